//! Fuzz target: the MJCF reader of `invariance-robot` fed arbitrary text.
//!
//! The contract under test (`Model::load_mjcf_str`): any text gives a model or a
//! `RobotError` naming the element, never a panic; a model that loads evaluates as in
//! the `urdf` target.

#![no_main]

use invariance_robot::{LoadOptions, Model};
use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let options = LoadOptions::default().accepting_nonphysical_inertia();
    if let Ok(loaded) = Model::load_mjcf_str(text, &options) {
        common::evaluate(&loaded.model);
    }
});
