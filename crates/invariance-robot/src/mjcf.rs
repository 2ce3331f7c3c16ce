//! MJCF (placeholder)
