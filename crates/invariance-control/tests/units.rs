//! Units (issue 23, item 2): the same problem in other units takes the same
//! decisions. With input limits, the paper's problem scaled by `1e-10` reported a
//! missed target as met and crossed, where at scale 1 it reported `TargetsMissed`
//! (absolute terms in the tolerances, `1 + |z_c| + |b|`, and an interior-point
//! solver with absolute tolerances).
//!
//! Scaling lengths by `L`, masses by `M` and time by `T` maps a solution of the
//! problem onto a solution of the scaled one; with `F = M L / T^2` the unit of
//! force:
//!
//! | quantity | scales by |
//! |---|---|
//! | positions `q`, plane offsets, `y` | `L` |
//! | velocities `q'`, `y'` | `L / T` |
//! | pseudo inputs `z`, `b`, `gamma`, targets, shortfalls | `L / T^2` |
//! | the row `a = M^-1 n` of a plane (normal `n` unitless) | `1 / M` |
//! | commands `u`, `u_no`, input limits | `F = M L / T^2` |
//! | sampling interval `T_A` | `T` |
//! | barrier poles `lambda` | `1 / T` |
//!
//! so `z = a^T u + b` scales by `L / T^2` on both sides, and every test of the
//! laws compares quantities of one unit. The property: for `L, M, T = 10^k`, `k`
//! in `-10..=10` each (where the scaled `gamma` stays within the library's range,
//! `|gamma| >= MIN_GAMMA_MAGNITUDE`), every law with and without limits takes the
//! same decisions (active set, cases, unenforced constraints, command source,
//! saturation, guarantee) and its command is the scaled command to `1e-12`
//! relative.
//!
//! The model is written by hand (`AnalyticConstraints`) so that the laws and the
//! filter are what is tested: `LinearConstraints` decides the relative degree
//! with an absolute threshold on `a` (`1e-10`), which masses above about `1e9`
//! fall below.

mod common;

use invariance_control::{
    AnalyticConstraints, CbfQpLaw, ChatteringReductionLaw, CorrectiveLaw, EulerLookAheadLaw,
    InputLimits, InvarianceFilter, Report, SmoothBrakingLaw, StandardLaw, MIN_GAMMA_MAGNITUDE,
};
use proptest::prelude::*;

/// The planes of the paper's example (Table I, variant h3, the acute corner),
/// `n^T q + c <= 0`: `x1 >= 0.57`, `x2 >= 0.13`, `x1 <= 0.70`, `-2 x1 + x2 + 1 <= 0`.
const PLANES: [([f64; 3], f64); 4] = [
    ([-1.0, 0.0, 0.0], 0.57),
    ([0.0, -1.0, 0.0], 0.13),
    ([1.0, 0.0, 0.0], -0.70),
    ([-2.0, 1.0, 0.0], 1.0),
];
const GAMMA: f64 = -18.0;
const T_A: f64 = 1e-3;
const POLE: f64 = 20.0;

/// Units: lengths, masses, time.
#[derive(Clone, Copy, Debug)]
struct Units {
    length: f64,
    mass: f64,
    time: f64,
}

impl Units {
    fn force(self) -> f64 {
        self.mass * self.length / (self.time * self.time)
    }
    fn pseudo_input(self) -> f64 {
        self.length / (self.time * self.time)
    }
}

/// The planes on `M q'' = u`, `M = mass I3`, in the given units.
fn model(mass: f64, units: Units) -> AnalyticConstraints {
    let mut model = AnalyticConstraints::new(6, 3).unwrap();
    let gamma = GAMMA * units.pseudo_input();
    let inverse = 1.0 / (mass * units.mass);
    for (normal, offset) in PLANES {
        let offset = offset * units.length;
        model = model
            .with_constraint(2, gamma, move |x, xi, a| {
                xi[0] = normal.iter().zip(&x[..3]).map(|(n, q)| n * q).sum::<f64>() + offset;
                xi[1] = normal.iter().zip(&x[3..]).map(|(n, v)| n * v).sum();
                for (aj, nj) in a.iter_mut().zip(normal) {
                    *aj = nj * inverse;
                }
                0.0
            })
            .unwrap();
    }
    model
}

fn law(index: usize, units: Units) -> Box<dyn CorrectiveLaw> {
    let pole = POLE / units.time;
    match index {
        0 => Box::new(ChatteringReductionLaw::new()),
        1 => Box::new(StandardLaw::new()),
        2 => Box::new(EulerLookAheadLaw::new()),
        3 => Box::new(SmoothBrakingLaw::new(pole).unwrap()),
        _ => Box::new(CbfQpLaw::new(pole).unwrap()),
    }
}

/// A sample near the acute corner of `x1 <= 0.70` and the tilted plane, with a
/// nominal command and (sometimes) a box, in base units.
struct Sample {
    mass: f64,
    x: [f64; 6],
    u_no: [f64; 3],
    limit: Option<f64>,
}

