//! The sampled-data loop (SPEC 7): at every sample `t_k = k T_A` the nominal
//! controller computes `u_no` from the measured state, the invariance filter (or
//! none) turns it into `u_k`, and the plant runs continuously over
//! `[t_k, t_k + T_A]` with `u_k` held (zero-order hold). The constraint values are
//! recorded at the samples and at `P >= 10` equally spaced points inside every
//! interval, from the plant's exact or sub-stepped solution.
//!
//! When the plant is not the filter's model (SPEC 14) the loop can also apply each
//! command one sample late ([`Simulation::actuation_delay`]), add seeded noise to
//! the state the controller measures ([`Simulation::measurement_noise`]), and, given
//! the constraint model of the true plant ([`Simulation::truth`]), record at every
//! sample the model error `z_true - (a^T u + b)` of every constraint against the
//! filter's outputs and the bound the filter declared.
//!
//! A constraint the filter knows only from measurements (SPEC 13,
//! [`Simulation::perceived`]) is measured at every sample `t_k` from its true
//! motion and set on the filter's model before the step; the monitor keeps the
//! true motion.

use crate::error::SimError;
use crate::metrics::{self, Metrics};
use crate::monitor::ConstraintMonitor;
use crate::nominal::NominalController;
use crate::perception::PerceivedConstraint;
use crate::perturbation::{MeasurementNoise, TrueConstraintModel};
use crate::plant::Plant;
use crate::reference::Reference;
use invariance_control::{
    invariance_function, Case, CommandSource, ConstraintModel, DynConstraintModel, DynLaw,
    InputLimits, InvarianceFilter, Measurement,
};
use std::time::Instant;

/// Fewest inter-sample points per interval (SPEC 7).
pub const MIN_INTER_SAMPLE_POINTS: usize = 10;

/// Most inter-sample points per interval: a bound that keeps the buffers small.
pub const MAX_INTER_SAMPLE_POINTS: usize = 1000;

/// The one check of the number of inter-sample points, for the simulation and the
/// scenario files.
///
/// # Errors
/// [`SimError::InvalidParameter`] outside
/// [`MIN_INTER_SAMPLE_POINTS`]`..=`[`MAX_INTER_SAMPLE_POINTS`].
pub fn check_inter_sample_points(points: usize) -> Result<(), SimError> {
    // The reasons spell the bounds out (a `&'static str`); a test ties them.
    let reason = if points < MIN_INTER_SAMPLE_POINTS {
        "must be at least 10 (SPEC 7)"
    } else if points > MAX_INTER_SAMPLE_POINTS {
        "must be at most 1000"
    } else {
        return Ok(());
    };
    Err(SimError::InvalidParameter {
        name: "inter-sample points",
        value: points as f64,
        reason,
    })
}

/// Most samples per run: the trace holds about 200 bytes per sample of the paper's
/// plant, so this bound keeps a run below about 2 GB.
pub const MAX_SAMPLES: usize = 10_000_000;

/// How often, in samples, the progress callback is called.
pub const PROGRESS_CHUNK: usize = 1000;

/// The filter type the simulation runs: any model, any law, chosen at run time.
pub type DynFilter = InvarianceFilter<DynConstraintModel, DynLaw>;

/// What sits between the nominal controller and the plant.
pub enum Controller {
    /// No filter: `u = u_no` (the law `nominal` of scenario files).
    Unfiltered,
    /// An invariance filter.
    Filter(Box<DynFilter>),
    /// No filter, through an actuator that saturates: `u = u_no` clipped to the
    /// input limits (the law `nominal` of a scenario with `input_limits`).
    Saturating(InputLimits),
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Controller::Unfiltered => f.write_str("Controller::Unfiltered"),
            Controller::Filter(filter) => write!(f, "Controller::Filter({})", filter.law().name()),
            Controller::Saturating(_) => f.write_str("Controller::Saturating"),
        }
    }
}

