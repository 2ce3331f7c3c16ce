//! The joint-space mass matrix `M(q)` by the composite rigid body algorithm (Featherstone
//! §6.2, table 6.2) on the kinematic tree, plus the joint armature on the diagonal.
//!
//! In body coordinates, with `Iᵢ` the body inertias and `λ(i)` the parent body, the
//! composite inertias are accumulated from the leaves, `Iᶜᵢ = Iᵢ` then for `i = n..1`
//! `Iᶜ_λ(i) += ^λ(i)Xᵢ* Iᶜᵢ ⁱX_λ(i)`; then for every body `Fᵢ = Iᶜᵢ Sᵢ`,
//! `Mᵢᵢ = Sᵢ · Fᵢ + armatureᵢ`, and walking towards the base through the ancestors
//! `j = λ(i), λ(λ(i)), …` with `F ← ^λ(j)Xⱼ* F` applied on the way,
//! `Mᵢⱼ = Mⱼᵢ = Sⱼ · F`. Entries of joints on different branches stay zero. The result
//! is exactly symmetric. (The armature is MuJoCo's joint `armature`, which `mj_fullM`
//! includes, and Pinocchio's `model.armature`, which its `crba` includes.)

use crate::model::Model;
use crate::workspace::Workspace;

impl Workspace {
    /// Fills `self.mass` from the poses of the last kinematics update.
    pub(crate) fn compute_mass_matrix(&mut self, model: &Model) {
        let n = self.dof;
        let joints = model.joints();
        for (b, body) in model.bodies().iter().enumerate() {
            self.composite[b] = body.inertia;
        }
        for b in (2..=n).rev() {
            let p = joints[b - 1].parent_body;
            if p > 0 {
                let moved = self.parent_pose[b].inertia_to_parent(&self.composite[b]);
                self.composite[p] = self.composite[p].add(&moved);
            }
        }
        self.mass.fill(0.0);
        for b in 1..=n {
            let mut f = self.composite[b].mul_motion(&self.subspace[b]);
            self.mass[(b - 1, b - 1)] = self.subspace[b].dot(&f) + joints[b - 1].armature;
            let mut j = b;
            while joints[j - 1].parent_body > 0 {
                f = self.parent_pose[j].force_to_parent(&f);
                j = joints[j - 1].parent_body;
                let m = self.subspace[j].dot(&f);
                self.mass[(b - 1, j - 1)] = m;
                self.mass[(j - 1, b - 1)] = m;
            }
        }
    }
}
