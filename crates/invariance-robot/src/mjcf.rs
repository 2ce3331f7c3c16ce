//! Loading an MJCF (MuJoCo XML) file into a [`Model`].
//!
//! What is read:
//! * `<compiler angle eulerseq inertiafromgeom autolimits settotalmass>` (MuJoCo's
//!   defaults: degrees, `xyz`, `auto`, `true`, none), `<option gravity>`;
//! * `<default>` classes, nested, with `class` on elements and `childclass` on bodies,
//!   for `joint`, `geom`, `site` and `inertial`;
//! * `<include file>` anywhere, relative to the including file (at most
//!   [`crate::LoadLimits::max_includes`] files; a document given as a string cannot
//!   include);
//! * the `<worldbody>` tree: each `<body>` with `pos` and an orientation (`quat`,
//!   `euler`, `axisangle`, `xyaxes`, `zaxis`), its `<joint>`s (`hinge`, `slide`; `pos`,
//!   `axis`, `range`, `limited`, `ref`, `armature`, `damping`, `frictionloss`,
//!   `actuatorfrcrange`), its `<inertial>` (`pos`, orientation, `mass`, `diaginertia`
//!   or `fullinertia`), its `<geom>`s when the inertia is derived from them, and its
//!   `<site>`s, which are frames (tool points);
//! * `<actuator>`: a `<motor>`'s `joint`, `gear` and `ctrlrange` (with `ctrllimited`),
//!   or any actuator's `forcerange` (with `forcelimited`), as the joint's effort limit.
//!
//! Bodies and sites are the model's frames, the world is the root link `world`; the
//! default tool is the last site on the last body, otherwise the last body. A body with
//! several joints becomes a chain of joint frames inside the body, composed as MuJoCo
//! does (each joint about its anchor `pos`, in the frame left by the joints before it);
//! `ref` shifts the joint's zero (MuJoCo's `qpos0`), so `q` is MuJoCo's `qpos`.
//!
//! Inertias from geoms (`inertiafromgeom`, or `auto` for a body without `<inertial>`):
//! each geom's mass is its `mass`, or `density` (default 1000 kg/m³) times its volume,
//! spread as a solid sphere, capsule (`size` radius and half-length, or `fromto`),
//! cylinder, box (half-sizes) or ellipsoid (radii); MuJoCo's solid-body formulas. A
//! `mesh`, `hfield` or `sdf` geom cannot be used (the mesh files are not read): such a
//! body needs an `<inertial>`, or the load fails naming the geom. `plane` geoms carry no
//! mass.
//!
//! Refused with an error naming the element: a `free` joint or `<freejoint>` (floating
//! base, [`RobotError::FloatingBase`]), `ball` joints, `<frame>`, `<replicate>` and
//! `<attach>`, `compiler coordinate="global"`. Tendons, equality constraints, contacts,
//! sensors, assets, visual and everything else are not read.

use crate::description::{self, checked_inertia, JointSpec, LinkSpec, RobotSpec};
use crate::error::RobotError;
use crate::load::{LoadOptions, LoadWarning, Loaded, MAX_ANGLE, MAX_LENGTH};
use crate::model::{JointKind, JointLimits, Model};
use crate::spatial::{SpatialInertia, Transform};
use crate::urdf::read_bounded;
use crate::xml::{self, Attributes, Element};
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A geom's mass, centre and rotational inertia about the centre (body frame).
type GeomInertia = (f64, Vector3<f64>, Matrix3<f64>);

/// MuJoCo's default geom density (kg/m³).
const DEFAULT_DENSITY: f64 = 1000.0;

impl Model {
    /// Loads an MJCF file with the default [`LoadOptions`].
    pub fn from_mjcf_file(path: impl AsRef<Path>) -> Result<Model, RobotError> {
        Ok(Model::load_mjcf_file(path, &LoadOptions::default())?.model)
    }

    /// Loads an MJCF document from a string with the default [`LoadOptions`] (it cannot
    /// `<include>` files).
    pub fn from_mjcf_str(text: &str) -> Result<Model, RobotError> {
        Ok(Model::load_mjcf_str(text, &LoadOptions::default())?.model)
    }

