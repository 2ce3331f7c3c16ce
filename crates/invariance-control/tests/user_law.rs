//! A law written outside the library, in the three ways the library offers: a
//! [`TargetRule`] run by the shared active-set driver, a law that fills the
//! workspace step by step, and a decorator that post-processes another law's
//! command through [`Workspace::override_command`]. Checked against hand-computed
//! commands.

use invariance_control::{
    invariance_function, ActiveSetRounds, Case, ChatteringReductionLaw, CommandSource,
    ConstraintModel, ConstraintOutputs, CorrectiveLaw, Error, InvarianceFilter, LinearConstraint,
    LinearConstraints, TargetRule, Workspace,
};
use nalgebra::DMatrix;

const T_A: f64 = 1e-3;

/// Standard invariance control with half the braking: active when
/// `Phi(xi, gamma) >= 0` and `z > gamma / 2`, target `gamma / 2`.
struct HalfBraking;

impl TargetRule for HalfBraking {
    const NAME: &'static str = "half_braking";
    const ROUNDS: ActiveSetRounds = ActiveSetRounds::Single;

    fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        _sampling_interval: f64,
    ) -> Option<(Case, f64)> {
        let gamma = outputs.gamma(i);
        (invariance_function(outputs.xi(i), gamma) >= 0.0 && z > gamma / 2.0)
            .then_some((Case::Boundary, gamma / 2.0))
    }
}

/// A decorator: the inner law's command scaled by `gain` (a crude actuator model
/// a user might bolt on), handed out through the workspace so that the report
/// says what it breaks.
struct Scaled<L> {
    inner: L,
    gain: f64,
    command: Vec<f64>,
}

impl<L: CorrectiveLaw> CorrectiveLaw for Scaled<L> {
    fn name(&self) -> &'static str {
        "scaled"
    }

    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        self.inner
            .correct(outputs, u_no, sampling_interval, workspace, u)?;
        self.command.clear();
        self.command.extend(u.iter().map(|v| v * self.gain));
        workspace.override_command(outputs, &self.command)?;
        u.copy_from_slice(&self.command);
        Ok(())
    }
}

/// Keeps every constraint's pseudo input at most `-1` whenever its output is
/// within 1 cm of the boundary, computing the command through the workspace's
/// steps.
struct Cushion {
    calls: usize,
}

impl CorrectiveLaw for Cushion {
    fn name(&self) -> &'static str {
        "cushion"
    }

    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        self.calls += 1;
        workspace.begin(outputs, u_no, sampling_interval, u)?;
        for i in 0..outputs.len() {
            let z = workspace.report().nominal_pseudo_inputs()[i];
            if outputs.xi(i)[0] > -0.01 && z > -1.0 {
                workspace.activate(outputs, i, Case::Barrier, -1.0, z, u_no);
            }
        }
        workspace.correct_active(outputs, u_no, u)?;
        workspace.finish(outputs, u);
        Ok(())
    }
}

fn wall() -> LinearConstraints {
    LinearConstraints::cartesian_robot(
        &DMatrix::from_diagonal_element(2, 2, 15.0),
        &[
            LinearConstraint::new(vec![1.0, 0.0], -0.70, -18.0),
            LinearConstraint::new(vec![0.0, 1.0], -0.40, -18.0),
        ],
    )
    .unwrap()
}

#[test]
fn a_target_rule_law_runs_on_the_shared_driver() {
    let mut filter = InvarianceFilter::new(wall(), HalfBraking).unwrap();
    // Wall 0: 1 mm away at 0.3 m/s: Phi = -0.001 + 0.09 / 36 > 0, active; wall 1
    // far away. z_no = 100 / 15; target -9, so u_1 = 15 (-9) = -135.
    let x = [0.699, 0.0, 0.3, 0.0];
    let mut u = [0.0; 2];
    let report = filter.step_into(&x, &[100.0, 5.0], T_A, &mut u).unwrap();
    assert_eq!(report.active(), &[0]);
    assert_eq!(report.cases()[0], Case::Boundary);
    assert_eq!(report.command_source(), CommandSource::PseudoInverse);
    assert!((u[0] - -135.0).abs() < 1e-12, "{u:?}");
    assert_eq!(u[1], 5.0);
    assert!((report.targets()[1] - 5.0 / 15.0).abs() < 1e-15);
    assert_eq!(filter.law().name(), "half_braking");
}

