//! A step of the filter on time-varying constraints (SPEC 11, time as a state)
//! allocates nothing: `TimeVaryingConstraints::evaluate_at` extends the state in a
//! stack buffer. The counting global allocator of `invariance-fixtures` records
//! allocations made on this thread while a robot is pushed into an obstacle that
//! moves towards it.

use invariance_control::{
    CartesianRobotSystem, ChatteringReductionLaw, ConstraintFunctions, InvarianceFilter,
    PiecewisePolynomial, RelativeDegreeSearch, Scalar, TimeVaryingConstraints,
};
use invariance_fixtures::allocations;
use nalgebra::DMatrix;

invariance_fixtures::install_counting_allocator!();

/// The obstacle `0.05^2 - |q - c(t)|^2 <= 0`, `c(t) = (0.75 - 0.05 t, 0.30)`.
struct MovingObstacle(PiecewisePolynomial);

impl ConstraintFunctions for MovingObstacle {
    fn count(&self) -> usize {
        1
    }
    fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
        let dx = x[0] - self.0.at(x[4]) - 0.75;
        let dy = x[1] - 0.30;
        -(dx * dx + dy * dy) + 0.0025
    }
}

#[test]
fn steps_on_time_varying_constraints_do_not_allocate() {
    let motion = PiecewisePolynomial::new(vec![0.0, 10.0], &[vec![0.0, -0.05]]).unwrap();
    let model = TimeVaryingConstraints::new(
        CartesianRobotSystem::new(&DMatrix::from_diagonal_element(2, 2, 15.0)).unwrap(),
        MovingObstacle(motion),
        &[-18.0],
        &[0.5, 0.29, 0.0, 0.0],
        0.0,
        RelativeDegreeSearch::default(),
    )
    .unwrap();
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    // Pulled towards (0.75, 0.29), just below the obstacle's path.
    let mut x = [0.5, 0.29, 0.0, 0.0];
    let (mut u, mut count, mut corrected) = ([0.0; 2], 0, 0);
    for k in 0..3000 {
        let t = k as f64 * 1e-3;
        let u_no = [
            600.0 * (0.75 - x[0]) - 80.0 * x[2],
            600.0 * (0.29 - x[1]) - 80.0 * x[3],
        ];
        let before = allocations();
        let ok = match filter.step_at(t, &x, &u_no, 1e-3) {
            Ok(command) => {
                u.copy_from_slice(command);
                true
            }
            Err(_) => false,
        };
        let active = !filter.report().active().is_empty();
        count += allocations() - before;
        assert!(ok, "step {k}");
        corrected += usize::from(active);
        for j in 0..2 {
            let acc = u[j] / 15.0;
            x[j] += 1e-3 * x[2 + j] + 0.5e-6 * acc;
            x[2 + j] += 1e-3 * acc;
        }
    }
    assert!(corrected > 0, "the obstacle never threatened");
    assert_eq!(count, 0);
}
