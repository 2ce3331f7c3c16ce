//! `IcConstraints`: a constraint model, either linear constraints on a linear plant
//! (the paper's planes on `M q'' = u`, or `x' = F x + B u` in general) or
//! constraints on a robot arm (planes, boxes, keep-out spheres, joint position and
//! velocity limits, orientation cones, with moving planes and obstacles). A filter
//! copies the model it is built from, so a set can be extended afterwards without
//! changing a filter built before.

use std::sync::Arc;

use invariance_control::Error;
use invariance_control::{
    DynConstraintModel, LinearConstraint, LinearConstraints, LinkSphere, ObstacleSphere,
    RobotConstraints, TightenedConstraints,
};
use invariance_robot::{with_joint_position_limits, with_joint_velocity_limits, Model};

use crate::args::{
    check_out, exact, free_handle, handle_mut, handle_ref, into_handle, slice, write_out, Handle,
    IcVec3,
};
use crate::motion::{motion_or_still, IcMotion};
use crate::robot::{IcRobot, Robot};
use crate::status::{guard, guard_void, CError, IcStatus};

/// A constraint model: linear constraints or constraints on a robot.
pub enum IcConstraints {}

pub(crate) enum Constraints {
    Linear(LinearConstraints),
    Robot {
        set: RobotConstraints<Arc<Model>>,
        model: Arc<Model>,
    },
}

impl Handle for Constraints {
    const TAG: u64 = 0x4943_434f_4e53_5401;
    const NAME: &'static str = "IcConstraints";
}

impl Constraints {
    /// The number of constraints (rows of the outputs).
    pub(crate) fn len(&self) -> usize {
        match self {
            Constraints::Linear(set) => set.len(),
            Constraints::Robot { set, .. } => set.constraints().len(),
        }
    }

    /// The model a filter runs on, tightened by `margins` (SPEC 12) when any are
    /// given: none, one for every constraint, or one per constraint.
    /// The robot of a robot constraint model.
    pub(crate) fn robot_model(&self) -> Option<Arc<Model>> {
        match self {
            Constraints::Robot { model, .. } => Some(model.clone()),
            Constraints::Linear(_) => None,
        }
    }

    pub(crate) fn filter_model(&self, margins: &[f64]) -> Result<DynConstraintModel, CError> {
        fn tightened<M>(model: M, margins: &[f64]) -> Result<DynConstraintModel, CError>
        where
            M: invariance_control::ConstraintModel + Send + Sync + 'static,
            M::Data: Sync + 'static,
        {
            Ok(match margins {
                [] => DynConstraintModel::new(model),
                [one] => DynConstraintModel::new(TightenedConstraints::uniform(model, *one)?),
                many => DynConstraintModel::new(TightenedConstraints::new(model, many.to_vec())?),
            })
        }
        match self {
            Constraints::Linear(set) => tightened(set.clone(), margins),
            Constraints::Robot { set, .. } => tightened(set.clone(), margins),
        }
    }

    fn robot(&mut self) -> Result<(&mut RobotConstraints<Arc<Model>>, &Arc<Model>), CError> {
        match self {
            Constraints::Robot { set, model } => Ok((set, model)),
            Constraints::Linear(_) => Err(CError::invalid(
                "constraints: linear constraints take no robot constraint \
                 (make the set with ic_constraints_robot)",
            )),
        }
    }

    /// Replaces the robot set by `add(copy)` where that succeeds: the library's
    /// builders consume the set, and a failed call must leave it as it was.
    fn add_robot(
        &mut self,
        add: impl FnOnce(
            RobotConstraints<Arc<Model>>,
            &Model,
        ) -> Result<RobotConstraints<Arc<Model>>, Error>,
    ) -> Result<(), CError> {
        let (set, model) = self.robot()?;
        *set = add(set.clone(), model)?;
        Ok(())
    }
}

/// Reads `count` rows of `width` numbers (row-major) as linear constraints.
fn linear_rows(
    width: usize,
    normals: &[f64],
    offsets: &[f64],
    gammas: &[f64],
) -> Result<Vec<LinearConstraint>, CError> {
    let count = offsets.len();
    if normals.len() != count * width {
        return Err(CError::dimension(
            "normals (count x dimension, row-major)",
            count * width,
            normals.len(),
        ));
    }
    let gamma_of = per_constraint_gammas(gammas, count)?;
    Ok((0..count)
        .map(|i| {
            LinearConstraint::new(
                normals[i * width..(i + 1) * width].to_vec(),
                offsets[i],
                gamma_of(i),
            )
        })
        .collect())
}

