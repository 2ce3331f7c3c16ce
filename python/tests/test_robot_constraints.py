"""Robot constraints and the smooth-braking law from Python: the outputs of a
plane, a keep-out sphere and the joint limits on the shipped Panda against the
robot model's own kinematics and dynamics, the filter through both entry points,
and bad input."""

import math

import numpy as np
import pytest

import invariance_control as ic
from conftest import GAMMA, MASS, NORMALS, OFFSETS, REPO

# The placeholder-inertia Panda: the states and torques below were chosen on it.
PANDA = REPO / "robots" / "panda" / "panda-placeholder-inertia.urdf"
Q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6])
QD = np.array([0.3, -0.2, 0.25, 0.4, -0.3, 0.2, 0.5])


@pytest.fixture(scope="module")
def panda():
    return ic.Robot.from_urdf(PANDA)


def test_a_plane_on_the_tool_has_the_outputs_of_the_dynamics(panda):
    normal, offset = np.array([0.0, 0.6, 0.8]), 0.3
    model = ic.RobotConstraints(panda).plane(panda.tool, normal, offset, gamma=-20.0)
    assert len(model) == 1 and model.kinds == ["plane"]
    assert model.relative_degrees == [2] and model.state_dim == 14
    xi, a, b = model.evaluate(np.concatenate([Q, QD]))
    position, _ = panda.frame_pose(Q, panda.tool)
    jacobian = panda.jacobian(Q, panda.tool)[:3]
    grad = normal @ jacobian
    mass = panda.mass_matrix(Q)
    free = -np.linalg.solve(mass, panda.bias(Q, QD))
    curvature = normal @ panda.jacobian_dot_times_qd(Q, QD, panda.tool)[:3]
    np.testing.assert_allclose(xi, [normal @ position - offset, grad @ QD], atol=1e-12)
    np.testing.assert_allclose(a[0], np.linalg.solve(mass, grad), rtol=1e-9, atol=1e-12)
    assert b[0] == pytest.approx(curvature + grad @ free, rel=1e-9, abs=1e-12)


def test_a_keep_out_sphere_measures_the_distance_between_the_spheres(panda):
    obstacle = np.array([0.5, 0.1, 0.4])
    model = ic.RobotConstraints(panda).keep_out_sphere(
        "panda_link7",
        radius=0.08,
        obstacle_center=obstacle,
        obstacle_radius=0.1,
        gamma=-20.0,
        center=[0.0, 0.0, 0.05],
    )
    xi, _, _ = model.evaluate(np.concatenate([Q, QD]))
    position, rotation = panda.frame_pose(Q, "panda_link7")
    centre = position + rotation @ np.array([0.0, 0.0, 0.05])
    assert xi[0] == pytest.approx(0.18 - np.linalg.norm(centre - obstacle), abs=1e-12)


def test_the_urdf_joint_limits_are_two_per_joint_and_bound(panda):
    model = ic.RobotConstraints(panda).joint_limits(-50.0).joint_velocity_limits(-200.0)
    n = panda.dof
    assert len(model) == 4 * n
    assert model.kinds == ["joint_position"] * 2 * n + ["joint_velocity"] * 2 * n
    assert model.relative_degrees == [2] * 2 * n + [1] * 2 * n
    np.testing.assert_array_equal(model.gammas, [-50.0] * 2 * n + [-200.0] * 2 * n)
    xi, _, _ = model.evaluate(np.concatenate([Q, QD]))
    # Upper then lower for each joint: q_j - upper and lower - q_j.
    positions = xi[: 4 * n].reshape(2 * n, 2)[:, 0]
    np.testing.assert_allclose(positions[0::2], Q - panda.upper, atol=1e-15)
    np.testing.assert_allclose(positions[1::2], panda.lower - Q, atol=1e-15)
    np.testing.assert_allclose(xi[4 * n :][0::2], QD - panda.velocity_limits, atol=1e-15)


def test_the_filter_keeps_the_tool_off_the_plane_through_both_entry_points(panda):
    # The tool 2 cm below the plane z = z0, moving up at 1.2 m/s (stopping at
    # gamma = -20 takes 3.6 cm):
    # the filter must correct the gravity-compensating command.
    position, _ = panda.frame_pose(Q, panda.tool)
    model = (
        ic.RobotConstraints(panda)
        .plane(panda.tool, [0.0, 0.0, 1.0], position[2] + 0.02, gamma=-20.0)
        .joint_limits(-50.0).joint_velocity_limits(-200.0)
    )
    jacobian = panda.jacobian(Q, panda.tool)[:3]
    qd = np.linalg.pinv(jacobian) @ np.array([0.0, 0.0, 1.2])
    x = np.concatenate([Q, qd])
    nominal = panda.gravity(Q) + panda.mass_matrix(Q) @ (np.linalg.pinv(jacobian) @ [0, 0, 5.0])
    for law in ("novel", ic.SmoothBrakingLaw(20.0), "standard"):
        f = ic.Filter(model, law)
        tau = f.step(x, nominal, 1e-3)
        assert tau.shape == (7,) and np.all(np.isfinite(tau))
        report = f.report()
        assert 0 in report.active, (law, report.cases)
        xi, a, b = model.evaluate(x)
        assert a[0] @ tau + b[0] <= report.targets[0] + 1e-6 * (1 + abs(report.targets[0]))
        of = ic.OutputFilter.for_model(model, law)
        np.testing.assert_array_equal(of.step_outputs(xi, a, b, nominal, 1e-3), tau)


