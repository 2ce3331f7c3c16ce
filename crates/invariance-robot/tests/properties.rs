//! Properties the Panda's dynamics must have at random states: `M` symmetric positive
//! definite, RNEA equal to `M q'' + c + g`, forward dynamics inverting it, every Jacobian
//! and `J' q'` equal to central differences of forward kinematics.

mod common;

use common::{jacobian_by_differences, jdot_qdot_by_differences, panda, Rng};
use invariance_robot::Workspace;
use nalgebra::{DMatrix, DVector, Matrix6xX, SymmetricEigen, Vector3};

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(1);
    for _ in 0..200 {
        let q = rng.vector(n, 3.0);
        ws.update(&model, &q, &vec![0.0; n]).unwrap();
        let m = ws.mass_matrix().unwrap().clone();
        assert!((&m - m.transpose()).amax() == 0.0);
        let eigen = SymmetricEigen::new(m.clone());
        assert!(eigen.eigenvalues.min() > 1e-3, "{}", eigen.eigenvalues);
        let l = ws.mass_factor().unwrap();
        assert!((l * l.transpose() - &m).amax() < 1e-12 * m.amax());
    }
}

#[test]
fn rnea_equals_m_qdd_plus_bias_and_forward_dynamics_inverts_it() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(2);
    let mut tau = vec![0.0; n];
    let mut qdd_back = vec![0.0; n];
    for _ in 0..200 {
        let q = rng.vector(n, 3.0);
        let qd = rng.vector(n, 2.5);
        let qdd = rng.vector(n, 5.0);
        ws.update(&model, &q, &qd).unwrap();
        ws.inverse_dynamics(&model, &qdd, &mut tau).unwrap();
        let expected =
            ws.mass_matrix().unwrap() * DVector::from_column_slice(&qdd) + ws.bias().unwrap();
        let err = (DVector::from_column_slice(&tau) - &expected).amax();
        assert!(err < 1e-11 * expected.amax().max(1.0), "{err}");
        ws.forward_dynamics(&tau, &mut qdd_back).unwrap();
        let err = (DVector::from_column_slice(&qdd_back) - DVector::from_column_slice(&qdd)).amax();
        assert!(err < 1e-9, "{err}");
    }
}

#[test]
fn bias_splits_into_gravity_and_velocity_terms() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(3);
    let mut g = vec![0.0; n];
    for _ in 0..50 {
        let q = rng.vector(n, 3.0);
        let qd = rng.vector(n, 2.0);
        // c(q, q') is quadratic in q': c(2 q') = 4 c(q').
        ws.update(&model, &q, &qd).unwrap();
        ws.gravity_torques(&model, &mut g).unwrap();
        let g = DVector::from_column_slice(&g);
        let c1 = ws.bias().unwrap() - &g;
        let qd2: Vec<f64> = qd.iter().map(|v| 2.0 * v).collect();
        ws.update(&model, &q, &qd2).unwrap();
        let c2 = ws.bias().unwrap() - &g;
        assert!((c2 - c1 * 4.0).amax() < 1e-10 * (1.0 + g.amax()));
        ws.update(&model, &q, &vec![0.0; n]).unwrap();
        assert!((ws.bias().unwrap() - &g).amax() == 0.0);
        // g(q) is the gradient of the potential energy.
        let h = 1e-6;
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            ws.update_kinematics(&model, &qp, &vec![0.0; n]).unwrap();
            let vp = ws.potential_energy(&model).unwrap();
            ws.update_kinematics(&model, &qm, &vec![0.0; n]).unwrap();
            let vm = ws.potential_energy(&model).unwrap();
            assert!(((vp - vm) / (2.0 * h) - g[k]).abs() < 1e-7, "joint {k}");
        }
    }
}

#[test]
fn mass_matrix_is_the_hessian_of_kinetic_energy() {
    // A second formulation: T(q, q') = ½ q'ᵀ M q' from the body velocities alone, so
    // M_ij = T(e_i + e_j) − T(e_i) − T(e_j) from forward velocity kinematics.
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let q = rng.vector(n, 3.0);
        ws.update(&model, &q, &vec![0.0; n]).unwrap();
        let m = ws.mass_matrix().unwrap().clone();
        let mut energy = |qd: &[f64]| {
            ws.update_kinematics(&model, &q, qd).unwrap();
            ws.kinetic_energy(&model).unwrap()
        };
        let mut from_energy = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                let mut e = vec![0.0; n];
                e[i] += 1.0;
                e[j] += 1.0;
                let mut ei = vec![0.0; n];
                ei[i] = 1.0;
                let mut ej = vec![0.0; n];
                ej[j] = 1.0;
                from_energy[(i, j)] = energy(&e) - energy(&ei) - energy(&ej);
            }
        }
        assert!((from_energy - &m).amax() < 1e-12, "at {q:?}");
    }
}

#[test]
fn jacobians_match_finite_differences_on_every_frame() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(5);
    let mut j = Matrix6xX::zeros(n);
    for _ in 0..10 {
        let q = rng.vector(n, 3.0);
        ws.update_kinematics(&model, &q, &vec![0.0; n]).unwrap();
        for (index, frame) in model.frames().iter().enumerate() {
            let id = model.frame_id(&frame.name).unwrap();
            assert_eq!(id.index(), index);
            let point = Vector3::new(
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
            );
            ws.point_jacobian(&model, id, &point, &mut j).unwrap();
            let fd = jacobian_by_differences(&model, &q, id, &point, 1e-6);
            assert!(
                (&j - &fd).amax() < 1e-8,
                "frame {}: {}",
                frame.name,
                (&j - fd).amax()
            );
        }
    }
}