/// A plant, a nominal controller, a reference and the timing of a run.
pub struct Simulation {
    /// The plant.
    pub plant: Box<dyn Plant>,
    /// The nominal controller.
    pub nominal: Box<dyn NominalController>,
    /// The reference trajectory.
    pub reference: Box<dyn Reference>,
    /// Sampling interval `T_A`, seconds.
    pub sampling_interval: f64,
    /// End time `T_end`, seconds.
    pub end_time: f64,
    /// The state at `t = 0`.
    pub initial_state: Vec<f64>,
    /// Inter-sample points per interval, at least [`MIN_INTER_SAMPLE_POINTS`].
    pub inter_sample_points: usize,
    /// The plant applies each command one sample late: the command computed at
    /// `t_k` acts over `[t_(k+1), t_(k+2))`, zero torque over the first interval
    /// (SPEC 14.3).
    pub actuation_delay: bool,
    /// Noise on the state the nominal controller and the filter measure; the
    /// plant, the constraint values and the metrics keep the true state.
    pub measurement_noise: Option<MeasurementNoise>,
    /// The constraint model of the true plant (the filter's constraints on the
    /// plant's own parameters), for the model error of every sample.
    pub truth: Option<TrueConstraintModel>,
    /// Constraints the filter knows only from measurements (SPEC 13): before
    /// every sample each is measured at `t_k` and set on the filter's model; the
    /// monitor keeps their true geometry.
    pub perceived: Vec<PerceivedConstraint>,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("sampling_interval", &self.sampling_interval)
            .field("end_time", &self.end_time)
            .field("initial_state", &self.initial_state)
            .field("inter_sample_points", &self.inter_sample_points)
            .field("actuation_delay", &self.actuation_delay)
            .field("measurement_noise", &self.measurement_noise)
            .field("perceived", &self.perceived)
            .finish_non_exhaustive()
    }
}

/// Everything recorded during one run. Series of samples are stored row after
/// row: `state[k * n..(k + 1) * n]` is `x(t_k)`.
#[derive(Clone, Debug)]
pub struct Trace {
    /// State dimension `n`.
    pub state_dim: usize,
    /// Input dimension `m`.
    pub input_dim: usize,
    /// Output dimension `p`.
    pub output_dim: usize,
    /// Number of constraints `l`.
    pub constraints: usize,
    /// Sample times `t_0 .. t_N` (`N + 1` values).
    pub time: Vec<f64>,
    /// States `x(t_0) .. x(t_N)`.
    pub state: Vec<f64>,
    /// Outputs `y_out(t_0) .. y_out(t_N)` ([`Plant::output`]): the leading state
    /// entries, or a robot arm's tool position.
    pub output: Vec<f64>,
    /// Reference positions `y_des(t_0) .. y_des(t_N)`.
    pub reference: Vec<f64>,
    /// Nominal commands `u_no,0 .. u_no,N-1`.
    pub u_no: Vec<f64>,
    /// Commands `u_0 .. u_{N-1}` held over each interval.
    pub u: Vec<f64>,
    /// Per sample and constraint: in the active set `K`.
    pub active: Vec<bool>,
    /// Per sample and constraint: the law's case.
    pub cases: Vec<Case>,
    /// Per sample: how the command was computed.
    pub solution: Vec<CommandSource>,
    /// Per sample: the input limits changed the command (SPEC 10).
    pub saturated: Vec<bool>,
    /// Constraint values `h_i(x(t_k))`, `N + 1` rows of `l`.
    pub constraint_values: Vec<f64>,
    /// Largest constraint value over the inter-sample points of each interval,
    /// `N` rows of `l`.
    pub inter_sample_max: Vec<f64>,
    /// Controller time of every sample, seconds.
    pub step_time: Vec<f64>,
    /// Per sample and constraint: `Phi_i(xi_i, gamma_i) > 0` at the filter's
    /// outputs, outside the invariant set (SPEC 11); false without a filter.
    pub outside_invariant_set: Vec<bool>,
    /// Per sample: the filter's report claims the guarantee
    /// (`Report::guarantee_holds`); false without a filter, which claims none.
    pub guarantee_claimed: Vec<bool>,
    /// Per sample and constraint, with a filter and the true plant's model: the
    /// model error `z_true,i - (a_i^T u + b_i)` at the measured state and the
    /// command the plant applies (SPEC 14); empty otherwise.
    pub model_error: Vec<f64>,
    /// Per sample and constraint, with a filter: the bound `eps_i` it declared
    /// (zeros without one).
    pub model_error_bound: Vec<f64>,
}

