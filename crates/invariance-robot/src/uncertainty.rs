//! Physical uncertainty of a robot turned into the model error bound of SPEC 14
//! (SPEC 14.4): a payload the model lacks ([`PayloadError`]) and a relative error
//! of every link's inertial parameters ([`InertialParameterError`]), both
//! [`invariance_control::ModelErrorBound`]s for the rows of `RobotConstraints`.
//!
//! Every row of `RobotConstraints` has `a_i = M^-1 J_h^T`, so `J_h = (M a_i)^T`.
//! With the model `M q'' + h = tau` (`h = c + g + D q'`) and the true plant
//! `M_t q'' + h_t = tau` (the same kinematics, the same damping), the error of the
//! row's pseudo input is
//!
//! ```text
//! e_i = J_h (q''_t - q'') = a_i^T M (M_t^-1 - M^-1)(tau - h) - a_i^T M M_t^-1 (h_t - h),
//! ```
//!
//! and with `B = M^(1/2) M_t^-1 M^(1/2)` and `||x||_M = sqrt(x^T M x)`
//!
//! ```text
//! |e_i| <= ||a_i||_M (||B - I|| ||tau - h||_(M^-1) + ||B|| ||h_t - h||_(M^-1)).
//! ```
//!
//! The command enters through `||tau - h||_(M^-1) <= ||tau||_(M^-1) + ||h||_(M^-1)`
//! with `tau^T M^-1 tau <= sum_jk |M^-1|_jk U_j U_k`, `U_j = max(|lower_j|,
//! |upper_j|)` over the filter's box of input limits; without a box the bound grows
//! with the command and the helpers refuse to give one.
//!
//! What they cover and what not:
//! * [`PayloadError`]: a point mass `delta_m in [0, m_max]` at a point of one link
//!   anywhere in a box of that link's coordinates. Not the payload's own rotational
//!   inertia (a body of extent adds `J_w^T I J_w` to `M`; model it as point masses
//!   at its corners' box, or add a [`invariance_control::ConstantModelError`]).
//! * [`InertialParameterError`]: every moving link's mass, first moment and
//!   rotational inertia scaled together by its own `s_L in [1 - rho, 1 + rho]`. Not
//!   errors of the joint armature or of the kinematics.
//! * Neither covers friction the model lacks, nor the change of `a` and `b` inside
//!   an interval (the drift of SPEC 12, which its margin covers), nor noise on the
//!   measured state (SPEC 13.2). Add a constant bound for friction: a Coulomb
//!   torque `|f_j| <= F_j` adds at most `||B|| ||a_i||_M ||F||_(M^-1)`.
//!
//! The bounds are evaluated at the sample's state and hold there for every command
//! in the box; every buffer is allocated at construction and a bound allocates
//! nothing.

use crate::dynamics::to_control;
use crate::error::RobotError;
use crate::model::{FrameId, Model};
use crate::spatial::{ForceVector, MotionVector, SpatialInertia};
use crate::workspace::Workspace;
use invariance_control::{ConstraintOutputs, Error, InputLimits, ModelErrorBound};
use nalgebra::{DMatrix, Matrix3, Matrix6xX, Vector3};
use std::sync::Arc;

impl Model {
    /// This model with a point mass `mass >= 0` at `point` (coordinates of the
    /// frame `frame`) added to the frame's body: the plant that carries a payload
    /// the filter's model lacks.
    ///
    /// # Errors
    /// [`RobotError::InvalidInertia`] for a negative or non-finite mass or a
    /// non-finite point; an unknown frame.
    pub fn with_payload(
        &self,
        frame: FrameId,
        mass: f64,
        point: [f64; 3],
    ) -> Result<Model, RobotError> {
        let f = self.frame(frame)?;
        if !(mass.is_finite() && mass >= 0.0) || point.iter().any(|p| !p.is_finite()) {
            return Err(RobotError::InvalidInertia {
                link: f.name.clone(),
                reason: format!(
                    "a payload needs a finite mass >= 0 and a finite point, got {mass} at {point:?}"
                ),
            });
        }
        let body = f.body;
        let at = f.placement.point_to_parent(&Vector3::from(point));
        let mut model = self.clone();
        let payload = SpatialInertia::from_com(mass, at, Matrix3::zeros());
        model.bodies[body].inertia = model.bodies[body].inertia.add(&payload);
        Ok(model)
    }

