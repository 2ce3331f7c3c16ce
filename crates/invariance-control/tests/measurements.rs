//! Constraint data set at run time (SPEC 13): a measurement equals the planned
//! motion with the same constant acceleration, bit for bit where the arithmetic
//! is the same; a wall whose offset is measured at every sample is kept by the
//! novel law between the samples too (Proposition 2 on the exact flow), and a
//! stale measurement is not (so the test can fail); measuring and stepping
//! allocate nothing.

use invariance_control::{
    ChatteringReductionLaw, ConstraintModel, Error, Geometry, InvarianceFilter, LinearConstraint,
    LinearConstraints, Measurement, ObstacleState, OffsetState, PiecewisePolynomial,
    PositionConstraints,
};
use invariance_fixtures::allocations;
use nalgebra::DMatrix;

invariance_fixtures::install_counting_allocator!();

const MASS: f64 = 15.0;
const T_A: f64 = 1e-3;

/// The wall `q + d(t) <= 0` on the one-axis Cartesian robot, `d(t)` at rest.
fn wall() -> LinearConstraints {
    LinearConstraints::cartesian_robot(
        &DMatrix::from_element(1, 1, MASS),
        &[LinearConstraint::new(vec![1.0], -0.70, -18.0)],
    )
    .unwrap()
}

/// The wall's offset: from -0.70, coming in at 0.05 m/s and accelerating at
/// 0.4 m/s^2 towards the robot (`d` grows, the bound `-d` shrinks).
fn offset(t: f64) -> [f64; 3] {
    [-0.70 + 0.05 * t + 0.2 * t * t, 0.05 + 0.4 * t, 0.4]
}

fn measured(t: f64) -> Measurement {
    let [offset, rate, acceleration] = offset(t);
    Measurement::Offset(OffsetState {
        time: t,
        offset,
        rate,
        acceleration,
    })
}

#[test]
fn a_measured_offset_equals_the_planned_motion_with_the_same_acceleration() {
    let planned = wall()
        .with_motion(
            0,
            PiecewisePolynomial::new(vec![0.0, 10.0], &[vec![0.0, 0.05, 0.2]]).unwrap(),
        )
        .unwrap();
    let mut measured_at_start = wall();
    measured_at_start
        .set_measurement(0, &measured(0.0))
        .unwrap();
    assert!(measured_at_start.is_time_varying());
    let x = [0.41, 0.3];
    for t in [0.0, 0.25, 1.0, 3.0] {
        let (mut a, mut b) = (planned.outputs().unwrap(), wall().outputs().unwrap());
        planned.evaluate_at(t, &x, &mut (), &mut a).unwrap();
        measured_at_start
            .evaluate_at(t, &x, &mut (), &mut b)
            .unwrap();
        for j in 0..2 {
            assert!((a.xi(0)[j] - b.xi(0)[j]).abs() < 1e-15, "t {t}, y^({j})");
        }
        assert_eq!(a.a(0), b.a(0));
        assert!((a.b(0) - b.b(0)).abs() < 1e-15);
        assert!((measured_at_start.offset_at(0, t) - offset(t)[0]).abs() < 1e-15);
    }
    // Clearing returns to the wall at rest.
    measured_at_start
        .set_measurement(0, &Measurement::Clear)
        .unwrap();
    assert!(!measured_at_start.is_time_varying());
    assert_eq!(measured_at_start.offset_at(0, 3.0), -0.70);
}

/// Runs the novel law on the one-axis robot pushed towards the wall for `steps`
/// samples, measuring the wall every `every` samples (never with `None`); the
/// plant is stepped exactly (`q'' = u / M` held over each interval). Returns the
/// largest `h(t) = q(t) + d(t)` at the samples and at 20 points inside each
/// interval.
fn closed_loop(every: Option<usize>, steps: usize) -> f64 {
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    let (mut q, mut v) = (0.5, 0.0);
    let mut worst = f64::NEG_INFINITY;
    for k in 0..steps {
        let t = k as f64 * T_A;
        match every {
            Some(n) if k % n == 0 => filter.set_measurement(0, &measured(t)).unwrap(),
            Some(_) => {}
            None if k == 0 => filter
                .set_measurement(
                    0,
                    &Measurement::Offset(OffsetState {
                        time: 0.0,
                        offset: offset(0.0)[0],
                        rate: 0.0,
                        acceleration: 0.0,
                    }),
                )
                .unwrap(),
            None => {}
        }
        let u_no = [600.0 * (0.9 - q) - 80.0 * v];
        let u = filter.step_at(t, &[q, v], &u_no, T_A).unwrap()[0];
        let acceleration = u / MASS;
        for j in 1..=20 {
            let s = T_A * j as f64 / 20.0;
            let h = q + v * s + 0.5 * acceleration * s * s + offset(t + s)[0];
            worst = worst.max(h);
        }
        q += v * T_A + 0.5 * acceleration * T_A * T_A;
        v += acceleration * T_A;
    }
    worst
}

