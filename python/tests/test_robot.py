"""The robot model from Python: the shipped Panda against Pinocchio 4.1
(crates/invariance-robot/reference/panda_pinocchio.json, the bound of the Rust
test crates/invariance-robot/tests/pinocchio.rs), the identities between the
dynamics, the Jacobian against finite differences of the poses, and bad input."""

import json

import numpy as np
import pytest

import invariance_control as ic
from conftest import REPO

# The placeholder-inertia Panda: the file the Pinocchio reference was written for.
PANDA = REPO / "robots" / "panda" / "panda-placeholder-inertia.urdf"
REFERENCE = json.loads(
    (REPO / "crates/invariance-robot/reference/panda_pinocchio.json").read_text()
)
# Relative error of a quantity as a whole (max |ours - ref| / max |ref|; absolute
# when the reference is zero to 1e-9), as in the Rust test.
TOLERANCE = 1e-9
STATES = REFERENCE["states"]


def relative_error(ours, reference):
    ours, reference = np.asarray(ours, float), np.asarray(reference, float)
    assert ours.shape == reference.shape
    scale = np.max(np.abs(reference))
    diff = np.max(np.abs(ours - reference))
    return diff / scale if scale > 1e-9 else diff


@pytest.fixture(scope="module")
def panda():
    return ic.Robot.from_urdf(PANDA)


def test_the_panda_loads_with_its_names_and_limits(panda):
    assert panda.dof == 7
    assert panda.joint_names == REFERENCE["joint_names"]
    assert panda.tool == REFERENCE["tool_frame"]
    assert "panda_link0" in panda.link_names and "panda_hand" in panda.link_names
    # panda_joint1 of the URDF: lower -2.9671, upper 2.9671, velocity 2.175, effort 87.
    assert panda.lower[0] == -2.9671 and panda.upper[0] == 2.9671
    assert panda.velocity_limits[0] == 2.175 and panda.effort_limits[0] == 87.0
    for limits in (panda.lower, panda.upper, panda.velocity_limits, panda.effort_limits):
        assert limits.shape == (7,) and limits.dtype == np.float64
    assert np.all(panda.lower < panda.upper)
    assert repr(panda).startswith("Robot(")


@pytest.mark.parametrize("s", range(len(STATES)))
def test_the_panda_agrees_with_pinocchio(panda, s):
    state = STATES[s]
    q, qd, qdd, tau = (np.array(state[k]) for k in ("q", "qd", "qdd", "tau"))
    tool = REFERENCE["tool_frame"]
    for name, pose in state["frame_poses"].items():
        position, rotation = panda.frame_pose(q, name)
        assert position.shape == (3,) and rotation.shape == (3, 3)
        assert relative_error(position, pose["translation"]) < TOLERANCE, name
        # The reference rotation is stored row-major, flat.
        assert relative_error(rotation, np.reshape(pose["rotation"], (3, 3))) < TOLERANCE, name
    jacobian = panda.jacobian(q, tool)
    assert jacobian.shape == (6, 7)
    assert relative_error(jacobian, state["tool_jacobian"]) < TOLERANCE
    jdot_qdot = panda.jacobian_dot_times_qd(q, qd, tool)
    assert relative_error(jdot_qdot, state["tool_jdot_qdot"]) < TOLERANCE
    assert relative_error(panda.mass_matrix(q), state["mass_matrix"]) < TOLERANCE
    assert relative_error(panda.bias(q, qd), state["bias"]) < TOLERANCE
    assert relative_error(panda.gravity(q), state["gravity_torques"]) < TOLERANCE
    rnea = panda.inverse_dynamics(q, qd, qdd)
    assert relative_error(rnea, state["rnea_tau"]) < TOLERANCE
    aba = panda.forward_dynamics(q, qd, tau)
    assert relative_error(aba, state["aba_qdd"]) < TOLERANCE


def random_states(count, seed):
    rng = np.random.default_rng(seed)
    robot = ic.Robot.from_urdf(PANDA)
    for _ in range(count):
        yield (
            rng.uniform(robot.lower, robot.upper),
            rng.uniform(-1.0, 1.0, 7) * robot.velocity_limits,
            rng.uniform(-0.5, 0.5, 7) * robot.effort_limits,
        )


def test_inverse_dynamics_undoes_forward_dynamics(panda):
    for q, qd, tau in random_states(20, seed=1):
        qdd = panda.forward_dynamics(q, qd, tau)
        back = panda.inverse_dynamics(q, qd, qdd)
        assert np.max(np.abs(back - tau)) <= 1e-9 * np.max(np.abs(tau))
        # and the pieces agree: tau = M qdd + (c + g), g = bias at rest.
        pieces = panda.mass_matrix(q) @ qdd + panda.bias(q, qd)
        assert np.max(np.abs(pieces - tau)) <= 1e-9 * np.max(np.abs(tau))
        at_rest = panda.bias(q, np.zeros(7)) - panda.gravity(q)
        assert np.max(np.abs(at_rest)) <= 1e-12


def test_the_mass_matrix_is_symmetric_positive_definite(panda):
    for q, _, _ in random_states(20, seed=2):
        m = panda.mass_matrix(q)
        assert m.shape == (7, 7)
        assert np.max(np.abs(m - m.T)) <= 1e-14 * np.max(np.abs(m))
        assert np.min(np.linalg.eigvalsh(m)) > 0.0
        np.linalg.cholesky(m)


def rotation_log(r):
    """The rotation vector of a small rotation matrix (first order is enough for
    the finite differences below, whose steps rotate by about 1e-6 rad)."""
    return 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])


