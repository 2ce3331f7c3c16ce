//! Every misuse ends in a clear, typed error or, where the input is legal but the
//! paper's assumptions fail, in a finite command and a report that says so.
//! docs/errors.md lists the same inputs and what the user gets; each row there is
//! one test here.

use invariance_control::diagnostics::{invariance_condition, stability_condition};
use invariance_control::{
    AnalyticConstraints, AutoDiffConstraints, ChatteringReductionLaw, CommandSource,
    ConstraintFunctions, ConstraintModel, ConstraintOutputs, ControlAffineSystem, CorrectiveLaw,
    Error, EulerLookAheadLaw, InvarianceFilter, LinearConstraint, LinearConstraints,
    RelativeDegreeSearch, Scalar, StandardLaw, Workspace, MAX_RELATIVE_DEGREE,
};
use nalgebra::DMatrix;

const T_A: f64 = 1e-3;

/// The paper's robot `15 kg * I3` with the wall `x1 <= 0.70`.
fn wall_model() -> LinearConstraints {
    let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
    LinearConstraints::cartesian_robot(
        &mass,
        &[LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0)],
    )
    .unwrap()
}

fn laws() -> Vec<Box<dyn CorrectiveLaw>> {
    vec![
        Box::new(StandardLaw::new()),
        Box::new(EulerLookAheadLaw::new()),
        Box::new(ChatteringReductionLaw::new()),
    ]
}

fn wall_filter(
    law: Box<dyn CorrectiveLaw>,
) -> InvarianceFilter<LinearConstraints, Box<dyn CorrectiveLaw>> {
    InvarianceFilter::new(wall_model(), law).unwrap()
}

const X_OK: [f64; 6] = [0.6974, 0.3, 0.0, 0.3, 0.0, 0.0];
const U_OK: [f64; 3] = [100.0, 0.0, 0.0];

// --- the control step -------------------------------------------------------

#[test]
fn nan_or_infinite_state_is_rejected_with_its_position() {
    for law in laws() {
        let mut filter = wall_filter(law);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut x = X_OK;
            x[4] = bad;
            let err = filter.step(&x, &U_OK, T_A).unwrap_err();
            assert!(
                matches!(err, Error::NonFinite { what: "state", index: 4, value } if value.to_bits() == bad.to_bits()),
                "{err:?}"
            );
        }
    }
}

#[test]
fn nan_or_infinite_nominal_command_is_rejected_with_its_position() {
    for law in laws() {
        let mut filter = wall_filter(law);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = filter.step(&X_OK, &[100.0, 0.0, bad], T_A).unwrap_err();
            assert!(
                matches!(err, Error::NonFinite { what: "u_no", index: 2, value } if value.to_bits() == bad.to_bits()),
                "{err:?}"
            );
        }
    }
}

#[test]
fn wrong_dimensions_of_state_and_command_are_rejected() {
    for law in laws() {
        let mut filter = wall_filter(law);
        assert_eq!(
            filter.step(&X_OK[..5], &U_OK, T_A).unwrap_err(),
            Error::DimensionMismatch {
                what: "state",
                expected: 6,
                got: 5
            }
        );
        assert_eq!(
            filter.step(&X_OK, &[1.0, 2.0, 3.0, 4.0], T_A).unwrap_err(),
            Error::DimensionMismatch {
                what: "u_no",
                expected: 3,
                got: 4
            }
        );
    }
}

#[test]
fn non_positive_or_non_finite_sampling_interval_is_rejected() {
    for law in laws() {
        let mut filter = wall_filter(law);
        for bad in [0.0, -0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = filter.step(&X_OK, &U_OK, bad).unwrap_err();
            assert!(
                matches!(err, Error::InvalidSamplingInterval { sampling_interval } if sampling_interval.to_bits() == bad.to_bits()),
                "T_A = {bad}: {err:?}"
            );
        }
    }
}

