//! What both readers produce and one builder turns into a [`Model`]: named links with
//! their inertias in their own frames, and joints (fixed or moving) between them, as
//! in URDF. The builder checks the tree (unique names, one parent per link, one root,
//! no loop), numbers the moving joints depth first from the root in file order (as
//! Pinocchio and MuJoCo do), merges links across fixed joints into bodies, and checks
//! that every moving joint moves some mass.

use crate::error::RobotError;
use crate::load::{LoadOptions, LoadWarning, Loaded, MAX_LENGTH, MAX_MASS};
use crate::model::{Body, Frame, FrameId, Joint, JointKind, JointLimits, Model, DEFAULT_GRAVITY};
use crate::spatial::{SpatialInertia, Transform};
use nalgebra::{Matrix3, SymmetricEigen, Unit, Vector3};
use std::collections::HashMap;

/// Relative tolerance of the principal-moment checks, as a fraction of the trace: a
/// moment of `-1e-22` beside moments of `1e-3` is the rounding of an eigen
/// decomposition (or of a CAD export), not a body with negative inertia.
const TRIANGLE_TOLERANCE: f64 = 1e-9;

/// A link: a frame with the inertia of what is rigidly attached there.
#[derive(Debug, Clone)]
pub(crate) struct LinkSpec {
    pub name: String,
    /// The inertia in the link frame.
    pub inertia: SpatialInertia,
    /// Whether the link is listed in [`Model::frames`] (MJCF's joint frames between
    /// the joints of one body are not).
    pub frame: bool,
}

/// A joint between two links; `kind` is `None` for a fixed joint.
#[derive(Debug, Clone)]
pub(crate) struct JointSpec {
    pub name: String,
    pub kind: Option<JointKind>,
    pub parent: String,
    pub child: String,
    /// The child link's frame in the parent link's frame at `q = 0`.
    pub origin: Transform,
    pub axis: Unit<Vector3<f64>>,
    pub limits: JointLimits,
    pub damping: f64,
    pub friction: f64,
    pub armature: f64,
}

/// A robot as read from a file, before the tree is built.
#[derive(Debug, Clone, Default)]
pub(crate) struct RobotSpec {
    pub name: String,
    pub links: Vec<LinkSpec>,
    pub joints: Vec<JointSpec>,
    pub gravity: Option<Vector3<f64>>,
    /// Frames preferred as the default tool (MJCF sites), in file order: the last of
    /// them on the last body is it; otherwise the last frame on the last body.
    pub tools: Vec<String>,
    pub warnings: Vec<LoadWarning>,
}

/// A link's spatial inertia from its mass, centre of mass and rotational inertia about
/// the centre of mass (link frame), checked: zero mass with a zero tensor is a massless
/// frame; a positive mass with a zero tensor a point mass; a negative mass an error;
/// otherwise the mass must be positive and the principal moments `I₁ ≤ I₂ ≤ I₃` of the
/// tensor satisfy `I₁ ≥ 0` and `I₁ + I₂ ≥ I₃`, both to `1e-9` of the trace (a thin
/// rod's zero moment and a lamina's `I₁ + I₂ = I₃` are the physical limits), unless
/// `options` accepts non-physical inertias, which keeps them as written and adds a
/// warning.
pub(crate) fn checked_inertia(
    label: &str,
    mass: f64,
    com: Vector3<f64>,
    tensor: Matrix3<f64>,
    options: &LoadOptions,
    warnings: &mut Vec<LoadWarning>,
) -> Result<SpatialInertia, RobotError> {
    let invalid = |reason: String| RobotError::InvalidInertia {
        link: label.to_string(),
        reason,
    };
    if !(mass.is_finite() && mass <= MAX_MASS) {
        return Err(invalid(format!(
            "mass {mass:e} is outside the physical range [0, {MAX_MASS:e}] kg"
        )));
    }
    if com.iter().any(|c| c.is_nan() || c.abs() > MAX_LENGTH) {
        return Err(invalid(format!(
            "centre of mass {:?} is outside the physical range of {MAX_LENGTH:e} m",
            com.as_slice()
        )));
    }
    let max_moment = MAX_MASS * MAX_LENGTH * MAX_LENGTH;
    if tensor.iter().any(|x| x.is_nan() || x.abs() > max_moment) {
        return Err(invalid(format!(
            "an inertia entry is outside the physical range of {max_moment:e} kg m^2"
        )));
    }
    let zero_tensor = tensor.iter().all(|x| *x == 0.0);
    if mass == 0.0 && zero_tensor {
        return Ok(SpatialInertia::zero());
    }
    if mass < 0.0 {
        return Err(RobotError::NonPositiveMass {
            link: label.to_string(),
            mass,
        });
    }
    if zero_tensor {
        return Ok(SpatialInertia::from_com(mass, com, tensor));
    }
    let symmetric = (tensor + tensor.transpose()) * 0.5;
    let mut moments: Vec<f64> = SymmetricEigen::new(symmetric)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    moments.sort_by(|a, b| a.total_cmp(b));
    let trace: f64 = moments.iter().sum();
    let problem = if mass == 0.0 {
        Some("mass 0 with a non-zero inertia tensor".to_string())
    } else if moments[0] < -TRIANGLE_TOLERANCE * trace {
        Some(format!(
            "the inertia tensor is not positive semidefinite (smallest principal moment {:e})",
            moments[0]
        ))
    } else if moments[0] + moments[1] < moments[2] - TRIANGLE_TOLERANCE * trace {
        Some(format!(
            "the principal moments {:e}, {:e}, {:e} violate the triangle inequality",
            moments[0], moments[1], moments[2]
        ))
    } else {
        None
    };
    if let Some(reason) = problem {
        if !options.accept_nonphysical_inertia {
            return Err(invalid(format!(
                "{reason} (LoadOptions::accept_nonphysical_inertia loads it with a warning)"
            )));
        }
        warnings.push(LoadWarning {
            element: label.to_string(),
            message: format!("{reason}; kept as written (non-physical inertia accepted)"),
        });
    }
    Ok(SpatialInertia::from_com(mass, com, symmetric))
}

