//! Loading and validating a URDF file into a [`Model`].
//!
//! What is read: revolute, continuous (a revolute joint without position limits),
//! prismatic and fixed joints with their `<origin xyz rpy>`, `<axis>`, `<limit>` and
//! `<dynamics>`; each link's `<inertial>` (mass, centre of mass `<origin xyz>`, inertia
//! tensor given in the frame rotated by `<origin rpy>`). Visual and collision geometry is
//! ignored. Fixed joints are merged: the child link's inertia is added to the body it is
//! fixed to and its frame stays available as a named [`crate::Frame`].
//!
//! A link without `<inertial>` (urdf-rs reads it as mass 0 and a zero tensor) is a
//! massless frame. A link with an inertial must have a positive mass and a symmetric
//! positive-definite inertia tensor whose principal moments satisfy the triangle
//! inequality `I₁ + I₂ ≥ I₃` (to a relative tolerance of `1e-9` of the trace).
//!
//! Every way a file can be unusable is a [`RobotError`] naming the joint or link.

use crate::error::RobotError;
use crate::model::{Body, Frame, FrameId, Joint, JointKind, JointLimits, Model, DEFAULT_GRAVITY};
use crate::spatial::{SpatialInertia, Transform};
use nalgebra::{Matrix3, SymmetricEigen, Unit, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Relative tolerance of the triangle-inequality check, as a fraction of the trace.
const TRIANGLE_TOLERANCE: f64 = 1e-9;

impl Model {
    /// Loads a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, RobotError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| RobotError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Model::from_urdf_str(&text)
    }

    /// Loads a URDF document from a string.
    pub fn from_urdf_str(text: &str) -> Result<Model, RobotError> {
        let robot =
            urdf_rs::read_from_string(text).map_err(|e| RobotError::Parse(e.to_string()))?;
        build(&robot)
    }
}

fn finite(
    v: &[f64],
    element: &'static str,
    name: &str,
    field: &'static str,
) -> Result<(), RobotError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(RobotError::NonFinite {
            element,
            name: name.to_string(),
            field,
        })
    }
}

/// A link's spatial inertia in its own frame, validated.
fn link_inertia(link: &urdf_rs::Link) -> Result<SpatialInertia, RobotError> {
    let name = &link.name;
    let inertial = &link.inertial;
    finite(&inertial.origin.xyz.0, "link", name, "inertial origin xyz")?;
    finite(&inertial.origin.rpy.0, "link", name, "inertial origin rpy")?;
    finite(&[inertial.mass.value], "link", name, "mass")?;
    let i = &inertial.inertia;
    let entries = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    finite(&entries, "link", name, "inertia")?;
    let mass = inertial.mass.value;
    let zero_tensor = entries.iter().all(|x| *x == 0.0);
    if mass == 0.0 && zero_tensor {
        return Ok(SpatialInertia::zero());
    }
    if mass <= 0.0 {
        return Err(RobotError::NonPositiveMass {
            link: name.clone(),
            mass,
        });
    }
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let eigen = SymmetricEigen::new(tensor);
    let mut moments = [
        eigen.eigenvalues[0],
        eigen.eigenvalues[1],
        eigen.eigenvalues[2],
    ];
    moments.sort_by(|a, b| a.total_cmp(b));
    if moments[0] <= 0.0 {
        return Err(RobotError::InvalidInertia {
            link: name.clone(),
            reason: format!(
                "the inertia tensor is not positive definite (smallest principal moment {:e})",
                moments[0]
            ),
        });
    }
    let trace = moments.iter().sum::<f64>();
    if moments[0] + moments[1] < moments[2] - TRIANGLE_TOLERANCE * trace {
        return Err(RobotError::InvalidInertia {
            link: name.clone(),
            reason: format!(
                "the principal moments {:e}, {:e}, {:e} violate the triangle inequality",
                moments[0], moments[1], moments[2]
            ),
        });
    }
    let origin = Transform::from_xyz_rpy(inertial.origin.xyz.0, inertial.origin.rpy.0);
    let i_c = origin.rot * tensor * origin.rot.transpose();
    Ok(SpatialInertia::from_com(mass, origin.pos, i_c))
}