#[test]
fn law_called_directly_with_wrong_buffers_is_rejected() {
    let model = wall_model();
    let mut outputs = model.outputs().unwrap();
    model.evaluate(&X_OK, &mut (), &mut outputs).unwrap();
    let other = ConstraintOutputs::new(3, &[2, 2], &[-1.0, -1.0]).unwrap();
    for mut law in laws() {
        let mut workspace = Workspace::new(&outputs);
        let mut u = [0.0; 2];
        assert_eq!(
            law.correct(&outputs, &U_OK, T_A, &mut workspace, &mut u)
                .unwrap_err(),
            Error::DimensionMismatch {
                what: "u",
                expected: 3,
                got: 2
            }
        );
        let mut u = [0.0; 3];
        let mut wrong = Workspace::new(&other);
        assert_eq!(
            law.correct(&outputs, &U_OK, T_A, &mut wrong, &mut u)
                .unwrap_err(),
            Error::DimensionMismatch {
                what: "workspace constraints",
                expected: 1,
                got: 2
            }
        );
    }
}

#[test]
fn failed_step_leaves_the_filter_usable() {
    let mut filter = wall_filter(Box::new(ChatteringReductionLaw::new()));
    let good = filter.step(&X_OK, &U_OK, T_A).unwrap().to_vec();
    assert!(filter.step(&[f64::NAN; 6], &U_OK, T_A).is_err());
    assert_eq!(filter.step(&X_OK, &U_OK, T_A).unwrap(), good.as_slice());
}

// --- controller parameter gamma ---------------------------------------------

#[test]
fn gamma_zero_positive_or_non_finite_is_rejected_everywhere() {
    let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let mass = DMatrix::identity(1, 1);
    for bad in [0.0, -0.0, 1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let is_bad = |err: Error, constraint: usize| matches!(err, Error::InvalidGamma { constraint: c, gamma } if c == constraint && gamma.to_bits() == bad.to_bits());
        let planes = [
            LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0),
            LinearConstraint::new(vec![-1.0, 0.0], -1.0, bad),
        ];
        assert!(is_bad(
            LinearConstraints::new(&f, &b, &planes).unwrap_err(),
            1
        ));
        let planes = [
            LinearConstraint::new(vec![1.0], -1.0, -1.0),
            LinearConstraint::new(vec![-1.0], -1.0, bad),
        ];
        assert!(is_bad(
            LinearConstraints::cartesian_robot(&mass, &planes).unwrap_err(),
            1
        ));
        assert!(is_bad(
            ConstraintOutputs::new(1, &[2, 1], &[-1.0, bad]).unwrap_err(),
            1
        ));
        let mut outputs = ConstraintOutputs::new(1, &[2], &[-1.0]).unwrap();
        assert!(is_bad(outputs.set_gamma(0, bad).unwrap_err(), 0));
        assert_eq!(
            outputs.gamma(0),
            -1.0,
            "a rejected gamma must not be stored"
        );
        let analytic =
            AnalyticConstraints::new(2, 1)
                .unwrap()
                .with_constraint(2, bad, |x, xi, a| {
                    xi.copy_from_slice(x);
                    a[0] = 1.0;
                    0.0
                });
        assert!(is_bad(analytic.unwrap_err(), 0));
        let autodiff = AutoDiffConstraints::new(
            DoubleIntegrator,
            Position,
            &[bad],
            &[0.0, 0.0],
            RelativeDegreeSearch::default(),
        );
        assert!(is_bad(autodiff.unwrap_err(), 0));
    }
}

// --- relative degree --------------------------------------------------------

#[test]
fn linear_constraint_without_relative_degree_is_rejected() {
    // x1' = 0, x2' = u: h = x1 never sees u.
    let f = DMatrix::zeros(2, 2);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let planes = [
        LinearConstraint::new(vec![0.0, 1.0], -1.0, -1.0),
        LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0),
    ];
    assert_eq!(
        LinearConstraints::new(&f, &b, &planes).unwrap_err(),
        Error::RelativeDegreeNotFound {
            constraint: 1,
            max_order: 2,
            tolerance: 1e-10
        }
    );
}

