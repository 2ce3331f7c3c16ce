//! The automatic-differentiation path against hand-derived Lie derivatives, on the
//! paper's Cartesian robot (SPEC 8) and on a damped pendulum with a nonlinear
//! constraint.

use invariance_control::{
    AnalyticConstraints, AutoDiffConstraints, CartesianRobotSystem, ConstraintFunctions,
    ConstraintModel, ControlAffineSystem, Error, LinearConstraints, RelativeDegreeSearch, Scalar,
};
use invariance_fixtures::paper::{
    constraints, linear_model, mass_matrix, PaperPlanes, Variant, GAMMA, START,
};
use nalgebra::DMatrix;

fn assert_close(
    a: &invariance_control::ConstraintOutputs,
    b: &invariance_control::ConstraintOutputs,
) {
    assert_eq!(a.relative_degrees(), b.relative_degrees());
    for i in 0..a.len() {
        for (p, q) in a.xi(i).iter().zip(b.xi(i)) {
            assert!((p - q).abs() <= 1e-10, "xi of {i}: {p} vs {q}");
        }
        for (p, q) in a.a(i).iter().zip(b.a(i)) {
            assert!((p - q).abs() <= 1e-10, "a of {i}: {p} vs {q}");
        }
        assert!((a.b(i) - b.b(i)).abs() <= 1e-10, "b of {i}");
    }
}

#[test]
fn paper_plant_matches_the_linear_model() {
    let gammas = [GAMMA; 4];
    let probe = START;
    let mass = mass_matrix();
    let ad = AutoDiffConstraints::new(
        CartesianRobotSystem::new(&mass).unwrap(),
        PaperPlanes,
        &gammas,
        &probe,
        RelativeDegreeSearch::default(),
    )
    .unwrap();
    let linear = linear_model(Variant::H1);
    assert_eq!(ad.relative_degrees(), &[2, 2, 2, 2]);
    let (mut a, mut b) = (ad.outputs().unwrap(), linear.outputs().unwrap());
    for x in [
        [0.6, 0.15, 0.0, 0.0, 0.0, 0.0],
        [0.69, 0.39, 0.01, 0.2, -0.1, 0.05],
        [0.58, 0.2, -0.3, -1.0, 2.0, 0.5],
    ] {
        ad.evaluate(&x, &mut (), &mut a).unwrap();
        linear.evaluate(&x, &mut (), &mut b).unwrap();
        assert_close(&a, &b);
    }
}

/// `theta'' = -(g/l) sin theta - c theta' + u / (m l^2)`, state `(theta, omega)`.
struct Pendulum;

const G_OVER_L: f64 = 9.81 / 0.8;
const DAMPING: f64 = 0.3;
const INV_INERTIA: f64 = 1.0 / (2.0 * 0.8 * 0.8);
const LENGTH: f64 = 0.8;

impl ControlAffineSystem for Pendulum {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
        f[0] = x[1];
        f[1] = -(x[0].sin() * G_OVER_L) - x[1] * DAMPING;
    }
    fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
        g[0] = D::from(0.0);
        g[1] = D::from(INV_INERTIA);
    }
}

/// The bob's horizontal position stays left of 0.6 m: `l sin theta - 0.6 <= 0`.
#[derive(Debug)]
struct HorizontalReach;

impl ConstraintFunctions for HorizontalReach {
    fn count(&self) -> usize {
        1
    }
    fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
        x[0].sin() * LENGTH - 0.6
    }
}

fn pendulum_by_hand() -> AnalyticConstraints {
    AnalyticConstraints::new(2, 1)
        .unwrap()
        .with_constraint(2, -5.0, |x, xi, a| {
            let (th, om) = (x[0], x[1]);
            let acc = -G_OVER_L * th.sin() - DAMPING * om;
            xi[0] = LENGTH * th.sin() - 0.6;
            xi[1] = LENGTH * th.cos() * om;
            a[0] = LENGTH * th.cos() * INV_INERTIA;
            // L_f^2 h = d/dt (l cos th om) along the drift.
            -LENGTH * th.sin() * om * om + LENGTH * th.cos() * acc
        })
        .unwrap()
}

#[test]
fn pendulum_with_nonlinear_constraint_matches_hand_derivation() {
    let ad = AutoDiffConstraints::new(
        Pendulum,
        HorizontalReach,
        &[-5.0],
        &[0.3, 0.0],
        RelativeDegreeSearch::default(),
    )
    .unwrap();
    let analytic = pendulum_by_hand();
    assert_eq!(ad.relative_degrees(), &[2]);
    let (mut a, mut b) = (ad.outputs().unwrap(), analytic.outputs().unwrap());
    for x in [[0.3, 0.0], [0.7, 1.5], [-1.2, -3.0], [2.5, 0.4]] {
        ad.evaluate(&x, &mut (), &mut a).unwrap();
        analytic.evaluate(&x, &mut (), &mut b).unwrap();
        assert_close(&a, &b);
    }
    // L_f^3 h as a further check of the nesting against a central difference of
    // L_f^2 h along the drift.
    let x: [f64; 2] = [0.7, 1.5];
    let f = [x[1], -G_OVER_L * x[0].sin() - DAMPING * x[1]];
    let eps = 1e-6;
    let plus = [x[0] + eps * f[0], x[1] + eps * f[1]];
    let minus = [x[0] - eps * f[0], x[1] - eps * f[1]];
    let fd = (ad.lie_derivative(0, 2, &plus) - ad.lie_derivative(0, 2, &minus)) / (2.0 * eps);
    assert!((ad.lie_derivative(0, 3, &x) - fd).abs() < 1e-6);
}

#[test]
fn relative_degree_not_found_at_a_singular_probe() {
    // With the input field scaled to zero, no derivative of h depends on u.
    #[derive(Debug)]
    struct Unactuated;
    impl ControlAffineSystem for Unactuated {
        fn state_dim(&self) -> usize {
            2
        }
        fn input_dim(&self) -> usize {
            1
        }
        fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
            Pendulum.drift(x, f)
        }
        fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
            g.fill(D::from(0.0));
        }
    }
    let err = AutoDiffConstraints::new(
        Unactuated,
        HorizontalReach,
        &[-5.0],
        &[0.3, 0.0],
        RelativeDegreeSearch::default(),
    )
    .unwrap_err();
    assert_eq!(
        err,
        Error::RelativeDegreeNotFound {
            constraint: 0,
            max_order: 4,
            tolerance: 1e-10
        }
    );
}

#[test]
fn coupled_mass_matrix_matches_the_linear_model() {
    let mass = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
    let ad = AutoDiffConstraints::new(
        CartesianRobotSystem::new(&mass).unwrap(),
        PaperPlanes,
        &[-18.0; 4],
        &[0.6, 0.15, 0.0, 0.0, 0.0, 0.0],
        RelativeDegreeSearch::default(),
    )
    .unwrap();
    // The paper's planes on a coupled mass matrix: not the paper's plant.
    let linear = LinearConstraints::cartesian_robot(&mass, &constraints(Variant::H1)).unwrap();
    let (mut a, mut b) = (ad.outputs().unwrap(), linear.outputs().unwrap());
    let x = [0.69, 0.39, 0.01, 0.2, -0.1, 0.05];
    ad.evaluate(&x, &mut (), &mut a).unwrap();
    linear.evaluate(&x, &mut (), &mut b).unwrap();
    assert_close(&a, &b);
    assert!(matches!(
        CartesianRobotSystem::new(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0])),
        Err(Error::InvalidModel { .. })
    ));
}
