"""Constraints that move, from Python (SPEC 11): a moving wall's outputs against
the closed form, Filter.step_at keeping it over a simulation integrated here, a
keep-out sphere with a moving obstacle against the robot model's kinematics, and
bad motions raising ValueError with the library's message."""

import math

import numpy as np
import pytest

import invariance_control as ic
from conftest import REPO

PANDA = REPO / "robots" / "panda" / "panda.urdf"
MASS = 15.0

# A cubic piece on [1, 3): m(s) = 0.02 s + 0.01 s^2 - 0.003 s^3, s = t - 1.
CUBIC = [0.0, 0.02, 0.01, -0.003]


def cubic(s):
    c = CUBIC
    return (
        c[0] + c[1] * s + c[2] * s**2 + c[3] * s**3,
        c[1] + 2 * c[2] * s + 3 * c[3] * s**2,
        2 * c[2] + 6 * c[3] * s,
    )


def wall():
    """The paper's wall x1 <= 0.70 on M q'' = u, M = 15 kg I2."""
    return ic.cartesian_robot([MASS, MASS], [[1.0, 0.0]], [-0.70], -18.0)


def test_a_moving_wall_has_the_closed_form_outputs():
    still = wall()
    moving = still.with_motion(0, [1.0, 3.0], [CUBIC])
    assert moving.is_time_varying and not still.is_time_varying
    x = [0.6, 0.1, 0.2, -0.3]
    for t in [1.0, 1.7, 2.0, 2.9]:
        m, dm, ddm = cubic(t - 1.0)
        xi, a, b = moving.evaluate(x, t)
        assert xi == pytest.approx([0.6 - 0.70 + m, 0.2 + dm], abs=1e-15)
        np.testing.assert_allclose(a, [[1.0 / MASS, 0.0]], rtol=1e-15, atol=0)
        # b gains m''(t): the plane itself has no drift on M q'' = u.
        assert b[0] == pytest.approx(ddm, abs=1e-15)
    # Held ends: before the first knot the start value, after the last the end
    # value, with zero derivatives; evaluate(x) is the time 0.
    end = cubic(2.0)[0]
    for t, value in [(0.0, 0.0), (-5.0, 0.0), (3.0, end), (100.0, end)]:
        xi, _, b = moving.evaluate(x, t)
        assert xi == pytest.approx([0.6 - 0.70 + value, 0.2], abs=1e-15)
        assert b[0] == 0.0
    np.testing.assert_array_equal(moving.evaluate(x)[0], still.evaluate(x)[0])
    # The original is unchanged (with_motion returns a copy).
    np.testing.assert_array_equal(still.evaluate(x, 2.0)[0], [0.6 - 0.70, 0.2])


def zoh(x, v, u, s):
    """Exact flow of x'' = u / M from (x, v) over s with u held."""
    return x + v * s + 0.5 * u / MASS * s * s, v + u / MASS * s


def simulate(law, motion, end_time=3.0, dt=1e-3):
    """The wall's worst h(x, t) over the samples and 10 inter-sample points per
    interval of a 1-D run (the second axis at rest) towards x = 0.8 under PD
    control, with the filter stepped at each sample time."""
    model = wall().with_motion(0, *motion)
    f = None if law is None else ic.Filter(model, law)
    x, v = 0.6, 0.0
    worst = -math.inf
    m_of = lambda t: model.evaluate([0.0, 0.0, 0.0, 0.0], t)[0][0] + 0.70
    for k in range(round(end_time / dt)):
        t = k * dt
        u_nominal = np.array([600.0 * (0.8 - x) - 80.0 * v, 0.0])
        u = u_nominal if f is None else f.step_at(t, [x, 0.0, v, 0.0], u_nominal, dt)
        for j in range(1, 11):
            s = dt * j / 11.0
            xs, _ = zoh(x, v, u[0], s)
            worst = max(worst, xs - 0.70 + m_of(t + s))
        x, v = zoh(x, v, u[0], dt)
        worst = max(worst, x - 0.70 + m_of(t + dt))
    return worst


# The wall comes in by 5 cm over 2 s and stops: m'' = +0.05 on [0, 1), -0.05 on
# [1, 2) (m continuously differentiable, its second derivative constant between
# knots on sample times: the prediction is exact, SPEC 11).
SMOOTH_IN = ([0.0, 1.0, 2.0], [[0.0, 0.0, 0.025], [0.025, 0.05, -0.025]])


def test_step_at_keeps_a_moving_wall_in_a_simulation():
    # The nominal controller drives through the wall (to 0.8 against 0.65).
    assert simulate(None, SMOOTH_IN) > 0.1
    # The novel law keeps it at all times (Proposition 2 on the exact flow).
    assert simulate("novel", SMOOTH_IN) <= 1e-12
    # A filter stepped with step(), blind to the time, would see the wall at
    # rest and let the tool through the moved wall: it refuses instead.
    model = wall().with_motion(0, *SMOOTH_IN)
    f = ic.Filter(model, "novel")
    with pytest.raises(ValueError, match="evaluate them at the sample's time"):
        f.step([0.6, 0.0, 0.0, 0.0], [0.0, 0.0], 1e-3)