#[test]
fn relative_degree_above_the_bound_is_rejected() {
    // A chain of 12 integrators: h = x1 has r = 12 > MAX_RELATIVE_DEGREE = 10.
    let n = 12;
    let mut f = DMatrix::zeros(n, n);
    for j in 0..n - 1 {
        f[(j, j + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let mut normal = vec![0.0; n];
    normal[0] = 1.0;
    assert_eq!(
        LinearConstraints::new(&f, &b, &[LinearConstraint::new(normal, -1.0, -1.0)]).unwrap_err(),
        Error::RelativeDegreeNotFound {
            constraint: 0,
            max_order: MAX_RELATIVE_DEGREE,
            tolerance: 1e-10
        }
    );
}

#[test]
fn declared_relative_degree_outside_the_range_is_rejected() {
    for bad in [0, MAX_RELATIVE_DEGREE + 1] {
        let err = AnalyticConstraints::new(2, 1)
            .unwrap()
            .with_constraint(bad, -1.0, |_, _, _| 0.0)
            .unwrap_err();
        assert_eq!(
            err,
            Error::InvalidRelativeDegree {
                constraint: 0,
                relative_degree: bad,
                max: MAX_RELATIVE_DEGREE
            }
        );
        assert_eq!(
            ConstraintOutputs::new(1, &[2, bad], &[-1.0, -1.0]).unwrap_err(),
            Error::InvalidRelativeDegree {
                constraint: 1,
                relative_degree: bad,
                max: MAX_RELATIVE_DEGREE
            }
        );
    }
}

/// `x1' = x2, x2' = u`, written once for every scalar type.
#[derive(Debug)]
struct DoubleIntegrator;

impl ControlAffineSystem for DoubleIntegrator {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
        f[0] = x[1];
        f[1] = D::from(0.0);
    }
    fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
        g[0] = D::from(0.0);
        g[1] = D::from(1.0);
    }
}

/// `h = x1 - 1`.
#[derive(Debug)]
struct Position;

impl ConstraintFunctions for Position {
    fn count(&self) -> usize {
        1
    }
    fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
        x[0] - D::from(1.0)
    }
}

/// `x1' = 0, x2' = u`: the position never feels the input.
#[derive(Debug)]
struct Disconnected;

impl ControlAffineSystem for Disconnected {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn drift<D: Scalar>(&self, _x: &[D], f: &mut [D]) {
        f[0] = D::from(0.0);
        f[1] = D::from(0.0);
    }
    fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
        g[0] = D::from(0.0);
        g[1] = D::from(1.0);
    }
}