#[test]
fn jdot_qdot_matches_finite_differences_on_every_frame() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(6);
    for _ in 0..10 {
        let q = rng.vector(n, 3.0);
        let qd = rng.vector(n, 2.0);
        ws.update_kinematics(&model, &q, &qd).unwrap();
        for frame in model.frames() {
            let id = model.frame_id(&frame.name).unwrap();
            let point = Vector3::new(
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
                rng.uniform(-0.1, 0.1),
            );
            let a = ws.point_jdot_qdot(&model, id, &point).unwrap();
            let fd = jdot_qdot_by_differences(&model, &q, &qd, id, &point, 1e-6);
            assert!(
                (a - fd).amax() < 1e-7,
                "frame {}: {}",
                frame.name,
                (a - fd).amax()
            );
            // And the velocity query is J q'.
            let mut j = Matrix6xX::zeros(n);
            ws.point_jacobian(&model, id, &point, &mut j).unwrap();
            let v = ws.point_velocity(&model, id, &point).unwrap();
            assert!((j * DVector::from_column_slice(&qd) - v).amax() < 1e-12);
        }
    }
}

#[test]
fn mass_solves_reuse_the_factor() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng::new(7);
    let q = rng.vector(n, 2.0);
    ws.update(&model, &q, &rng.vector(n, 1.0)).unwrap();
    let m = ws.mass_matrix().unwrap().clone();
    let rhs = DMatrix::from_fn(n, 300, |_, _| rng.uniform(-1.0, 1.0));
    let mut x = rhs.clone();
    ws.solve_mass_in_place(&mut x).unwrap();
    assert!((&m * &x - &rhs).amax() < 1e-12);
    let mut y = rhs.clone();
    ws.solve_factor_in_place(&mut y).unwrap();
    // rhsᵀ M⁻¹ rhs = (L⁻¹ rhs)ᵀ (L⁻¹ rhs)
    assert!((y.transpose() * &y - rhs.transpose() * &x).amax() < 1e-11);
    let mut wrong = DMatrix::zeros(n + 1, 2);
    assert!(ws.solve_mass_in_place(&mut wrong).is_err());
}

#[test]
fn queries_reject_bad_arguments() {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    assert!(ws.mass_matrix().is_err());
    assert!(ws.update(&model, &vec![0.0; n - 1], &vec![0.0; n]).is_err());
    let mut q = vec![0.0; n];
    q[3] = f64::NAN;
    assert!(ws.update(&model, &q, &vec![0.0; n]).is_err());
    ws.update_kinematics(&model, &vec![0.0; n], &vec![0.0; n])
        .unwrap();
    assert!(ws.bias().is_err(), "kinematics alone computes no dynamics");
    let mut j = Matrix6xX::zeros(n - 1);
    assert!(ws
        .point_jacobian(&model, model.default_tool(), &Vector3::zeros(), &mut j)
        .is_err());
    ws.update(&model, &vec![0.0; n], &vec![0.0; n]).unwrap();
    let mut qdd = vec![0.0; n];
    assert!(ws.forward_dynamics(&[f64::INFINITY; 7], &mut qdd).is_err());
    assert!(model.frame_id("no_such_link").is_err());
}

/// A serial chain of `n` revolute links, for solves longer than the Panda's.
fn chain(n: usize) -> invariance_robot::Model {
    let mut body = String::from(
        r#"<link name="l0"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#,
    );
    for i in 1..=n {
        let axis = ["1 0 0", "0 1 0", "0 0 1"][i % 3];
        body += &format!(
            r#"<link name="l{i}"><inertial><origin xyz="0.1 0 0"/><mass value="{m}"/><inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0" ixz="0" iyz="0"/></inertial></link>
<joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/><origin xyz="0.2 0 0"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>"#,
            m = 1.0 + 0.1 * i as f64,
            p = i - 1,
        );
    }
    invariance_robot::Model::from_urdf_str(&format!(r#"<robot name="chain">{body}</robot>"#))
        .unwrap()
}

#[test]
fn slice_mass_solves_are_the_generic_solves_bit_for_bit() {
    // solve_mass_columns promises the rounding of solve_mass_in_place: the Panda
    // (n = 7, every dot product shorter than nalgebra's blocks of eight) and chains
    // whose back substitution runs one and two blocks of eight and a remainder.
    let mut rng = Rng::new(11);
    for model in [panda(), chain(9), chain(17)] {
        let n = model.dof();
        let mut ws = Workspace::new(&model);
        let mut columns = vec![0.0; 3 * n];
        assert!(ws.solve_mass_columns(&mut columns).is_err(), "no state yet");
        for _ in 0..20 {
            ws.update(&model, &rng.vector(n, 2.0), &rng.vector(n, 1.0))
                .unwrap();
            let rhs = DMatrix::from_fn(n, 3, |_, _| rng.uniform(-10.0, 10.0));
            let mut generic = rhs.clone();
            ws.solve_mass_in_place(&mut generic).unwrap();
            columns.copy_from_slice(rhs.as_slice());
            ws.solve_mass_columns(&mut columns).unwrap();
            for (a, b) in columns.iter().zip(generic.as_slice()) {
                assert_eq!(a.to_bits(), b.to_bits(), "n = {n}: {a} against {b}");
            }
            let m = ws.mass_matrix().unwrap();
            let x = DMatrix::from_column_slice(n, 3, &columns);
            assert!((m * x - &rhs).amax() < 1e-10 * rhs.amax() * m.amax());
        }
        assert!(ws.solve_mass_columns(&mut vec![0.0; n + 1]).is_err());
    }
}
