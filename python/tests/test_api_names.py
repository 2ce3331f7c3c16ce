"""The public vocabulary of the package: laws by name from the library's registry,
the Cartesian robot's planes (and the deprecated name), the robot's joint-limit
helpers as in scenario files, keep-out spheres with named radii, and the
output-level filter with input limits through the same correction as Filter."""

import numpy as np
import pytest

import invariance_control as ic
from conftest import REPO

WALL_X = [0.6974, 0.3, 0.0, 0.3, 0.0, 0.0]
PUSH = [100.0, 0.0, 0.0]


def wall():
    return ic.cartesian_robot([15.0, 15.0, 15.0], [[1.0, 0.0, 0.0]], [-0.70], -18.0)


def test_every_registered_law_is_available_by_name_with_its_parameters():
    registered = ic.laws()
    assert list(registered) == ["standard", "euler", "novel", "cbf_qp", "smooth"]
    summary, parameters = registered["cbf_qp"]
    assert "barrier" in summary
    assert parameters[0][:3] == ("lam", "per_constraint", False)
    for name, (_, parameters) in registered.items():
        required = {p[0]: 20.0 for p in parameters if p[2]}
        law = ic.law(name, **required)
        assert isinstance(law, ic.RegisteredLaw) and law.name == name
        f = ic.Filter(wall(), law)
        f.step(WALL_X, PUSH, 1e-3)
        assert f.law == name


def test_a_law_by_name_equals_the_law_by_class():
    by_name = ic.Filter(wall(), ic.law("euler", alpha_1=0.5, alpha_2=0.5, k=10.0))
    by_class = ic.Filter(wall(), ic.EulerLookAheadLaw(0.5, 0.5, 10.0))
    np.testing.assert_array_equal(
        by_name.step(WALL_X, PUSH, 1e-3), by_class.step(WALL_X, PUSH, 1e-3)
    )
    poles = ic.Filter(wall(), ic.law("smooth", lam=[7.0]))
    same = ic.Filter(wall(), ic.SmoothBrakingLaw([7.0]))
    np.testing.assert_array_equal(
        poles.step(WALL_X, PUSH, 1e-3), same.step(WALL_X, PUSH, 1e-3)
    )
    flag = ic.law("cbf_qp", lam=20.0, reuse_solver=True)
    assert repr(flag) == 'law("cbf_qp", lam=20.0, reuse_solver=True)'


def test_mechanical_is_the_deprecated_name_of_cartesian_robot():
    with pytest.warns(DeprecationWarning, match="use cartesian_robot"):
        old = ic.mechanical([15.0, 15.0, 15.0], [[1.0, 0.0, 0.0]], [-0.70], -18.0)
    new = wall()
    for a, b in zip(old.evaluate(WALL_X), new.evaluate(WALL_X)):
        np.testing.assert_array_equal(a, b)


def test_the_output_filter_takes_input_limits_like_the_filter():
    lower, upper = np.full(3, -50.0), np.full(3, 50.0)
    f = ic.Filter(wall(), "novel", input_limits=(lower, upper))
    o = ic.OutputFilter.for_model(wall(), "novel")
    assert o.input_limits is None
    o.set_input_limits(lower, upper)
    u = f.step(WALL_X, PUSH, 1e-3)
    xi, a, b = wall().evaluate(WALL_X)
    v = o.step_outputs(xi, a, b, PUSH, 1e-3)
    np.testing.assert_array_equal(u, v)
    assert o.report().input_saturated and f.report().input_saturated
    assert o.report().command_source == f.report().command_source
    assert np.all(np.abs(v) <= 50.0)
    built = ic.OutputFilter([2], -18.0, 3, "novel", input_limits=(lower, upper))
    np.testing.assert_array_equal(built.step_outputs(xi, a, b, PUSH, 1e-3), u)
    o.set_input_limits()
    assert o.input_limits is None
    with pytest.raises(ValueError, match="give both lower and upper"):
        o.set_input_limits(lower)


def test_mixed_relative_degrees_concatenate_their_output_states():
    # A relative-degree-1 row and a relative-degree-2 row on a 2-input plant:
    # xi = [y_0, y_1, y_1'].
    o = ic.OutputFilter([1, 2], [-1.0, -18.0], 2, "novel")
    u = o.step_outputs([-1.0, -1.0, 0.0], [[1.0, 0.0], [0.0, 1.0]], [0.0, 0.0], [0.5, 0.5], 1e-3)
    np.testing.assert_array_equal(u, [0.5, 0.5])
    with pytest.raises(ValueError, match=r"xi: expected shape \(3,\)"):
        o.step_outputs([-1.0, -1.0], [[1.0, 0.0], [0.0, 1.0]], [0.0, 0.0], [0.5, 0.5], 1e-3)


@pytest.fixture(scope="module")
def panda():
    return ic.Robot.from_urdf(REPO / "robots" / "panda" / "panda.urdf")


def test_robot_joint_limits_speak_the_scenario_vocabulary(panda):
    model = ic.RobotConstraints(panda)
    position = model.joint_limits(-5.0, margin=0.1)
    assert position.kinds == ["joint_position"] * 14
    both = position.joint_velocity_limits(-20.0, fraction=0.5)
    assert both.kinds[14:] == ["joint_velocity"] * 14
    with pytest.raises(ValueError, match="must be finite and >= 0"):
        ic.RobotConstraints(panda).joint_limits(-5.0, margin=-0.1)
    with pytest.raises(ValueError, match="must lie in \\(0, 1\\]"):
        ic.RobotConstraints(panda).joint_velocity_limits(-20.0, fraction=1.5)
    with pytest.raises(TypeError):
        ic.RobotConstraints(panda).joint_limits(position_gamma=-5.0, velocity_gamma=-20.0)


def test_a_point_is_kept_out_of_a_ball_and_the_radii_are_named(panda):
    point = ic.RobotConstraints(panda).keep_out_sphere(
        panda.tool, radius=0.0, obstacle_center=[0.5, 0.0, 0.4], obstacle_radius=0.1, gamma=-20.0
    )
    assert point.kinds == ["keep_out_sphere"]
    with pytest.raises(TypeError):
        ic.RobotConstraints(panda).keep_out_sphere(panda.tool, 0.0, [0.5, 0.0, 0.4], 0.1, -20.0)
    with pytest.raises(ValueError, match="obstacle radius"):
        ic.RobotConstraints(panda).keep_out_sphere(
            panda.tool, radius=0.1, obstacle_center=[0.5, 0.0, 0.4], obstacle_radius=-0.1,
            gamma=-20.0,
        )