    /// Loads an MJCF file with `options`; includes are resolved against its directory.
    pub fn load_mjcf_file(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<Loaded, RobotError> {
        let path = path.as_ref();
        let text = read_bounded(path, options)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        load(&text, Some(dir), options)
    }

    /// Loads an MJCF document from a string with `options`.
    pub fn load_mjcf_str(text: &str, options: &LoadOptions) -> Result<Loaded, RobotError> {
        load(text, None, options)
    }
}

fn load(text: &str, dir: Option<PathBuf>, options: &LoadOptions) -> Result<Loaded, RobotError> {
    let mut root = xml::parse(text, "", &options.limits)?;
    if root.name != "mujoco" {
        return Err(RobotError::InvalidElement {
            element: root.label(),
            reason: "the root element of an MJCF file must be <mujoco>".to_string(),
        });
    }
    let mut includes = 0;
    expand_includes(&mut root, dir.as_deref(), 1, &mut includes, options)?;
    description::build(Reader::new(&root, options)?.read(&root)?, options)
}

/// Replaces every `<include file>` below `el` by the children of the included file's
/// `<mujoco>` element, recursively; `depth` is `el`'s nesting depth.
fn expand_includes(
    el: &mut Element,
    dir: Option<&Path>,
    depth: usize,
    count: &mut usize,
    options: &LoadOptions,
) -> Result<(), RobotError> {
    let children = std::mem::take(&mut el.children);
    el.children = expand_list(children, dir, depth + 1, count, options)?;
    Ok(())
}

/// The elements `list` (siblings at nesting depth `depth`) with every include replaced
/// by the included elements, themselves expanded.
fn expand_list(
    list: Vec<Element>,
    dir: Option<&Path>,
    depth: usize,
    count: &mut usize,
    options: &LoadOptions,
) -> Result<Vec<Element>, RobotError> {
    let limits = &options.limits;
    if list.is_empty() {
        return Ok(list);
    }
    if depth > limits.max_depth {
        return Err(RobotError::LimitExceeded {
            what: "XML nesting depth",
            limit: limits.max_depth,
        });
    }
    let mut out = Vec::with_capacity(list.len());
    for mut child in list {
        if child.name != "include" {
            expand_includes(&mut child, dir, depth, count, options)?;
            out.push(child);
            continue;
        }
        let label = child.label();
        let file = Attributes::new(&child, label.clone()).required_text("file")?;
        let Some(dir) = dir else {
            return Err(RobotError::InvalidElement {
                element: label,
                reason: "a document given as a string cannot include files: load it from its file"
                    .to_string(),
            });
        };
        *count += 1;
        if *count > limits.max_includes {
            return Err(RobotError::LimitExceeded {
                what: "included files",
                limit: limits.max_includes,
            });
        }
        let path = dir.join(file);
        let text = read_bounded(&path, options).map_err(|e| RobotError::InvalidElement {
            element: label.clone(),
            reason: e.to_string(),
        })?;
        let included = xml::parse(&text, &path.display().to_string(), limits)?;
        if included.name != "mujoco" {
            return Err(RobotError::InvalidElement {
                element: included.label(),
                reason: "an included file's root element must be <mujoco>".to_string(),
            });
        }
        // Paths in an included file are relative to the same directory, as in MuJoCo.
        out.extend(expand_list(
            included.children,
            Some(dir),
            depth,
            count,
            options,
        )?);
    }
    Ok(out)
}

/// The compiler settings that change how numbers are read.
#[derive(Debug, Clone)]
struct Compiler {
    degrees: bool,
    eulerseq: [u8; 3],
    inertia_from_geom: InertiaFromGeom,
    autolimits: bool,
    /// `settotalmass`: every body's mass and inertia scaled so that they add up to it.
    total_mass: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum InertiaFromGeom {
    Never,
    Always,
    /// Only for a body without `<inertial>`.
    Auto,
}

/// Attribute defaults of one class, per element kind, with its ancestors' folded in.
type ClassDefaults = HashMap<String, Vec<(String, String)>>;

struct Reader<'a> {
    options: &'a LoadOptions,
    compiler: Compiler,
    classes: HashMap<String, ClassDefaults>,
    spec: RobotSpec,
    /// Effort limits from actuators, by joint name.
    efforts: HashMap<String, f64>,
    /// Every site in file order, for the default tool.
    sites: Vec<String>,
}

impl<'a> Reader<'a> {
    fn new(root: &Element, options: &'a LoadOptions) -> Result<Self, RobotError> {
        let mut compiler = Compiler {
            degrees: true,
            eulerseq: *b"xyz",
            inertia_from_geom: InertiaFromGeom::Auto,
            autolimits: true,
            total_mass: None,
        };
        let mut gravity = None;
        for el in &root.children {
            let a = Attributes::new(el, el.label());
            match el.name.as_str() {
                "compiler" => {
                    if let Some(angle) = a.text("angle") {
                        compiler.degrees = match angle {
                            "degree" => true,
                            "radian" => false,
                            other => {
                                return Err(a.invalid("angle", other, "must be degree or radian"))
                            }
                        };
                    }
                    if let Some(seq) = a.text("eulerseq") {
                        let bytes = seq.as_bytes();
                        if bytes.len() != 3 || !bytes.iter().all(|b| b"xyzXYZ".contains(b)) {
                            return Err(a.invalid(
                                "eulerseq",
                                seq,
                                "must be three of x, y, z, X, Y, Z",
                            ));
                        }
                        compiler.eulerseq = [bytes[0], bytes[1], bytes[2]];
                    }
                    if let Some(v) = a.text("inertiafromgeom") {
                        compiler.inertia_from_geom = match v {
                            "true" => InertiaFromGeom::Always,
                            "false" => InertiaFromGeom::Never,
                            "auto" => InertiaFromGeom::Auto,
                            other => {
                                return Err(a.invalid(
                                    "inertiafromgeom",
                                    other,
                                    "must be true, false or auto",
                                ))
                            }
                        };
                    }
                    if let Some(m) = a.number("settotalmass")? {
                        a.bounded("settotalmass", &[m], crate::load::MAX_MASS, "a mass")?;
                        // MuJoCo: a value <= 0 leaves the masses as they are.
                        compiler.total_mass = (m > 0.0).then_some(m);
                    }
                    if let Some(v) = a.text("autolimits") {
                        compiler.autolimits = boolean(&a, "autolimits", v)?;
                    }
                    if let Some(v) = a.text("coordinate") {
                        if v != "local" {
                            return Err(a.invalid(
                                "coordinate",
                                v,
                                "only local coordinates are supported",
                            ));
                        }
                    }
                }
                "option" => {
                    if let Some(g) = a.array::<3>("gravity")? {
                        a.bounded("gravity", &g, MAX_LENGTH, "an acceleration")?;
                        gravity = Some(Vector3::from(g));
                    }
                }
                _ => {}
            }
        }
        let mut reader = Reader {
            options,
            compiler,
            classes: HashMap::new(),
            spec: RobotSpec {
                name: root.attribute("model").unwrap_or_default().to_string(),
                gravity,
                ..RobotSpec::default()
            },
            efforts: HashMap::new(),
            sites: Vec::new(),
        };
        reader
            .classes
            .insert("main".to_string(), ClassDefaults::new());
        for el in root.children_named("default") {
            reader.read_defaults(el, &ClassDefaults::new(), true)?;
        }
        for el in root.children_named("actuator") {
            reader.read_actuators(el)?;
        }
        Ok(reader)
    }