#[test]
fn autodiff_constraint_without_relative_degree_is_rejected() {
    let err = AutoDiffConstraints::new(
        Disconnected,
        Position,
        &[-1.0],
        &[0.0, 0.0],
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
    // The same constraint is fine on the double integrator (r = 2).
    let ok = AutoDiffConstraints::new(
        DoubleIntegrator,
        Position,
        &[-1.0],
        &[0.0, 0.0],
        RelativeDegreeSearch::default(),
    )
    .unwrap();
    assert_eq!(ok.relative_degrees(), &[2]);
}

#[test]
fn autodiff_search_parameters_and_probe_state_are_checked() {
    let build = |search: RelativeDegreeSearch, probe: &[f64]| {
        AutoDiffConstraints::new(DoubleIntegrator, Position, &[-1.0], probe, search).unwrap_err()
    };
    for max_order in [0, 5] {
        let err = build(
            RelativeDegreeSearch {
                tolerance: 1e-10,
                max_order,
            },
            &[0.0, 0.0],
        );
        assert!(
            matches!(err, Error::InvalidParameter { name: "max_order", value, .. } if value == max_order as f64),
            "{err:?}"
        );
    }
    for tolerance in [-1.0, f64::NAN, f64::INFINITY] {
        let err = build(
            RelativeDegreeSearch {
                tolerance,
                max_order: 4,
            },
            &[0.0, 0.0],
        );
        assert!(
            matches!(
                err,
                Error::InvalidParameter {
                    name: "tolerance",
                    ..
                }
            ),
            "{err:?}"
        );
    }
    let err = build(RelativeDegreeSearch::default(), &[0.0, f64::NAN]);
    assert!(
        matches!(
            err,
            Error::NonFinite {
                what: "probe state",
                index: 1,
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        build(RelativeDegreeSearch::default(), &[0.0]),
        Error::DimensionMismatch {
            what: "probe state",
            expected: 2,
            got: 1
        }
    );
}

// --- admissible set and model data --------------------------------------------

#[test]
fn empty_admissible_set_is_detected_at_construction() {
    // q1 + q2 <= 1, q1 >= 1, q2 >= 1: a triangle's three sides facing apart.
    let mass = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
    let planes = [
        LinearConstraint::new(vec![1.0, 1.0], -1.0, -1.0),
        LinearConstraint::new(vec![-1.0, 0.0], 1.0, -1.0),
        LinearConstraint::new(vec![0.0, -1.0], 1.0, -1.0),
    ];
    assert_eq!(
        LinearConstraints::cartesian_robot(&mass, &planes).unwrap_err(),
        Error::EmptyAdmissibleSet
    );
    // Moving the first plane out to q1 + q2 <= 3 makes the set non-empty.
    let mut planes = planes;
    planes[0].offset = -3.0;
    assert!(LinearConstraints::cartesian_robot(&mass, &planes).is_ok());
}

/// The same for constraints of a general linear plant: emptiness of
/// `{x : c_i^T x + d_i <= 0}` is decided at construction too.
#[test]
fn empty_admissible_set_of_general_linear_constraints_is_detected() {
    let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let planes = [
        LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0), // x1 <= 1
        LinearConstraint::new(vec![-1.0, 0.0], 2.0, -1.0), // x1 >= 2
    ];
    assert_eq!(
        LinearConstraints::new(&f, &b, &planes).unwrap_err(),
        Error::EmptyAdmissibleSet
    );
}

#[test]
fn mass_matrix_must_be_symmetric_positive_definite() {
    let plane = [LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0)];
    for mass in [
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]),
        DMatrix::zeros(2, 2),
    ] {
        assert_eq!(
            LinearConstraints::cartesian_robot(&mass, &plane).unwrap_err(),
            Error::InvalidModel {
                what: "mass matrix",
                reason: "must be symmetric positive definite"
            }
        );
    }
    let err = LinearConstraints::cartesian_robot(&DMatrix::zeros(2, 3), &plane).unwrap_err();
    assert_eq!(
        err,
        Error::DimensionMismatch {
            what: "mass matrix columns",
            expected: 2,
            got: 3
        }
    );
    let mut nan = DMatrix::identity(2, 2);
    nan[(1, 1)] = f64::NAN;
    assert!(matches!(
        LinearConstraints::cartesian_robot(&nan, &plane).unwrap_err(),
        Error::NonFinite {
            what: "mass matrix",
            index: 3,
            ..
        }
    ));
}

#[test]
fn plane_normals_must_fit_and_not_vanish() {
    let mass = DMatrix::identity(2, 2);
    assert_eq!(
        LinearConstraints::cartesian_robot(&mass, &[LinearConstraint::new(vec![1.0], -1.0, -1.0)])
            .unwrap_err(),
        Error::DimensionMismatch {
            what: "plane normal",
            expected: 2,
            got: 1
        }
    );
    assert_eq!(
        LinearConstraints::cartesian_robot(
            &mass,
            &[LinearConstraint::new(vec![0.0, 0.0], -1.0, -1.0)]
        )
        .unwrap_err(),
        Error::InvalidModel {
            what: "plane normal",
            reason: "must not be zero"
        }
    );
    assert!(matches!(
        LinearConstraints::cartesian_robot(
            &mass,
            &[LinearConstraint::new(vec![0.0, f64::INFINITY], -1.0, -1.0)]
        )
        .unwrap_err(),
        Error::NonFinite {
            what: "plane normal",
            index: 1,
            ..
        }
    ));
    assert!(matches!(
        LinearConstraints::cartesian_robot(
            &mass,
            &[LinearConstraint::new(vec![1.0, 0.0], f64::NAN, -1.0)]
        )
        .unwrap_err(),
        Error::NonFinite {
            what: "constraint offset",
            index: 0,
            ..
        }
    ));
}

