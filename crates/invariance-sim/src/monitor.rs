//! Constraint values `h_i(x)` at samples and inter-sample points, for the metrics.
//!
//! Any [`ConstraintModel`] gives them (its `xi_i[0] = h_i(x)`, wrapped by
//! [`ModelMonitor`]), but it also computes the derivatives and the pseudo-input
//! rows the filter needs; [`PlaneMonitor`] evaluates position planes
//! `n_i^T q + c_i` alone, eleven times per sample in the loop.

use crate::error::SimError;
use invariance_control::{
    ConstraintModel, ConstraintOutputs, LinearConstraint, PiecewisePolynomial,
};

/// A source of constraint values `h_i(x)`.
pub trait ConstraintMonitor {
    /// Number of constraints `l`.
    fn len(&self) -> usize;
    /// True without constraints.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// State dimension `n` it reads.
    fn state_dim(&self) -> usize;
    /// Writes `h_i(x)` into `values` (length `l`).
    ///
    /// # Errors
    /// [`SimError`] for a state the model rejects.
    fn values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), SimError>;

    /// Writes `h_i(x, t)` into `values`, for constraints that move (SPEC 11); the
    /// default ignores `t`.
    ///
    /// # Errors
    /// As [`ConstraintMonitor::values`].
    fn values_at(&mut self, t: f64, x: &[f64], values: &mut [f64]) -> Result<(), SimError> {
        let _ = t;
        self.values(x, values)
    }

    /// As [`ConstraintMonitor::raise_max`] over the `P` inter-sample states of the
    /// interval `[start, start + interval]`, state `j` at
    /// `start + interval (j + 1) / (P + 1)` (the layout of
    /// [`crate::plant::Plant::step`]), each constraint at its own time through
    /// [`ConstraintMonitor::values_at`] ([`raise_max_at_times`]).
    ///
    /// # Errors
    /// As [`ConstraintMonitor::values`].
    fn raise_max_at(
        &mut self,
        start: f64,
        interval: f64,
        states: &[f64],
        scratch: &mut [f64],
        max: &mut [f64],
    ) -> Result<(), SimError> {
        raise_max_at_times(self, start, interval, states, scratch, max)
    }

    /// Raises `max[i]` to the largest `h_i` over `states` (states of `n` entries,
    /// one after the other), using `scratch` (length `l`) for [`Self::values`].
    /// NaN is kept, so that the metrics flag it.
    ///
    /// # Errors
    /// As [`ConstraintMonitor::values`].
    fn raise_max(
        &mut self,
        states: &[f64],
        scratch: &mut [f64],
        max: &mut [f64],
    ) -> Result<(), SimError> {
        for state in states.chunks_exact(self.state_dim().max(1)) {
            self.values(state, scratch)?;
            raise(max, scratch);
        }
        Ok(())
    }
}

/// [`ConstraintMonitor::raise_max_at`] by [`ConstraintMonitor::values_at`] at each
/// inter-sample state's own time: the general path, which a monitor with a faster
/// one for constraints that do not move falls back to when they do.
///
/// # Errors
/// As [`ConstraintMonitor::values`].
pub fn raise_max_at_times<M: ConstraintMonitor + ?Sized>(
    monitor: &mut M,
    start: f64,
    interval: f64,
    states: &[f64],
    scratch: &mut [f64],
    max: &mut [f64],
) -> Result<(), SimError> {
    let n = monitor.state_dim().max(1);
    let points = (states.len() / n) as f64;
    for (j, state) in states.chunks_exact(n).enumerate() {
        let t = start + interval * (j + 1) as f64 / (points + 1.0);
        monitor.values_at(t, state, scratch)?;
        raise(max, scratch);
    }
    Ok(())
}

/// Constraint values from any constraint model.
#[derive(Debug)]
pub struct ModelMonitor<M: ConstraintModel> {
    model: M,
    data: M::Data,
    outputs: ConstraintOutputs,
}

