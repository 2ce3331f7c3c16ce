//! Fuzz target: the control step fed arbitrary `f64` states, nominal commands,
//! sampling intervals, controller parameters, plant matrices and constraints.
//!
//! The contract under test (SPEC 4.1, `CorrectiveLaw::correct`, `InvarianceFilter::step`):
//! whatever the numbers, a call returns an error or a finite command, and never
//! panics. Every law runs on every decoded problem, so one input checks all of them;
//! with fuzzed input limits (SPEC 10: the bounded QP and the least shortfall on the
//! dense QP of SPEC 6a.1) and a fuzzed declared model error (SPEC 14.1) where the
//! input carries them, and the report must not claim a guarantee it lost.

#![no_main]

use arbitrary::Arbitrary;
use invariance_control::diagnostics::{invariance_condition, stability_condition};
use invariance_control::{
    CbfQpLaw, ChatteringReductionLaw, ConstraintModel, ConstraintOutputs, CorrectiveLaw,
    EulerLookAheadLaw, InputLimits, InvarianceFilter, LinearConstraint, LinearConstraints,
    OutputFilter, Report, SmoothBrakingLaw, StandardLaw, Workspace,
};
use libfuzzer_sys::fuzz_target;
use nalgebra::DMatrix;

/// A number: raw bits (NaN, infinities, subnormals, huge values all reachable), a
/// moderate value on a fine grid, or one of the values where branches change.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Num {
    Raw(f64),
    Scaled(i16),
    Special(u8),
}

const SPECIAL: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-300,
    -1e-300,
    1e300,
    -1e300,
    f64::MIN_POSITIVE,
    f64::EPSILON,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e-3,
    -18.0,
    f64::MAX,
];

impl Num {
    fn get(self) -> f64 {
        match self {
            Num::Raw(x) => x,
            Num::Scaled(v) => f64::from(v) / 256.0,
            Num::Special(k) => SPECIAL[usize::from(k) % SPECIAL.len()],
        }
    }
}

/// `len` numbers from `source`, cycled (zeros if it is empty), so that the fuzzer
/// need not hit exact lengths to reach the numeric code.
fn fill(source: &[Num], len: usize) -> Vec<f64> {
    if source.is_empty() {
        return vec![0.0; len];
    }
    (0..len).map(|k| source[k % source.len()].get()).collect()
}

/// Numbers as given, so that wrong lengths reach the validation too.
fn raw(source: &[Num], max: usize) -> Vec<f64> {
    source.iter().take(max).map(|v| v.get()).collect()
}

#[derive(Arbitrary, Debug)]
struct Plane {
    normal: Vec<Num>,
    offset: Num,
    gamma: Num,
    /// Use the normal's length as given instead of the plant's dimension.
    exact_length: bool,
}

#[derive(Arbitrary, Debug)]
enum Problem {
    /// `x' = F x + B u` with `c^T x + d <= 0` (LinearConstraints::new).
    Linear {
        n: u8,
        m: u8,
        drift: Vec<Num>,
        input: Vec<Num>,
        planes: Vec<Plane>,
    },
    /// `M q'' = u` with planes (LinearConstraints::cartesian_robot).
    Mechanical {
        p: u8,
        mass: Vec<Num>,
        symmetrise: bool,
        planes: Vec<Plane>,
    },
    /// Outputs filled directly: arbitrary `xi`, `a`, `b` of any relative degree.
    Outputs { m: u8, rows: Vec<OutputRow> },
}

/// One constraint's outputs, written directly into `ConstraintOutputs`.
#[derive(Arbitrary, Debug)]
struct OutputRow {
    /// Relative degree, taken modulo 12 so that the invalid 0 and 11 occur.
    degree: u8,
    gamma: Num,
    xi: Vec<Num>,
    a: Vec<Num>,
    b: Num,
}

#[derive(Arbitrary, Debug)]
struct Sample {
    x: Vec<Num>,
    u_no: Vec<Num>,
    sampling_interval: Num,
    /// Use `x` and `u_no` as given instead of resizing them to the problem.
    exact_lengths: bool,
}

#[derive(Arbitrary, Debug)]
struct Input {
    problem: Problem,
    euler: Option<(Num, Num, Num)>,
    /// Pole of the CBF-QP comparison law.
    pole: Num,
    samples: Vec<Sample>,
    lyapunov_gradient: Vec<Num>,
    /// Input limits: the lower bounds and the widths added to them.
    limits: Option<(Vec<Num>, Vec<Num>)>,
    /// A declared model error per constraint (OutputFilter::set_model_error).
    model_error: Option<Vec<Num>>,
}