#[test]
fn linear_plant_matrices_are_checked() {
    let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let plane = [LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0)];
    assert_eq!(
        LinearConstraints::new(&DMatrix::zeros(2, 3), &b, &plane).unwrap_err(),
        Error::DimensionMismatch {
            what: "drift matrix F columns",
            expected: 2,
            got: 3
        }
    );
    assert_eq!(
        LinearConstraints::new(&f, &DMatrix::zeros(3, 1), &plane).unwrap_err(),
        Error::DimensionMismatch {
            what: "input matrix B rows",
            expected: 2,
            got: 3
        }
    );
    assert_eq!(
        LinearConstraints::new(&f, &DMatrix::zeros(2, 0), &plane).unwrap_err(),
        Error::Empty { what: "input" }
    );
    assert_eq!(
        LinearConstraints::new(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 1), &plane).unwrap_err(),
        Error::Empty { what: "state" }
    );
    assert_eq!(
        LinearConstraints::new(&f, &b, &[]).unwrap_err(),
        Error::Empty {
            what: "constraint set"
        }
    );
    let mut nan = f.clone();
    nan[(0, 1)] = f64::NAN;
    assert!(matches!(
        LinearConstraints::new(&nan, &b, &plane).unwrap_err(),
        Error::NonFinite {
            what: "drift matrix F",
            index: 2,
            ..
        }
    ));
    let mut inf = b.clone();
    inf[(1, 0)] = f64::INFINITY;
    assert!(matches!(
        LinearConstraints::new(&f, &inf, &plane).unwrap_err(),
        Error::NonFinite {
            what: "input matrix B",
            index: 1,
            ..
        }
    ));
    assert_eq!(
        LinearConstraints::new(&f, &b, &[LinearConstraint::new(vec![1.0], -1.0, -1.0)])
            .unwrap_err(),
        Error::DimensionMismatch {
            what: "constraint normal",
            expected: 2,
            got: 1
        }
    );
}

#[test]
fn analytic_model_with_non_finite_values_is_rejected_at_the_step() {
    for (what, bad_xi, bad_a, bad_b) in [
        ("xi", f64::NAN, 1.0, 0.0),
        ("a", 0.0, f64::INFINITY, 0.0),
        ("b", 0.0, 1.0, f64::NEG_INFINITY),
    ] {
        let model = AnalyticConstraints::new(1, 1)
            .unwrap()
            .with_constraint(1, -1.0, |x, xi, a| {
                xi[0] = x[0] - 1.0;
                a[0] = 1.0;
                0.0
            })
            .unwrap()
            .with_constraint(1, -1.0, move |_, xi, a| {
                xi[0] = bad_xi;
                a[0] = bad_a;
                bad_b
            })
            .unwrap();
        for law in laws() {
            let mut filter = InvarianceFilter::new(
                AnalyticConstraints::new(1, 1)
                    .unwrap()
                    .with_constraint(1, -1.0, move |_, xi, a| {
                        xi[0] = bad_xi;
                        a[0] = bad_a;
                        bad_b
                    })
                    .unwrap(),
                law,
            )
            .unwrap();
            assert_eq!(
                filter.step(&[0.0], &[0.0], T_A).unwrap_err(),
                Error::NonFiniteModel {
                    constraint: 0,
                    what
                }
            );
        }
        let mut outputs = model.outputs().unwrap();
        assert_eq!(
            model.evaluate(&[0.0], &mut (), &mut outputs).unwrap_err(),
            Error::NonFiniteModel {
                constraint: 1,
                what
            }
        );
    }
}

#[test]
fn empty_problems_are_rejected() {
    assert_eq!(
        AnalyticConstraints::new(0, 1).unwrap_err(),
        Error::Empty { what: "state" }
    );
    assert_eq!(
        AnalyticConstraints::new(1, 0).unwrap_err(),
        Error::Empty { what: "input" }
    );
    // A model without constraints cannot become a filter.
    let err = InvarianceFilter::new(AnalyticConstraints::new(1, 1).unwrap(), StandardLaw::new())
        .unwrap_err();
    assert_eq!(
        err,
        Error::Empty {
            what: "constraint set"
        }
    );
    assert_eq!(
        LinearConstraints::cartesian_robot(&DMatrix::identity(2, 2), &[]).unwrap_err(),
        Error::Empty {
            what: "constraint set"
        }
    );
    assert_eq!(
        ConstraintOutputs::new(2, &[2], &[-1.0, -1.0]).unwrap_err(),
        Error::DimensionMismatch {
            what: "gammas",
            expected: 1,
            got: 2
        }
    );
}

