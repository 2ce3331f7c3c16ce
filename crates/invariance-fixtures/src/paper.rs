//! The paper's numerical example (section V, Table I; SPEC 8): the Cartesian robot
//! `M q'' = u`, `M = 15 kg I3`, state `x = (q, q')`, sampled at `T_A = 1 ms`, with
//! four planes `n^T q + c <= 0` and `gamma = -18` for every constraint. Three
//! planes are common to every variant (`x1 >= 0.57`, `x2 >= 0.13`, `x1 <= 0.70`);
//! the fourth is the tilted plane of the variant, as in `scenarios/paper-fig3.toml`:
//! h1 = `0.86 x1 + x2 - 1.0`, h2 = `x2 - 0.4`, h3 = `-2 x1 + x2 + 1.0`.
//!
//! Exact answers: every plane has relative degree 2 with output state
//! `xi = (n^T q + c, n^T q')`, input row `a = n / 15` and `b = 0`; at the sample
//! `one` of [`samples`] the wall `x1 <= 0.70` has `xi = (-0.002, 0.3)` and
//! `Phi(xi, gamma) = -0.002 + 0.3^2 / 36 = 0.0005` (checked below).

use invariance_control::{
    AnalyticConstraints, ConstraintFunctions, LinearConstraint, LinearConstraints, Scalar,
};
use nalgebra::DMatrix;

/// The mass of every axis, `15 kg`.
pub const MASS: f64 = 15.0;
/// The paper's sampling interval `T_A = 1 ms`.
pub const T_A: f64 = 1e-3;
/// The paper's `gamma = -18` for every constraint.
pub const GAMMA: f64 = -18.0;

/// A plane `n^T q + c <= 0` as `(n, c)`.
pub type Plane = ([f64; 3], f64);

/// The tilted plane that the variant adds to the three common planes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// `0.86 x1 + x2 - 1.0 <= 0`.
    H1,
    /// `x2 - 0.4 <= 0`.
    H2,
    /// `-2 x1 + x2 + 1.0 <= 0`.
    H3,
}

impl Variant {
    /// The three variants in the order of the scenario file.
    pub const ALL: [Variant; 3] = [Variant::H1, Variant::H2, Variant::H3];

    /// The variant's tilted plane.
    pub fn tilted_plane(self) -> Plane {
        match self {
            Variant::H1 => ([0.86, 1.0, 0.0], -1.0),
            Variant::H2 => ([0.0, 1.0, 0.0], -0.4),
            Variant::H3 => ([-2.0, 1.0, 0.0], 1.0),
        }
    }

    /// The four planes: the common three, then the tilted one.
    pub fn planes(self) -> [Plane; 4] {
        [
            COMMON_PLANES[0],
            COMMON_PLANES[1],
            COMMON_PLANES[2],
            self.tilted_plane(),
        ]
    }
}

/// `x1 >= 0.57`, `x2 >= 0.13`, `x1 <= 0.70`.
pub const COMMON_PLANES: [Plane; 3] = [
    ([-1.0, 0.0, 0.0], 0.57),
    ([0.0, -1.0, 0.0], 0.13),
    ([1.0, 0.0, 0.0], -0.70),
];

/// The four planes of variant h1, the one the tests and benches use.
pub const PLANES: [Plane; 4] = [
    COMMON_PLANES[0],
    COMMON_PLANES[1],
    COMMON_PLANES[2],
    ([0.86, 1.0, 0.0], -1.0),
];

/// `M = 15 kg I3`.
pub fn mass_matrix() -> DMatrix<f64> {
    DMatrix::from_diagonal_element(3, 3, MASS)
}

/// The variant's planes as linear constraints, all with `gamma = -18`.
pub fn constraints(variant: Variant) -> Vec<LinearConstraint> {
    variant
        .planes()
        .iter()
        .map(|(n, c)| LinearConstraint::new(n.to_vec(), *c, GAMMA))
        .collect()
}

/// The variant's plant as [`LinearConstraints`].
pub fn linear_model(variant: Variant) -> LinearConstraints {
    LinearConstraints::cartesian_robot(&mass_matrix(), &constraints(variant))
        .expect("the paper's model is valid")
}

/// The h1 planes as generic constraint functions `h_i(q)`, for
/// `AutoDiffConstraints` (the Lie derivatives come from dual numbers).
pub struct PaperPlanes;

impl ConstraintFunctions for PaperPlanes {
    fn count(&self) -> usize {
        PLANES.len()
    }

    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let (n, c) = PLANES[i];
        x[0] * n[0] + x[1] * n[1] + x[2] * n[2] + c
    }
}

/// The h1 planes derived by hand as [`AnalyticConstraints`]: `y = n^T q + c`,
/// `y' = n^T q'`, `a = n / 15`, `b = 0`.
pub fn analytic_model() -> AnalyticConstraints {
    PLANES
        .iter()
        .try_fold(
            AnalyticConstraints::new(6, 3).expect("valid dimensions"),
            |model, &(n, c)| {
                model.with_constraint(2, GAMMA, move |x, xi, a| {
                    xi[0] = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + c;
                    xi[1] = n[0] * x[3] + n[1] * x[4] + n[2] * x[5];
                    for (ak, nk) in a.iter_mut().zip(n) {
                        *ak = nk / MASS;
                    }
                    0.0
                })
            },
        )
        .expect("valid constraints")
}