/// A moving joint's kind, unit axis and limits.
type MovingJoint = (JointKind, Unit<Vector3<f64>>, JointLimits);

/// A moving joint's kind, axis and limits, validated; `None` for a fixed joint.
fn moving_joint(joint: &urdf_rs::Joint) -> Result<Option<MovingJoint>, RobotError> {
    let name = &joint.name;
    let kind = match joint.joint_type {
        urdf_rs::JointType::Fixed => return Ok(None),
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Floating => return Err(unsupported(name, "floating")),
        urdf_rs::JointType::Planar => return Err(unsupported(name, "planar")),
        urdf_rs::JointType::Spherical => return Err(unsupported(name, "spherical")),
    };
    let a = Vector3::from(joint.axis.xyz.0);
    let norm = a.norm();
    if norm == 0.0 {
        return Err(RobotError::ZeroAxis {
            joint: name.clone(),
        });
    }
    let axis = Unit::new_unchecked(a / norm);
    let l = &joint.limit;
    finite(&[l.velocity], "joint", name, "velocity limit")?;
    finite(&[l.effort], "joint", name, "effort limit")?;
    let (lower, upper) = if kind == JointKind::Continuous {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        finite(&[l.lower, l.upper], "joint", name, "position limit")?;
        if l.lower > l.upper {
            return Err(RobotError::InvalidLimits {
                joint: name.clone(),
                lower: l.lower,
                upper: l.upper,
            });
        }
        (l.lower, l.upper)
    };
    Ok(Some((
        kind,
        axis,
        JointLimits {
            lower,
            upper,
            velocity: l.velocity,
            effort: l.effort,
        },
    )))
}

fn unsupported(joint: &str, kind: &str) -> RobotError {
    RobotError::UnsupportedJointType {
        joint: joint.to_string(),
        kind: kind.to_string(),
    }
}