// --- the law's parameters -----------------------------------------------------

#[test]
fn euler_law_parameters_are_checked() {
    for (a1, a2, k, name) in [
        (-0.1, 0.75, 50.0, "alpha_1"),
        (f64::NAN, 0.75, 50.0, "alpha_1"),
        (0.25, f64::INFINITY, 50.0, "alpha_2"),
        (0.25, -1.0, 50.0, "alpha_2"),
        (0.0, 0.0, 50.0, "alpha_1 + alpha_2"),
        (0.25, 0.75, 0.0, "k"),
        (0.25, 0.75, -5.0, "k"),
        (0.25, 0.75, f64::NAN, "k"),
        (0.25, 0.75, f64::INFINITY, "k"),
    ] {
        let err = EulerLookAheadLaw::with_parameters(a1, a2, k).unwrap_err();
        assert!(
            matches!(err, Error::InvalidParameter { name: n, .. } if n == name),
            "({a1}, {a2}, {k}): {err:?}"
        );
    }
    assert_eq!(
        EulerLookAheadLaw::with_parameters(0.25, 0.75, 50.0)
            .unwrap()
            .parameters(),
        (0.25, 0.75, 50.0)
    );
}

// --- legal input where the paper's assumptions fail ---------------------------

#[test]
fn duplicate_constraints_fall_back_to_the_qp_with_a_finite_command() {
    let mass = DMatrix::from_diagonal_element(2, 2, 15.0);
    let wall = LinearConstraint::new(vec![1.0, 0.0], -0.70, -18.0);
    let model = LinearConstraints::cartesian_robot(&mass, &[wall.clone(), wall]).unwrap();
    for law in laws() {
        let mut filter = InvarianceFilter::new(model.clone(), law).unwrap();
        // On the wall, moving out of it, pushed further out.
        let u = filter
            .step(&[0.70, 0.0, 0.3, 0.0], &[100.0, 0.0], T_A)
            .unwrap()
            .to_vec();
        assert!(u.iter().all(|v| v.is_finite()), "{u:?}");
        let report = filter.report();
        assert_eq!(report.active(), &[0, 1]);
        assert!(
            report.command_source().is_fallback(),
            "{:?}",
            report.command_source()
        );
        // The QP meets both (identical) targets: z = u_1 / 15 <= z_c.
        let target = report.targets()[0].min(report.targets()[1]);
        assert!(
            u[0] / 15.0 <= target + 1e-6 * target.abs().max(1.0),
            "{u:?} {target}"
        );
        assert!(u[0] < 100.0, "it must brake");
    }
}

#[test]
fn more_active_constraints_than_inputs_fall_back_to_the_qp() {
    // One input, two walls facing the same way at slightly different places.
    let mass = DMatrix::identity(1, 1);
    let planes = [
        LinearConstraint::new(vec![1.0], -1.0, -1.0),
        LinearConstraint::new(vec![2.0], -2.000001, -1.0),
    ];
    let model = LinearConstraints::cartesian_robot(&mass, &planes).unwrap();
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    let u = filter.step(&[0.999, 1.0], &[5.0], T_A).unwrap().to_vec();
    assert!(u[0].is_finite() && u[0] < 0.0, "{u:?}");
    let report = filter.report();
    assert_eq!(report.active().len(), 2);
    assert_eq!(report.command_source(), CommandSource::QuadraticProgram);
}