    /// This model with the spatial inertia of every moving body `b` (mass, first
    /// moment and rotational inertia together) scaled by `scale[b - 1]`, one
    /// factor `> 0` per joint (body `b` is the child of joint `b - 1`).
    ///
    /// # Errors
    /// [`RobotError::DimensionMismatch`] unless one factor per joint,
    /// [`RobotError::InvalidInertia`] for a factor that is not finite and `> 0`.
    pub fn with_scaled_inertias(&self, scale: &[f64]) -> Result<Model, RobotError> {
        self.check_joint_vector("inertia scale", scale)?;
        let mut model = self.clone();
        for (b, &s) in scale.iter().enumerate() {
            let body = &mut model.bodies[b + 1];
            if !(s.is_finite() && s > 0.0) {
                return Err(RobotError::InvalidInertia {
                    link: body.link.clone(),
                    reason: format!("an inertia scale must be finite and > 0, got {s}"),
                });
            }
            let i = body.inertia;
            body.inertia = SpatialInertia {
                mass: s * i.mass,
                h: i.h * s,
                rotational: i.rotational * s,
            };
        }
        Ok(model)
    }
}

/// The model's side of both bounds at one state: `M`, `M^-1`, `h = c + g + D q'`
/// and the norms of SPEC 14.4, in buffers allocated once.
#[derive(Debug, Clone)]
struct ModelNorms {
    model: Arc<Model>,
    workspace: Workspace,
    damping: Vec<f64>,
    /// `M^-1`, column after column.
    inverse: DMatrix<f64>,
    /// `h = c + g + D q'`.
    bias: Vec<f64>,
    /// `tau - h` for the bound at one command (SPEC 14.6).
    difference: Vec<f64>,
    /// The model's `q'' = M^-1 (tau - h)` at that command.
    acceleration: Vec<f64>,
    /// The state the buffers were evaluated at, so that the rounds of SPEC 14.6
    /// at one sample evaluate the model once.
    state: Vec<f64>,
    evaluated: bool,
}

impl ModelNorms {
    fn new(model: Arc<Model>) -> Self {
        let n = model.dof();
        Self {
            workspace: Workspace::new(&model),
            damping: vec![0.0; n],
            inverse: DMatrix::zeros(n, n),
            bias: vec![0.0; n],
            difference: vec![0.0; n],
            acceleration: vec![0.0; n],
            state: vec![0.0; 2 * n],
            evaluated: false,
            model,
        }
    }

    fn set_damping(&mut self, damping: Vec<f64>) -> Result<(), RobotError> {
        self.model.check_joint_vector("joint damping", &damping)?;
        if damping.iter().any(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(RobotError::NonFiniteInput("joint damping (finite, >= 0)"));
        }
        self.damping = damping;
        self.evaluated = false;
        Ok(())
    }