/// `gamma` of constraint `i`: one value for every constraint or one per constraint.
fn per_constraint_gammas(
    gammas: &[f64],
    count: usize,
) -> Result<impl Fn(usize) -> f64 + '_, CError> {
    if gammas.len() != 1 && gammas.len() != count {
        return Err(CError::new(
            IcStatus::DimensionMismatch,
            format!(
                "gammas: expected length 1 or {count} (one per constraint), got {}",
                gammas.len()
            ),
        ));
    }
    Ok(move |i: usize| {
        if gammas.len() == 1 {
            gammas[0]
        } else {
            gammas[i]
        }
    })
}

/// A square matrix, row-major, as nalgebra's matrix.
fn square(values: &[f64], dim: usize) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_row_slice(dim, dim, values)
}

/// The paper's planes on the Cartesian robot `M q'' = u` (section V, (44)):
/// state `x = (q, q')` of length `2 dim`, input `u` of length `dim`, the mass
/// matrix `M` (`dim x dim`, row-major, symmetric positive definite), and
/// `count = offsets_len` planes `n_i^T q + offset_i <= 0` (`normals`: `count x dim`,
/// row-major). `gammas` holds one `gamma < 0` for every plane or one per plane.
///
/// # Safety
/// Each buffer holds its stated number of doubles; `constraints` points to
/// writable storage for a pointer.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ic_constraints_cartesian_robot(
    dim: usize,
    mass: *const f64,
    mass_len: usize,
    normals: *const f64,
    normals_len: usize,
    offsets: *const f64,
    offsets_len: usize,
    gammas: *const f64,
    gammas_len: usize,
    constraints: *mut *mut IcConstraints,
) -> IcStatus {
    guard("ic_constraints_cartesian_robot", || {
        check_out(constraints, "constraints")?;
        // SAFETY: the caller's contract.
        let (mass, normals, offsets, gammas) = unsafe {
            (
                exact(mass, mass_len, dim * dim, "mass (dim x dim, row-major)")?,
                slice(normals, normals_len, "normals")?,
                slice(offsets, offsets_len, "offsets")?,
                slice(gammas, gammas_len, "gammas")?,
            )
        };
        let planes = linear_rows(dim, normals, offsets, gammas)?;
        let set = LinearConstraints::cartesian_robot(&square(mass, dim), &planes)?;
        // SAFETY: checked above.
        unsafe {
            write_out(
                constraints,
                "constraints",
                into_handle(Constraints::Linear(set)),
            )
        }
    })
}

/// Linear constraints `c_i^T x + d_i <= 0` on the linear plant `x' = F x + B u`:
/// `drift` is `F` (`n x n`), `input` is `B` (`n x m`), both row-major; `normals`
/// the `count x n` rows `c_i` (row-major), `offsets` the `count` values `d_i`,
/// `gammas` one `gamma < 0` for every constraint or one per constraint. The
/// relative degrees are found from `F` and `B` (SPEC 1).
///
/// # Safety
/// Each buffer holds its stated number of doubles; `constraints` points to
/// writable storage for a pointer.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ic_constraints_linear(
    state_dim: usize,
    input_dim: usize,
    drift: *const f64,
    drift_len: usize,
    input: *const f64,
    input_len: usize,
    normals: *const f64,
    normals_len: usize,
    offsets: *const f64,
    offsets_len: usize,
    gammas: *const f64,
    gammas_len: usize,
    constraints: *mut *mut IcConstraints,
) -> IcStatus {
    guard("ic_constraints_linear", || {
        check_out(constraints, "constraints")?;
        let (n, m) = (state_dim, input_dim);
        // SAFETY: the caller's contract.
        let (drift, input, normals, offsets, gammas) = unsafe {
            (
                exact(drift, drift_len, n * n, "drift (F, n x n, row-major)")?,
                exact(input, input_len, n * m, "input (B, n x m, row-major)")?,
                slice(normals, normals_len, "normals")?,
                slice(offsets, offsets_len, "offsets")?,
                slice(gammas, gammas_len, "gammas")?,
            )
        };
        let rows = linear_rows(n, normals, offsets, gammas)?;
        let set = LinearConstraints::new(
            &square(drift, n),
            &nalgebra::DMatrix::from_row_slice(n, m, input),
            &rows,
        )?;
        // SAFETY: checked above.
        unsafe {
            write_out(
                constraints,
                "constraints",
                into_handle(Constraints::Linear(set)),
            )
        }
    })
}