/// The start of the paper's run, at rest at `y_des(0) = (0.60, 0.15, 0)`.
pub const START: [f64; 6] = [0.60, 0.15, 0.0, 0.0, 0.0, 0.0];

/// A state `x = (q, q')` with a nominal command and the number of constraints
/// that are active there.
#[derive(Clone, Debug)]
pub struct Sample {
    /// The name benchmarks report.
    pub label: &'static str,
    /// The state.
    pub x: Vec<f64>,
    /// The nominal command.
    pub u_no: Vec<f64>,
    /// Active constraints (of the h1 plant) for every law.
    pub active: usize,
}

/// States on the h1 plant where every law (standard, Euler look-ahead, novel,
/// CBF-QP with the default pole) has exactly 0, 1 and 2 active constraints: just
/// beyond the invariant set's boundary, where the standard law engages too.
pub fn samples() -> Vec<Sample> {
    vec![
        Sample {
            label: "none",
            x: START.to_vec(),
            u_no: vec![0.0, 0.0, 0.0],
            active: 0,
        },
        Sample {
            // 2 mm from the wall x1 <= 0.70 at 0.3 m/s: Phi(gamma) = 0.5 mm > 0.
            label: "one",
            x: vec![0.698, 0.30, 0.0, 0.3, 0.0, 0.0],
            u_no: vec![100.0, 0.0, 0.0],
            active: 1,
        },
        Sample {
            // The corner of the wall and the tilted plane, moving into both.
            label: "two",
            x: vec![0.698, 0.396, 0.0, 0.3, 0.2, 0.0],
            u_no: vec![100.0, 100.0, 0.0],
            active: 2,
        },
    ]
}

/// States in front of the boundary, where the novel law works in cases 2b/3b
/// (conditions C1 and C2, its most expensive branch) and the standard law is idle.
pub fn samples_case_b() -> Vec<Sample> {
    vec![
        Sample {
            // 2.6 mm from the wall at 0.3 m/s (the crate's doc example).
            label: "one_case_b",
            x: vec![0.6974, 0.30, 0.0, 0.3, 0.0, 0.0],
            u_no: vec![100.0, 0.0, 0.0],
            active: 1,
        },
        Sample {
            label: "two_case_b",
            x: vec![0.6974, 0.394, 0.0, 0.3, 0.2, 0.0],
            u_no: vec![100.0, 100.0, 0.0],
            active: 2,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use invariance_control::{invariance_function, ConstraintModel};

    #[test]
    fn outputs_have_their_closed_forms() {
        let x = [0.69, 0.39, 0.01, 0.2, -0.1, 0.05];
        for variant in Variant::ALL {
            let model = linear_model(variant);
            assert_eq!(model.relative_degrees(), &[2, 2, 2, 2]);
            let mut out = model.outputs().expect("valid outputs");
            model.evaluate(&x, &mut (), &mut out).expect("valid state");
            for (i, (n, c)) in variant.planes().iter().enumerate() {
                let y = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + c;
                let dy = n[0] * x[3] + n[1] * x[4] + n[2] * x[5];
                assert!((out.xi(i)[0] - y).abs() < 1e-15, "{variant:?} {i}");
                assert!((out.xi(i)[1] - dy).abs() < 1e-15, "{variant:?} {i}");
                for (ak, nk) in out.a(i).iter().zip(n) {
                    assert!((ak - nk / 15.0).abs() < 1e-16);
                }
                assert_eq!(out.b(i), 0.0);
            }
        }
        let analytic = analytic_model();
        let (linear, mut a, mut b) = {
            let linear = linear_model(Variant::H1);
            let a = analytic.outputs().expect("valid outputs");
            let b = linear.outputs().expect("valid outputs");
            (linear, a, b)
        };
        analytic.evaluate(&x, &mut (), &mut a).expect("valid state");
        linear.evaluate(&x, &mut (), &mut b).expect("valid state");
        for i in 0..4 {
            let pairs = a.xi(i).iter().zip(b.xi(i)).chain(a.a(i).iter().zip(b.a(i)));
            for (p, q) in pairs {
                assert!((p - q).abs() <= 1e-16, "constraint {i}: {p} vs {q}");
            }
        }
    }

    #[test]
    fn the_wall_sample_is_half_a_millimetre_beyond_the_invariant_set() {
        let one = &samples()[1];
        let model = linear_model(Variant::H1);
        let mut out = model.outputs().expect("valid outputs");
        model
            .evaluate(&one.x, &mut (), &mut out)
            .expect("valid state");
        let xi = out.xi(2);
        assert!((xi[0] - -0.002).abs() < 1e-15 && (xi[1] - 0.3).abs() < 1e-15);
        let phi = invariance_function(xi, GAMMA);
        assert!((phi - 0.0005).abs() < 1e-15, "Phi = {phi}");
    }

    #[test]
    fn the_start_is_strictly_inside_every_variant() {
        for variant in Variant::ALL {
            for (n, c) in variant.planes() {
                assert!(n[0] * START[0] + n[1] * START[1] + n[2] * START[2] + c < 0.0);
            }
        }
    }
}