    /// Evaluates the model at `x = (q, q')` for the rows of `outputs`; returns
    /// false when the buffers already hold that state (nothing recomputed).
    fn update(
        &mut self,
        x: &[f64],
        outputs: &ConstraintOutputs,
        eps: &[f64],
    ) -> Result<bool, Error> {
        let n = self.model.dof();
        for (what, expected, got) in [
            ("state (q, q') of the model error bound", 2 * n, x.len()),
            ("inputs of the constraint outputs", n, outputs.input_dim()),
            (
                "model error bounds (one per constraint)",
                outputs.len(),
                eps.len(),
            ),
        ] {
            if expected != got {
                return Err(Error::DimensionMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        if self.evaluated
            && self
                .state
                .iter()
                .zip(x)
                .all(|(s, v)| s.to_bits() == v.to_bits())
        {
            return Ok(false);
        }
        self.evaluated = false;
        let (q, qd) = x.split_at(n);
        self.workspace
            .update(&self.model, q, qd)
            .map_err(to_control)?;
        self.inverse.fill_with_identity();
        self.workspace
            .solve_mass_in_place(&mut self.inverse)
            .map_err(to_control)?;
        let bias = self.workspace.bias().map_err(to_control)?;
        for (((h, c), d), v) in self
            .bias
            .iter_mut()
            .zip(bias.iter())
            .zip(&self.damping)
            .zip(qd)
        {
            *h = c + d * v;
        }
        self.state.copy_from_slice(x);
        self.evaluated = true;
        Ok(true)
    }

    /// The model's joint accelerations `q'' = M^-1 (u - h)` at one command (SPEC
    /// 14.6).
    fn model_acceleration(&mut self, u: &[f64]) -> Result<(), Error> {
        invariance_control::outputs::check_vector(
            "command of the model error bound",
            u,
            self.model.dof(),
        )?;
        for ((d, u), h) in self.difference.iter_mut().zip(u).zip(&self.bias) {
            *d = u - h;
        }
        for (j, a) in self.acceleration.iter_mut().enumerate() {
            *a = self
                .inverse
                .row(j)
                .iter()
                .zip(&self.difference)
                .map(|(m, d)| m * d)
                .sum();
        }
        Ok(())
    }

    /// `||v||_(M^-1) = sqrt(v^T M^-1 v)`.
    fn inverse_norm(&self, v: &[f64]) -> f64 {
        quadratic_form(&self.inverse, v).max(0.0).sqrt()
    }

    /// `||a||_M = sqrt(a^T M a)`.
    fn mass_norm(&self, a: &[f64]) -> f64 {
        quadratic_form(&self.workspace.mass, a).max(0.0).sqrt()
    }

    /// `sup ||tau - h||_(M^-1)` over the box: `sqrt(sum_jk |M^-1|_jk U_j U_k) +
    /// ||h||_(M^-1)`.
    fn command_reach(
        &self,
        limits: Option<&InputLimits>,
        what: &'static str,
    ) -> Result<f64, Error> {
        let Some(limits) = limits else {
            return Err(Error::InvalidModel {
                what,
                reason: "grows with the command: it is bounded only inside input limits",
            });
        };
        let n = self.model.dof();
        let reach = |j: usize| limits.lower()[j].abs().max(limits.upper()[j].abs());
        let mut sum = 0.0;
        for k in 0..n {
            for j in 0..n {
                sum += self.inverse[(j, k)].abs() * reach(j) * reach(k);
            }
        }
        let bound = sum.sqrt() + self.inverse_norm(&self.bias);
        if bound.is_finite() {
            Ok(bound)
        } else {
            Err(Error::InvalidModel {
                what,
                reason: "is not finite: the box of input limits has an infinite side",
            })
        }
    }

    /// `eps_i = ||a_i||_M (beta_minus_one * T + beta * H)` for every row.
    fn write_bounds(
        &self,
        outputs: &ConstraintOutputs,
        beta_minus_one: f64,
        command: f64,
        beta: f64,
        bias_change: f64,
        eps: &mut [f64],
    ) {
        let per_metric = beta_minus_one * command + beta * bias_change;
        for (i, e) in eps.iter_mut().enumerate() {
            *e = self.mass_norm(outputs.a(i)) * per_metric;
        }
    }
}

/// `J v` split into its linear and angular parts, for a `[linear; angular]`
/// point Jacobian.
fn jacobian_product(jacobian: &Matrix6xX<f64>, v: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let mut out = [0.0; 6];
    for (column, vj) in jacobian.column_iter().zip(v) {
        for (o, c) in out.iter_mut().zip(column.iter()) {
            *o += c * vj;
        }
    }
    (
        Vector3::new(out[0], out[1], out[2]),
        Vector3::new(out[3], out[4], out[5]),
    )
}

fn quadratic_form(matrix: &DMatrix<f64>, v: &[f64]) -> f64 {
    let mut sum = 0.0;
    for (k, vk) in v.iter().enumerate() {
        let column: f64 = matrix.column(k).iter().zip(v).map(|(m, vj)| m * vj).sum();
        sum += vk * column;
    }
    sum
}

/// A payload the filter's model lacks (SPEC 14.4): a point mass of at most
/// `mass_max` anywhere in a box of one frame's coordinates. With `J_r` the
/// point's linear Jacobian, `kappa = m_max ||J_r M^-1/2||^2` gives
/// `||B - I|| <= kappa / (1 + kappa)` and `||B|| <= 1`, and `||h_t - h||_(M^-1) <=
/// m_max ||M^-1/2 J_r^T|| ||J_r' q' - g||`; both norms are convex in the point, so
/// their maxima over the box are at its eight vertices (module docs).
#[derive(Debug, Clone)]
pub struct PayloadError {
    norms: ModelNorms,
    frame: FrameId,
    mass_max: f64,
    vertices: [Vector3<f64>; 8],
    jacobian: Matrix6xX<f64>,
    /// `J_r^T`, then `L^-1 J_r^T` (`M = L L^T`).
    transposed: DMatrix<f64>,
    /// `(kappa / (1 + kappa), H)` at the state the norms hold.
    state_terms: (f64, f64),
    /// The box's centre in the frame's coordinates, its point Jacobian (base
    /// coordinates, `[linear; angular]`), and per vertex its offset from the
    /// centre and its `J' q'` (linear), at the state the norms hold (SPEC 14.6).
    centre: Vector3<f64>,
    centre_jacobian: Matrix6xX<f64>,
    offsets: [Vector3<f64>; 8],
    vertex_jdot: [Vector3<f64>; 8],
    /// Whether `centre_jacobian`, `offsets`, `vertex_jdot` are of that state.
    per_command_ready: bool,
    /// Whether `state_terms` must be recomputed for the state the norms hold.
    state_terms_stale: bool,
}

impl PayloadError {
    /// A payload of at most `mass_max` kg on `frame` of `model` (the filter's
    /// model), anywhere in the box `lower <= r <= upper` of the frame's
    /// coordinates (`lower == upper`: a known point).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite mass or a box
    /// that is not finite with `lower <= upper`; an unknown frame.
    pub fn new(
        model: Arc<Model>,
        frame: FrameId,
        mass_max: f64,
        lower: [f64; 3],
        upper: [f64; 3],
    ) -> Result<Self, Error> {
        model.frame(frame).map_err(to_control)?;
        if !(mass_max.is_finite() && mass_max >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "payload mass",
                value: mass_max,
                reason: "must be finite and >= 0",
            });
        }
        if let Some(bad) = (0..3)
            .find(|&k| !(lower[k].is_finite() && upper[k].is_finite() && lower[k] <= upper[k]))
        {
            return Err(Error::InvalidParameter {
                name: "payload point box (lower <= upper, finite)",
                value: upper[bad] - lower[bad],
                reason: "needs finite corners with lower <= upper on every axis",
            });
        }
        let vertices = std::array::from_fn(|v| {
            Vector3::from_fn(|k, _| if v >> k & 1 == 0 { lower[k] } else { upper[k] })
        });
        let n = model.dof();
        Ok(Self {
            norms: ModelNorms::new(model),
            frame,
            mass_max,
            vertices,
            jacobian: Matrix6xX::zeros(n),
            transposed: DMatrix::zeros(n, 3),
            state_terms: (0.0, 0.0),
            centre: Vector3::from_fn(|k, _| 0.5 * (lower[k] + upper[k])),
            centre_jacobian: Matrix6xX::zeros(n),
            offsets: [Vector3::zeros(); 8],
            vertex_jdot: [Vector3::zeros(); 8],
            per_command_ready: false,
            state_terms_stale: true,
        })
    }

    /// The bound for a filter model with viscous joint damping `D = diag(damping)`
    /// in `h` (the damping the plant has too).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::InvalidModel`] for a bad list.
    pub fn with_damping(mut self, damping: Vec<f64>) -> Result<Self, Error> {
        self.norms.set_damping(damping).map_err(to_control)?;
        Ok(self)
    }

    /// `(max_r ||J_r M^-1/2||^2, max_r ||J_r' q' - g||)` over the box's vertices.
    fn vertex_maxima(&mut self) -> Result<(f64, f64), Error> {
        let norms = &self.norms;
        let (model, ws) = (&*norms.model, &norms.workspace);
        let gravity = model.gravity();
        let (mut gain, mut acceleration) = (0.0_f64, 0.0_f64);
        for r in &self.vertices {
            ws.point_jacobian(model, self.frame, r, &mut self.jacobian)
                .map_err(to_control)?;
            for j in 0..model.dof() {
                for k in 0..3 {
                    self.transposed[(j, k)] = self.jacobian[(k, j)];
                }
            }
            ws.solve_factor_in_place(&mut self.transposed)
                .map_err(to_control)?;
            // J M^-1 J^T = (L^-1 J^T)^T (L^-1 J^T): its largest eigenvalue is
            // ||J M^-1/2||^2.
            let gram =
                Matrix3::from_fn(|a, b| self.transposed.column(a).dot(&self.transposed.column(b)));
            gain = gain.max(gram.symmetric_eigenvalues().max());
            let jdot = ws
                .point_jdot_qdot(model, self.frame, r)
                .map_err(to_control)?;
            let relative = Vector3::new(jdot[0], jdot[1], jdot[2]) - gravity;
            acceleration = acceleration.max(relative.norm());
        }
        Ok((gain, acceleration))
    }
}

impl PayloadError {
    /// The model at `x`, and the centre's Jacobian and the vertices' offsets
    /// and `J' q'` there (SPEC 14.6).
    fn command_terms(
        &mut self,
        x: &[f64],
        outputs: &ConstraintOutputs,
        eps: &[f64],
    ) -> Result<(), Error> {
        if self.norms.update(x, outputs, eps)? {
            // The (14.4) terms belong to the state too; recompute them on demand.
            self.per_command_ready = false;
            self.state_terms_stale = true;
        }
        if self.per_command_ready {
            return Ok(());
        }
        let (model, ws) = (&*self.norms.model, &self.norms.workspace);
        ws.point_jacobian(model, self.frame, &self.centre, &mut self.centre_jacobian)
            .map_err(to_control)?;
        let centre = ws
            .point_position(model, self.frame, &self.centre)
            .map_err(to_control)?;
        for (v, r) in self.vertices.iter().enumerate() {
            self.offsets[v] = ws
                .point_position(model, self.frame, r)
                .map_err(to_control)?
                - centre;
            let jdot = ws
                .point_jdot_qdot(model, self.frame, r)
                .map_err(to_control)?;
            self.vertex_jdot[v] = Vector3::new(jdot[0], jdot[1], jdot[2]);
        }
        self.per_command_ready = true;
        Ok(())
    }