/// An empty set of constraints on the robot `robot` (state `x = (q, q')` of
/// length `2 n`, input `tau` of length `n`); add constraints with the
/// `ic_constraints_add_*` functions. The set shares the robot's model: the robot
/// handle may be freed before the set.
///
/// # Safety
/// `robot` is a live `IcRobot`; `constraints` points to writable storage for a
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_robot(
    robot: *const IcRobot,
    constraints: *mut *mut IcConstraints,
) -> IcStatus {
    guard("ic_constraints_robot", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        check_out(constraints, "constraints")?;
        let model = Arc::clone(&robot.model);
        let set = RobotConstraints::new(Arc::clone(&model))?;
        // SAFETY: checked above.
        unsafe {
            write_out(
                constraints,
                "constraints",
                into_handle(Constraints::Robot { set, model }),
            )
        }
    })
}

/// Frees a constraint set (null: nothing happens). Filters built from it keep
/// their own copy.
///
/// # Safety
/// `constraints` is null or a live `IcConstraints` that is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_free(constraints: *mut IcConstraints) {
    // SAFETY: the caller's contract.
    guard_void("ic_constraints_free", || unsafe {
        free_handle::<Constraints, _>(constraints, "constraints")
    });
}

/// The number of constraints in the set (the rows of a filter's report; a box adds
/// six, joint limits two per joint).
///
/// # Safety
/// `constraints` is a live `IcConstraints`; `count` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_count(
    constraints: *const IcConstraints,
    count: *mut usize,
) -> IcStatus {
    guard("ic_constraints_count", || {
        // SAFETY: the caller's contract.
        let set = unsafe { handle_ref::<Constraints, _>(constraints, "constraints") }?;
        // SAFETY: as above.
        unsafe { write_out(count, "count", set.len()) }
    })
}

/// Runs `add` on the robot set behind `constraints`.
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
unsafe fn add_to(
    function: &str,
    constraints: *mut IcConstraints,
    add: impl FnOnce(
        RobotConstraints<Arc<Model>>,
        &Model,
    ) -> Result<RobotConstraints<Arc<Model>>, Error>,
) -> IcStatus {
    guard(function, || {
        // SAFETY: the caller's contract.
        let set = unsafe { handle_mut::<Constraints, _>(constraints, "constraints") }?;
        set.add_robot(add)
    })
}

/// Adds `normal^T p <= offset` for the point `point` (link coordinates) on `link`
/// (base coordinates; the normal is normalised and the offset scaled with it).
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_plane(
    constraints: *mut IcConstraints,
    link: usize,
    point: IcVec3,
    normal: IcVec3,
    offset: f64,
    gamma: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to("ic_constraints_add_plane", constraints, |set, _| {
            set.with_plane(link, point.into(), normal.into(), offset, gamma)
        })
    }
}

/// Adds `lower <= p <= upper` componentwise for `point` on `link`: six planes in
/// the order `x+, x-, y+, y-, z+, z-`.
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_box(
    constraints: *mut IcConstraints,
    link: usize,
    point: IcVec3,
    lower: IcVec3,
    upper: IcVec3,
    gamma: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to("ic_constraints_add_box", constraints, |set, _| {
            set.with_box(link, point.into(), lower.into(), upper.into(), gamma)
        })
    }
}

/// Adds a keep-out sphere: the sphere of radius `radius >= 0` centred at `center`
/// (link coordinates) on `link` stays outside the obstacle sphere of radius
/// `obstacle_radius >= 0` centred at `obstacle_center` (base coordinates):
/// `h = radius + obstacle_radius - |p - o|`.
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_keep_out_sphere(
    constraints: *mut IcConstraints,
    link: usize,
    center: IcVec3,
    radius: f64,
    obstacle_center: IcVec3,
    obstacle_radius: f64,
    gamma: f64,
) -> IcStatus {
    let sphere = LinkSphere {
        link,
        center: center.into(),
        radius,
    };
    let obstacle = ObstacleSphere {
        center: obstacle_center.into(),
        radius: obstacle_radius,
    };
    // SAFETY: the caller's contract.
    unsafe {
        add_to(
            "ic_constraints_add_keep_out_sphere",
            constraints,
            |set, _| set.with_keep_out_sphere(sphere, obstacle, gamma),
        )
    }
}

/// Adds `lower <= q_j <= upper` for joint `joint` (two constraints, the upper
/// first; an infinite side adds nothing).
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_joint_position_limits(
    constraints: *mut IcConstraints,
    joint: usize,
    lower: f64,
    upper: f64,
    gamma: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to(
            "ic_constraints_add_joint_position_limits",
            constraints,
            |set, _| set.with_joint_position_limits(joint, lower, upper, gamma),
        )
    }
}