@pytest.mark.parametrize("link", ["panda_link4", "panda_hand", "panda_grasptarget"])
def test_the_jacobian_is_the_derivative_of_the_pose(panda, link):
    point = np.array([0.03, -0.02, 0.05])
    step = 1e-6
    for q, _, _ in random_states(5, seed=3):
        jacobian = panda.jacobian(q, link, point)
        numeric = np.empty((6, 7))
        for j in range(7):
            dq = np.zeros(7)
            dq[j] = step
            p_plus, r_plus = panda.frame_pose(q + dq, link)
            p_minus, r_minus = panda.frame_pose(q - dq, link)
            x_plus, x_minus = p_plus + r_plus @ point, p_minus + r_minus @ point
            numeric[:3, j] = (x_plus - x_minus) / (2 * step)
            # Angular velocity in base axes: log(R+ R-^T) / (2 step).
            numeric[3:, j] = rotation_log(r_plus @ r_minus.T) / (2 * step)
        assert np.max(np.abs(jacobian - numeric)) < 1e-8, link


def test_jacobian_dot_times_qd_is_the_derivative_of_the_jacobian(panda):
    # J' q' = d/dt (J(q(t))) q' along q(t) = q + t q', by central differences.
    step = 1e-6
    tool = panda.tool
    for q, qd, _ in random_states(5, seed=4):
        plus, minus = panda.jacobian(q + step * qd, tool), panda.jacobian(q - step * qd, tool)
        numeric = (plus - minus) @ qd / (2 * step)
        ours = panda.jacobian_dot_times_qd(q, qd, tool)
        assert ours.shape == (6,)
        assert np.max(np.abs(ours - numeric)) < 1e-6 * max(1.0, np.max(np.abs(ours)))


def test_lists_and_other_dtypes_are_accepted(panda):
    q = STATES[0]["q"]
    np.testing.assert_array_equal(panda.gravity(q), panda.gravity(np.array(q)))
    np.testing.assert_array_equal(panda.gravity(np.asarray(q, ">f8")), panda.gravity(q))
    integers = np.zeros(7, dtype=np.int64)
    np.testing.assert_array_equal(panda.gravity(integers), panda.gravity(np.zeros(7)))
    p = np.array([0.0, 0.0, 0.1])
    np.testing.assert_array_equal(
        panda.jacobian(q, "panda_hand", list(p)), panda.jacobian(q, "panda_hand", p)
    )


def test_a_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.urdf"):
        ic.Robot.from_urdf(tmp_path / "nope.urdf")


def test_an_unusable_urdf_names_the_element(tmp_path):
    text = PANDA.read_text().replace(
        '<joint name="panda_joint3" type="revolute">',
        '<joint name="panda_joint3" type="floating">',
    )
    assert 'type="floating"' in text
    path = tmp_path / "floating.urdf"
    path.write_text(text)
    with pytest.raises(ValueError, match="panda_joint3.*floating"):
        ic.Robot.from_urdf(path)
    path.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(ValueError, match="cannot parse"):
        ic.Robot.from_urdf(path)


def test_an_unknown_link_lists_the_links(panda):
    links = 'no link named "panda_link9"; the links are panda_link0, .*, panda_grasptarget$'
    with pytest.raises(ValueError, match=links):
        panda.frame_pose(np.zeros(7), "panda_link9")
    with pytest.raises(ValueError, match="panda_link9"):
        panda.jacobian(np.zeros(7), "panda_link9")
    with pytest.raises(ValueError, match="panda_link9"):
        panda.jacobian_dot_times_qd(np.zeros(7), np.zeros(7), "panda_link9")


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda r, v: r.mass_matrix(v), "q"),
        (lambda r, v: r.gravity(v), "q"),
        (lambda r, v: r.frame_pose(v, "panda_hand"), "q"),
        (lambda r, v: r.jacobian(v, "panda_hand"), "q"),
        (lambda r, v: r.bias(np.zeros(7), v), "qd"),
        (lambda r, v: r.jacobian_dot_times_qd(np.zeros(7), v, "panda_hand"), "qd"),
        (lambda r, v: r.inverse_dynamics(np.zeros(7), np.zeros(7), v), "qdd"),
        (lambda r, v: r.forward_dynamics(np.zeros(7), np.zeros(7), v), "tau"),
        (lambda r, v: r.forward_dynamics(v, np.zeros(7), np.zeros(7)), "q"),
    ],
)
def test_bad_joint_vectors_name_the_argument(panda, call, name):
    with pytest.raises(ValueError, match=rf"^{name}: expected 7 entries"):
        call(panda, np.zeros(6))
    bad = np.zeros(7)
    bad[3] = np.nan
    with pytest.raises(ValueError, match=rf"^{name} contains a NaN"):
        call(panda, bad)
    bad[3] = np.inf
    with pytest.raises(ValueError, match=rf"^{name} contains a NaN"):
        call(panda, bad)
    with pytest.raises(ValueError, match=rf"^{name} must be one-dimensional"):
        call(panda, np.zeros((7, 1)))
    with pytest.raises(TypeError, match=rf"^{name} must be an array of real numbers"):
        call(panda, ["a"] * 7)


def test_a_bad_point_is_named(panda):
    with pytest.raises(ValueError, match="^point: expected 3 entries"):
        panda.jacobian(np.zeros(7), "panda_hand", np.zeros(2))
    with pytest.raises(ValueError, match="^point contains a NaN"):
        panda.jacobian_dot_times_qd(np.zeros(7), np.zeros(7), "panda_hand", [0.0, np.nan, 0.0])


def test_help_shows_the_docstrings():
    assert "URDF" in ic.Robot.__doc__
    assert "FileNotFoundError" in ic.Robot.from_urdf.__doc__
    assert "LOCAL_WORLD_ALIGNED" in ic.Robot.jacobian.__doc__
    assert "Newton-Euler" in ic.Robot.inverse_dynamics.__doc__
