//! Small robots against their textbook closed forms: a pendulum, a two-link planar arm,
//! a prismatic joint under gravity, and fixed joints merged into an equivalent body.

mod common;

use invariance_robot::{Model, Workspace};
use nalgebra::{DVector, Matrix3, Rotation3, Vector3};

/// One revolute joint about y; the link's centre of mass is `l` along x.
fn pendulum(m: f64, l: f64, iyy: f64) -> Model {
    Model::from_urdf_str(&format!(
        r#"<robot name="pendulum">
          <link name="base"/>
          <link name="rod"><inertial><origin xyz="{l} 0 0"/><mass value="{m}"/>
            <inertia ixx="0.002" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{iyy}"/></inertial></link>
          <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/></joint>
        </robot>"#
    ))
    .unwrap()
}

#[test]
fn pendulum_matches_its_closed_form() {
    let (m, l, iyy, g) = (1.7, 0.45, 0.03, 9.81);
    let model = pendulum(m, l, iyy);
    assert!(model.joints()[0].limits.lower.is_infinite());
    let mut ws = Workspace::new(&model);
    let mut tau = [0.0];
    for &(theta, omega, alpha) in &[(0.0, 0.0, 0.0), (0.7, -1.3, 2.0), (-2.4, 3.1, -0.5)] {
        ws.update(&model, &[theta], &[omega]).unwrap();
        let inertia = iyy + m * l * l;
        // Rotating by θ about y takes x to (cos θ, 0, −sin θ): height −l sin θ,
        // V = −m g l sin θ, g(θ) = dV/dθ = −m g l cos θ; no Coriolis term for one joint.
        let gravity = -m * g * l * theta.cos();
        assert!((ws.mass_matrix().unwrap()[(0, 0)] - inertia).abs() < 1e-14);
        assert!((ws.bias().unwrap()[0] - gravity).abs() < 1e-13);
        ws.inverse_dynamics(&model, &[alpha], &mut tau).unwrap();
        assert!((tau[0] - (inertia * alpha + gravity)).abs() < 1e-13);
        let mut qdd = [0.0];
        ws.forward_dynamics(&[0.0], &mut qdd).unwrap();
        assert!((qdd[0] + gravity / inertia).abs() < 1e-13);
    }
}

struct Arm {
    m1: f64,
    m2: f64,
    l1: f64,
    lc1: f64,
    lc2: f64,
    i1: f64,
    i2: f64,
}

/// Two revolute joints about z in the x-y plane; gravity is set along −y.
fn planar_arm(a: &Arm) -> Model {
    let mut model = Model::from_urdf_str(&format!(
        r#"<robot name="planar">
          <link name="base"/>
          <link name="upper"><inertial><origin xyz="{lc1} 0 0"/><mass value="{m1}"/>
            <inertia ixx="0.001" ixy="0" ixz="0" iyy="{i1}" iyz="0" izz="{i1}"/></inertial></link>
          <link name="fore"><inertial><origin xyz="{lc2} 0 0"/><mass value="{m2}"/>
            <inertia ixx="0.001" ixy="0" ixz="0" iyy="{i2}" iyz="0" izz="{i2}"/></inertial></link>
          <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
            <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
          <joint name="elbow" type="revolute"><origin xyz="{l1} 0 0"/><parent link="upper"/><child link="fore"/>
            <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
        </robot>"#,
        lc1 = a.lc1,
        m1 = a.m1,
        i1 = a.i1,
        lc2 = a.lc2,
        m2 = a.m2,
        i2 = a.i2,
        l1 = a.l1
    ))
    .unwrap();
    model.set_gravity(Vector3::new(0.0, -9.81, 0.0)).unwrap();
    model
}