    /// One `<default>` element and the classes nested in it, depth first without
    /// recursion.
    fn read_defaults(
        &mut self,
        top: &Element,
        inherited: &ClassDefaults,
        is_top: bool,
    ) -> Result<(), RobotError> {
        let mut stack = vec![(top, inherited.clone(), is_top)];
        while let Some((el, inherited, is_top)) = stack.pop() {
            let class = match el.attribute("class") {
                Some(c) => c.to_string(),
                None if is_top => "main".to_string(),
                None => {
                    return Err(RobotError::MissingAttribute {
                        element: el.label(),
                        attribute: "class".to_string(),
                    })
                }
            };
            let mut defaults = inherited;
            for child in &el.children {
                if child.name == "default" {
                    continue;
                }
                let entry = defaults.entry(child.name.clone()).or_default();
                for (k, v) in &child.attributes {
                    match entry.iter_mut().find(|(name, _)| name == k) {
                        Some(slot) => slot.1 = v.clone(),
                        None => entry.push((k.clone(), v.clone())),
                    }
                }
            }
            for child in el.children_named("default") {
                stack.push((child, defaults.clone(), false));
            }
            self.classes.insert(class, defaults);
        }
        Ok(())
    }

    /// `el` with the attributes of its class (its own `class`, else `childclass`)
    /// filled in where it has none.
    fn with_defaults(&self, el: &Element, childclass: &str) -> Result<Element, RobotError> {
        let class = el.attribute("class").unwrap_or(childclass);
        let Some(defaults) = self.classes.get(class) else {
            return Err(RobotError::InvalidAttribute {
                element: el.label(),
                attribute: "class".to_string(),
                value: class.to_string(),
                reason: "no default class of that name".to_string(),
            });
        };
        let mut out = Element {
            name: el.name.clone(),
            attributes: el.attributes.clone(),
            children: Vec::new(),
            line: el.line,
            file: el.file.clone(),
        };
        if let Some(values) = defaults.get(&el.name) {
            for (k, v) in values {
                if out.attribute(k).is_none() {
                    out.attributes.push((k.clone(), v.clone()));
                }
            }
        }
        Ok(out)
    }