const MAX_CONSTRAINTS: usize = 6;
const MAX_SAMPLES: usize = 6;

fn assert_finite(law: &str, u: &[f64]) {
    assert!(
        u.iter().all(|v| v.is_finite()),
        "{law} returned a non-finite command {u:?}"
    );
}

/// A report whose guarantee holds has nothing unenforced, no shortfall and no
/// constraint outside its invariant set.
fn assert_consistent(law: &str, report: &Report) {
    if report.guarantee_holds() {
        assert!(report.unenforced().is_empty(), "{law}: {report:?}");
        assert!(report.max_shortfall() == 0.0, "{law}: {report:?}");
        assert!(
            !report.outside_invariant_set().iter().any(|&o| o),
            "{law}: {report:?}"
        );
    }
    assert!(report.shortfall().iter().all(|s| *s >= 0.0), "{law}: {report:?}");
}

/// Input limits from the fuzzed bounds, for `m` inputs, if they are valid.
fn limits(input: &Input, m: usize) -> Option<InputLimits> {
    let (lower, width) = input.limits.as_ref()?;
    let lower = fill(lower, m);
    let upper: Vec<f64> = lower.iter().zip(fill(width, m)).map(|(l, w)| l + w).collect();
    InputLimits::new(lower, upper).ok()
}

fn laws(euler: &Option<(Num, Num, Num)>, pole: Num) -> Vec<Box<dyn CorrectiveLaw>> {
    let mut laws: Vec<Box<dyn CorrectiveLaw>> = vec![
        Box::new(StandardLaw::new()),
        Box::new(EulerLookAheadLaw::new()),
        Box::new(ChatteringReductionLaw::new()),
    ];
    if let Ok(law) = CbfQpLaw::new(pole.get()) {
        laws.push(Box::new(law));
    }
    if let Ok(law) = SmoothBrakingLaw::new(pole.get()) {
        laws.push(Box::new(law));
    }
    if let Some((a1, a2, k)) = euler {
        if let Ok(law) = EulerLookAheadLaw::with_parameters(a1.get(), a2.get(), k.get()) {
            laws.push(Box::new(law));
        }
    }
    laws
}

fn sized(sample: &Sample, n: usize, m: usize) -> (Vec<f64>, Vec<f64>) {
    if sample.exact_lengths {
        (raw(&sample.x, 16), raw(&sample.u_no, 16))
    } else {
        (fill(&sample.x, n), fill(&sample.u_no, m))
    }
}

fn planes(planes: &[Plane], dim: usize) -> Vec<LinearConstraint> {
    planes
        .iter()
        .take(MAX_CONSTRAINTS)
        .map(|p| {
            let normal = if p.exact_length {
                raw(&p.normal, 16)
            } else {
                fill(&p.normal, dim)
            };
            LinearConstraint::new(normal, p.offset.get(), p.gamma.get())
        })
        .collect()
}

/// Runs every law through `InvarianceFilter::step` on a model.
fn run_model(model: LinearConstraints, input: &Input, input_matrix: Option<&DMatrix<f64>>) {
    let n = model.state_dim();
    let m = model.input_dim();
    for law in laws(&input.euler, input.pole) {
        let name = law.name();
        let Ok(mut filter) = InvarianceFilter::new(model.clone(), law) else {
            continue;
        };
        if let Some(limits) = limits(input, m) {
            if filter.set_input_limits(Some(limits)).is_err() {
                continue;
            }
        }
        for sample in input.samples.iter().take(MAX_SAMPLES) {
            let (x, u_no) = sized(sample, n, m);
            let t = sample.sampling_interval.get();
            if let Ok(u) = filter.step(&x, &u_no, t).map(<[f64]>::to_vec) {
                let u = u.as_slice();
                assert_finite(name, u);
                assert_eq!(u.len(), m);
                if let Some(limits) = filter.input_limits() {
                    assert!(limits.contains(u), "{name}: {u:?} outside the box");
                }
                let report = filter.report();
                assert_consistent(name, report);
                assert!(report.active().iter().all(|&i| i < model.len()));
                let _ = invariance_condition(filter.model(), filter.outputs(), report);
                if let Some(g) = input_matrix {
                    let gradient = fill(&input.lyapunov_gradient, n);
                    let _ = stability_condition(&gradient, g, filter.outputs(), report);
                }
            }
        }
    }
}