    /// The model at `x` and `(||B - I||, H)` of (14.4) there.
    fn state_terms(
        &mut self,
        x: &[f64],
        outputs: &ConstraintOutputs,
        eps: &[f64],
    ) -> Result<(f64, f64), Error> {
        if self.norms.update(x, outputs, eps)? {
            self.per_command_ready = false;
            self.state_terms_stale = true;
        }
        if self.state_terms_stale {
            let (gain, acceleration) = self.vertex_maxima()?;
            let kappa = self.mass_max * gain;
            self.state_terms = (
                kappa / (1.0 + kappa),
                self.mass_max * gain.sqrt() * acceleration,
            );
            self.state_terms_stale = false;
        }
        Ok(self.state_terms)
    }
}

impl ModelErrorBound for PayloadError {
    fn bound(
        &mut self,
        _t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        let (beta_minus_one, bias_change) = self.state_terms(x, outputs, eps)?;
        let command = self.norms.command_reach(limits, "payload model error")?;
        self.norms
            .write_bounds(outputs, beta_minus_one, command, 1.0, bias_change, eps);
        Ok(())
    }

    fn depends_on_command(&self) -> bool {
        true
    }

    /// `eps_i = m_max max_v |J_v a_i| max_v |p''_v - g|` at the command (SPEC
    /// 14.6): the payload's inertial force through the row.
    fn bound_at_command(
        &mut self,
        _t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        self.command_terms(x, outputs, eps)?;
        self.norms.model_acceleration(u)?;
        let jacobian = &self.centre_jacobian;
        let (linear, angular) = jacobian_product(jacobian, &self.norms.acceleration);
        let gravity = self.norms.model.gravity();
        let specific_force = self
            .offsets
            .iter()
            .zip(&self.vertex_jdot)
            .map(|(d, jdot)| (linear + angular.cross(d) + jdot - gravity).norm())
            .fold(0.0_f64, f64::max);
        for (i, e) in eps.iter_mut().enumerate() {
            let (l, w) = jacobian_product(jacobian, outputs.a(i));
            let reach = self
                .offsets
                .iter()
                .map(|d| (l + w.cross(d)).norm())
                .fold(0.0_f64, f64::max);
            *e = self.mass_max * reach * specific_force;
        }
        Ok(())
    }
}

/// A relative error `rho < 1` of every moving link's inertial parameters (SPEC
/// 14.4): each link's mass, first moment and rotational inertia scaled together by
/// some `s_L in [1 - rho, 1 + rho]`. Then `-rho M <= M_t - M <= rho M`, so
/// `||B - I|| <= rho / (1 - rho)` and `||B|| <= 1 / (1 - rho)`, and
/// `h_t - h = sum_L (s_L - 1) h_L` with `h_L` link `L`'s share of `c + g`, so
/// `||h_t - h||_(M^-1) <= rho sum_L ||h_L||_(M^-1)`.
#[derive(Debug, Clone)]
pub struct InertialParameterError {
    norms: ModelNorms,
    relative: f64,
    /// One link's share of `c + g`.
    share: Vec<f64>,
    /// `rho sum_L ||h_L||_(M^-1)` at the state the norms hold.
    bias_change: f64,
    /// Whether `bias_change` must be recomputed for the state the norms hold.
    bias_change_stale: bool,
    /// Column `L`: link `L`'s share `tau_L` of the inverse dynamics at the
    /// model's acceleration under a command (SPEC 14.6).
    shares: DMatrix<f64>,
    /// The bodies' accelerations beyond the bias pass under that command.
    extra_acceleration: Vec<MotionVector>,
}

impl InertialParameterError {
    /// The bound for a relative error `0 <= relative < 1` of the inertial
    /// parameters of `model` (the filter's model).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] outside `[0, 1)`.
    pub fn new(model: Arc<Model>, relative: f64) -> Result<Self, Error> {
        if !(relative.is_finite() && (0.0..1.0).contains(&relative)) {
            return Err(Error::InvalidParameter {
                name: "relative inertia error",
                value: relative,
                reason: "must lie in [0, 1)",
            });
        }
        let n = model.dof();
        Ok(Self {
            norms: ModelNorms::new(model),
            relative,
            share: vec![0.0; n],
            bias_change: 0.0,
            bias_change_stale: true,
            shares: DMatrix::zeros(n, n),
            extra_acceleration: vec![MotionVector::zero(); n + 1],
        })
    }