impl Trace {
    /// Samples of a filtered run whose report does not claim the guarantee; 0
    /// for a run without a filter (which claims none).
    fn guarantee_lost_steps(&self) -> usize {
        if self.model_error_bound.is_empty() {
            0
        } else {
            self.guarantee_claimed.iter().filter(|&&g| !g).count()
        }
    }

    /// Number of control samples `N`.
    pub fn samples(&self) -> usize {
        self.step_time.len()
    }

    /// The corrective flag of every sample (SPEC 8).
    pub fn corrective_flags(&self) -> Vec<bool> {
        metrics::corrective_flags(&self.u, &self.u_no, self.input_dim)
    }

    /// The metrics of SPEC 8.
    pub fn metrics(&self) -> Metrics {
        let flags = self.corrective_flags();
        let p = self.output_dim;
        let squared_errors: f64 = (1..self.time.len())
            .map(|k| {
                let y = &self.output[k * p..(k + 1) * p];
                let r = &self.reference[k * p..(k + 1) * p];
                y.iter().zip(r).map(|(a, b)| (a - b) * (a - b)).sum::<f64>()
            })
            .sum();
        let rows = self.time.len().saturating_sub(1);
        let times = metrics::timing_statistics(&self.step_time);
        Metrics {
            max_violation: metrics::max_violation(&self.constraint_values)
                .max(metrics::max_violation(&self.inter_sample_max)),
            corrective_steps: metrics::corrective_steps(&flags),
            switches: metrics::switches(&flags),
            total_variation_u: metrics::total_variation(&self.u, self.input_dim),
            max_command_jump: metrics::max_command_jump(&self.u, self.input_dim),
            rms_tracking: metrics::rms_of_squares(squared_errors, rows),
            step_time_median_s: times.median,
            step_time_p99_s: times.p99,
            step_time_p999_s: times.p999,
            step_time_max_s: times.max,
            saturated_steps: self.saturated.iter().filter(|&&s| s).count(),
            outside_invariant_set_steps: metrics::flagged_steps(
                &self.outside_invariant_set,
                self.constraints,
            ),
            max_model_error: metrics::max_abs(&self.model_error),
            max_model_error_over_bound: metrics::max_error_over_bound(
                &self.model_error,
                &self.model_error_bound,
            ),
            guarantee_lost_steps: self.guarantee_lost_steps(),
            false_guarantee_steps: metrics::false_guarantee_steps(
                &self.guarantee_claimed,
                &self.constraint_values,
                &self.inter_sample_max,
                self.constraints,
            ),
        }
    }
}

impl Simulation {
    /// Number of control samples `N = round(T_end / T_A)`.
    pub fn samples(&self) -> usize {
        (self.end_time / self.sampling_interval).round() as usize
    }

