//! Loading a URDF file into a [`Model`].
//!
//! What is read: `<robot name>`; each `<link>`'s `<inertial>` (`<mass value>`, the
//! centre of mass `<origin xyz>`, the `<inertia>` tensor given in the frame rotated by
//! `<origin rpy>`); each `<joint>`'s `type` (revolute, continuous, prismatic, fixed),
//! `<parent link>`, `<child link>`, `<origin xyz rpy>`, `<axis xyz>` (default
//! `1 0 0`), `<limit lower upper effort velocity>` and `<dynamics damping friction>`.
//! Everything else (visual and collision geometry, meshes, materials, transmissions,
//! `<gazebo>` and any unknown element) is never read, so it never makes a file fail.
//!
//! A link without `<inertial>`, or with mass 0 and a zero tensor, is a massless frame;
//! a positive mass with a zero tensor is a point mass; any other tensor must have
//! principal moments `>= 0` that satisfy the triangle inequality, both to `1e-9` of the
//! trace ([`crate::LoadOptions::accept_nonphysical_inertia`] accepts others with a
//! warning).
//! Numbers must be finite and in the physical ranges of [`crate::load`]; `effort` and
//! `velocity` limits must be `>= 0` (0, the URDF default, means "not given").
//!
//! The tree may branch (a hand with fingers, two arms on a torso). The root link is
//! fixed to the world, as Pinocchio and ROS take a URDF without a root joint; a
//! `floating` or `planar` joint is [`RobotError::FloatingBase`] (a legged robot or
//! humanoid written with one).
//!
//! Every way a file can be unusable is a [`RobotError`] naming the element and its line.

use crate::description::{self, checked_inertia, JointSpec, LinkSpec, RobotSpec};
use crate::error::RobotError;
use crate::load::{LoadOptions, Loaded, MAX_ANGLE, MAX_LENGTH};
use crate::model::{JointKind, JointLimits, Model};
use crate::spatial::{SpatialInertia, Transform};
use crate::xml::{self, Attributes, Element};
use nalgebra::{Matrix3, Unit, Vector3};
use std::path::Path;

impl Model {
    /// Loads a URDF file with the default [`LoadOptions`].
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, RobotError> {
        Ok(Model::load_urdf_file(path, &LoadOptions::default())?.model)
    }

    /// Loads a URDF document from a string with the default [`LoadOptions`].
    pub fn from_urdf_str(text: &str) -> Result<Model, RobotError> {
        Ok(Model::load_urdf_str(text, &LoadOptions::default())?.model)
    }