    /// As [`PayloadError::with_damping`].
    ///
    /// # Errors
    /// As [`PayloadError::with_damping`].
    pub fn with_damping(mut self, damping: Vec<f64>) -> Result<Self, Error> {
        self.norms.set_damping(damping).map_err(to_control)?;
        Ok(self)
    }

    /// `sum_L ||h_L||_(M^-1)`: each body's Newton-Euler force of the bias pass
    /// (gravity as a base acceleration, `q'' = 0`, Featherstone table 5.1) carried
    /// to the joints of its ancestors alone.
    fn link_shares(&mut self) -> f64 {
        let norms = &self.norms;
        let (model, ws) = (&*norms.model, &norms.workspace);
        let joints = model.joints();
        let mut total = 0.0;
        for b in 1..=model.dof() {
            let inertia = &model.bodies()[b].inertia;
            let v = &ws.velocity[b];
            let mut f: ForceVector = inertia
                .mul_motion(&ws.acceleration[b])
                .add(&v.cross_force(&inertia.mul_motion(v)));
            self.share.fill(0.0);
            let mut j = b;
            loop {
                self.share[j - 1] = ws.subspace[j].dot(&f);
                let parent = joints[j - 1].parent_body;
                if parent == 0 {
                    break;
                }
                f = ws.parent_pose[j].force_to_parent(&f);
                j = parent;
            }
            total += norms.inverse_norm(&self.share);
        }
        total
    }
}

impl InertialParameterError {
    /// The model at `x` and `H` of (14.4) there.
    fn bias_change(
        &mut self,
        x: &[f64],
        outputs: &ConstraintOutputs,
        eps: &[f64],
    ) -> Result<f64, Error> {
        if self.norms.update(x, outputs, eps)? || self.bias_change_stale {
            self.bias_change = self.relative * self.link_shares();
            self.bias_change_stale = false;
        }
        Ok(self.bias_change)
    }

