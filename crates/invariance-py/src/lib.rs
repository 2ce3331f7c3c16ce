//! # invariance_control._core
//!
//! The native module of the Python package `invariance_control`: the filter, its
//! laws and constraint models, scenario runs and the robot model, over the Rust
//! crates `invariance-control`, `invariance-sim`, `invariance-report` and
//! `invariance-robot`. Arrays go in and out as `float64` NumPy arrays (read in
//! place when C-contiguous); every library error becomes a Python exception with
//! the library's message (module `errors`).

mod arrays;
mod errors;
mod filter;
mod laws;
mod models;
mod position;
mod report;
mod robot;
mod robot_constraints;
mod scenarios;
mod sweeps;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("InvarianceError", py.get_type::<errors::InvarianceError>())?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add_class::<models::PyLinearConstraints>()?;
    m.add_function(wrap_pyfunction!(models::cartesian_robot, m)?)?;
    m.add_function(wrap_pyfunction!(models::linear, m)?)?;
    m.add_class::<laws::PyStandardLaw>()?;
    m.add_class::<laws::PyEulerLookAheadLaw>()?;
    m.add_class::<laws::PyChatteringReductionLaw>()?;
    m.add_class::<laws::PyCbfQpLaw>()?;
    m.add_class::<laws::PySmoothBrakingLaw>()?;
    m.add_function(wrap_pyfunction!(laws::fitted_pole, m)?)?;
    m.add_function(wrap_pyfunction!(laws::fitted_gamma, m)?)?;
    m.add_class::<laws::PyLaw>()?;
    m.add_function(wrap_pyfunction!(laws::law, m)?)?;
    m.add_function(wrap_pyfunction!(laws::laws, m)?)?;
    m.add_class::<filter::PyFilter>()?;
    m.add_class::<filter::PyOutputFilter>()?;
    m.add_class::<report::PyReport>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<robot_constraints::PyRobotConstraints>()?;
    m.add_class::<position::PyPositionConstraints>()?;
    m.add_function(wrap_pyfunction!(scenarios::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios::check_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::sweep_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweeps::sweep_local, m)?)?;
    Ok(())
}