    /// Loads a URDF file with `options`; the model comes with the warnings of loading.
    pub fn load_urdf_file(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<Loaded, RobotError> {
        let text = read_bounded(path.as_ref(), options)?;
        Model::load_urdf_str(&text, options)
    }

    /// Loads a URDF document from a string with `options`.
    pub fn load_urdf_str(text: &str, options: &LoadOptions) -> Result<Loaded, RobotError> {
        let root = xml::parse(text, "", &options.limits)?;
        description::build(read(&root, options)?, options)
    }
}

/// A file's text, refused before it is read when it exceeds the size limit.
pub(crate) fn read_bounded(path: &Path, options: &LoadOptions) -> Result<String, RobotError> {
    let io = |e: std::io::Error| RobotError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    xml::check_size(usize::try_from(size).unwrap_or(usize::MAX), &options.limits)?;
    std::fs::read_to_string(path).map_err(io)
}

fn read(root: &Element, options: &LoadOptions) -> Result<RobotSpec, RobotError> {
    if root.name != "robot" {
        return Err(RobotError::InvalidElement {
            element: root.label(),
            reason: "the root element of a URDF must be <robot>".to_string(),
        });
    }
    let mut spec = RobotSpec {
        name: root.attribute("name").unwrap_or_default().to_string(),
        ..RobotSpec::default()
    };
    for el in &root.children {
        match el.name.as_str() {
            "link" => {
                let link = read_link(el, options, &mut spec)?;
                spec.links.push(link);
            }
            "joint" => spec.joints.push(read_joint(el)?),
            _ => {}
        }
    }
    Ok(spec)
}

fn name_of(el: &Element) -> Result<String, RobotError> {
    Attributes::new(el, el.label())
        .required_text("name")
        .map(str::to_string)
}

/// `<origin xyz rpy>` of `el` (identity when absent), within the physical ranges.
fn origin(el: &Element, owner: &str) -> Result<Transform, RobotError> {
    let Some(o) = el.child("origin") else {
        return Ok(Transform::identity());
    };
    let a = Attributes::new(o, o.label_in(owner));
    let xyz = a.array::<3>("xyz")?.unwrap_or([0.0; 3]);
    a.bounded("xyz", &xyz, MAX_LENGTH, "a length")?;
    let rpy = a.array::<3>("rpy")?.unwrap_or([0.0; 3]);
    a.bounded("rpy", &rpy, MAX_ANGLE, "an angle")?;
    Ok(Transform::from_xyz_rpy(xyz, rpy))
}

fn read_link(
    el: &Element,
    options: &LoadOptions,
    spec: &mut RobotSpec,
) -> Result<LinkSpec, RobotError> {
    let name = name_of(el)?;
    let label = el.label();
    let inertia = match el.child("inertial") {
        None => SpatialInertia::zero(),
        Some(inertial) => {
            let owner = inertial.label_in(&label);
            let frame = origin(inertial, &owner)?;
            let mass = match inertial.child("mass") {
                Some(m) => Attributes::new(m, m.label_in(&owner))
                    .number("value")?
                    .unwrap_or(0.0),
                None => 0.0,
            };
            let tensor = match inertial.child("inertia") {
                Some(i) => {
                    let a = Attributes::new(i, i.label_in(&owner));
                    let get = |k: &str| a.number(k).map(|v| v.unwrap_or(0.0));
                    let (ixx, ixy, ixz) = (get("ixx")?, get("ixy")?, get("ixz")?);
                    let (iyy, iyz, izz) = (get("iyy")?, get("iyz")?, get("izz")?);
                    Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
                }
                None => Matrix3::zeros(),
            };
            // The tensor is given in the inertial frame; into link axes, about the com.
            let tensor_in_link = frame.rot * tensor * frame.rot.transpose();
            checked_inertia(
                &label,
                mass,
                frame.pos,
                tensor_in_link,
                options,
                &mut spec.warnings,
            )?
        }
    };
    Ok(LinkSpec {
        name,
        inertia,
        frame: true,
    })
}

fn read_joint(el: &Element) -> Result<JointSpec, RobotError> {
    let name = name_of(el)?;
    let label = el.label();
    let a = Attributes::new(el, label.clone());
    let kind = match a.required_text("type")? {
        "fixed" => None,
        "revolute" => Some(JointKind::Revolute),
        "continuous" => Some(JointKind::Continuous),
        "prismatic" => Some(JointKind::Prismatic),
        kind @ ("floating" | "planar") => {
            return Err(RobotError::FloatingBase {
                element: label,
                reason: format!(
                    "a {kind} joint: give the robot a fixed base, or load its fixed-base part"
                ),
            })
        }
        other => {
            return Err(RobotError::UnsupportedJointType {
                joint: name,
                kind: other.to_string(),
            })
        }
    };
    let link_of = |role: &str| -> Result<String, RobotError> {
        let Some(e) = el.child(role) else {
            return Err(RobotError::InvalidElement {
                element: label.clone(),
                reason: format!("has no <{role}> element"),
            });
        };
        Attributes::new(e, e.label_in(&label))
            .required_text("link")
            .map(str::to_string)
    };
    let parent = link_of("parent")?;
    let child = link_of("child")?;
    let origin = origin(el, &label)?;
    let axis_xyz = match el.child("axis") {
        Some(ax) => {
            let a = Attributes::new(ax, ax.label_in(&label));
            let xyz = a.array::<3>("xyz")?.unwrap_or([1.0, 0.0, 0.0]);
            a.bounded("xyz", &xyz, MAX_LENGTH, "an axis entry")?;
            xyz
        }
        None => [1.0, 0.0, 0.0],
    };
    let axis = Vector3::from(axis_xyz);
    let norm = axis.norm();
    let axis = if kind.is_some() {
        if norm == 0.0 {
            return Err(RobotError::ZeroAxis { joint: name });
        }
        Unit::new_unchecked(axis / norm)
    } else {
        Vector3::x_axis()
    };
    let limits = read_limits(el, &label, kind, &name)?;
    let (mut damping, mut friction) = (0.0, 0.0);
    if let Some(d) = el.child("dynamics") {
        let a = Attributes::new(d, d.label_in(&label));
        damping = a.nonnegative("damping")?;
        friction = a.nonnegative("friction")?;
    }
    Ok(JointSpec {
        name,
        kind,
        parent,
        child,
        origin,
        axis,
        limits,
        damping,
        friction,
        armature: 0.0,
    })
}

fn read_limits(
    el: &Element,
    label: &str,
    kind: Option<JointKind>,
    name: &str,
) -> Result<JointLimits, RobotError> {
    let mut limits = JointLimits {
        lower: 0.0,
        upper: 0.0,
        velocity: 0.0,
        effort: 0.0,
    };
    if let Some(l) = el.child("limit") {
        let a = Attributes::new(l, l.label_in(label));
        limits.lower = a.number("lower")?.unwrap_or(0.0);
        limits.upper = a.number("upper")?.unwrap_or(0.0);
        limits.velocity = a.nonnegative("velocity")?;
        limits.effort = a.nonnegative("effort")?;
    }
    if kind == Some(JointKind::Continuous) {
        limits.lower = f64::NEG_INFINITY;
        limits.upper = f64::INFINITY;
    } else if limits.lower > limits.upper {
        return Err(RobotError::InvalidLimits {
            joint: name.to_string(),
            lower: limits.lower,
            upper: limits.upper,
        });
    }
    Ok(limits)
}