/// One entry of the depth-first walk: a link, how it is reached and where it sits.
struct Visit {
    link: usize,
    /// The joint that reaches it (none for the root).
    joint: Option<usize>,
    /// The body the joint hangs from and the joint origin in that body's frame.
    parent_body: usize,
    origin: Transform,
}

pub(crate) fn build(spec: RobotSpec, options: &LoadOptions) -> Result<Loaded, RobotError> {
    let limits = &options.limits;
    if spec.links.is_empty() {
        return Err(RobotError::NoLinks);
    }
    if spec.links.len() > limits.max_links {
        return Err(RobotError::LimitExceeded {
            what: "links",
            limit: limits.max_links,
        });
    }
    if spec.joints.len() > limits.max_joints {
        return Err(RobotError::LimitExceeded {
            what: "joints",
            limit: limits.max_joints,
        });
    }
    if spec.joints.iter().filter(|j| j.kind.is_some()).count() > limits.max_moving_joints {
        return Err(RobotError::LimitExceeded {
            what: "moving joints",
            limit: limits.max_moving_joints,
        });
    }
    let mut link_index = HashMap::with_capacity(spec.links.len());
    for (i, link) in spec.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(RobotError::DuplicateName {
                element: "link",
                name: link.name.clone(),
            });
        }
    }
    let mut joint_names = HashMap::with_capacity(spec.joints.len());
    for joint in &spec.joints {
        if joint_names.insert(joint.name.as_str(), ()).is_some() {
            return Err(RobotError::DuplicateName {
                element: "joint",
                name: joint.name.clone(),
            });
        }
    }

    let mut parent_joint: Vec<Option<usize>> = vec![None; spec.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); spec.links.len()];
    let mut ends = Vec::with_capacity(spec.joints.len());
    for (j, joint) in spec.joints.iter().enumerate() {
        let lookup = |role: &'static str, link: &str| {
            link_index
                .get(link)
                .copied()
                .ok_or_else(|| RobotError::UnknownLink {
                    joint: joint.name.clone(),
                    role,
                    link: link.to_string(),
                })
        };
        let parent = lookup("parent", &joint.parent)?;
        let child = lookup("child", &joint.child)?;
        if let Some(first) = parent_joint[child] {
            return Err(RobotError::MultipleParents {
                link: joint.child.clone(),
                first: spec.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[child] = Some(j);
        children[parent].push(j);
        ends.push((parent, child));
    }
    let mut roots = (0..spec.links.len()).filter(|&l| parent_joint[l].is_none());
    let root = match (roots.next(), roots.next()) {
        (None, _) => {
            return Err(RobotError::KinematicLoop {
                joint: loop_joint(&spec, &parent_joint, &ends, 0),
            })
        }
        (Some(root), None) => root,
        (Some(first), Some(second)) => {
            return Err(RobotError::MultipleRoots {
                first: spec.links[first].name.clone(),
                second: spec.links[second].name.clone(),
            })
        }
    };

    let mut link_body: Vec<Option<(usize, Transform)>> = vec![None; spec.links.len()];
    let mut bodies = vec![Body {
        link: spec.links[root].name.clone(),
        inertia: SpatialInertia::zero(),
    }];
    let mut joints: Vec<Joint> = Vec::new();
    let mut stack = vec![Visit {
        link: root,
        joint: None,
        parent_body: 0,
        origin: Transform::identity(),
    }];
    while let Some(visit) = stack.pop() {
        let (body, placement) = match visit.joint.map(|j| (j, &spec.joints[j])) {
            Some((_, joint)) if joint.kind.is_some() => {
                let body = bodies.len();
                bodies.push(Body {
                    link: joint.child.clone(),
                    inertia: SpatialInertia::zero(),
                });
                joints.push(Joint {
                    name: joint.name.clone(),
                    kind: joint.kind.unwrap_or(JointKind::Revolute),
                    parent_link: joint.parent.clone(),
                    child_link: joint.child.clone(),
                    parent_body: visit.parent_body,
                    placement: visit.origin,
                    axis: joint.axis,
                    limits: joint.limits,
                    damping: joint.damping,
                    friction: joint.friction,
                    armature: joint.armature,
                });
                (body, Transform::identity())
            }
            _ => (visit.parent_body, visit.origin),
        };
        link_body[visit.link] = Some((body, placement));
        bodies[body].inertia = bodies[body]
            .inertia
            .add(&placement.inertia_to_parent(&spec.links[visit.link].inertia));
        // Reversed, so that the first child in file order is visited first.
        for &j in children[visit.link].iter().rev() {
            stack.push(Visit {
                link: ends[j].1,
                joint: Some(j),
                parent_body: body,
                origin: placement.compose(&spec.joints[j].origin),
            });
        }
    }
    if let Some(unreached) = link_body.iter().position(|b| b.is_none()) {
        return Err(RobotError::KinematicLoop {
            joint: loop_joint(&spec, &parent_joint, &ends, unreached),
        });
    }
    if joints.is_empty() {
        return Err(RobotError::NoMovingJoints);
    }

    let mut frames = Vec::with_capacity(spec.links.len());
    for (l, link) in spec.links.iter().enumerate() {
        if !link.frame {
            continue;
        }
        let (body, placement) = link_body[l].unwrap_or((0, Transform::identity()));
        frames.push(Frame {
            name: link.name.clone(),
            body,
            placement,
            mass: link.inertia.mass,
        });
    }
    let last = joints.len();
    let on_last = |name: &String| {
        frames
            .iter()
            .position(|f| &f.name == name && f.body == last)
    };
    let default_tool = spec
        .tools
        .iter()
        .rev()
        .find_map(on_last)
        .or_else(|| frames.iter().rposition(|f| f.body == last))
        .map(FrameId)
        .unwrap_or(FrameId(0));
    let model = Model {
        name: spec.name,
        joints,
        bodies,
        frames,
        gravity: spec
            .gravity
            .unwrap_or_else(|| Vector3::from(DEFAULT_GRAVITY)),
        default_tool,
        locked: Vec::new(),
    };
    // Locking comes before the check that every joint moves mass, so that the joints
    // of massless links (a thumb without inertials) can be locked away.
    let model = if options.locked.is_empty() {
        check_moved_mass(&model.joints, &model.bodies)?;
        model
    } else {
        let locks: Vec<(&str, f64)> = options
            .locked
            .iter()
            .map(|(name, value)| (name.as_str(), *value))
            .collect();
        model.locked(&locks)?
    };
    Ok(Loaded {
        model,
        warnings: spec.warnings,
    })
}

/// Every moving joint must move some mass, or the mass matrix is singular: the mass of
/// the subtree of each joint's body, accumulated from the leaves (a body's parent has
/// a smaller index).
pub(crate) fn check_moved_mass(joints: &[Joint], bodies: &[Body]) -> Result<(), RobotError> {
    let mut subtree: Vec<f64> = bodies.iter().map(|b| b.inertia.mass).collect();
    for (i, joint) in joints.iter().enumerate().rev() {
        let body = i + 1;
        if subtree[body] <= 0.0 && joint.armature <= 0.0 {
            return Err(RobotError::MasslessJoint {
                joint: joint.name.clone(),
            });
        }
        subtree[joint.parent_body] += subtree[body];
    }
    Ok(())
}

/// A joint on the cycle reached by following parent joints from `start`.
fn loop_joint(
    spec: &RobotSpec,
    parent_joint: &[Option<usize>],
    ends: &[(usize, usize)],
    start: usize,
) -> String {
    let mut seen = vec![false; parent_joint.len()];
    let mut link = start;
    let mut last_joint = None;
    while !seen[link] {
        seen[link] = true;
        match parent_joint[link] {
            Some(j) => {
                last_joint = Some(j);
                link = ends[j].0;
            }
            None => break,
        }
    }
    last_joint
        .and_then(|j| spec.joints.get(j))
        .map(|j| j.name.clone())
        .unwrap_or_default()
}