#[test]
fn two_link_planar_arm_matches_its_closed_form() {
    let a = Arm {
        m1: 2.0,
        m2: 1.3,
        l1: 0.6,
        lc1: 0.25,
        lc2: 0.2,
        i1: 0.05,
        i2: 0.02,
    };
    let g = 9.81;
    let model = planar_arm(&a);
    let mut ws = Workspace::new(&model);
    let mut gravity_only = [0.0; 2];
    for &(q1, q2, v1, v2) in &[
        (0.3, -0.8, 1.2, -0.7),
        (-1.9, 2.2, -2.0, 1.5),
        (0.0, 0.0, 0.4, 0.9),
    ] {
        ws.update(&model, &[q1, q2], &[v1, v2]).unwrap();
        // Spong, Hutchinson, Vidyasagar, "Robot Modeling and Control", §7.4.
        let m11 = a.m1 * a.lc1 * a.lc1
            + a.m2 * (a.l1 * a.l1 + a.lc2 * a.lc2 + 2.0 * a.l1 * a.lc2 * q2.cos())
            + a.i1
            + a.i2;
        let m12 = a.m2 * (a.lc2 * a.lc2 + a.l1 * a.lc2 * q2.cos()) + a.i2;
        let m22 = a.m2 * a.lc2 * a.lc2 + a.i2;
        let h = -a.m2 * a.l1 * a.lc2 * q2.sin();
        let c1 = h * (2.0 * v1 * v2 + v2 * v2);
        let c2 = -h * v1 * v1;
        let g1 = (a.m1 * a.lc1 + a.m2 * a.l1) * g * q1.cos() + a.m2 * a.lc2 * g * (q1 + q2).cos();
        let g2 = a.m2 * a.lc2 * g * (q1 + q2).cos();
        let m = ws.mass_matrix().unwrap();
        assert!((m[(0, 0)] - m11).abs() < 1e-14 && (m[(0, 1)] - m12).abs() < 1e-14);
        assert!((m[(1, 0)] - m12).abs() < 1e-14 && (m[(1, 1)] - m22).abs() < 1e-14);
        ws.gravity_torques(&model, &mut gravity_only).unwrap();
        assert!((gravity_only[0] - g1).abs() < 1e-13 && (gravity_only[1] - g2).abs() < 1e-13);
        let bias = ws.bias().unwrap();
        assert!(
            (bias[0] - (c1 + g1)).abs() < 1e-13,
            "{} vs {}",
            bias[0],
            c1 + g1
        );
        assert!(
            (bias[1] - (c2 + g2)).abs() < 1e-13,
            "{} vs {}",
            bias[1],
            c2 + g2
        );
        // The tip at l1 + (fore link) 0.3: its Jacobian in closed form.
        let fore = model.frame_id("fore").unwrap();
        let mut j = nalgebra::Matrix6xX::zeros(2);
        ws.point_jacobian(&model, fore, &Vector3::new(0.3, 0.0, 0.0), &mut j)
            .unwrap();
        let (s1, c1_, s12, c12) = (q1.sin(), q1.cos(), (q1 + q2).sin(), (q1 + q2).cos());
        let expected = [
            [-a.l1 * s1 - 0.3 * s12, -0.3 * s12],
            [a.l1 * c1_ + 0.3 * c12, 0.3 * c12],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [1.0, 1.0],
        ];
        for (r, row) in expected.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                assert!((j[(r, c)] - value).abs() < 1e-14, "J[{r},{c}]");
            }
        }
    }
}

#[test]
fn prismatic_joint_lifts_the_whole_mass() {
    let model = Model::from_urdf_str(
        r#"<robot name="lift">
          <link name="base"/>
          <link name="carriage"><inertial><origin xyz="0.1 0.2 0.3"/><mass value="4"/>
            <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
          <joint name="z" type="prismatic"><origin xyz="0 0 0.5" rpy="0.3 0 0"/><parent link="base"/><child link="carriage"/>
            <axis xyz="0 0 2"/><limit lower="0" upper="1" effort="100" velocity="0.5"/></joint>
        </robot>"#,
    )
    .unwrap();
    let mut ws = Workspace::new(&model);
    ws.update(&model, &[0.4], &[0.7]).unwrap();
    // The axis is z tilted by roll 0.3: gravity's component along it is 9.81 cos 0.3.
    assert!((ws.mass_matrix().unwrap()[(0, 0)] - 4.0).abs() < 1e-14);
    assert!((ws.bias().unwrap()[0] - 4.0 * 9.81 * 0.3f64.cos()).abs() < 1e-13);
    let pose = ws
        .frame_pose(&model, model.frame_id("carriage").unwrap())
        .unwrap();
    assert!(
        (pose.pos - Vector3::new(0.0, -0.4 * 0.3f64.sin(), 0.5 + 0.4 * 0.3f64.cos())).norm()
            < 1e-14
    );
}

fn inertia_xml(m: f64, xyz: [f64; 3], rpy: [f64; 3], diag: [f64; 3]) -> String {
    format!(
        r#"<inertial><origin xyz="{} {} {}" rpy="{} {} {}"/><mass value="{m}"/><inertia ixx="{}" ixy="0" ixz="0" iyy="{}" iyz="0" izz="{}"/></inertial>"#,
        xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2], diag[0], diag[1], diag[2]
    )
}