#[test]
fn a_law_can_fill_the_workspace_itself() {
    let mut filter = InvarianceFilter::new(wall(), Cushion { calls: 0 }).unwrap();
    let x = [0.695, 0.395, 0.0, 0.0];
    let u = filter.step(&x, &[30.0, -60.0], T_A).unwrap().to_vec();
    let report = filter.report();
    // Wall 0: z_no = 2 > -1, corrected to -1 (u_1 = -15); wall 1: z_no = -4, kept.
    assert_eq!(report.active(), &[0]);
    assert!((u[0] - -15.0).abs() < 1e-12, "{u:?}");
    assert_eq!(u[1], -60.0);
    assert!((report.targets()[1] - -4.0).abs() < 1e-15);
    let z_no = report.nominal_pseudo_inputs();
    assert!((z_no[0] - 2.0).abs() < 1e-14 && (z_no[1] - -4.0).abs() < 1e-14);
    filter.step(&x, &[30.0, -60.0], T_A).unwrap();
    assert_eq!(filter.law().calls, 2);
    filter.law_mut().calls = 0;
    assert_eq!(filter.law().calls, 0);
    // The model and the outputs stay reachable for a law's diagnostics.
    assert_eq!(filter.model().relative_degrees(), &[2, 2]);
}

#[test]
fn a_decorator_overrides_the_command_and_the_report_says_what_it_breaks() {
    let scaled = |gain| Scaled {
        inner: ChatteringReductionLaw::new(),
        gain,
        command: Vec::with_capacity(2),
    };
    // Wall 0 threatened (2.6 mm away at 0.3 m/s, pushed by 100 N): the novel law
    // brakes (case 2b) with target z_c < 0; wall 1 far away.
    let x = [0.6974, 0.0, 0.3, 0.0];
    let u_no = [100.0, 5.0];
    let mut plain = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    let braking = plain.step(&x, &u_no, T_A).unwrap().to_vec();
    let target = plain.report().targets()[0];
    assert!(braking[0] < 0.0 && target < 0.0);

    // Scaling by 1 changes nothing but the source: every bound holds.
    let mut same = InvarianceFilter::new(wall(), scaled(1.0)).unwrap();
    let u = same.step(&x, &u_no, T_A).unwrap().to_vec();
    assert_eq!(u, braking);
    let report = same.report();
    assert_eq!(report.command_source(), CommandSource::Overridden);
    assert_eq!(report.max_shortfall(), 0.0);
    assert!(report.guarantee_holds());

    // Halving the brake misses wall 0's target by half of it (z = a u, a = 1/15):
    // the shortfall says so and the guarantee is not claimed. Wall 1's pseudo
    // input shrinks with its command: within its bound.
    let mut weak = InvarianceFilter::new(wall(), scaled(0.5)).unwrap();
    let u = weak.step(&x, &u_no, T_A).unwrap().to_vec();
    assert_eq!(u, [0.5 * braking[0], 2.5]);
    let report = weak.report();
    let z = u[0] / 15.0;
    assert!(
        (report.shortfall()[0] - (z - target)).abs() < 1e-12,
        "{report:?}"
    );
    assert!((z - target - -0.5 * target).abs() < 1e-12);
    assert_eq!(report.shortfall()[1], 0.0);
    assert!((report.targets()[1] - 2.5 / 15.0).abs() < 1e-15);
    assert_eq!(report.targets()[0], target, "the active target stays");
    assert!(!report.guarantee_holds());

    // Doubling the command raises wall 1's pseudo input above what the inner law
    // checked (5 / 15): that is a broken bound too.
    let mut strong = InvarianceFilter::new(wall(), scaled(2.0)).unwrap();
    strong.step(&x, &u_no, T_A).unwrap();
    let report = strong.report();
    assert!(
        (report.shortfall()[1] - 5.0 / 15.0).abs() < 1e-12,
        "{report:?}"
    );
    assert_eq!(
        report.shortfall()[0],
        0.0,
        "more braking keeps wall 0's bound"
    );
    assert!(!report.guarantee_holds());
}