impl<M: ConstraintModel> ModelMonitor<M> {
    /// The monitor of `model`.
    ///
    /// # Errors
    /// As [`ConstraintModel::outputs`].
    pub fn new(model: M) -> Result<Self, SimError> {
        let outputs = model.outputs()?;
        let data = model.new_data();
        Ok(Self {
            model,
            data,
            outputs,
        })
    }
}

impl<M: ConstraintModel> ConstraintMonitor for ModelMonitor<M> {
    fn len(&self) -> usize {
        self.outputs.len()
    }

    fn state_dim(&self) -> usize {
        self.model.state_dim()
    }

    fn values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), SimError> {
        self.model.evaluate(x, &mut self.data, &mut self.outputs)?;
        for (i, v) in values.iter_mut().enumerate() {
            *v = self.outputs.xi(i)[0];
        }
        Ok(())
    }

    fn values_at(&mut self, t: f64, x: &[f64], values: &mut [f64]) -> Result<(), SimError> {
        self.model
            .evaluate_at(t, x, &mut self.data, &mut self.outputs)?;
        for (i, v) in values.iter_mut().enumerate() {
            *v = self.outputs.xi(i)[0];
        }
        Ok(())
    }
}

fn raise(max: &mut [f64], values: &[f64]) {
    for (slot, &h) in max.iter_mut().zip(values) {
        if h.is_nan() || h > *slot {
            *slot = h;
        }
    }
}

/// Planes `n_i^T q + c_i` on the mechanical state `x = (q, q')`.
#[derive(Clone, Debug)]
pub struct PlaneMonitor {
    axes: usize,
    normals: Vec<f64>,
    offsets: Vec<f64>,
    /// Per plane, the motion added to its offset (SPEC 11); empty when none moves.
    motions: Vec<Option<PiecewisePolynomial>>,
}

impl PlaneMonitor {
    /// The monitor of `planes`, each with a normal of `axes` entries.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for a normal of another length.
    pub fn new(axes: usize, planes: &[LinearConstraint]) -> Result<Self, SimError> {
        let mut normals = Vec::with_capacity(axes * planes.len());
        for plane in planes {
            if plane.normal.len() != axes {
                return Err(SimError::DimensionMismatch {
                    what: "plane normal",
                    expected: axes,
                    got: plane.normal.len(),
                });
            }
            normals.extend_from_slice(&plane.normal);
        }
        Ok(Self {
            axes,
            normals,
            offsets: planes.iter().map(|p| p.offset).collect(),
            motions: Vec::new(),
        })
    }

    /// The planes move: plane `i` has the offset `c_i + m_i(t)` (SPEC 11). Entries
    /// beyond the planes are ignored, missing ones do not move.
    pub fn with_motions(mut self, motions: Vec<Option<PiecewisePolynomial>>) -> Self {
        self.motions = if motions.iter().any(Option::is_some) {
            motions
        } else {
            Vec::new()
        };
        self
    }

    fn plane_value(&self, i: usize, normal: &[f64], q: &[f64], t: f64) -> f64 {
        let h = normal.iter().zip(q).map(|(a, b)| a * b).sum::<f64>() + self.offsets[i];
        match self.motions.get(i) {
            Some(Some(motion)) => h + motion.value(t),
            _ => h,
        }
    }
}

impl ConstraintMonitor for PlaneMonitor {
    fn len(&self) -> usize {
        self.offsets.len()
    }

    fn state_dim(&self) -> usize {
        2 * self.axes
    }