@pytest.fixture(scope="module")
def panda():
    return ic.Robot.from_urdf(PANDA)


Q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6])
QD = np.array([0.3, -0.2, 0.25, 0.4, -0.3, 0.2, 0.5])
REST = np.array([0.8, 0.2, 0.3])
# Obstacle displacement per axis on [0, 4): constant acceleration in x, constant
# speed in y, at rest in z.
MOTION = [([0.0, 4.0], [[0.0, 0.1, 0.05]]), ([0.0, 4.0], [[0.0, -0.2]]), ([0.0, 1.0], [[0.0]])]


def test_a_moving_obstacle_sphere_has_the_relative_velocity_and_acceleration(panda):
    t = 1.5
    o = REST + [0.1 * t + 0.05 * t * t, -0.2 * t, 0.0]
    do = np.array([0.1 + 0.1 * t, -0.2, 0.0])
    ddo = np.array([0.1, 0.0, 0.0])
    moving = ic.RobotConstraints(panda).keep_out_sphere(
        panda.tool,
        radius=0.03,
        obstacle_center=REST,
        obstacle_radius=0.05,
        gamma=-10.0,
        obstacle_motion=MOTION,
    )
    assert moving.is_time_varying
    np.testing.assert_allclose(moving.obstacle_center_at(0, t), o, rtol=0, atol=1e-15)
    still = ic.RobotConstraints(panda).keep_out_sphere(panda.tool, radius=0.03, obstacle_center=o, obstacle_radius=0.05, gamma=-10.0)
    x = np.concatenate([Q, QD])
    xi_m, a_m, b_m = moving.evaluate(x, t)
    xi_s, a_s, b_s = still.evaluate(x)
    p, _ = panda.frame_pose(Q, panda.tool)
    v = panda.jacobian(Q, panda.tool)[:3] @ QD
    d = np.linalg.norm(p - o)
    u = (p - o) / d
    rel = v - do
    assert xi_m[0] == pytest.approx(0.08 - d, abs=1e-14)
    assert xi_m[1] == pytest.approx(-u @ rel, abs=1e-12)
    assert xi_m[1] - xi_s[1] == pytest.approx(u @ do, abs=1e-12)
    np.testing.assert_allclose(a_m, a_s, rtol=1e-14, atol=0)
    curvature = lambda w: (w @ w - (u @ w) ** 2) / d
    assert b_m[0] - b_s[0] == pytest.approx(u @ ddo - curvature(rel) + curvature(v), abs=1e-9)
    # Dicts work as pairs; a constant motion is the static sphere bit for bit.
    as_dicts = [{"knots": k, "coefficients": c} for k, c in MOTION]
    same = ic.RobotConstraints(panda).keep_out_sphere(
        panda.tool,
        radius=0.03,
        obstacle_center=REST,
        obstacle_radius=0.05,
        gamma=-10.0,
        obstacle_motion=as_dicts,
    )
    np.testing.assert_array_equal(same.evaluate(x, t)[0], xi_m)
    offset = [0.01, -0.02, 0.005]
    constant = [([0.0, 1.0], [[c]]) for c in offset]
    fixed = ic.RobotConstraints(panda).keep_out_sphere(
        panda.tool,
        radius=0.03,
        obstacle_center=REST,
        obstacle_radius=0.05,
        gamma=-10.0,
        obstacle_motion=constant,
    )
    there = ic.RobotConstraints(panda).keep_out_sphere(
        panda.tool,
        radius=0.03,
        obstacle_center=[r + c for r, c in zip(REST, offset)],
        obstacle_radius=0.05,
        gamma=-10.0,
    )
    for got, want in zip(fixed.evaluate(x, 7.0), there.evaluate(x)):
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize(
    "knots, coefficients, message",
    [
        ([0.0, 0.0], [[1.0]], "knots must be strictly increasing"),
        ([1.0, 0.5], [[1.0]], "knots must be strictly increasing"),
        ([0.0], [], "at least two knots"),
        ([0.0, 1.0], [[1.0], [2.0]], "expected length 1, got 2"),
        ([0.0, 1.0, 2.0], [[1.0]], "expected length 2, got 1"),
        ([0.0, 1.0], [[]], r"1 to MAX_MOTION_DEGREE \+ 1 = 8 coefficients"),
        ([0.0, 1.0], [[0.0] * 9], r"1 to MAX_MOTION_DEGREE \+ 1 = 8 coefficients"),
        ([0.0, math.nan], [[1.0]], "not finite"),
        ([0.0, math.inf], [[1.0]], "not finite"),
        ([0.0, 1.0], [[math.nan]], "not finite"),
        ([0.0, 1e300], [[0.0, 0.0, 1e10]], "overflows"),
        ([[0.0, 1.0]], [[1.0]], "one-dimensional"),
        ([0.0, 1.0], [1.0], "one-dimensional"),
    ],
)
def test_bad_motions_raise_value_error(panda, knots, coefficients, message):
    with pytest.raises(ValueError, match=message):
        wall().with_motion(0, knots, coefficients)
    still = ([0.0, 1.0], [[0.0]])
    model = ic.RobotConstraints(panda)
    with pytest.raises(ValueError, match=f"obstacle_motion\\[1\\].*{message}"):
        model.keep_out_sphere(
            panda.tool,
            radius=0.03,
            obstacle_center=REST,
            obstacle_radius=0.05,
            gamma=-10.0,
            obstacle_motion=[still, (knots, coefficients), still],
        )
    assert len(model) == 0


