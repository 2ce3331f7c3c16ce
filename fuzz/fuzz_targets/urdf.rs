//! Fuzz target: the URDF reader of `invariance-robot` fed arbitrary text.
//!
//! The contract under test (`Model::load_urdf_str`): any text gives a model or a
//! `RobotError` naming the element; never a panic, a stack overflow or an allocation
//! beyond the loader's limits. A model that loads must evaluate: at `q = 0`, `q' = 0`
//! and at one state inside its limits, `update` either succeeds with a finite `M`
//! and bias or reports the mass matrix as not positive definite; a successful state
//! gives finite Jacobians and forward dynamics.

#![no_main]

use invariance_robot::{LoadOptions, Model};
use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let options = LoadOptions::default().accepting_nonphysical_inertia();
    if let Ok(loaded) = Model::load_urdf_str(text, &options) {
        common::evaluate(&loaded.model);
    }
});
