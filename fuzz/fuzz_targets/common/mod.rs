//! What the robot-file targets check on a model that loaded.

use invariance_robot::{Model, RobotError, Workspace};
use nalgebra::{Matrix6xX, Vector3};

/// Evaluates `model` at rest at `q = 0` and at a state inside its limits: either the
/// mass matrix is reported as not positive definite, or everything is finite.
pub fn evaluate(model: &Model) {
    let n = model.dof();
    assert!(n > 0, "a loaded model has a moving joint");
    let mut ws = Workspace::new(model);
    let inside: Vec<f64> = model
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
            0.5 * (lo + hi)
        })
        .collect();
    for (q, qd) in [(vec![0.0; n], vec![0.0; n]), (inside, vec![0.5; n])] {
        match ws.update(model, &q, &qd) {
            Ok(()) => {}
            Err(RobotError::MassMatrixNotPositiveDefinite { .. }) => continue,
            Err(e) => panic!("update of a loaded model failed: {e}"),
        }
        assert!(ws.mass_matrix().unwrap().iter().all(|x| x.is_finite()));
        assert!(ws.bias().unwrap().iter().all(|x| x.is_finite()));
        let mut j = Matrix6xX::zeros(n);
        ws.point_jacobian(model, model.default_tool(), &Vector3::zeros(), &mut j)
            .unwrap();
        assert!(j.iter().all(|x| x.is_finite()));
        let mut qdd = vec![0.0; n];
        ws.forward_dynamics(&vec![0.0; n], &mut qdd).unwrap();
    }
}