fn sample(seed: u64) -> Sample {
    let mut rng = common::Rng::new(seed);
    let mass = rng.uniform(1.0, 20.0);
    let x = [
        rng.uniform(0.66, 0.705),
        rng.uniform(0.30, 0.45),
        rng.uniform(-0.1, 0.1),
        rng.uniform(-0.5, 0.5),
        rng.uniform(-0.5, 0.5),
        rng.uniform(-0.1, 0.1),
    ];
    let u_no = [
        rng.uniform(-3e3, 3e3),
        rng.uniform(-3e3, 3e3),
        rng.uniform(-300.0, 300.0),
    ];
    let limit = (rng.uniform(0.0, 1.0) < 0.7).then(|| mass * rng.log_uniform(0.0, 3.0));
    Sample {
        mass,
        x,
        u_no,
        limit,
    }
}

/// The filter's command and report for the sample in the given units.
fn step(s: &Sample, index: usize, units: Units) -> (Vec<f64>, Report) {
    let mut filter = InvarianceFilter::new(model(s.mass, units), law(index, units)).unwrap();
    if let Some(limit) = s.limit {
        let limits = InputLimits::symmetric(&[limit * units.force(); 3]).unwrap();
        filter.set_input_limits(Some(limits)).unwrap();
    }
    let x: Vec<f64> = (0..6)
        .map(|j| {
            let unit = if j < 3 {
                units.length
            } else {
                units.length / units.time
            };
            s.x[j] * unit
        })
        .collect();
    let u_no: Vec<f64> = s.u_no.iter().map(|u| u * units.force()).collect();
    let u = filter
        .step(&x, &u_no, T_A * units.time)
        .unwrap_or_else(|e| panic!("{units:?}: {e}"))
        .to_vec();
    (u, filter.report().clone())
}

fn check_units(seed: u64, index: usize, units: Units) -> Result<(), TestCaseError> {
    let s = sample(seed);
    let base = Units {
        length: 1.0,
        mass: 1.0,
        time: 1.0,
    };
    let (u, report) = step(&s, index, base);
    let (scaled_u, scaled) = step(&s, index, units);
    let context = format!("law {index}, {units:?}, seed {seed}");
    prop_assert_eq!(scaled.active(), report.active(), "{}", &context);
    prop_assert_eq!(scaled.cases(), report.cases(), "{}", &context);
    prop_assert_eq!(scaled.unenforced(), report.unenforced(), "{}", &context);
    prop_assert_eq!(
        scaled.command_source(),
        report.command_source(),
        "{}",
        &context
    );
    prop_assert_eq!(scaled.input_saturated(), report.input_saturated());
    prop_assert_eq!(scaled.guarantee_holds(), report.guarantee_holds());
    let size = u.iter().chain(&s.u_no).fold(0.0_f64, |m, v| m.max(v.abs()));
    for j in 0..3 {
        let back = scaled_u[j] / units.force();
        prop_assert!(
            (back - u[j]).abs() <= 1e-12 * size,
            "{}: u[{}] = {} against {} ({:e})",
            &context,
            j,
            back,
            u[j],
            (back - u[j]).abs() / size
        );
    }
    let unit = units.pseudo_input();
    for i in 0..PLANES.len() {
        let (a, b) = (scaled.shortfall()[i] / unit, report.shortfall()[i]);
        let scale = report.targets()[i].abs() + GAMMA.abs();
        prop_assert!(
            (a - b).abs() <= 1e-9 * scale,
            "{}: shortfall {} {}",
            &context,
            a,
            b
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::config(512, "proptest-regressions/units.txt"))]

    /// Every law, with and without a box, in units from 1e-10 to 1e10 of length,
    /// mass and time: the same decisions, the command scaled to 1e-12.
    #[test]
    fn no_decision_depends_on_the_units(
        seed in any::<u64>(),
        index in 0usize..5,
        k_length in -10i32..=10,
        k_mass in -10i32..=10,
        k_time in -10i32..=10,
    ) {
        // Slow time only as far as the scaled gamma stays within the library's
        // range: 18 L / T^2 >= 1e-12.
        let k_time = k_time.min((k_length + 13).div_euclid(2));
        let units = Units {
            length: 10f64.powi(k_length),
            mass: 10f64.powi(k_mass),
            time: 10f64.powi(k_time),
        };
        prop_assert!(GAMMA.abs() * units.pseudo_input() >= MIN_GAMMA_MAGNITUDE);
        check_units(seed, index, units)?;
    }
}

#[test]
fn the_issues_scale_of_1e_minus_10_reports_the_missed_target() {
    // The same samples at scale 1 and with every length, and so every pseudo
    // input and command, scaled by 1e-10 (the issue's case): the reports agree.
    let units = Units {
        length: 1e-10,
        mass: 1.0,
        time: 1.0,
    };
    let mut missed = 0;
    for seed in 0..400 {
        let s = sample(seed);
        let (_, report) = step(
            &s,
            0,
            Units {
                length: 1.0,
                mass: 1.0,
                time: 1.0,
            },
        );
        if report.command_source() == invariance_control::CommandSource::TargetsMissed {
            missed += 1;
        }
        check_units(seed, 0, units).unwrap();
    }
    assert!(
        missed > 0,
        "no sample missed its targets: the check checks nothing"
    );
}