    fn write_bounds(
        &self,
        outputs: &ConstraintOutputs,
        command: f64,
        bias_change: f64,
        eps: &mut [f64],
    ) {
        let rho = self.relative;
        self.norms.write_bounds(
            outputs,
            rho / (1.0 - rho),
            command,
            1.0 / (1.0 - rho),
            bias_change,
            eps,
        );
    }
}

impl InertialParameterError {
    /// Every link's share `tau_L` of `M q'' + c + g` at the model's acceleration
    /// `q''` the norms hold (Newton-Euler: the bias pass's body accelerations plus
    /// those of `q''`, each body's force carried to its ancestors' joints alone;
    /// the armature is not a link's and is not scaled).
    fn shares_at_acceleration(&mut self) {
        let norms = &self.norms;
        let (model, ws) = (&*norms.model, &norms.workspace);
        let joints = model.joints();
        let qdd = &norms.acceleration;
        self.extra_acceleration[0] = MotionVector::zero();
        for b in 1..=model.dof() {
            let parent = joints[b - 1].parent_body;
            self.extra_acceleration[b] = ws.parent_pose[b]
                .motion_to_child(&self.extra_acceleration[parent])
                .add(&ws.subspace[b].scale(qdd[b - 1]));
        }
        self.shares.fill(0.0);
        for b in 1..=model.dof() {
            let inertia = &model.bodies()[b].inertia;
            let v = &ws.velocity[b];
            let acceleration = ws.acceleration[b].add(&self.extra_acceleration[b]);
            let mut f: ForceVector = inertia
                .mul_motion(&acceleration)
                .add(&v.cross_force(&inertia.mul_motion(v)));
            let mut j = b;
            loop {
                self.shares[(j - 1, b - 1)] = ws.subspace[j].dot(&f);
                let parent = joints[j - 1].parent_body;
                if parent == 0 {
                    break;
                }
                f = ws.parent_pose[j].force_to_parent(&f);
                j = parent;
            }
        }
    }
}

impl ModelErrorBound for InertialParameterError {
    fn bound(
        &mut self,
        _t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        let bias_change = self.bias_change(x, outputs, eps)?;
        let command = self
            .norms
            .command_reach(limits, "inertial parameter model error")?;
        self.write_bounds(outputs, command, bias_change, eps);
        Ok(())
    }

    fn depends_on_command(&self) -> bool {
        true
    }

    /// `eps_i = rho sum_L |a_i^T tau_L| + rho^2 / (1 - rho) ||a_i||_M sum_L
    /// ||tau_L||_(M^-1)` with the links' shares at the model's acceleration
    /// under the command (SPEC 14.6).
    fn bound_at_command(
        &mut self,
        _t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        if self.norms.update(x, outputs, eps)? {
            self.bias_change_stale = true;
        }
        self.norms.model_acceleration(u)?;
        self.shares_at_acceleration();
        let rho = self.relative;
        let total: f64 = self
            .shares
            .column_iter()
            .map(|tau| {
                quadratic_form(&self.norms.inverse, tau.as_slice())
                    .max(0.0)
                    .sqrt()
            })
            .sum();
        let remainder = rho * rho / (1.0 - rho) * total;
        for (i, e) in eps.iter_mut().enumerate() {
            let a = outputs.a(i);
            let first: f64 = self
                .shares
                .column_iter()
                .map(|tau| tau.iter().zip(a).map(|(t, a)| t * a).sum::<f64>().abs())
                .sum();
            *e = rho * first + remainder * self.norms.mass_norm(a);
        }
        Ok(())
    }
}
