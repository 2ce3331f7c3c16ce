//! Per-sample checks of the paper's guarantees (SPEC 6): the stability condition
//! (29) of Proposition 1 and the invariance condition (37) of Proposition 3.
//! Diagnostics allocate; call them for logging, not in the hard real-time path.

use crate::error::Error;
use crate::laws::Report;
use crate::models::linear::LinearConstraints;
use crate::outputs::{check_vector, ConstraintOutputs};
use nalgebra::{DMatrix, DVector};

/// Relative slack of the sign tests, so that entries that are zero in exact
/// arithmetic do not fail by rounding: `v >= -1e-12 max(1, max |v|)`.
pub const SIGN_TOLERANCE: f64 = 1e-12;

/// The element-wise result of a condition at one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionCheck {
    /// One value per active constraint, in the order of the report's active set.
    pub values: Vec<f64>,
    /// Whether every value has the required sign; for (37) also that the active
    /// normals are linearly independent.
    pub holds: bool,
}

fn stack_active_rows(outputs: &ConstraintOutputs, active: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(active.len(), outputs.input_dim(), |p, j| {
        outputs.a(active[p])[j]
    })
}

/// Condition (29): element-wise `dV/de * dy_out/dx * G(x) * A_K^+(x) >= 0`.
///
/// `lyapunov_gradient` is the row `dV/de * dy_out/dx` (length `n`), `input_matrix`
/// is `G(x)` (`n x m`). `A_K^+` is the Moore-Penrose pseudo-inverse, through an SVD
/// so that it exists even where Assumption 7 fails. Without active constraints the
/// condition holds trivially.
///
/// # Errors
/// [`Error::DimensionMismatch`], [`Error::NonFinite`].
pub fn stability_condition(
    lyapunov_gradient: &[f64],
    input_matrix: &DMatrix<f64>,
    outputs: &ConstraintOutputs,
    report: &Report,
) -> Result<ConditionCheck, Error> {
    let n = lyapunov_gradient.len();
    check_vector("lyapunov gradient", lyapunov_gradient, input_matrix.nrows())?;
    if input_matrix.ncols() != outputs.input_dim() {
        return Err(Error::DimensionMismatch {
            what: "input matrix G columns",
            expected: outputs.input_dim(),
            got: input_matrix.ncols(),
        });
    }
    check_vector(
        "input matrix G",
        input_matrix.as_slice(),
        n * outputs.input_dim(),
    )?;
    let active = report.active();
    if active.is_empty() {
        return Ok(ConditionCheck {
            values: Vec::new(),
            holds: true,
        });
    }
    let pinv = stack_active_rows(outputs, active)
        .pseudo_inverse(1e-12)
        .map_err(|reason| Error::InvalidModel {
            what: "A_K pseudo-inverse",
            reason,
        })?;
    let row = DVector::from_column_slice(lyapunov_gradient).transpose() * input_matrix * pinv;
    let values: Vec<f64> = row.iter().copied().collect();
    Ok(ConditionCheck {
        holds: signs_hold(&values, 1.0),
        values,
    })
}

/// Condition (37) of Proposition 3 for linear constraints: element-wise
/// `z_c,K - b_K <= 0`, with the normals of the active constraints linearly
/// independent (Assumption 7).
///
/// # Errors
/// [`Error::DimensionMismatch`] if `outputs` or `report` do not belong to `model`.
pub fn invariance_condition(
    model: &LinearConstraints,
    outputs: &ConstraintOutputs,
    report: &Report,
) -> Result<ConditionCheck, Error> {
    if outputs.len() != model.len() || report.targets().len() != model.len() {
        return Err(Error::DimensionMismatch {
            what: "constraint count",
            expected: model.len(),
            got: outputs.len(),
        });
    }
    let active = report.active();
    let values: Vec<f64> = active
        .iter()
        .map(|&i| report.targets()[i] - outputs.b(i))
        .collect();
    let normals = DMatrix::from_fn(active.len(), model.state_normal(0).len(), |p, j| {
        model.state_normal(active[p])[j]
    });
    let independent = active.is_empty() || {
        let singular = normals.singular_values();
        let largest = singular.max();
        singular.iter().all(|&s| s > 1e-10 * largest)
    } && active.len() <= normals.ncols();
    Ok(ConditionCheck {
        holds: independent && signs_hold(&values, -1.0),
        values,
    })
}