    fn read_actuators(&mut self, actuators: &Element) -> Result<(), RobotError> {
        for el in &actuators.children {
            let el = self.with_defaults(el, "main")?;
            let a = Attributes::new(&el, el.label());
            let Some(joint) = a.text("joint") else {
                continue;
            };
            let mut effort = None;
            if let Some([lo, hi]) = a.array::<2>("forcerange")? {
                let limited = match a.text("forcelimited") {
                    Some(v) if v != "auto" => boolean(&a, "forcelimited", v)?,
                    _ => self.compiler.autolimits,
                };
                if limited {
                    effort = Some(lo.abs().max(hi.abs()));
                }
            }
            if effort.is_none() && el.name == "motor" {
                if let Some([lo, hi]) = a.array::<2>("ctrlrange")? {
                    let limited = match a.text("ctrllimited") {
                        Some(v) if v != "auto" => boolean(&a, "ctrllimited", v)?,
                        _ => self.compiler.autolimits,
                    };
                    let gear = a
                        .numbers("gear")?
                        .and_then(|g| g.first().copied())
                        .unwrap_or(1.0);
                    if limited {
                        effort = Some(lo.abs().max(hi.abs()) * gear.abs());
                    }
                }
            }
            if let Some(effort) = effort {
                self.efforts.insert(joint.to_string(), effort);
            }
        }
        Ok(())
    }

    fn angle(&self, v: f64) -> f64 {
        if self.compiler.degrees {
            v * PI / 180.0
        } else {
            v
        }
    }

    /// The frame an element's `pos` and orientation attributes give (identity without
    /// them).
    fn frame(&self, a: &Attributes<'_>) -> Result<Transform, RobotError> {
        let pos = a.array::<3>("pos")?.unwrap_or([0.0; 3]);
        a.bounded("pos", &pos, MAX_LENGTH, "a length")?;
        let rot = self.orientation(a)?;
        Ok(Transform::new(rot, Vector3::from(pos)))
    }

    fn orientation(&self, a: &Attributes<'_>) -> Result<Matrix3<f64>, RobotError> {
        let given: Vec<&str> = ["quat", "euler", "axisangle", "xyaxes", "zaxis"]
            .into_iter()
            .filter(|k| a.text(k).is_some())
            .collect();
        if given.len() > 1 {
            return Err(a.invalid(
                given[1],
                a.text(given[1]).unwrap_or_default(),
                format!("only one orientation may be given ({})", given.join(", ")),
            ));
        }
        if let Some(q) = a.array::<4>("quat")? {
            let quat = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
            if quat.norm() == 0.0 {
                return Err(a.invalid(
                    "quat",
                    a.text("quat").unwrap_or_default(),
                    "has zero length",
                ));
            }
            return Ok(UnitQuaternion::from_quaternion(quat)
                .to_rotation_matrix()
                .into_inner());
        }
        if let Some(e) = a.array::<3>("euler")? {
            let e = e.map(|v| self.angle(v));
            a.bounded("euler", &e, MAX_ANGLE, "an angle")?;
            let mut quat = UnitQuaternion::identity();
            for (axis, angle) in self.compiler.eulerseq.iter().zip(e) {
                let unit = match axis.to_ascii_lowercase() {
                    b'x' => Vector3::x_axis(),
                    b'y' => Vector3::y_axis(),
                    _ => Vector3::z_axis(),
                };
                let step = UnitQuaternion::from_axis_angle(&unit, angle);
                // Lower case: about the rotating (new) axes; upper case: the fixed ones.
                quat = if axis.is_ascii_lowercase() {
                    quat * step
                } else {
                    step * quat
                };
            }
            return Ok(quat.to_rotation_matrix().into_inner());
        }
        if let Some(v) = a.array::<4>("axisangle")? {
            let axis = Vector3::new(v[0], v[1], v[2]);
            let angle = self.angle(v[3]);
            a.bounded("axisangle", &[angle], MAX_ANGLE, "an angle")?;
            let Some(axis) = Unit::try_new(axis, 0.0) else {
                return Err(a.invalid(
                    "axisangle",
                    a.text("axisangle").unwrap_or_default(),
                    "the axis has zero length",
                ));
            };
            return Ok(Rotation3::from_axis_angle(&axis, angle).into_inner());
        }
        if let Some(v) = a.array::<6>("xyaxes")? {
            let x = Vector3::new(v[0], v[1], v[2]);
            let y = Vector3::new(v[3], v[4], v[5]);
            let bad = || {
                a.invalid(
                    "xyaxes",
                    a.text("xyaxes").unwrap_or_default(),
                    "the axes are zero or parallel",
                )
            };
            let x = Unit::try_new(x, 0.0).ok_or_else(bad)?.into_inner();
            let y = Unit::try_new(y - x * x.dot(&y), 1e-12 * y.norm())
                .ok_or_else(bad)?
                .into_inner();
            let z = x.cross(&y);
            return Ok(Matrix3::from_columns(&[x, y, z]));
        }
        if let Some(z) = a.array::<3>("zaxis")? {
            let z = Vector3::from(z);
            return z_to(&z).ok_or_else(|| {
                a.invalid(
                    "zaxis",
                    a.text("zaxis").unwrap_or_default(),
                    "has zero length",
                )
            });
        }
        Ok(Matrix3::identity())
    }