/// Adds `|q'_j| <= limit` for joint `joint` (two constraints of relative degree 1,
/// `q'_j <= limit` first).
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_joint_velocity_limit(
    constraints: *mut IcConstraints,
    joint: usize,
    limit: f64,
    gamma: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to(
            "ic_constraints_add_joint_velocity_limit",
            constraints,
            |set, _| set.with_joint_velocity_limit(joint, limit, gamma),
        )
    }
}

/// Adds every finite URDF position limit of the robot, narrowed by `margin >= 0`
/// on each side (`lower + margin <= q_j <= upper - margin`).
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_urdf_joint_limits(
    constraints: *mut IcConstraints,
    gamma: f64,
    margin: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to(
            "ic_constraints_add_urdf_joint_limits",
            constraints,
            |set, model| with_joint_position_limits(set, model, gamma, margin),
        )
    }
}

/// Adds `|q'_j| <= fraction v_j` for every joint whose URDF gives a velocity limit
/// `v_j > 0` (`0 < fraction <= 1`).
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_urdf_velocity_limits(
    constraints: *mut IcConstraints,
    gamma: f64,
    fraction: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to(
            "ic_constraints_add_urdf_velocity_limits",
            constraints,
            |set, model| with_joint_velocity_limits(set, model, gamma, fraction),
        )
    }
}

/// Adds an orientation cone: the axis `axis` (link coordinates) of `link` within
/// the angle `angle` (rad, in `(0, pi)`) of the direction `direction` (base
/// coordinates).
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_add_orientation_cone(
    constraints: *mut IcConstraints,
    link: usize,
    axis: IcVec3,
    direction: IcVec3,
    angle: f64,
    gamma: f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        add_to(
            "ic_constraints_add_orientation_cone",
            constraints,
            |set, _| set.with_orientation_cone(link, axis.into(), direction.into(), angle, gamma),
        )
    }
}

/// Makes the plane in row `row` move (SPEC 11), replacing any motion it had. On a
/// robot set (a plane or a box face) the plane moves by `m(t)` metres along its
/// unit normal (`h = n^T p - d + m(t)`); on a linear set the offset becomes
/// `d_i + m(t)`, in the unit of `h`. The motion is copied.
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread; `motion` a
/// live `IcMotion`.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_set_plane_motion(
    constraints: *mut IcConstraints,
    row: usize,
    motion: *const IcMotion,
) -> IcStatus {
    guard("ic_constraints_set_plane_motion", || {
        // SAFETY: the caller's contract.
        let set = unsafe { handle_mut::<Constraints, _>(constraints, "constraints") }?;
        // SAFETY: as above.
        let motion = unsafe {
            crate::args::handle_ref::<invariance_control::PiecewisePolynomial, _>(motion, "motion")
        }?
        .clone();
        match set {
            Constraints::Linear(linear) => {
                *linear = linear.clone().with_motion(row, motion)?;
                Ok(())
            }
            Constraints::Robot { .. } => {
                set.add_robot(|robot, _| robot.with_plane_motion(row, motion))
            }
        }
    })
}

/// Makes the obstacle of the keep-out sphere in row `row` move: its centre becomes
/// `o + (m_x(t), m_y(t), m_z(t))` (SPEC 11), replacing any motion it had. A null
/// motion is an axis along which the obstacle does not move. The motions are
/// copied.
///
/// # Safety
/// `constraints` is a live `IcConstraints` not used by another thread; each motion
/// is null or a live `IcMotion`.
#[no_mangle]
pub unsafe extern "C" fn ic_constraints_set_obstacle_motion(
    constraints: *mut IcConstraints,
    row: usize,
    motion_x: *const IcMotion,
    motion_y: *const IcMotion,
    motion_z: *const IcMotion,
) -> IcStatus {
    guard("ic_constraints_set_obstacle_motion", || {
        // SAFETY: the caller's contract.
        let set = unsafe { handle_mut::<Constraints, _>(constraints, "constraints") }?;
        // SAFETY: as above.
        let motion = unsafe {
            [
                motion_or_still(motion_x, "motion_x")?,
                motion_or_still(motion_y, "motion_y")?,
                motion_or_still(motion_z, "motion_z")?,
            ]
        };
        set.add_robot(|robot, _| robot.with_obstacle_motion(row, motion))
    })
}