/// `sign * v >= -tol` for every value.
fn signs_hold(values: &[f64], sign: f64) -> bool {
    let scale = values.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    values.iter().all(|&v| sign * v >= -SIGN_TOLERANCE * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::{CorrectiveLaw, Workspace};
    use crate::models::linear::LinearConstraint;
    use crate::ChatteringReductionLaw;
    use crate::ConstraintModel;

    /// The paper's robot at 1 um from the wall `x1 <= 0.70` and the plane
    /// `x1 - x2 <= 0.30` (normal (1, -1)), pushed into both.
    fn corner(planes: &[LinearConstraint]) -> (LinearConstraints, ConstraintOutputs, Workspace) {
        let model =
            LinearConstraints::cartesian_robot(&DMatrix::from_diagonal_element(3, 3, 15.0), planes)
                .unwrap();
        let mut outputs = model.outputs().unwrap();
        model
            .evaluate(&[0.699999, 0.4, 0.0, 0.0, 0.0, 0.0], &mut (), &mut outputs)
            .unwrap();
        let mut workspace = Workspace::new(&outputs);
        let mut u = [0.0; 3];
        ChatteringReductionLaw::new()
            .correct(&outputs, &[100.0, -50.0, 0.0], 1e-3, &mut workspace, &mut u)
            .unwrap();
        (model, outputs, workspace)
    }

    fn wall() -> LinearConstraint {
        LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0)
    }

    #[test]
    fn stability_condition_is_the_velocity_error_along_the_wall_normal() {
        let (_, outputs, workspace) = corner(&[wall()]);
        assert_eq!(workspace.report().active(), &[0]);
        // G = [0; M^-1], a = (1/15, 0, 0), A^+ = (15, 0, 0)^T, so w G A^+ = w_4.
        let mut g = DMatrix::zeros(6, 3);
        g.view_mut((3, 0), (3, 3)).fill_diagonal(1.0 / 15.0);
        let ok = stability_condition(
            &[0.3, 0.0, 0.0, 2.0, 1.0, 0.0],
            &g,
            &outputs,
            workspace.report(),
        )
        .unwrap();
        assert!((ok.values[0] - 2.0).abs() < 1e-12 && ok.holds);
        let bad = stability_condition(
            &[0.0, 0.0, 0.0, -2.0, 1.0, 0.0],
            &g,
            &outputs,
            workspace.report(),
        )
        .unwrap();
        assert!(!bad.holds);
        assert!(matches!(
            stability_condition(&[0.0; 5], &g, &outputs, workspace.report()),
            Err(Error::DimensionMismatch { .. })
        ));
    }

    #[test]
    fn invariance_condition_in_a_corner() {
        let plane = LinearConstraint::new(vec![1.0, -1.0, 0.0], -0.30, -18.0);
        let (model, outputs, workspace) = corner(&[wall(), plane]);
        assert_eq!(workspace.report().active().len(), 2);
        let check = invariance_condition(&model, &outputs, workspace.report()).unwrap();
        // b = 0 and every target of the novel law is <= 0 here.
        assert!(check.holds, "{check:?}");
        assert!(check.values.iter().all(|&v| v <= 0.0));
    }

    #[test]
    fn invariance_condition_fails_for_dependent_normals() {
        let (model, outputs, workspace) = corner(&[wall(), wall()]);
        assert_eq!(workspace.report().active().len(), 2);
        let check = invariance_condition(&model, &outputs, workspace.report()).unwrap();
        assert!(!check.holds);
    }
}