#[test]
fn input_matrix_losing_rank_gives_a_finite_command_and_reports_the_constraint_unenforced() {
    // G(x) = [0; x1]: at x1 = 0 the row a = L_g h vanishes, although h = x2 - 1
    // has relative degree 1 elsewhere. Outside the set with a positive drift, no
    // command can help: the nominal command passes, and the report names the
    // constraint whose correction could not be given (Assumption 5 fails there).
    let model = AnalyticConstraints::new(2, 1)
        .unwrap()
        .with_constraint(1, -1.0, |x, xi, a| {
            xi[0] = x[1] - 1.0;
            a[0] = x[0];
            0.5
        })
        .unwrap();
    for law in laws() {
        let mut filter = InvarianceFilter::new(
            AnalyticConstraints::new(2, 1)
                .unwrap()
                .with_constraint(1, -1.0, |x, xi, a| {
                    xi[0] = x[1] - 1.0;
                    a[0] = x[0];
                    0.5
                })
                .unwrap(),
            law,
        )
        .unwrap();
        let u = filter.step(&[0.0, 1.01], &[3.0], T_A).unwrap().to_vec();
        assert_eq!(u, [3.0]);
        let report = filter.report();
        assert_eq!(report.unenforced(), &[0]);
        assert!(report.active().is_empty());
        assert!(!report.guarantee_holds());
    }
    let mut outputs = model.outputs().unwrap();
    model.evaluate(&[0.0, 1.01], &mut (), &mut outputs).unwrap();
    assert_eq!(outputs.a(0), &[0.0]);
}

#[test]
fn two_rows_made_parallel_by_the_input_matrix_fall_back() {
    // Two inputs, but B = [[1, 1], [1, 1]] has rank 1: both constraints' rows are
    // parallel although their normals are not.
    let f = DMatrix::zeros(2, 2);
    let b = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
    let planes = [
        LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0),
        LinearConstraint::new(vec![0.0, 1.0], -1.0, -1.0),
    ];
    let model = LinearConstraints::new(&f, &b, &planes).unwrap();
    for law in laws() {
        let mut filter = InvarianceFilter::new(model.clone(), law).unwrap();
        let u = filter.step(&[1.0, 1.0], &[2.0, 2.0], T_A).unwrap().to_vec();
        assert!(u.iter().all(|v| v.is_finite()), "{u:?}");
        let report = filter.report();
        assert_eq!(report.active().len(), 2, "{:?}", report.cases());
        assert!(
            report.command_source().is_fallback(),
            "{:?}",
            report.command_source()
        );
    }
}

/// Found by the `control_step` fuzz target (docs/verification.md): a legal but
/// extreme problem where the corrective command overflows. Vanishing rows
/// `a = 0` with `b > gamma` (no command meets their targets) and one row
/// `a = (-1, 0)` with `b = f64::MAX`, `u_no = (1e300, 0)`: the least-squares
/// correction `(f64::MAX, 0)` was finite, but `u_no + correction` overflowed to
/// `+inf`. The library used to return that; then it reported `CommandOverflow`.
/// Now the zero rows are unenforced (their correction would need an infinite
/// command) and so is the last one, whose correction is `1.8e8` times the nominal
/// command: the nominal command passes and the report says why. With a nominal
/// command of `1e305` the last row's correction is within bounds, but its
/// half-size row needs `3.6e308`: an overflow, reported as such.
#[test]
fn overflowing_correction_is_an_error_not_a_non_finite_command() {
    for mut law in laws() {
        let mut outputs = ConstraintOutputs::new(2, &[1, 1, 1], &[-1.0, -1.0, -1.0]).unwrap();
        for (i, a0, b) in [(0, 0.0, 1.0), (1, 0.0, 1.0), (2, -1.0, f64::MAX)] {
            let (xi, a, b_out) = outputs.row_mut(i);
            xi[0] = 0.0;
            a[0] = a0;
            a[1] = 0.0;
            *b_out = b;
        }
        let mut workspace = Workspace::new(&outputs);
        let mut u = [0.0; 2];
        let result = law.correct(&outputs, &[1e300, 0.0], T_A, &mut workspace, &mut u);
        assert_eq!(result, Ok(()), "{}", law.name());
        assert_eq!(u, [1e300, 0.0]);
        assert_eq!(workspace.report().unenforced(), &[0, 1, 2]);

        outputs.row_mut(2).1[0] = -0.5;
        let result = law.correct(&outputs, &[1e305, 0.0], T_A, &mut workspace, &mut u);
        assert_eq!(
            result,
            Err(Error::CommandOverflow { active: 1 }),
            "{}",
            law.name()
        );
        assert_eq!(u, [1e305, 0.0], "on error the command is the nominal one");
        assert_eq!(workspace.report().unenforced(), &[0, 1]);
    }
}

