//! `invctl robot FILE`: what a user checks first about a robot file (URDF, or MJCF for
//! a `.xml` or `.mjcf` file) — the joints and their tree, and at one configuration the
//! link frames, the tool point's Jacobian, `M(q)`, the gravity torques and the bias
//! `c(q, q') + g(q)`, as tables or JSON. `--lock NAME=VALUE` holds joints fixed; the
//! loader's warnings go to standard error.

use anyhow::{anyhow, Result};
use clap::Args;
use invariance_robot::{LoadOptions, Model, Transform, Workspace};
use nalgebra::{DMatrix, Matrix6xX, Rotation3, Vector3};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

/// Arguments of `invctl robot`.
#[derive(Args, Debug)]
pub struct RobotArgs {
    /// The robot file: URDF, or MJCF when it ends in .xml or .mjcf.
    pub file: PathBuf,
    /// Hold a joint at a position (rad or m), NAME=VALUE; repeat for more joints.
    #[arg(long = "lock", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub lock: Vec<String>,
    /// Load a file whose inertia tensors are not positive definite (with a warning).
    #[arg(long)]
    pub accept_nonphysical_inertia: bool,
    /// Joint positions, comma-separated, one per moving joint (default: zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Joint velocities, comma-separated (default: zeros).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// The link whose frame origin is the tool point (default: the last link of the chain).
    #[arg(long)]
    pub tool: Option<String>,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

fn parse_vector(what: &str, text: Option<&str>, n: usize) -> Result<Vec<f64>> {
    let Some(text) = text else {
        return Ok(vec![0.0; n]);
    };
    let values = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| anyhow!("--{what}: {s:?} is not a finite number"))
        })
        .collect::<Result<Vec<f64>>>()?;
    if values.len() != n {
        return Err(anyhow!(
            "--{what}: the robot has {n} moving joints, got {} values",
            values.len()
        ));
    }
    Ok(values)
}

fn parse_lock(text: &str) -> Result<(String, f64)> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--lock: {text:?} is not NAME=VALUE"))?;
    let value = value
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| anyhow!("--lock: {value:?} is not a finite number"))?;
    Ok((name.trim().to_string(), value))
}

/// Everything the command reports, computed once for both output formats.
struct Report {
    model: Model,
    warnings: Vec<String>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tool: String,
    poses: Vec<(String, Transform)>,
    jacobian: Matrix6xX<f64>,
    mass: DMatrix<f64>,
    gravity: Vec<f64>,
    bias: Vec<f64>,
}

fn compute(args: &RobotArgs) -> Result<Report> {
    let file = args.file.display();
    let options = LoadOptions {
        locked: args
            .lock
            .iter()
            .map(|l| parse_lock(l))
            .collect::<Result<_>>()?,
        accept_nonphysical_inertia: args.accept_nonphysical_inertia,
        ..LoadOptions::default()
    };
    let mjcf = matches!(
        args.file.extension().and_then(|e| e.to_str()),
        Some("xml" | "mjcf")
    );
    let loaded = if mjcf {
        Model::load_mjcf_file(&args.file, &options)
    } else {
        Model::load_urdf_file(&args.file, &options)
    }
    .map_err(|e| anyhow!("{file}: {e}"))?;
    let warnings: Vec<String> = loaded
        .warnings
        .iter()
        .map(|w| format!("{file}: warning: {w}"))
        .collect();
    let model = loaded.model;
    let n = model.dof();
    let q = parse_vector("q", args.q.as_deref(), n)?;
    let qd = parse_vector("qd", args.qd.as_deref(), n)?;
    let tool = match &args.tool {
        Some(name) => model.frame_id(name).map_err(|e| anyhow!("--tool: {e}"))?,
        None => model.default_tool(),
    };
    let mut ws = Workspace::new(&model);
    ws.update(&model, &q, &qd).map_err(|e| anyhow!("{e}"))?;
    let mut poses = Vec::new();
    for (i, frame) in model.frames().iter().enumerate() {
        let id = model.frame_id(&frame.name).map_err(|e| anyhow!("{e}"))?;
        debug_assert_eq!(id.index(), i);
        poses.push((
            frame.name.clone(),
            ws.frame_pose(&model, id).map_err(|e| anyhow!("{e}"))?,
        ));
    }
    let mut jacobian = Matrix6xX::zeros(n);
    ws.point_jacobian(&model, tool, &Vector3::zeros(), &mut jacobian)
        .map_err(|e| anyhow!("{e}"))?;
    let mut gravity = vec![0.0; n];
    ws.gravity_torques(&model, &mut gravity)
        .map_err(|e| anyhow!("{e}"))?;
    let mass = ws.mass_matrix().map_err(|e| anyhow!("{e}"))?.clone();
    let bias = ws.bias().map_err(|e| anyhow!("{e}"))?.as_slice().to_vec();
    let tool = model.frame(tool).map_err(|e| anyhow!("{e}"))?.name.clone();
    Ok(Report {
        model,
        warnings,
        q,
        qd,
        tool,
        poses,
        jacobian,
        mass,
        gravity,
        bias,
    })
}