fn build(robot: &urdf_rs::Robot) -> Result<Model, RobotError> {
    if robot.links.is_empty() {
        return Err(RobotError::NoLinks);
    }
    let mut link_index = HashMap::new();
    for (i, link) in robot.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(RobotError::DuplicateName {
                element: "link",
                name: link.name.clone(),
            });
        }
    }
    let mut joint_names = HashMap::new();
    for joint in &robot.joints {
        if joint_names.insert(joint.name.as_str(), ()).is_some() {
            return Err(RobotError::DuplicateName {
                element: "joint",
                name: joint.name.clone(),
            });
        }
    }

    // Per joint: parent and child link indices, checked.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut ends = Vec::with_capacity(robot.joints.len());
    for (j, joint) in robot.joints.iter().enumerate() {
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
        let parent = lookup("parent", &joint.parent.link)?;
        let child = lookup("child", &joint.child.link)?;
        if let Some(first) = parent_joint[child] {
            return Err(RobotError::MultipleParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[child] = Some(j);
        children[parent].push(j);
        ends.push((parent, child));
    }

    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => {
            // Every link has a parent: following parents from any link must cycle.
            return Err(RobotError::KinematicLoop {
                joint: loop_joint(robot, &parent_joint, &ends, 0),
            });
        }
        [root] => *root,
        [first, second, ..] => {
            return Err(RobotError::MultipleRoots {
                first: robot.links[*first].name.clone(),
                second: robot.links[*second].name.clone(),
            })
        }
    };

    // Validate every element before the walk so that errors do not depend on order.
    let mut inertias = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        inertias.push(link_inertia(link)?);
    }
    let mut moving = Vec::with_capacity(robot.joints.len());
    for joint in &robot.joints {
        finite(&joint.origin.xyz.0, "joint", &joint.name, "origin xyz")?;
        finite(&joint.origin.rpy.0, "joint", &joint.name, "origin rpy")?;
        finite(&joint.axis.xyz.0, "joint", &joint.name, "axis")?;
        if let Some(d) = &joint.dynamics {
            finite(&[d.damping, d.friction], "joint", &joint.name, "dynamics")?;
        }
        moving.push(moving_joint(joint)?);
    }

    // Walk the tree from the root, merging links across fixed joints.
    let mut link_body: Vec<Option<(usize, Transform)>> = vec![None; robot.links.len()];
    link_body[root] = Some((0, Transform::identity()));
    let mut bodies = vec![Body {
        link: robot.links[root].name.clone(),
        inertia: SpatialInertia::zero(),
    }];
    let mut moving_child: Vec<Option<usize>> = vec![None];
    let mut joints: Vec<Joint> = Vec::new();
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        let Some((body, placement)) = link_body[link] else {
            continue;
        };
        bodies[body].inertia = bodies[body]
            .inertia
            .add(&placement.inertia_to_parent(&inertias[link]));
        for &j in &children[link] {
            let joint = &robot.joints[j];
            let child = ends[j].1;
            let origin = placement.compose(&Transform::from_xyz_rpy(
                joint.origin.xyz.0,
                joint.origin.rpy.0,
            ));
            match moving[j] {
                None => link_body[child] = Some((body, origin)),
                Some((kind, axis, limits)) => {
                    if let Some(first) = moving_child[body] {
                        return Err(RobotError::BranchingChain {
                            link: robot.links[link].name.clone(),
                            first: robot.joints[first].name.clone(),
                            second: joint.name.clone(),
                        });
                    }
                    moving_child[body] = Some(j);
                    let new_body = bodies.len();
                    bodies.push(Body {
                        link: joint.child.link.clone(),
                        inertia: SpatialInertia::zero(),
                    });
                    moving_child.push(None);
                    let (damping, friction) = joint
                        .dynamics
                        .as_ref()
                        .map(|d| (d.damping, d.friction))
                        .unwrap_or((0.0, 0.0));
                    joints.push(Joint {
                        name: joint.name.clone(),
                        kind,
                        parent_link: joint.parent.link.clone(),
                        child_link: joint.child.link.clone(),
                        placement: origin,
                        axis,
                        limits,
                        damping,
                        friction,
                    });
                    link_body[child] = Some((new_body, Transform::identity()));
                }
            }
            stack.push(child);
        }
    }
    if let Some(unreached) = link_body.iter().position(|b| b.is_none()) {
        return Err(RobotError::KinematicLoop {
            joint: loop_joint(robot, &parent_joint, &ends, unreached),
        });
    }
    if joints.is_empty() {
        return Err(RobotError::NoMovingJoints);
    }
    // The stack walk creates each body after its parent and every body has at most one
    // moving child, so body i's parent is body i - 1. The mass matrix is singular if a
    // joint moves no mass at all.
    let mut outboard_mass = 0.0;
    for (i, joint) in joints.iter().enumerate().rev() {
        outboard_mass += bodies[i + 1].inertia.mass;
        if outboard_mass <= 0.0 {
            return Err(RobotError::MasslessJoint {
                joint: joint.name.clone(),
            });
        }
    }

    let mut frames = Vec::with_capacity(robot.links.len());
    for (l, link) in robot.links.iter().enumerate() {
        let (body, placement) = link_body[l].unwrap_or((0, Transform::identity()));
        frames.push(Frame {
            name: link.name.clone(),
            body,
            placement,
            mass: inertias[l].mass,
        });
    }
    let last = joints.len();
    let default_tool = frames
        .iter()
        .rposition(|f| f.body == last)
        .map(FrameId)
        .unwrap_or(FrameId(0));
    Ok(Model {
        name: robot.name.clone(),
        joints,
        bodies,
        frames,
        gravity: Vector3::from(DEFAULT_GRAVITY),
        default_tool,
    })
}

/// A joint on the cycle reached by following parent joints from `start`.
fn loop_joint(
    robot: &urdf_rs::Robot,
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
        .and_then(|j| robot.joints.get(j))
        .map(|j| j.name.clone())
        .unwrap_or_default()
}