def test_bad_indices_times_and_shapes_raise(panda):
    with pytest.raises(ValueError, match="constraint index of a motion"):
        wall().with_motion(1, [0.0, 1.0], [[0.0]])
    with pytest.raises(ValueError, match="must be >= 0"):
        wall().with_motion(-1, [0.0, 1.0], [[0.0]])
    moving = wall().with_motion(0, [0.0, 1.0], [[0.0, 1.0]])
    for t in [math.nan, math.inf, -math.inf]:
        with pytest.raises(ValueError, match="time must be finite"):
            moving.evaluate([0.0] * 4, t)
    with pytest.raises(TypeError):
        wall().with_motion(0, "abc", [[0.0]])
    with pytest.raises(TypeError):
        wall().with_motion(0, [0.0, 1.0], 3.0)
    with pytest.raises(TypeError):
        wall().with_motion(0, [0.0, 1.0], [["a"]])
    still = ([0.0, 1.0], [[0.0]])
    model = ic.RobotConstraints(panda)
    for bad in [
        [still, still],
        [still, still, still, still],
        "xyz",
        [still, still, ([0.0, 1.0],)],
        [still, still, {"knots": [0.0, 1.0]}],
        [still, still, {"knots": [0.0, 1.0], "coefficients": [[0.0]], "x": 1}],
        [still, still, "ab"],
        3.0,
    ]:
        with pytest.raises(ValueError, match="three motions"):
            model.keep_out_sphere(panda.tool, radius=0.03, obstacle_center=REST, obstacle_radius=0.05, gamma=-10.0, obstacle_motion=bad)
    assert len(model) == 0
    with pytest.raises(ValueError, match="not a keep-out sphere"):
        model.obstacle_center_at(0)
    model.keep_out_sphere(panda.tool, radius=0.03, obstacle_center=REST, obstacle_radius=0.05, gamma=-10.0)
    np.testing.assert_array_equal(model.obstacle_center_at(0, 3.0), REST)
    with pytest.raises(ValueError, match="not a keep-out sphere"):
        model.obstacle_center_at(-1)
    with pytest.raises(ValueError, match="time must be finite"):
        model.obstacle_center_at(0, math.nan)
    assert not model.is_time_varying


def test_a_robot_plane_moves_along_its_unit_normal(panda):
    # The tool plane 2 z >= 0.2 (unit normal (0, 0, -1), h = -z + 0.1 + m(t)),
    # moving by m(t) = 0.05 t + 0.1 t^2 metres along its normal.
    motion = ([0.0, 2.0], [[0.0, 0.05, 0.1]])
    tool = panda.tool
    still = ic.RobotConstraints(panda).plane(tool, [0, 0, -2.0], -0.2, -20.0)
    moving = ic.RobotConstraints(panda).plane(tool, [0, 0, -2.0], -0.2, -20.0, motion=motion)
    x = np.concatenate([[0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785], np.linspace(0.1, 0.4, 7)])
    t = 0.5
    m, dm, ddm = 0.05 * t + 0.1 * t * t, 0.05 + 0.2 * t, 0.2
    assert moving.plane_motion_at(0, t) == pytest.approx((m, dm, ddm), abs=1e-15)
    assert still.plane_motion_at(0, t) == (0.0, 0.0, 0.0)
    xi0, a0, b0 = still.evaluate(x)
    xi, a, b = moving.evaluate(x, t)
    np.testing.assert_allclose(xi - xi0, [m, dm], atol=1e-15)
    np.testing.assert_array_equal(a, a0)
    np.testing.assert_allclose(b - b0, [ddm], atol=1e-13)
    # The same plane given as a dict; bad motions and rows raise.
    as_dict = ic.RobotConstraints(panda).plane(
        tool, [0, 0, -2.0], -0.2, -20.0, motion={"knots": motion[0], "coefficients": motion[1]}
    )
    np.testing.assert_array_equal(as_dict.evaluate(x, t)[0], xi)
    with pytest.raises(ValueError, match="strictly increasing"):
        ic.RobotConstraints(panda).plane(tool, [0, 0, 1.0], 0.5, -20.0, motion=([1.0, 0.0], [[0.0]]))
    with pytest.raises(ValueError, match="motion must be"):
        ic.RobotConstraints(panda).plane(tool, [0, 0, 1.0], 0.5, -20.0, motion="up")
    with pytest.raises(ValueError, match="not a plane"):
        moving.plane_motion_at(1)
    with pytest.raises(ValueError, match="finite"):
        moving.plane_motion_at(0, math.nan)
