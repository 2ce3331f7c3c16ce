//! The joint-space mass matrix `M(q)` by the composite rigid body algorithm (Featherstone
//! §6.2, table 6.2) for a serial chain.
//!
//! In body coordinates, with `Iᵢ` the body inertias, the composite inertias are
//! accumulated from the tip, `Iᶜₙ = Iₙ`, `Iᶜᵢ₋₁ = Iᵢ₋₁ + ⁱ⁻¹Xᵢ* Iᶜᵢ ⁱXᵢ₋₁`; then
//! `Fᵢ = Iᶜᵢ Sᵢ`, `Mᵢᵢ = Sᵢ · Fᵢ`, and walking towards the base with `F ← ʲ⁻¹Xⱼ* F`,
//! `Mᵢⱼ = Mⱼᵢ = Sⱼ · F` for `j < i`. The result is exactly symmetric.

use crate::model::Model;
use crate::workspace::Workspace;

impl Workspace {
    /// Fills `self.mass` from the poses of the last kinematics update.
    pub(crate) fn compute_mass_matrix(&mut self, model: &Model) {
        let n = self.dof;
        for (b, body) in model.bodies().iter().enumerate() {
            self.composite[b] = body.inertia;
        }
        for b in (2..=n).rev() {
            let moved = self.parent_pose[b].inertia_to_parent(&self.composite[b]);
            self.composite[b - 1] = self.composite[b - 1].add(&moved);
        }
        for b in 1..=n {
            let mut f = self.composite[b].mul_motion(&self.subspace[b]);
            self.mass[(b - 1, b - 1)] = self.subspace[b].dot(&f);
            for j in (1..b).rev() {
                f = self.parent_pose[j + 1].force_to_parent(&f);
                let m = self.subspace[j].dot(&f);
                self.mass[(b - 1, j - 1)] = m;
                self.mass[(j - 1, b - 1)] = m;
            }
        }
    }
}