#[test]
fn a_wall_measured_at_every_sample_is_kept_between_the_samples() {
    // The nominal command drives to 0.9, far through the wall, which comes in
    // from 0.70: 2 s of pressing while it moves.
    let worst = closed_loop(Some(1), 2000);
    assert!(worst <= 1e-12, "the measured wall is crossed by {worst:e}");
    // Measured every 10 samples the prediction is still exact (constant
    // acceleration between the measurements), and so is the guarantee.
    let sparse = closed_loop(Some(10), 2000);
    assert!(sparse <= 1e-12, "{sparse:e}");
}

#[test]
fn a_stale_measurement_lets_the_moving_wall_through() {
    // Measured once at rest: the filter keeps the wall where it was.
    let stale = closed_loop(None, 2000);
    assert!(stale > 1e-3, "{stale:e}");
}

#[test]
fn measurements_of_the_wrong_kind_or_row_are_refused_and_change_nothing() {
    let mut model = wall();
    let obstacle = Measurement::Obstacle(ObstacleState::at_rest(0.0, [0.0; 3]));
    assert!(matches!(
        model.set_measurement(0, &obstacle),
        Err(Error::InvalidModel {
            what: "measurement",
            ..
        })
    ));
    assert!(matches!(
        model.set_measurement(1, &measured(0.0)),
        Err(Error::DimensionMismatch { got: 1, .. })
    ));
    let mut bad = OffsetState {
        time: 0.0,
        offset: 0.0,
        rate: 0.0,
        acceleration: 0.0,
    };
    bad.rate = f64::NAN;
    assert!(matches!(
        model.set_measurement(0, &Measurement::Offset(bad)),
        Err(Error::NonFinite { .. })
    ));
    assert!(!model.is_time_varying());
    // A model without geometry takes none.
    let mut analytic = invariance_control::AnalyticConstraints::new(2, 1)
        .unwrap()
        .with_constraint(1, -1.0, |x, xi, a| {
            xi[0] = x[0];
            a[0] = 1.0;
            0.0
        })
        .unwrap();
    assert!(matches!(
        analytic.set_measurement(0, &measured(0.0)),
        Err(Error::InvalidModel { .. })
    ));
}

#[test]
fn measuring_and_stepping_allocate_nothing() {
    let mut linear = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    let sphere = PositionConstraints::cartesian_robot(
        &DMatrix::from_diagonal_element(3, 3, MASS),
        &[(
            Geometry::KeepOutSphere {
                center: [1.0, 0.0, 0.0],
                radius: 0.1,
            },
            -5.0,
        )],
    )
    .unwrap();
    let mut position = InvarianceFilter::new(sphere, ChatteringReductionLaw::new()).unwrap();
    let x3 = [0.5, 0.0, 0.0, 0.2, 0.0, 0.0];
    let mut checksum = 0.0;
    let before = allocations();
    for k in 0..200 {
        let t = k as f64 * T_A;
        linear.set_measurement(0, &measured(t)).unwrap();
        checksum += linear.step_at(t, &[0.4, 0.1], &[10.0], T_A).unwrap()[0];
        let state = ObstacleState {
            time: t,
            position: [0.8 - 0.1 * t, 0.0, 0.0],
            velocity: [-0.1, 0.0, 0.0],
            acceleration: [0.0; 3],
        };
        position
            .set_measurement(0, &Measurement::Obstacle(state))
            .unwrap();
        checksum += position.step_at(t, &x3, &[50.0, 0.0, 0.0], T_A).unwrap()[0];
    }
    let after = allocations();
    assert!(checksum.is_finite());
    assert_eq!(after - before, 0, "allocations in 200 measured samples");
}
