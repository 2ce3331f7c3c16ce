//! # Sampled-data simulation of invariance control
//!
//! The layer between the control library (`invariance-control`, no I/O, no time
//! stepping) and the command line: continuous plants under zero-order hold
//! ([`plant`]), nominal controllers ([`nominal`]), reference trajectories
//! ([`mod@reference`]), the sampled-data loop with inter-sample constraint values
//! ([`simulation`], SPEC 7), the metrics of SPEC 8 ([`metrics`]) and scenario
//! files ([`scenario`]). It writes no files; `invariance-report` does. Plants
//! that are not the filter's model, and measurement noise, are in
//! [`perturbation`] (SPEC 14); constraints the filter knows only from measurements
//! in [`perception`] (SPEC 13).
//!
//! ```
//! use invariance_sim::scenario::Scenario;
//!
//! let text = r#"
//! name = "wall"
//! sampling_interval = 0.001
//! end_time = 0.5
//! gamma = -18.0
//! initial_state = [0.6, 0.0]
//! [plant]
//! kind = "cartesian_robot"
//! mass = [15.0]
//! [nominal]
//! kind = "impedance"
//! stiffness = [600.0]
//! damping = [80.0]
//! [reference]
//! kind = "constant"
//! position = [0.8]
//! [[constraint]]
//! kind = "plane"
//! normal = [1.0]
//! offset = -0.70
//! [[variant]]
//! name = "base"
//! [[law]]
//! kind = "novel"
//! "#;
//! let scenario = Scenario::from_toml(text, "wall.toml")?;
//! let mut simulation = scenario.simulation()?;
//! let variant = &scenario.variants()[0];
//! let mut controller = scenario.controller(variant, &scenario.laws()[0])?;
//! let mut monitor = scenario.monitor(variant)?;
//! let trace = simulation.run(&mut controller, monitor.as_mut(), &mut |_| {})?;
//! let metrics = trace.metrics();
//! assert!(metrics.max_violation <= 1e-12); // the wall holds, between samples too
//! assert!(metrics.corrective_steps > 0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod arm;
pub mod error;
pub mod metrics;
pub mod monitor;
pub mod nominal;
pub mod perception;
pub mod perturbation;
pub mod plant;
pub mod reference;
pub mod scenario;
pub mod simulation;
pub mod sweep;

pub use error::{ScenarioError, SimError};
pub use metrics::Metrics;
pub use monitor::{ConstraintMonitor, ModelMonitor, PlaneMonitor};
pub use scenario::{Constraint, LawSpec, Outline, Scenario, Variant};
pub use simulation::{Controller, Simulation, Trace};
pub use sweep::{Axis, Sweep, SweepError, SweepRow};