    fn read(mut self, root: &Element) -> Result<RobotSpec, RobotError> {
        self.spec.links.push(LinkSpec {
            name: "world".to_string(),
            inertia: SpatialInertia::zero(),
            frame: true,
        });
        // Depth first through the bodies, without recursion: (element, parent link,
        // inherited childclass).
        let mut stack: Vec<(&Element, String, String)> = Vec::new();
        for world in root.children_named("worldbody") {
            self.read_contents(world, "world", "main", &mut stack)?;
        }
        while let Some((body, parent, childclass)) = stack.pop() {
            self.read_body(body, &parent, &childclass, &mut stack)?;
        }
        for name in self.efforts.keys() {
            if !self.spec.joints.iter().any(|j| &j.name == name) {
                return Err(RobotError::InvalidElement {
                    element: "actuator".to_string(),
                    reason: format!("names the joint {name:?}, which does not exist"),
                });
            }
        }
        if let Some(target) = self.compiler.total_mass {
            let total: f64 = self.spec.links.iter().map(|l| l.inertia.mass).sum();
            if total > 0.0 {
                let k = target / total;
                for link in &mut self.spec.links {
                    let i = &mut link.inertia;
                    i.mass *= k;
                    i.h *= k;
                    i.rotational *= k;
                }
            }
        }
        self.spec.tools = std::mem::take(&mut self.sites);
        Ok(self.spec)
    }

    /// The sites and child bodies of a body (or the world) named `link`; refuses the
    /// elements that are not supported.
    fn read_contents<'e>(
        &mut self,
        el: &'e Element,
        link: &str,
        childclass: &str,
        stack: &mut Vec<(&'e Element, String, String)>,
    ) -> Result<(), RobotError> {
        for child in &el.children {
            match child.name.as_str() {
                "site" => {
                    let site = self.with_defaults(child, childclass)?;
                    let a = Attributes::new(&site, child.label());
                    let name = site_or_body_name(child, "site");
                    let origin = self.frame(&a)?;
                    self.fixed(link, &name, origin, true);
                    self.sites.push(name);
                }
                "freejoint" => {
                    return Err(RobotError::FloatingBase {
                        element: child.label(),
                        reason: "a free joint".to_string(),
                    })
                }
                "frame" | "replicate" | "attach" => {
                    return Err(RobotError::InvalidElement {
                        element: child.label(),
                        reason: format!("<{}> is not supported: write its bodies out", child.name),
                    })
                }
                _ => {}
            }
        }
        // Reversed, so that the first body in file order is read first.
        for child in el.children.iter().rev().filter(|c| c.name == "body") {
            stack.push((child, link.to_string(), childclass.to_string()));
        }
        Ok(())
    }

    /// A massless link `name` fixed to `parent` at `origin`.
    fn fixed(&mut self, parent: &str, name: &str, origin: Transform, frame: bool) {
        self.spec.links.push(LinkSpec {
            name: name.to_string(),
            inertia: SpatialInertia::zero(),
            frame,
        });
        self.spec.joints.push(JointSpec {
            name: format!("{name} (fixed)"),
            kind: None,
            parent: parent.to_string(),
            child: name.to_string(),
            origin,
            axis: Vector3::x_axis(),
            limits: JointLimits {
                lower: 0.0,
                upper: 0.0,
                velocity: 0.0,
                effort: 0.0,
            },
            damping: 0.0,
            friction: 0.0,
            armature: 0.0,
        });
    }