    fn validate(&self, monitor: &dyn ConstraintMonitor) -> Result<(), SimError> {
        let n = self.plant.state_dim();
        let p = self.plant.output_dim();
        for (name, value) in [
            ("sampling interval T_A", self.sampling_interval),
            ("end time T_end", self.end_time),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(SimError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        check_inter_sample_points(self.inter_sample_points)?;
        let samples = self.end_time / self.sampling_interval;
        if samples > MAX_SAMPLES as f64 {
            return Err(SimError::InvalidParameter {
                name: "samples T_end / T_A",
                value: samples,
                reason: "must be at most 10,000,000 per run",
            });
        }
        let checks = [
            ("initial state", n, self.initial_state.len()),
            (
                "reference dimension (plant output)",
                p,
                self.reference.dim(),
            ),
            ("constraint model state dimension", n, monitor.state_dim()),
            (
                "nominal controller axes (plant output)",
                p,
                self.nominal.dim(),
            ),
            (
                "plant state (the nominal controller's layout, x = (q, q') for the robots)",
                self.nominal.state_dim(),
                n,
            ),
        ];
        for (what, expected, got) in checks {
            if expected != got {
                return Err(SimError::DimensionMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        Ok(())
    }

    /// Runs `controller` from the initial state to `T_end`. `monitor` evaluates
    /// the constraint values `h_i(x)` at samples and inter-sample points; `progress` is called with the number of samples done since its
    /// last call, every [`PROGRESS_CHUNK`] samples and at the end.
    ///
    /// # Errors
    /// [`SimError`] for inconsistent dimensions or parameters, a failing filter
    /// step, or a non-finite state.
    pub fn run(
        &mut self,
        controller: &mut Controller,
        monitor: &mut dyn ConstraintMonitor,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Trace, SimError> {
        self.validate(&*monitor)?;
        if let Controller::Filter(filter) = controller {
            if filter.model().state_dim() != self.plant.state_dim()
                || filter.model().input_dim() != self.plant.input_dim()
            {
                return Err(SimError::DimensionMismatch {
                    what: "filter model state dimension",
                    expected: self.plant.state_dim(),
                    got: filter.model().state_dim(),
                });
            }
        }
        let n = self.plant.state_dim();
        let m = self.plant.input_dim();
        let p = self.plant.output_dim();
        let l = monitor.len();
        let samples = self.samples();
        let points = self.inter_sample_points;
        let t_a = self.sampling_interval;

        let mut trace = Trace {
            state_dim: n,
            input_dim: m,
            output_dim: p,
            constraints: l,
            time: Vec::with_capacity(samples + 1),
            state: Vec::with_capacity((samples + 1) * n),
            output: Vec::with_capacity((samples + 1) * p),
            reference: Vec::with_capacity((samples + 1) * p),
            u_no: Vec::with_capacity(samples * m),
            u: Vec::with_capacity(samples * m),
            active: Vec::with_capacity(samples * l),
            cases: Vec::with_capacity(samples * l),
            solution: Vec::with_capacity(samples),
            saturated: Vec::with_capacity(samples),
            constraint_values: Vec::with_capacity((samples + 1) * l),
            inter_sample_max: Vec::with_capacity(samples * l),
            step_time: Vec::with_capacity(samples),
            outside_invariant_set: Vec::with_capacity(samples * l),
            guarantee_claimed: Vec::with_capacity(samples),
            model_error: Vec::new(),
            model_error_bound: Vec::new(),
        };
        let filtered = matches!(controller, Controller::Filter(_));
        let mut truth = match (&self.truth, filtered) {
            (Some(truth), true) => {
                let model = truth.model();
                if model.state_dim() != n || model.input_dim() != m {
                    return Err(SimError::DimensionMismatch {
                        what: "true plant's constraint model state dimension",
                        expected: n,
                        got: model.state_dim(),
                    });
                }
                let data = truth.new_data()?;
                if data.1.len() != l {
                    return Err(SimError::DimensionMismatch {
                        what: "true plant's constraints (one per monitored constraint)",
                        expected: l,
                        got: data.1.len(),
                    });
                }
                trace.model_error.reserve(samples * l);
                Some((truth, data, vec![0.0; l]))
            }
            _ => None,
        };
        if filtered {
            trace.model_error_bound.reserve(samples * l);
        }
        let mut noise = self.measurement_noise.clone();
        if let Some(noise) = &mut noise {
            noise.restart();
        }
        for perceived in &mut self.perceived {
            perceived.restart();
        }
        let mut sensed = vec![Measurement::Clear; self.perceived.len()];
        let mut measured = vec![0.0; n];
        let mut applied = vec![0.0; m];
        let mut values = vec![0.0; l];
        let mut x = self.initial_state.clone();
        let mut next = vec![0.0; n];
        let mut interior = vec![0.0; points * n];
        let mut position = vec![0.0; p];
        let mut velocity = vec![0.0; p];
        let mut output = vec![0.0; p];
        let mut u_no = vec![0.0; m];
        let mut u = vec![0.0; m];
        let mut pending = 0;

        for k in 0..=samples {
            let t = k as f64 * t_a;
            self.reference.sample(t, &mut position, &mut velocity);
            trace.time.push(t);
            trace.state.extend_from_slice(&x);
            self.plant.output(&x, &mut output);
            trace.output.extend_from_slice(&output);
            trace.reference.extend_from_slice(&position);
            monitor.values_at(t, &x, &mut values)?;
            trace.constraint_values.extend_from_slice(&values);
            if k == samples {
                break;
            }

            let seen: &[f64] = match &mut noise {
                Some(noise) => {
                    noise.measure(&x, m, &mut measured);
                    &measured
                }
                None => &x,
            };
            self.nominal
                .command(t, seen, &position, &velocity, &mut u_no);
            // The sensor's draws are not the controller's time; setting what it
            // measured on the filter's model is.
            for (perceived, slot) in self.perceived.iter_mut().zip(&mut sensed) {
                *slot = perceived.measure(t);
            }
            let start = Instant::now();
            match controller {
                Controller::Unfiltered => u.copy_from_slice(&u_no),
                Controller::Filter(filter) => {
                    for (perceived, measurement) in self.perceived.iter().zip(&sensed) {
                        filter.set_measurement(perceived.row(), measurement)?;
                    }
                    u.copy_from_slice(filter.step_at(t, seen, &u_no, t_a)?);
                }
                Controller::Saturating(limits) => {
                    u.copy_from_slice(&u_no);
                    limits.clip(&mut u);
                }
            }
            trace.step_time.push(start.elapsed().as_secs_f64());
            trace.u_no.extend_from_slice(&u_no);
            trace.u.extend_from_slice(&u);
            match controller {
                Controller::Unfiltered | Controller::Saturating(_) => {
                    let clipped = u != u_no;
                    trace.active.extend((0..l).map(|_| false));
                    trace.outside_invariant_set.extend((0..l).map(|_| false));
                    trace.cases.extend((0..l).map(|_| Case::None));
                    trace.guarantee_claimed.push(false);
                    trace.solution.push(if clipped {
                        CommandSource::Clipped
                    } else {
                        CommandSource::PassThrough
                    });
                    trace.saturated.push(clipped);
                }
                Controller::Filter(filter) => {
                    let report = filter.report();
                    trace.active.extend((0..l).map(|i| report.is_active(i)));
                    let outputs = filter.outputs();
                    trace.outside_invariant_set.extend(
                        (0..outputs.len())
                            .map(|i| invariance_function(outputs.xi(i), outputs.gamma(i)) > 0.0),
                    );
                    trace.cases.extend_from_slice(report.cases());
                    trace.solution.push(report.command_source());
                    trace.saturated.push(report.input_saturated());
                    trace.guarantee_claimed.push(report.guarantee_holds());
                    trace
                        .model_error_bound
                        .extend_from_slice(filter.model_error_at_command());
                }
            }
            if !self.actuation_delay {
                applied.copy_from_slice(&u);
            }
            if let (Some((truth, data, z)), Controller::Filter(filter)) = (&mut truth, &*controller)
            {
                truth.pseudo_inputs(t, seen, &applied, data, z)?;
                let filled = filter.outputs();
                trace.model_error.extend(
                    z.iter()
                        .enumerate()
                        .map(|(i, zi)| zi - filled.pseudo_input(i, &applied)),
                );
            }

            self.plant
                .step(&x, &applied, t_a, &mut next, &mut interior)?;
            if self.actuation_delay {
                applied.copy_from_slice(&u);
            }
            if next.iter().any(|v| !v.is_finite()) {
                return Err(SimError::NonFiniteState { sample: k + 1 });
            }
            let row = trace.inter_sample_max.len();
            trace
                .inter_sample_max
                .extend((0..l).map(|_| f64::NEG_INFINITY));
            monitor.raise_max_at(
                t,
                t_a,
                &interior,
                &mut values,
                &mut trace.inter_sample_max[row..],
            )?;
            x.copy_from_slice(&next);
            pending += 1;
            if pending == PROGRESS_CHUNK {
                progress(pending);
                pending = 0;
            }
        }
        if pending > 0 {
            progress(pending);
        }
        Ok(trace)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monitor::PlaneMonitor;
    use crate::nominal::{ExternalForce, Impedance};
    use crate::plant::CartesianRobot;
    use crate::reference::Constant;
    use invariance_control::LinearConstraint;

    /// One axis of mass 1 pushed back by a constant 2 N, starting at the wall
    /// `q <= 0` with `q' = 1`: `q(t) = t - t^2` is 0 at both samples of the single
    /// interval `[0, 1]` and positive between them.
    fn thrown_at_the_wall(points: usize) -> Trace {
        let mut simulation = Simulation {
            plant: Box::new(CartesianRobot::diagonal(&[1.0]).unwrap()),
            nominal: Box::new(
                Impedance::new(vec![0.0], vec![0.0], ExternalForce::Constant(vec![-2.0])).unwrap(),
            ),
            reference: Box::new(Constant::new(vec![0.0])),
            sampling_interval: 1.0,
            end_time: 1.0,
            initial_state: vec![0.0, 1.0],
            inter_sample_points: points,
            actuation_delay: false,
            measurement_noise: None,
            truth: None,
            perceived: Vec::new(),
        };
        let wall = LinearConstraint::new(vec![1.0], 0.0, -1.0);
        let mut monitor = PlaneMonitor::new(1, &[wall]).unwrap();
        simulation
            .run(&mut Controller::Unfiltered, &mut monitor, &mut |_| {})
            .unwrap()
    }

    /// A unit mass at rest under a stiffness of 1 towards 1 m and a constant
    /// push of -2 N, over two intervals of 1 s, unfiltered.
    fn pushed(delay: bool, noise: Option<MeasurementNoise>) -> Trace {
        let mut simulation = Simulation {
            plant: Box::new(CartesianRobot::diagonal(&[1.0]).unwrap()),
            nominal: Box::new(
                Impedance::new(vec![1.0], vec![0.0], ExternalForce::Constant(vec![-2.0])).unwrap(),
            ),
            reference: Box::new(Constant::new(vec![1.0])),
            sampling_interval: 1.0,
            end_time: 2.0,
            initial_state: vec![0.0, 0.0],
            inter_sample_points: 10,
            actuation_delay: delay,
            measurement_noise: noise,
            truth: None,
            perceived: Vec::new(),
        };
        let wall = LinearConstraint::new(vec![1.0], 0.0, -10.0);
        let mut monitor = PlaneMonitor::new(1, &[wall]).unwrap();
        simulation
            .run(&mut Controller::Unfiltered, &mut monitor, &mut |_| {})
            .unwrap()
    }

    #[test]
    fn a_delayed_plant_holds_zero_then_each_command_one_interval_late() {
        // u_0 = 1 (1 - 0) - 2 = -1 N; prompt: q(1) = -1/2, q'(1) = -1.
        let prompt = pushed(false, None);
        assert_eq!(prompt.u[0], -1.0);
        assert_eq!(prompt.state[2..4], [-0.5, -1.0]);
        // Delayed: zero force over [0, 1], the mass stays at rest; u_0 acts over
        // [1, 2]: the state at 2 is the prompt plant's at 1.
        let late = pushed(true, None);
        assert_eq!(late.u[..2], [-1.0, -1.0]);
        assert_eq!(late.state[2..4], [0.0, 0.0]);
        assert_eq!(late.state[4..6], [-0.5, -1.0]);
    }

    #[test]
    fn measurement_noise_changes_what_the_controller_sees_not_the_plant() {
        let clean = pushed(false, None);
        let silent = pushed(false, Some(MeasurementNoise::new(0.0, 0.0, 3).unwrap()));
        assert_eq!(clean.u, silent.u);
        let noisy = pushed(false, Some(MeasurementNoise::new(0.1, 0.1, 3).unwrap()));
        let again = pushed(false, Some(MeasurementNoise::new(0.1, 0.1, 3).unwrap()));
        // The command reads the noisy position; the plant integrates that
        // command from the true state (recorded as it is), the same every run.
        assert_ne!(noisy.u[0], clean.u[0]);
        assert_eq!(noisy.u, again.u);
        assert_eq!(noisy.state[..2], [0.0, 0.0]);
        let q1 = noisy.u[0] / 2.0;
        assert!((noisy.state[2] - q1).abs() < 1e-15);
    }

    #[test]
    fn violation_between_the_samples_is_measured_on_the_interior_points() {
        let trace = thrown_at_the_wall(10);
        assert_eq!(trace.samples(), 1);
        assert!(trace.constraint_values.iter().all(|h| h.abs() < 1e-15));
        // Highest interior point s = 5/11 (or 6/11): q = 30/121.
        let expected = 30.0 / 121.0;
        assert!((trace.inter_sample_max[0] - expected).abs() < 1e-15);
        assert!((trace.metrics().max_violation - expected).abs() < 1e-15);
        // Eleven points, s = j/12: the peak s = 1/2 is one of them.
        let finer = thrown_at_the_wall(11);
        assert!((finer.metrics().max_violation - 0.25).abs() < 1e-15);
    }

    #[test]
    fn the_reasons_of_the_inter_sample_check_name_its_bounds() {
        for (points, bound) in [
            (MIN_INTER_SAMPLE_POINTS - 1, MIN_INTER_SAMPLE_POINTS),
            (MAX_INTER_SAMPLE_POINTS + 1, MAX_INTER_SAMPLE_POINTS),
        ] {
            match check_inter_sample_points(points) {
                Err(SimError::InvalidParameter { reason, .. }) => {
                    assert!(reason.contains(&bound.to_string()), "{reason}")
                }
                other => panic!("{other:?}"),
            }
        }
        for points in [MIN_INTER_SAMPLE_POINTS, MAX_INTER_SAMPLE_POINTS] {
            assert!(check_inter_sample_points(points).is_ok());
        }
    }

    #[test]
    fn fewer_than_ten_inter_sample_points_are_rejected() {
        let mut simulation = Simulation {
            plant: Box::new(CartesianRobot::diagonal(&[1.0]).unwrap()),
            nominal: Box::new(Impedance::new(vec![0.0], vec![0.0], ExternalForce::Zero).unwrap()),
            reference: Box::new(Constant::new(vec![0.0])),
            sampling_interval: 1.0,
            end_time: 1.0,
            initial_state: vec![0.0, 1.0],
            inter_sample_points: 9,
            actuation_delay: false,
            measurement_noise: None,
            truth: None,
            perceived: Vec::new(),
        };
        let wall = LinearConstraint::new(vec![1.0], 0.0, -1.0);
        let mut monitor = PlaneMonitor::new(1, &[wall]).unwrap();
        let result = simulation.run(&mut Controller::Unfiltered, &mut monitor, &mut |_| {});
        assert!(matches!(
            result,
            Err(SimError::InvalidParameter {
                name: "inter-sample points",
                ..
            })
        ));
    }

    #[test]
    fn tracking_error_is_measured_at_the_next_sample_and_progress_counts_every_sample() {
        // At rest 0.1 m from a constant reference, no force: the error stays 0.1.
        let mut simulation = Simulation {
            plant: Box::new(CartesianRobot::diagonal(&[1.0, 1.0]).unwrap()),
            nominal: Box::new(
                Impedance::new(vec![0.0; 2], vec![0.0; 2], ExternalForce::Zero).unwrap(),
            ),
            reference: Box::new(Constant::new(vec![0.1, 0.0])),
            sampling_interval: 1e-3,
            end_time: 2.5,
            initial_state: vec![0.0; 4],
            inter_sample_points: 10,
            actuation_delay: false,
            measurement_noise: None,
            truth: None,
            perceived: Vec::new(),
        };
        let wall = LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0);
        let mut monitor = PlaneMonitor::new(2, &[wall]).unwrap();
        let mut done = 0;
        let trace = simulation
            .run(&mut Controller::Unfiltered, &mut monitor, &mut |n| {
                done += n
            })
            .unwrap();
        assert_eq!(done, 2500);
        let m = trace.metrics();
        assert!((m.rms_tracking - 0.1).abs() < 1e-12, "{}", m.rms_tracking);
        assert_eq!((m.corrective_steps, m.switches), (0, 0));
        assert_eq!(m.max_violation, 0.0);
    }
}
