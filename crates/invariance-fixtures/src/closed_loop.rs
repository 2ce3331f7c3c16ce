//! One sampled-data closed loop (SPEC 7): at every sample `t_k` a nominal
//! command is computed from the state, the filter corrects it, the command is held
//! over `[t_k, t_k + T]`, and the plant moves along its exact flow. The caller sees
//! every interval (state, commands, the filter's report, the exact flow), checks
//! the continuous output at interior points through the flow, and may stop the
//! run by returning `ControlFlow::Break`.

use crate::zoh::{HeldInputPlant, IntervalFlow};
use invariance_control::{ConstraintModel, CorrectiveLaw, InvarianceFilter};
use std::ops::ControlFlow;

/// One sampling interval of a run, as [`run_closed_loop`] hands it to the observer.
pub struct Interval<'a, M: ConstraintModel, L: CorrectiveLaw, F> {
    /// Index of the sample, from 0.
    pub step: usize,
    /// The state at the sample.
    pub x: &'a [f64],
    /// The nominal command.
    pub u_no: &'a [f64],
    /// The filter's command, held over the interval (checked finite).
    pub u: &'a [f64],
    /// The filter after the step: its report, outputs and model.
    pub filter: &'a InvarianceFilter<M, L>,
    /// The exact flow over the interval.
    pub flow: &'a F,
    /// The sampling interval `T`.
    pub sampling_interval: f64,
}

/// Runs `steps` samples of `filter` on `plant` from `x0` with sampling interval
/// `t`; sample `k` is at time `k t` ([`InvarianceFilter::step_at`], so that
/// constraints that move are evaluated at their time; a time-invariant model
/// gives what `step` gives). At each sample `nominal(step, x)` gives the nominal command; after the
/// filter's step, `observe` sees the interval; the state then moves to the end of
/// the interval's exact flow. Returns `Break(b)` from the first observer that
/// breaks (the state is not advanced past that interval), else `Continue(())`.
///
/// Panics if the filter rejects a step or returns a non-finite command: in the
/// set-ups the fixtures serve, both are faults the test must report.
pub fn run_closed_loop<M, L, P, B>(
    filter: &mut InvarianceFilter<M, L>,
    plant: &P,
    x0: &[f64],
    t: f64,
    steps: usize,
    mut nominal: impl FnMut(usize, &[f64]) -> Vec<f64>,
    mut observe: impl FnMut(&Interval<'_, M, L, P::Flow>) -> ControlFlow<B>,
) -> ControlFlow<B>
where
    M: ConstraintModel,
    L: CorrectiveLaw,
    P: HeldInputPlant,
{
    let mut x = x0.to_vec();
    for step in 0..steps {
        let u_no = nominal(step, &x);
        let u = filter
            .step_at(step as f64 * t, &x, &u_no, t)
            .expect("valid step")
            .to_vec();
        assert!(
            u.iter().all(|v| v.is_finite()),
            "non-finite command {u:?} at step {step}"
        );
        let flow = plant.flow(&x, &u, t);
        observe(&Interval {
            step,
            x: &x,
            u_no: &u_no,
            u: &u,
            filter,
            flow: &flow,
            sampling_interval: t,
        })?;
        x = flow.state(t);
    }
    ControlFlow::Continue(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zoh::{check_points, horner, ZeroOrderHold};
    use invariance_control::{ChatteringReductionLaw, LinearConstraint, LinearConstraints};
    use nalgebra::DMatrix;

    /// A single integrator `x' = u` pushed at `u_no = 1` towards `x <= 1` from
    /// `x = 0`: the novel law stops it before the boundary, and the loop hands over
    /// every interval in order with the flow the command implies.
    #[test]
    fn single_integrator_is_stopped_before_the_boundary() {
        let drift = DMatrix::zeros(1, 1);
        let input = DMatrix::from_element(1, 1, 1.0);
        let model = LinearConstraints::new(
            &drift,
            &input,
            &[LinearConstraint::new(vec![1.0], -1.0, -5.0)],
        )
        .expect("valid plant");
        let mut filter =
            InvarianceFilter::new(model, ChatteringReductionLaw::new()).expect("valid filter");
        let zoh = ZeroOrderHold::new(&drift, &input);
        let t = 0.01;
        let mut seen = 0;
        let mut worst = f64::NEG_INFINITY;
        let mut last = 0.0;
        let outcome: ControlFlow<()> = run_closed_loop(
            &mut filter,
            &zoh,
            &[0.0],
            t,
            300,
            |_, _| vec![1.0],
            |interval| {
                assert_eq!(interval.step, seen);
                seen += 1;
                // x(s) = x + u s exactly.
                let (output, _) = interval.flow.output_polynomial(&[1.0], -1.0, t);
                for s in check_points(t) {
                    let y = horner(&output, s);
                    assert!((y - (interval.x[0] + interval.u[0] * s - 1.0)).abs() < 1e-15);
                    worst = worst.max(y);
                }
                last = interval.x[0] + interval.u[0] * t;
                ControlFlow::Continue(())
            },
        );
        assert_eq!(outcome, ControlFlow::Continue(()));
        assert_eq!(seen, 300);
        assert!(worst <= 1e-12, "crossed the boundary: {worst}");
        assert!(last > 0.95, "did not approach the boundary: {last}");
    }

    #[test]
    fn breaking_stops_the_run() {
        let drift = DMatrix::zeros(1, 1);
        let input = DMatrix::from_element(1, 1, 1.0);
        let model = LinearConstraints::new(
            &drift,
            &input,
            &[LinearConstraint::new(vec![1.0], -1.0, -5.0)],
        )
        .expect("valid plant");
        let mut filter =
            InvarianceFilter::new(model, ChatteringReductionLaw::new()).expect("valid filter");
        let zoh = ZeroOrderHold::new(&drift, &input);
        let outcome = run_closed_loop(
            &mut filter,
            &zoh,
            &[0.0],
            0.01,
            100,
            |_, _| vec![1.0],
            |i| {
                if i.step == 7 {
                    ControlFlow::Break(i.step)
                } else {
                    ControlFlow::Continue(())
                }
            },
        );
        assert_eq!(outcome, ControlFlow::Break(7));
    }
}