// --- diagnostics ----------------------------------------------------------------

#[test]
fn diagnostics_reject_mismatched_arguments() {
    let mut filter = wall_filter(Box::new(ChatteringReductionLaw::new()));
    filter.step(&X_OK, &U_OK, T_A).unwrap();
    let g = DMatrix::zeros(6, 3);
    assert_eq!(
        stability_condition(&[0.0; 5], &g, filter.outputs(), filter.report()).unwrap_err(),
        Error::DimensionMismatch {
            what: "lyapunov gradient",
            expected: 6,
            got: 5
        }
    );
    assert_eq!(
        stability_condition(
            &[0.0; 6],
            &DMatrix::zeros(6, 2),
            filter.outputs(),
            filter.report()
        )
        .unwrap_err(),
        Error::DimensionMismatch {
            what: "input matrix G columns",
            expected: 3,
            got: 2
        }
    );
    let mut nan = g.clone();
    nan[(5, 2)] = f64::NAN;
    assert!(matches!(
        stability_condition(&[0.0; 6], &nan, filter.outputs(), filter.report()).unwrap_err(),
        Error::NonFinite {
            what: "input matrix G",
            index: 17,
            ..
        }
    ));
    let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
    let two = LinearConstraints::cartesian_robot(
        &mass,
        &[
            LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0),
            LinearConstraint::new(vec![0.0, 1.0, 0.0], -0.70, -18.0),
        ],
    )
    .unwrap();
    assert_eq!(
        invariance_condition(&two, filter.outputs(), filter.report()).unwrap_err(),
        Error::DimensionMismatch {
            what: "constraint count",
            expected: 2,
            got: 1
        }
    );
}

#[test]
fn errors_have_readable_messages() {
    let err = Error::InvalidGamma {
        constraint: 2,
        gamma: 0.5,
    };
    assert_eq!(
        err.to_string(),
        "constraint 2: gamma must be finite and <= -1e-12 (the braking the plant can \
         always give on the output, in units of its r-th derivative), got 5e-1"
    );
    let err = Error::InvalidSamplingInterval {
        sampling_interval: -1e-3,
    };
    assert_eq!(
        err.to_string(),
        "sampling interval T_A must be finite and > 0, got -0.001"
    );
    assert_eq!(
        Error::EmptyAdmissibleSet.to_string(),
        "the admissible set of the linear constraints is empty"
    );
}

/// Found by the `control_step` fuzz target (docs/verification.md), the same
/// overflow in the CBF-QP comparison law: when its QP fails (here a vanishing row
/// `a = 0` with `b = 1` above the barrier bound `beta = 0`), `CbfQpLaw::correct`
/// falls back to least squares, and with `a = (-1, 0)`, `b = f64::MAX`,
/// `u_no = (1e300, 0)` the correction overflows. It used to return
/// `u = (+inf, 0)`; now it must give `CommandOverflow` (or a finite command).
#[test]
fn cbf_qp_overflowing_correction_is_an_error_not_a_non_finite_command() {
    let mut law = invariance_control::CbfQpLaw::new(1.0).unwrap();
    let mut outputs = ConstraintOutputs::new(2, &[1, 1], &[-1.0, -1.0]).unwrap();
    for (i, a0, b) in [(0, 0.0, 1.0), (1, -1.0, f64::MAX)] {
        let (xi, a, b_out) = outputs.row_mut(i);
        xi[0] = 0.0;
        a[0] = a0;
        a[1] = 0.0;
        *b_out = b;
    }
    let mut workspace = Workspace::new(&outputs);
    let mut u = [0.0; 2];
    let result = law.correct(&outputs, &[1e300, 0.0], T_A, &mut workspace, &mut u);
    match result {
        Ok(()) => assert!(u.iter().all(|v| v.is_finite()), "u = {u:?}"),
        Err(err) => assert_eq!(err, Error::CommandOverflow { active: 2 }),
    }
}
