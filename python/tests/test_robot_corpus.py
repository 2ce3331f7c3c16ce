"""Every URDF of example-robot-data (Pinocchio's data set, 69 files) against
Pinocchio 4.1, both loading the file with a fixed base: every file that loads
matches Pinocchio to 1e-9 relative at random states (the pose of every link
frame, M(q), the bias c + g), every other file gives a ValueError that says why
(a floating base, a joint type that is not modelled), and none crashes.

`python -m pytest python/tests/test_robot_corpus.py -s` prints the table of
docs/verification.md (robot, joints, result, worst error)."""

import site
from pathlib import Path

import numpy as np
import pytest

import invariance_control as ic

pin = pytest.importorskip("pinocchio")

TOLERANCE = 1e-9
STATES = 5


def corpus_dir():
    for prefix in site.getsitepackages():
        d = Path(prefix) / "cmeel.prefix/share/example-robot-data/robots"
        if d.is_dir():
            return d
    return None


ROBOTS = corpus_dir()
FILES = sorted(ROBOTS.rglob("*.urdf")) if ROBOTS else []
# What a refused file's message must say, by the reason it is refused.
REFUSALS = ("floating base", "is not supported", "no moving joint", "moves only massless links", "has no link")


def relative_error(ours, reference):
    ours, reference = np.asarray(ours, float), np.asarray(reference, float)
    assert ours.shape == reference.shape
    scale = np.max(np.abs(reference))
    diff = np.max(np.abs(ours - reference))
    return diff / scale if scale > 1e-9 else diff


def load(path):
    """Ours, with non-physical inertias accepted when the default refuses them
    (Pinocchio does not check them)."""
    try:
        return ic.Robot.from_urdf(path), ""
    except ValueError as e:
        if "accept_nonphysical_inertia" not in str(e):
            raise
        robot = ic.Robot.from_urdf(path, accept_nonphysical_inertia=True)
        return robot, "non-physical inertia accepted with a warning"


def pinocchio_state(model, names, q, v):
    """Pinocchio's (q, v) for ours: a continuous joint is (cos, sin) there."""
    qp = pin.neutral(model)
    vp = np.zeros(model.nv)
    for i, name in enumerate(names):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            qp[joint.idx_q : joint.idx_q + 2] = [np.cos(q[i]), np.sin(q[i])]
        else:
            qp[joint.idx_q] = q[i]
        vp[joint.idx_v] = v[i]
    return qp, vp


def compare(robot, path, rng):
    """The worst relative error over every quantity and state."""
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    names = robot.joint_names
    assert model.nv == robot.dof, f"{model.nv} Pinocchio velocities, {robot.dof} joints"
    order = [model.joints[model.getJointId(n)].idx_v for n in names]
    worst = 0.0
    lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    for _ in range(STATES):
        q = rng.uniform(lower, upper)
        v = rng.uniform(-1.0, 1.0, robot.dof)
        qp, vp = pinocchio_state(model, names, q, v)
        pin.framesForwardKinematics(model, data, qp)
        for link in robot.link_names:
            frame = model.getFrameId(link, pin.BODY)
            position, rotation = robot.frame_pose(q, link)
            ref = data.oMf[frame]
            worst = max(worst, relative_error(position, ref.translation))
            worst = max(worst, relative_error(rotation, ref.rotation))
        m = pin.crba(model, data, qp)
        m = np.triu(m) + np.triu(m, 1).T
        worst = max(worst, relative_error(robot.mass_matrix(q), m[np.ix_(order, order)]))
        bias = pin.rnea(model, data, qp, vp, np.zeros(model.nv))
        worst = max(worst, relative_error(robot.bias(q, v), bias[order]))
    return worst