fn run_outputs(m: usize, rows: &[OutputRow], input: &Input) {
    let rows = &rows[..rows.len().min(MAX_CONSTRAINTS)];
    // Degrees 0 and 11 included on purpose: construction must reject them.
    let degrees: Vec<usize> = rows.iter().map(|r| usize::from(r.degree) % 12).collect();
    let gammas: Vec<f64> = rows.iter().map(|r| r.gamma.get()).collect();
    let Ok(mut outputs) = ConstraintOutputs::new(m, &degrees, &gammas) else {
        return;
    };
    for (i, row) in rows.iter().enumerate() {
        let r = outputs.relative_degree(i);
        let (xi_out, a_out, b_out) = outputs.row_mut(i);
        xi_out.copy_from_slice(&fill(&row.xi, r));
        a_out.copy_from_slice(&fill(&row.a, m));
        *b_out = row.b.get();
    }
    for mut law in laws(&input.euler, input.pole) {
        let mut workspace = Workspace::new(&outputs);
        for sample in input.samples.iter().take(MAX_SAMPLES) {
            let (_, u_no) = sized(sample, 0, m);
            let mut u = vec![0.0; m];
            let t = sample.sampling_interval.get();
            if law
                .correct(&outputs, &u_no, t, &mut workspace, &mut u)
                .is_ok()
            {
                assert_finite(law.name(), &u);
                assert_consistent(law.name(), workspace.report());
            }
        }
    }
    // The output-level filter: the law, then the declared model error and the
    // input limits through the same corrector as InvarianceFilter.
    for law in laws(&input.euler, input.pole) {
        let name = law.name();
        let mut filter = OutputFilter::new(outputs.clone(), law);
        if let Some(limits) = limits(input, m) {
            match filter.with_input_limits(limits) {
                Ok(limited) => filter = limited,
                Err(_) => continue,
            }
        }
        if let Some(eps) = &input.model_error {
            if filter.set_model_error(&fill(eps, rows.len())).is_err() {
                continue;
            }
        }
        for sample in input.samples.iter().take(MAX_SAMPLES) {
            let (_, u_no) = sized(sample, 0, m);
            let t = sample.sampling_interval.get();
            if let Ok(u) = filter.step(&u_no, t).map(<[f64]>::to_vec) {
                let u = u.as_slice();
                assert_finite(name, u);
                if let Some(limits) = filter.input_limits() {
                    assert!(limits.contains(u), "{name}: {u:?} outside the box");
                }
                assert_consistent(name, filter.report());
            }
        }
    }
}

fuzz_target!(|input: Input| {
    match &input.problem {
        Problem::Linear {
            n,
            m,
            drift,
            input: b,
            planes: p,
        } => {
            let n = 1 + usize::from(*n) % 6;
            let m = 1 + usize::from(*m) % 4;
            let f = DMatrix::from_vec(n, n, fill(drift, n * n));
            let b = DMatrix::from_vec(n, m, fill(b, n * m));
            if let Ok(model) = LinearConstraints::new(&f, &b, &planes(p, n)) {
                run_model(model, &input, Some(&b));
            }
        }
        Problem::Mechanical {
            p,
            mass,
            symmetrise,
            planes: pl,
        } => {
            let p = 1 + usize::from(*p) % 4;
            let mut mass = DMatrix::from_vec(p, p, fill(mass, p * p));
            if *symmetrise {
                // M M^T + I: symmetric positive definite whenever finite, so the
                // fuzzer reaches the stepping code and not only the rejection.
                mass = &mass * mass.transpose() + DMatrix::identity(p, p);
            }
            if let Ok(model) = LinearConstraints::cartesian_robot(&mass, &planes(pl, p)) {
                let mut g = DMatrix::zeros(2 * p, p);
                if let Some(inverse) = mass.clone().try_inverse() {
                    g.view_mut((p, 0), (p, p)).copy_from(&inverse);
                }
                run_model(model, &input, Some(&g));
            }
        }
        Problem::Outputs { m, rows } => {
            run_outputs(1 + usize::from(*m) % 4, rows, &input);
        }
    }
});