    fn values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), SimError> {
        if x.len() != 2 * self.axes {
            return Err(SimError::DimensionMismatch {
                what: "state",
                expected: 2 * self.axes,
                got: x.len(),
            });
        }
        let q = &x[..self.axes];
        for ((v, normal), offset) in values
            .iter_mut()
            .zip(self.normals.chunks_exact(self.axes))
            .zip(&self.offsets)
        {
            *v = normal.iter().zip(q).map(|(a, b)| a * b).sum::<f64>() + offset;
        }
        Ok(())
    }

    fn values_at(&mut self, t: f64, x: &[f64], values: &mut [f64]) -> Result<(), SimError> {
        self.values(x, values)?;
        if self.motions.is_empty() {
            return Ok(());
        }
        let q = &x[..self.axes];
        for (i, (v, normal)) in values
            .iter_mut()
            .zip(self.normals.chunks_exact(self.axes))
            .enumerate()
        {
            *v = self.plane_value(i, normal, q, t);
        }
        Ok(())
    }

    fn raise_max_at(
        &mut self,
        start: f64,
        interval: f64,
        states: &[f64],
        scratch: &mut [f64],
        max: &mut [f64],
    ) -> Result<(), SimError> {
        if self.motions.is_empty() {
            return self.raise_max(states, scratch, max);
        }
        raise_max_at_times(self, start, interval, states, scratch, max)
    }

    // The loop runs this on every inter-sample point: one call per interval.
    fn raise_max(
        &mut self,
        states: &[f64],
        _scratch: &mut [f64],
        max: &mut [f64],
    ) -> Result<(), SimError> {
        let n = 2 * self.axes;
        if !states.len().is_multiple_of(n) {
            return Err(SimError::DimensionMismatch {
                what: "inter-sample states (a multiple of the state dimension)",
                expected: (states.len() / n) * n,
                got: states.len(),
            });
        }
        for ((slot, normal), offset) in max
            .iter_mut()
            .zip(self.normals.chunks_exact(self.axes))
            .zip(&self.offsets)
        {
            for state in states.chunks_exact(n) {
                let h = normal.iter().zip(state).map(|(a, b)| a * b).sum::<f64>() + offset;
                if h.is_nan() || h > *slot {
                    *slot = h;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use invariance_control::LinearConstraints;
    use nalgebra::DMatrix;

    #[test]
    fn plane_values_equal_the_models_outputs() {
        let planes = [
            LinearConstraint::new(vec![-1.0, 0.0, 0.0], 0.57, -18.0),
            LinearConstraint::new(vec![0.86, 1.0, 0.0], -1.0, -18.0),
        ];
        let model =
            LinearConstraints::cartesian_robot(&(DMatrix::identity(3, 3) * 15.0), &planes).unwrap();
        let mut by_model = ModelMonitor::new(model).unwrap();
        let mut by_planes = PlaneMonitor::new(3, &planes).unwrap();
        let x = [0.61, 0.42, 0.1, 0.3, -0.2, 0.0];
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        by_model.values(&x, &mut a).unwrap();
        by_planes.values(&x, &mut b).unwrap();
        assert!((a[0] - (0.57 - 0.61)).abs() < 1e-15);
        assert!((a[1] - (0.86 * 0.61 + 0.42 - 1.0)).abs() < 1e-15);
        assert!((a[0] - b[0]).abs() < 1e-15 && (a[1] - b[1]).abs() < 1e-15);
        assert!(by_planes.values(&x[..4], &mut b).is_err());
        // The maximum over several states, both ways.
        let y = [0.50, 0.60, 0.1, 0.3, -0.2, 0.0];
        let states: Vec<f64> = x.iter().chain(&y).copied().collect();
        let (mut ma, mut mb) = ([f64::NEG_INFINITY; 2], [f64::NEG_INFINITY; 2]);
        by_model.raise_max(&states, &mut a, &mut ma).unwrap();
        by_planes.raise_max(&states, &mut b, &mut mb).unwrap();
        assert!((ma[0] - (0.57 - 0.50)).abs() < 1e-15);
        assert!((ma[1] - (0.86 * 0.50 + 0.60 - 1.0)).abs() < 1e-15);
        assert!((ma[0] - mb[0]).abs() < 1e-15 && (ma[1] - mb[1]).abs() < 1e-15);
    }
}