    fn read_body<'e>(
        &mut self,
        body: &'e Element,
        parent: &str,
        inherited_class: &str,
        stack: &mut Vec<(&'e Element, String, String)>,
    ) -> Result<(), RobotError> {
        let label = body.label();
        let a = Attributes::new(body, label.clone());
        let name = site_or_body_name(body, "body");
        let childclass = a.text("childclass").unwrap_or(inherited_class).to_string();
        if !self.classes.contains_key(&childclass) {
            return Err(a.invalid("childclass", &childclass, "no default class of that name"));
        }
        let body_frame = self.frame(&a)?;
        let inertia = self.body_inertia(body, &label, &childclass)?;

        // The body's joints as a chain of joint frames: each joint about its anchor, in
        // the frame the joints before it leave (MuJoCo's composition).
        let joints: Vec<&Element> = body.children.iter().filter(|c| c.name == "joint").collect();
        let mut previous = parent.to_string();
        let mut pending = body_frame;
        for (k, el) in joints.iter().enumerate() {
            let joint = self.with_defaults(el, &childclass)?;
            let ja = Attributes::new(&joint, el.label());
            let joint_name = site_or_body_name(el, "joint");
            let kind = match ja.text("type").unwrap_or("hinge") {
                "hinge" => JointKind::Revolute,
                "slide" => JointKind::Prismatic,
                "free" => {
                    return Err(RobotError::FloatingBase {
                        element: el.label(),
                        reason: "a free joint".to_string(),
                    })
                }
                other => {
                    return Err(RobotError::UnsupportedJointType {
                        joint: joint_name,
                        kind: other.to_string(),
                    })
                }
            };
            let anchor = Vector3::from(ja.array::<3>("pos")?.unwrap_or([0.0; 3]));
            ja.bounded("pos", anchor.as_slice(), MAX_LENGTH, "a length")?;
            let axis = Vector3::from(ja.array::<3>("axis")?.unwrap_or([0.0, 0.0, 1.0]));
            ja.bounded("axis", axis.as_slice(), MAX_LENGTH, "an axis entry")?;
            let Some(axis) = Unit::try_new(axis, 0.0) else {
                return Err(RobotError::ZeroAxis { joint: joint_name });
            };
            let to_unit = |v: f64| {
                if kind == JointKind::Revolute {
                    self.angle(v)
                } else {
                    v
                }
            };
            let reference = to_unit(ja.number("ref")?.unwrap_or(0.0));
            ja.bounded("ref", &[reference], MAX_LENGTH.max(MAX_ANGLE), "a position")?;
            let range = ja.array::<2>("range")?;
            let limited = match ja.text("limited") {
                Some(v) if v != "auto" => boolean(&ja, "limited", v)?,
                _ => self.compiler.autolimits && range.is_some(),
            };
            let (kind, lower, upper) = match (limited, range) {
                (true, Some([lo, hi])) => {
                    let (lo, hi) = (to_unit(lo), to_unit(hi));
                    if lo > hi {
                        return Err(RobotError::InvalidLimits {
                            joint: joint_name,
                            lower: lo,
                            upper: hi,
                        });
                    }
                    (kind, lo, hi)
                }
                (true, None) => {
                    return Err(ja.invalid("limited", "true", "a limited joint needs a range"));
                }
                (false, _) if kind == JointKind::Revolute => {
                    (JointKind::Continuous, f64::NEG_INFINITY, f64::INFINITY)
                }
                (false, _) => (kind, f64::NEG_INFINITY, f64::INFINITY),
            };
            let nonnegative = |attr: &str| -> Result<f64, RobotError> {
                let v = ja.nonnegative(attr)?;
                ja.bounded(
                    attr,
                    &[v],
                    crate::load::MAX_MASS * MAX_LENGTH * MAX_LENGTH,
                    "a value",
                )?;
                Ok(v)
            };
            let armature = nonnegative("armature")?;
            let damping = nonnegative("damping")?;
            let friction = nonnegative("frictionloss")?;
            if ja.number("stiffness")?.unwrap_or(0.0) != 0.0 {
                self.spec.warnings.push(LoadWarning {
                    element: el.label(),
                    message: "the joint spring (stiffness) is not modelled".to_string(),
                });
            }
            let mut effort = self.efforts.get(&joint_name).copied().unwrap_or(0.0);
            if let Some([lo, hi]) = ja.array::<2>("actuatorfrcrange")? {
                let limited = match ja.text("actuatorfrclimited") {
                    Some(v) if v != "auto" => boolean(&ja, "actuatorfrclimited", v)?,
                    _ => self.compiler.autolimits,
                };
                if limited {
                    effort = lo.abs().max(hi.abs());
                }
            }
            let motion_back = if kind == JointKind::Prismatic {
                Transform::translation(axis.into_inner() * -reference)
            } else {
                Transform::rotation(&axis, -reference)
            };
            let origin = pending
                .compose(&Transform::translation(anchor))
                .compose(&motion_back);
            let last = k + 1 == joints.len();
            let child = if last && anchor == Vector3::zeros() {
                name.clone()
            } else {
                let link = format!("{name}/{joint_name}");
                self.spec.links.push(LinkSpec {
                    name: link.clone(),
                    inertia: SpatialInertia::zero(),
                    frame: false,
                });
                link
            };
            self.spec.joints.push(JointSpec {
                name: joint_name,
                kind: Some(kind),
                parent: previous.clone(),
                child: child.clone(),
                origin,
                axis,
                limits: JointLimits {
                    lower,
                    upper,
                    velocity: 0.0,
                    effort,
                },
                damping,
                friction,
                armature,
            });
            previous = child;
            pending = Transform::translation(-anchor);
        }
        if previous == name {
            self.spec.links.push(LinkSpec {
                name: name.clone(),
                inertia,
                frame: true,
            });
        } else {
            self.fixed(&previous, &name, pending, true);
            if let Some(link) = self.spec.links.last_mut() {
                link.inertia = inertia;
            }
        }
        self.read_contents(body, &name, &childclass, stack)
    }