/// Runs `invctl robot`.
pub fn run(args: &RobotArgs) -> Result<()> {
    let report = compute(args)?;
    for w in &report.warnings {
        eprintln!("{w}");
    }
    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&to_json(&report))?;
        s.push('\n');
        s
    } else {
        tables(&report)
    };
    // A closed pipe (`invctl robot ... | head`) is no error worth a panic.
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    Ok(())
}

fn rpy(t: &Transform) -> (f64, f64, f64) {
    Rotation3::from_matrix_unchecked(t.rot).euler_angles()
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn matrix_rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

fn to_json(r: &Report) -> Value {
    let m = &r.model;
    let joints: Vec<Value> = m
        .joints()
        .iter()
        .map(|j| {
            json!({
                "name": j.name,
                "type": j.kind.urdf_name(),
                "parent": j.parent_link,
                "child": j.child_link,
                "parent_joint": m.joints().get(j.parent_body.wrapping_sub(1)).map(|p| p.name.clone()),
                "axis": j.axis.as_slice(),
                "lower": finite_or_null(j.limits.lower),
                "upper": finite_or_null(j.limits.upper),
                "velocity_limit": j.limits.velocity,
                "effort_limit": j.limits.effort,
                "damping": j.damping,
                "friction": j.friction,
                "armature": j.armature,
            })
        })
        .collect();
    let links: Vec<Value> = m
        .frames()
        .iter()
        .map(|f| json!({"name": f.name, "body": f.body, "mass": f.mass}))
        .collect();
    let poses: Vec<Value> = r
        .poses
        .iter()
        .map(|(name, t)| {
            let (roll, pitch, yaw) = rpy(t);
            json!({
                "link": name,
                "position": t.pos.as_slice(),
                "rpy": [roll, pitch, yaw],
                "rotation": (0..3).map(|i| (0..3).map(|k| t.rot[(i, k)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            })
        })
        .collect();
    let jac: Vec<Vec<f64>> = (0..6)
        .map(|row| (0..m.dof()).map(|c| r.jacobian[(row, c)]).collect())
        .collect();
    json!({
        "robot": m.name(),
        "dof": m.dof(),
        "total_mass": m.total_mass(),
        "moving_mass": m.moving_mass(),
        "gravity": m.gravity().as_slice(),
        "joints": joints,
        "locked": m.locked_joints().iter().map(|(n, v)| json!({"name": n, "position": v})).collect::<Vec<_>>(),
        "warnings": r.warnings,
        "links": links,
        "q": r.q,
        "qd": r.qd,
        "frame_poses": poses,
        "tool": r.tool,
        "tool_jacobian": jac,
        "mass_matrix": matrix_rows(&r.mass),
        "gravity_torques": r.gravity,
        "bias": r.bias,
    })
}

fn limit(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.4}")
    } else {
        "none".to_string()
    }
}

fn row(label: &str, values: impl IntoIterator<Item = f64>) -> String {
    let mut s = format!("  {label:<8}");
    for v in values {
        let _ = write!(s, " {v:>11.5}");
    }
    s.push('\n');
    s
}

fn tables(r: &Report) -> String {
    let m = &r.model;
    let n = m.dof();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "robot {}: {n} moving joints, total mass {:.4} kg ({:.4} kg moving), gravity {:?}",
        m.name(),
        m.total_mass(),
        m.moving_mass(),
        m.gravity().as_slice()
    );
    if !m.locked_joints().is_empty() {
        let locked: Vec<String> = m
            .locked_joints()
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        let _ = writeln!(s, "locked joints: {}", locked.join(", "));
    }
    let _ = writeln!(
        s,
        "\njoints (axis in the joint frame; limits rad or m, rad/s or m/s, N m or N; parent -> child links, the parent joint in brackets where the tree branches):"
    );
    let _ = writeln!(
        s,
        "  {:<3} {:<22} {:<10} {:<24} {:>9} {:>9} {:>8} {:>8}  parent -> child",
        "#", "name", "type", "axis", "lower", "upper", "vel", "effort"
    );
    for (i, j) in m.joints().iter().enumerate() {
        let a = j.axis;
        let parent = if j.parent_body == i {
            String::new()
        } else if j.parent_body == 0 {
            " [base]".to_string()
        } else {
            format!(" [{}]", m.joints()[j.parent_body - 1].name)
        };
        let _ = writeln!(
            s,
            "  {:<3} {:<22} {:<10} {:<24} {:>9} {:>9} {:>8.4} {:>8.4}  {} -> {}{}",
            i + 1,
            j.name,
            j.kind.urdf_name(),
            format!("({:.3}, {:.3}, {:.3})", a.x, a.y, a.z),
            limit(j.limits.lower),
            limit(j.limits.upper),
            j.limits.velocity,
            j.limits.effort,
            j.parent_link,
            j.child_link,
            parent
        );
    }
    let _ = writeln!(
        s,
        "\nlinks (body 0 is the fixed base; links fixed to a body share its number):"
    );
    for f in m.frames() {
        let _ = writeln!(
            s,
            "  {:<26} body {:<3} mass {:>9.4} kg",
            f.name, f.body, f.mass
        );
    }
    let _ = writeln!(s, "\nstate:");
    s.push_str(&row("q", r.q.iter().copied()));
    s.push_str(&row("qd", r.qd.iter().copied()));
    let _ = writeln!(
        s,
        "\nlink frames in the base frame (position m, roll-pitch-yaw rad):"
    );
    for (name, t) in &r.poses {
        let (roll, pitch, yaw) = rpy(t);
        let _ = writeln!(
            s,
            "  {:<26} xyz ({:>9.5}, {:>9.5}, {:>9.5})  rpy ({:>8.5}, {:>8.5}, {:>8.5})",
            name, t.pos.x, t.pos.y, t.pos.z, roll, pitch, yaw
        );
    }
    let _ = writeln!(
        s,
        "\nJacobian of the tool point (origin of {}), base frame, [linear; angular]:",
        r.tool
    );
    for (k, label) in ["vx", "vy", "vz", "wx", "wy", "wz"].iter().enumerate() {
        s.push_str(&row(label, (0..n).map(|c| r.jacobian[(k, c)])));
    }
    let _ = writeln!(s, "\nmass matrix M(q) (kg m^2, kg m, kg):");
    for i in 0..n {
        s.push_str(&row(
            &format!("row {}", i + 1),
            (0..n).map(|c| r.mass[(i, c)]),
        ));
    }
    let _ = writeln!(
        s,
        "\ngravity torques g(q) and bias c(q, qd) + g(q) (N m or N):"
    );
    s.push_str(&row("g", r.gravity.iter().copied()));
    s.push_str(&row("c + g", r.bias.iter().copied()));
    s
}