@pytest.mark.skipif(not FILES, reason="example-robot-data is not installed")
def test_every_file_of_example_robot_data_matches_pinocchio_or_says_why():
    rng = np.random.default_rng(25)
    rows, failures = [], []
    for path in FILES:
        name = str(path.relative_to(ROBOTS))
        try:
            robot, note = load(path)
        except ValueError as e:
            message = str(e)
            if not any(r in message for r in REFUSALS):
                failures.append(f"{name}: refused without a reason: {message}")
            rows.append((name, "-", f"refused: {message}", "-"))
            continue
        worst = compare(robot, path, rng)
        branches = sum(1 for p in robot.parents if p == -1)
        kind = "serial" if all(p == i - 1 for i, p in enumerate(robot.parents)) else "tree"
        result = f"loads ({kind}, {branches} joint(s) on the base)"
        if note:
            result += f"; {note}"
        rows.append((name, str(robot.dof), result, f"{worst:.1e}"))
        if not worst < TOLERANCE:
            failures.append(f"{name}: worst relative error {worst:e}")
    print("\n| robot file | joints | result | worst relative error |")
    print("|---|---:|---|---:|")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    assert not failures, "\n".join(failures)
    assert len(rows) == len(FILES)


@pytest.mark.skipif(not FILES, reason="example-robot-data is not installed")
def test_the_franka_with_its_fingers_locked_is_the_arm_with_the_fingers_fixed():
    path = ROBOTS / "panda_description/urdf/panda.urdf"
    full = ic.Robot.from_urdf(path)
    assert full.dof == 9
    locked = ic.Robot.from_urdf(
        path, lock={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.03}
    )
    assert locked.dof == 7
    assert locked.locked_joints == {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.03}
    rng = np.random.default_rng(3)
    keep = [full.joint_names.index(n) for n in locked.joint_names]
    for _ in range(5):
        q = rng.uniform(full.lower, full.upper)
        q[full.joint_names.index("panda_finger_joint1")] = 0.02
        q[full.joint_names.index("panda_finger_joint2")] = 0.03
        v = rng.uniform(-1, 1, full.dof)
        v[7:] = 0.0
        m = full.mass_matrix(q)[np.ix_(keep, keep)]
        assert relative_error(locked.mass_matrix(q[keep]), m) < 1e-12
        b = full.bias(q, v)[keep]
        assert relative_error(locked.bias(q[keep], v[keep]), b) < 1e-12
        for link in locked.link_names:
            assert relative_error(
                locked.frame_pose(q[keep], link)[0], full.frame_pose(q, link)[0]
            ) < 1e-12
    # And against Pinocchio's own reduction of the same model.
    model = pin.buildModelFromUrdf(str(path))
    ids = [model.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    q0 = pin.neutral(model)
    q0[model.joints[ids[0]].idx_q] = 0.02
    q0[model.joints[ids[1]].idx_q] = 0.03
    reduced = pin.buildReducedModel(model, ids, q0)
    data = reduced.createData()
    q = rng.uniform(locked.lower, locked.upper)
    m = pin.crba(reduced, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    assert relative_error(locked.mass_matrix(q), m) < TOLERANCE


@pytest.mark.skipif(not FILES, reason="example-robot-data is not installed")
def test_a_locked_joint_must_exist_and_lie_within_its_limits():
    path = ROBOTS / "panda_description/urdf/panda.urdf"
    with pytest.raises(ValueError, match="no moving joint of that name"):
        ic.Robot.from_urdf(path, lock={"nowhere": 0.0})
    with pytest.raises(ValueError, match="outside its limits"):
        ic.Robot.from_urdf(path, lock={"panda_finger_joint1": 1.0})


def test_the_shipped_urdf_files_match_pinocchio():
    from conftest import REPO

    rng = np.random.default_rng(11)
    files = sorted(REPO.glob("robots/*/*.urdf"))
    assert files
    print("\n| robot file | joints | worst relative error |\n|---|---:|---:|")
    for path in files:
        robot = ic.Robot.from_urdf(path)
        assert robot.warnings == []
        worst = compare(robot, path, rng)
        print(f"| {path.relative_to(REPO)} | {robot.dof} | {worst:.1e} |")
        assert worst < TOLERANCE, path