def test_bad_robot_constraints_raise_and_leave_the_model_as_it_was(panda):
    model = ic.RobotConstraints(panda).joint_limits(-50.0).joint_velocity_limits(-200.0)
    before = len(model)
    with pytest.raises(ValueError, match='no link named "nope"'):
        model.plane("nope", [0, 0, 1], 0.0, gamma=-1.0)
    with pytest.raises(ValueError, match="expected 3 entries"):
        model.plane(panda.tool, [0, 1], 0.0, gamma=-1.0)
    with pytest.raises(ValueError, match="gamma"):
        model.plane(panda.tool, [0, 0, 1], 0.0, gamma=1.0)
    with pytest.raises(ValueError):
        model.plane(panda.tool, [0, 0, 0], 0.0, gamma=-1.0)
    with pytest.raises(ValueError):
        model.plane(panda.tool, [0, 0, math.nan], 0.0, gamma=-1.0)
    with pytest.raises(ValueError, match="the robot has 7 joints"):
        model.joint_velocity_limit(7, 1.0, gamma=-1.0)
    with pytest.raises(ValueError, match="no joint named"):
        model.joint_velocity_limit("elbow", 1.0, gamma=-1.0)
    with pytest.raises(ValueError):
        model.joint_position_limit("panda_joint1", 1.0, -1.0, gamma=-1.0)
    with pytest.raises(ValueError):
        model.keep_out_sphere(panda.tool, radius=-0.1, obstacle_center=[0, 0, 0], obstacle_radius=0.1, gamma=-1.0)
    with pytest.raises(ValueError):
        model.orientation_cone(panda.tool, [0, 0, 1], [0, 0, 1], 4.0, gamma=-1.0)
    with pytest.raises(ValueError):
        model.box(panda.tool, [0, 0, 0], [0, 0, 0], gamma=-1.0)
    assert len(model) == before
    f = ic.Filter(model, "novel")
    with pytest.raises(ValueError):
        f.step(np.zeros(13), np.zeros(7), 1e-3)
    with pytest.raises(ValueError):
        f.step(np.full(14, math.nan), np.zeros(7), 1e-3)
    with pytest.raises(ValueError):
        model.evaluate(np.zeros(3))


def test_the_smooth_law_by_name_and_class_with_its_fitted_pole(paper_model):
    # SPEC 9.5: r = 2, gamma = -18, 9 cm: lam = sqrt(18 e^2 / 0.09).
    assert ic.fitted_pole(-18.0, 2, 0.09, 1e-3) == pytest.approx(
        math.sqrt(18.0 * math.e**2 / 0.09), rel=1e-12
    )
    assert ic.fitted_pole(-18.0, 1, 0.09, 1e-3) == 500.0
    for bad in ((0.0, 2, 0.09, 1e-3), (-18.0, 0, 0.09, 1e-3), (-18.0, 2, -1.0, 1e-3)):
        with pytest.raises(ValueError):
            ic.fitted_pole(*bad)
    for bad in (0.0, -1.0, math.nan, [20.0, -1.0]):
        with pytest.raises(ValueError):
            ic.SmoothBrakingLaw(bad)
    assert repr(ic.law("smooth", lam=5.0)) == 'law("smooth", lam=5.0)'
    assert ic.SmoothBrakingLaw().name == "smooth"
    # The slot of the Rust test on the paper's planes: 2.6 mm from x1 <= 0.70 at
    # 0.3 m/s; the opposite wall's barrier bound gives way to the one-step brake.
    x = [0.6974, 0.30, 0.0, 0.3, 0.0, 0.0]
    smooth = ic.Filter(paper_model, "smooth")
    novel = ic.Filter(paper_model, "novel")
    u = smooth.step(x, [100.0, 0.0, 0.0], 1e-3)
    np.testing.assert_allclose(u, novel.step(x, [100.0, 0.0, 0.0], 1e-3), atol=1e-9)
    assert smooth.report().cases[2] == "2b" and smooth.report().command_source == "pinv"
    # Per-constraint poles must match the constraints.
    f = ic.Filter(ic.cartesian_robot(MASS, NORMALS, OFFSETS, GAMMA), ic.SmoothBrakingLaw([20.0] * 3))
    with pytest.raises(ValueError):
        f.step(x, [100.0, 0.0, 0.0], 1e-3)


def test_the_urdf_effort_box_bounds_the_torques_and_is_reported(panda):
    model = ic.RobotConstraints(panda).joint_limits(-50.0).joint_velocity_limits(-200.0)
    effort = panda.effort_limits
    np.testing.assert_array_equal(effort, [87.0] * 4 + [12.0] * 3)
    f = ic.Filter(model, ic.SmoothBrakingLaw(20.0), input_limits=(-effort, effort))
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
    x = np.concatenate([q, np.zeros(7)])
    # Inside the box the command is the law's, bit for bit.
    small = np.full(7, 1.0)
    unbounded = ic.Filter(model, ic.SmoothBrakingLaw(20.0))
    np.testing.assert_array_equal(f.step(x, small, 1e-3), unbounded.step(x, small, 1e-3))
    assert not f.report().input_saturated
    # 50 N m on every joint is beyond the wrist's 12 N m: the box binds there.
    u = f.step(x, np.full(7, 50.0), 1e-3)
    assert np.all(np.abs(u) <= effort * (1 + 1e-12))
    assert f.report().input_saturated
    np.testing.assert_allclose(u[4:6], 12.0)