    /// The body's inertia from its `<inertial>` or its geoms, as the compiler says.
    fn body_inertia(
        &mut self,
        body: &Element,
        label: &str,
        childclass: &str,
    ) -> Result<SpatialInertia, RobotError> {
        let inertial = body.child("inertial");
        let from_geoms = match (self.compiler.inertia_from_geom, inertial) {
            (InertiaFromGeom::Always, _) | (InertiaFromGeom::Auto, None) => true,
            (InertiaFromGeom::Never, _) | (InertiaFromGeom::Auto, Some(_)) => false,
        };
        if !from_geoms {
            let Some(el) = inertial else {
                return Ok(SpatialInertia::zero());
            };
            let el = self.with_defaults(el, childclass)?;
            let a = Attributes::new(&el, el.label_in(label));
            if a.text("fullinertia").is_some() {
                if let Some(k) = ["quat", "euler", "axisangle", "xyaxes", "zaxis"]
                    .into_iter()
                    .find(|k| a.text(k).is_some())
                {
                    // As MuJoCo: a full tensor is given in the body frame.
                    return Err(a.invalid(
                        k,
                        a.text(k).unwrap_or_default(),
                        "fullinertia takes no orientation",
                    ));
                }
            }
            let frame = self.frame(&a)?;
            let mass = a
                .number("mass")?
                .ok_or_else(|| RobotError::MissingAttribute {
                    element: a.label.clone(),
                    attribute: "mass".to_string(),
                })?;
            let tensor = match (a.array::<3>("diaginertia")?, a.array::<6>("fullinertia")?) {
                (Some(d), None) => Matrix3::from_diagonal(&Vector3::from(d)),
                (None, Some(f)) => {
                    Matrix3::new(f[0], f[3], f[4], f[3], f[1], f[5], f[4], f[5], f[2])
                }
                (Some(_), Some(_)) => {
                    return Err(a.invalid(
                        "fullinertia",
                        a.text("fullinertia").unwrap_or_default(),
                        "give diaginertia or fullinertia, not both",
                    ))
                }
                (None, None) => {
                    return Err(RobotError::MissingAttribute {
                        element: a.label.clone(),
                        attribute: "diaginertia".to_string(),
                    })
                }
            };
            let tensor = frame.rot * tensor * frame.rot.transpose();
            let mut warnings = std::mem::take(&mut self.spec.warnings);
            let result = checked_inertia(
                &a.label,
                mass,
                frame.pos,
                tensor,
                self.options,
                &mut warnings,
            );
            self.spec.warnings = warnings;
            return result;
        }
        let mut total = SpatialInertia::zero();
        for el in body.children_named("geom") {
            let geom = self.with_defaults(el, childclass)?;
            let glabel = el.label_in(label);
            let a = Attributes::new(&geom, glabel.clone());
            let (mass, com, tensor) = match self.geom_inertia(&a)? {
                Some(g) => g,
                None => continue,
            };
            let mut warnings = std::mem::take(&mut self.spec.warnings);
            let part = checked_inertia(&glabel, mass, com, tensor, self.options, &mut warnings);
            self.spec.warnings = warnings;
            total = total.add(&part?);
        }
        Ok(total)
    }