#[test]
fn merged_fixed_joints_equal_one_equivalent_body() {
    // Link "arm" carries, through a fixed joint, a "block" whose inertia frame is rotated;
    // the second revolute joint hangs off the block. The equivalent single body is built
    // by hand: combined mass, centre of mass, and the parallel-axis theorem.
    let (ma, ca, da) = (1.5, [0.2, 0.05, -0.1], [0.02, 0.03, 0.04]);
    let (mb, cb, db, rb) = (0.8, [0.0, 0.1, 0.05], [0.01, 0.015, 0.02], [0.4, -0.2, 0.9]);
    let fixed_xyz = [0.3, -0.1, 0.2];
    let fixed_rpy = [0.5, 0.3, -0.7];
    let tail = r#"<link name="tip"><inertial><origin xyz="0.1 0 0"/><mass value="0.6"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/></inertial></link>"#;
    let j1 = r#"<joint name="j1" type="revolute"><origin xyz="0 0 0.3"/><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>"#;
    let merged = Model::from_urdf_str(&format!(
        r#"<robot name="merged"><link name="base"/>
          <link name="arm">{}</link><link name="block">{}</link>{tail}{j1}
          <joint name="weld" type="fixed"><origin xyz="{} {} {}" rpy="{} {} {}"/><parent link="arm"/><child link="block"/></joint>
          <joint name="j2" type="revolute"><origin xyz="0.1 0.2 0"/><parent link="block"/><child link="tip"/><axis xyz="1 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#,
        inertia_xml(ma, ca, [0.0; 3], da),
        inertia_xml(mb, cb, rb, db),
        fixed_xyz[0], fixed_xyz[1], fixed_xyz[2], fixed_rpy[0], fixed_rpy[1], fixed_rpy[2]
    ))
    .unwrap();

    // The block's frame in the arm's frame, and the block's inertia in the arm's frame.
    let r_fixed =
        Rotation3::from_euler_angles(fixed_rpy[0], fixed_rpy[1], fixed_rpy[2]).into_inner();
    let p_fixed = Vector3::from(fixed_xyz);
    let r_inertia = r_fixed * Rotation3::from_euler_angles(rb[0], rb[1], rb[2]).into_inner();
    let cb_arm = p_fixed + r_fixed * Vector3::from(cb);
    let ib_arm = r_inertia * Matrix3::from_diagonal(&Vector3::from(db)) * r_inertia.transpose();
    let ia = Matrix3::from_diagonal(&Vector3::from(da));
    let m = ma + mb;
    let c = (Vector3::from(ca) * ma + cb_arm * mb) / m;
    let shift =
        |mass: f64, d: Vector3<f64>| (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * mass;
    let i_c = ia + shift(ma, Vector3::from(ca) - c) + ib_arm + shift(mb, cb_arm - c);
    // j2's origin composed with the weld: a rotated joint frame, so write it with rpy.
    let j2_pos = p_fixed + r_fixed * Vector3::new(0.1, 0.2, 0.0);
    let single = Model::from_urdf_str(&format!(
        r#"<robot name="single"><link name="base"/>
          <link name="arm"><inertial><origin xyz="{} {} {}"/><mass value="{m}"/>
            <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>{tail}{j1}
          <joint name="j2" type="revolute"><origin xyz="{} {} {}" rpy="{} {} {}"/><parent link="arm"/><child link="tip"/><axis xyz="1 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>"#,
        c.x, c.y, c.z,
        i_c[(0, 0)], i_c[(0, 1)], i_c[(0, 2)], i_c[(1, 1)], i_c[(1, 2)], i_c[(2, 2)],
        j2_pos.x, j2_pos.y, j2_pos.z, fixed_rpy[0], fixed_rpy[1], fixed_rpy[2]
    ))
    .unwrap();

    assert_eq!(merged.dof(), 2);
    assert_eq!(merged.bodies().len(), 3);
    assert!((merged.bodies()[1].inertia.mass - m).abs() < 1e-15);
    let block = merged.frame(merged.frame_id("block").unwrap()).unwrap();
    assert_eq!(block.body, 1);
    assert!((block.placement.pos - p_fixed).norm() < 1e-15);

    let mut wm = Workspace::new(&merged);
    let mut ws = Workspace::new(&single);
    let mut rng = common::Rng::new(11);
    for _ in 0..20 {
        let q = rng.vector(2, 3.0);
        let qd = rng.vector(2, 2.0);
        wm.update(&merged, &q, &qd).unwrap();
        ws.update(&single, &q, &qd).unwrap();
        let dm = wm.mass_matrix().unwrap() - ws.mass_matrix().unwrap();
        assert!(dm.amax() < 1e-13, "{dm}");
        let db: DVector<f64> = wm.bias().unwrap() - ws.bias().unwrap();
        assert!(db.amax() < 1e-12, "{db}");
        let tip_m = wm
            .frame_pose(&merged, merged.frame_id("tip").unwrap())
            .unwrap();
        let tip_s = ws
            .frame_pose(&single, single.frame_id("tip").unwrap())
            .unwrap();
        assert!((tip_m.pos - tip_s.pos).norm() < 1e-14 && (tip_m.rot - tip_s.rot).amax() < 1e-14);
    }
}