    /// A geom's mass, centre and rotational inertia about its centre (body frame);
    /// `None` for a geom without volume (a plane).
    fn geom_inertia(&self, a: &Attributes<'_>) -> Result<Option<GeomInertia>, RobotError> {
        let kind = a.text("type").unwrap_or("sphere");
        let size = a.numbers("size")?.unwrap_or_default();
        a.bounded("size", &size, MAX_LENGTH, "a length")?;
        let need = |n: usize| -> Result<(), RobotError> {
            if size.len() < n || size[..n].iter().any(|s| *s < 0.0) {
                return Err(a.invalid(
                    "size",
                    a.text("size").unwrap_or_default(),
                    format!("a {kind} needs {n} sizes >= 0"),
                ));
            }
            Ok(())
        };
        let (frame, half_length) = match a.array::<6>("fromto")? {
            Some(ft) if matches!(kind, "capsule" | "cylinder") => {
                a.bounded("fromto", &ft, MAX_LENGTH, "a length")?;
                let from = Vector3::new(ft[0], ft[1], ft[2]);
                let to = Vector3::new(ft[3], ft[4], ft[5]);
                let d = to - from;
                let rot = z_to(&d).unwrap_or_else(Matrix3::identity);
                (Transform::new(rot, (from + to) * 0.5), Some(d.norm() * 0.5))
            }
            Some(_) => {
                return Err(a.invalid(
                    "fromto",
                    a.text("fromto").unwrap_or_default(),
                    format!("fromto is read for capsules and cylinders, not a {kind}"),
                ))
            }
            None => (self.frame(a)?, None),
        };
        // Volume and the principal moments per unit mass about the centre.
        let (volume, moments) = match kind {
            "plane" => return Ok(None),
            "sphere" => {
                need(1)?;
                let r = size[0];
                (4.0 / 3.0 * PI * r.powi(3), Vector3::repeat(0.4 * r * r))
            }
            "capsule" | "cylinder" => {
                let h = match half_length {
                    Some(h) => {
                        need(1)?;
                        h
                    }
                    None => {
                        need(2)?;
                        size[1]
                    }
                };
                let r = size[0];
                if kind == "cylinder" {
                    let v = PI * r * r * 2.0 * h;
                    let lateral = (3.0 * r * r + 4.0 * h * h) / 12.0;
                    (v, Vector3::new(lateral, lateral, 0.5 * r * r))
                } else {
                    // A cylinder of length 2h and two hemispherical caps; per unit of the
                    // total mass (the caps' centres at 3r/8 beyond the cylinder's ends).
                    let vc = PI * r * r * 2.0 * h;
                    let vs = 4.0 / 3.0 * PI * r.powi(3);
                    let v = vc + vs;
                    let (mc, ms) = (vc / v, vs / v);
                    let length = 2.0 * h;
                    let lateral = mc * (3.0 * r * r + length * length) / 12.0
                        + ms * (0.4 * r * r + length * length / 4.0 + 3.0 * length * r / 8.0);
                    let axial = mc * 0.5 * r * r + ms * 0.4 * r * r;
                    (v, Vector3::new(lateral, lateral, axial))
                }
            }
            "box" => {
                need(3)?;
                let (x, y, z) = (size[0], size[1], size[2]);
                (8.0 * x * y * z, Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) / 3.0)
            }
            "ellipsoid" => {
                need(3)?;
                let (x, y, z) = (size[0], size[1], size[2]);
                (4.0 / 3.0 * PI * x * y * z, Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) / 5.0)
            }
            "mesh" | "hfield" | "sdf" => {
                return Err(RobotError::InvalidElement {
                    element: a.label.clone(),
                    reason: format!(
                        "the inertia of a {kind} geom is not derived (its file is not read): give the body an <inertial>"
                    ),
                })
            }
            other => return Err(a.invalid("type", other, "not a geom type")),
        };
        let mass = match a.number("mass")? {
            Some(m) => m,
            None => {
                let density = a.number("density")?.unwrap_or(DEFAULT_DENSITY);
                if density < 0.0 {
                    return Err(a.invalid(
                        "density",
                        a.text("density").unwrap_or_default(),
                        "must be >= 0",
                    ));
                }
                density * volume
            }
        };
        let tensor = frame.rot * Matrix3::from_diagonal(&(moments * mass)) * frame.rot.transpose();
        Ok(Some((mass, frame.pos, tensor)))
    }
}

/// The element's `name`, or one made from its kind and line for an unnamed element.
fn site_or_body_name(el: &Element, kind: &str) -> String {
    match el.attribute("name") {
        Some(name) => name.to_string(),
        None => format!("{kind}@line{}", el.line),
    }
}

fn boolean(a: &Attributes<'_>, name: &str, v: &str) -> Result<bool, RobotError> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        other => Err(a.invalid(name, other, "must be true or false")),
    }
}

/// The smallest rotation taking the z axis to `z` (MuJoCo's `zaxis` and `fromto`).
fn z_to(z: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let z = Unit::try_new(*z, 0.0)?;
    let rot = UnitQuaternion::rotation_between(&Vector3::z(), &z)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
    Some(rot.to_rotation_matrix().into_inner())
}
