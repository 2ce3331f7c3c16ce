"""MJCF files against MuJoCo 4.1: the project's MJCF fixture (a tree using
every attribute the reader reads), the shipped robots' MJCF files and every
MJCF asset of Gymnasium's MuJoCo environments. Each file that loads matches
MuJoCo to 1e-9 relative at random states: the pose of every body and site,
the mass matrix (mj_fullM, joint armature included) and the bias (qfrc_bias,
c + g); every other file gives a ValueError that says why.

`python -m pytest python/tests/test_robot_mjcf.py -s` prints the table of
docs/verification.md."""

from pathlib import Path

import numpy as np
import pytest

import invariance_control as ic
from conftest import REPO

mujoco = pytest.importorskip("mujoco")

TOLERANCE = 1e-9
STATES = 5
OURS = sorted((REPO / "crates/invariance-robot/tests/mjcf").glob("tree.xml")) + sorted(
    REPO.glob("robots/*/*.xml")
)
REFUSALS = ("floating base", "is not supported", "is not derived")


def gymnasium_assets():
    try:
        import gymnasium
    except ImportError:
        return []
    d = Path(gymnasium.__file__).parent / "envs/mujoco/assets"
    return sorted(d.glob("*.xml"))


def relative_error(ours, reference):
    ours, reference = np.asarray(ours, float), np.asarray(reference, float)
    assert ours.shape == reference.shape
    scale = np.max(np.abs(reference))
    diff = np.max(np.abs(ours - reference))
    return diff / scale if scale > 1e-9 else diff


def compare(robot, path, rng):
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    names = [model.joint(i).name for i in range(model.njnt)]
    assert names == robot.joint_names
    assert model.nq == model.nv == robot.dof
    lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    worst = 0.0
    for _ in range(STATES):
        q = rng.uniform(lower, upper)
        v = rng.uniform(-1.0, 1.0, robot.dof)
        data.qpos[:] = q
        data.qvel[:] = v
        mujoco.mj_forward(model, data)
        for b in range(1, model.nbody):
            name = model.body(b).name
            if name not in robot.link_names:
                continue
            position, rotation = robot.frame_pose(q, name)
            worst = max(worst, relative_error(position, data.xpos[b]))
            worst = max(worst, relative_error(rotation, data.xmat[b].reshape(3, 3)))
        for s in range(model.nsite):
            name = model.site(s).name
            position, rotation = robot.frame_pose(q, name)
            worst = max(worst, relative_error(position, data.site_xpos[s]))
            worst = max(worst, relative_error(rotation, data.site_xmat[s].reshape(3, 3)))
        m = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, m)
        worst = max(worst, relative_error(robot.mass_matrix(q), m))
        worst = max(worst, relative_error(robot.bias(q, v), data.qfrc_bias))
    assert np.allclose(robot.armature, model.dof_armature, rtol=0, atol=0)
    assert np.allclose(robot.damping, model.dof_damping, rtol=0, atol=0)
    return worst


def check(paths):
    rng = np.random.default_rng(7)
    rows, failures = [], []
    for path in paths:
        try:
            robot = ic.Robot.from_mjcf(path)
        except ValueError as e:
            message = str(e)
            if not any(r in message for r in REFUSALS):
                failures.append(f"{path.name}: refused without a reason: {message}")
            rows.append((path.name, "-", f"refused: {message}", "-"))
            continue
        worst = compare(robot, path, rng)
        kind = "serial" if all(p == i - 1 for i, p in enumerate(robot.parents)) else "tree"
        rows.append((path.name, str(robot.dof), f"loads ({kind})", f"{worst:.1e}"))
        if not worst < TOLERANCE:
            failures.append(f"{path.name}: worst relative error {worst:e}")
    print("\n| MJCF file | joints | result | worst relative error |")
    print("|---|---:|---|---:|")
    for row in rows:
        print("| " + " | ".join(row) + " |")
    return rows, failures


def test_the_project_mjcf_files_match_mujoco():
    rows, failures = check(OURS)
    assert not failures, "\n".join(failures)
    assert all(r[2].startswith("loads") for r in rows), rows


@pytest.mark.skipif(not gymnasium_assets(), reason="gymnasium[mujoco] is not installed")
def test_gymnasium_mujoco_assets_match_mujoco_or_say_why():
    rows, failures = check(gymnasium_assets())
    assert not failures, "\n".join(failures)
    loaded = {r[0] for r in rows if r[2].startswith("loads")}
    assert {"pusher.xml", "reacher.xml"} <= loaded, rows


def test_the_fixture_reads_defaults_includes_sites_and_actuators():
    robot = ic.Robot.from_mjcf(REPO / "crates/invariance-robot/tests/mjcf/tree.xml")
    assert robot.tool == "right_tool"
    assert "right_tool" in robot.link_names and "left_hand" in robot.link_names
    i = robot.joint_names.index("finger_a_slide")
    assert (robot.lower[i], robot.upper[i]) == (0.0, 0.04)
    assert robot.armature[i] == 0.001 and robot.damping[i] == 2.0
    effort = dict(zip(robot.joint_names, robot.effort_limits))
    assert effort["torso_yaw"] == 50.0 and effort["left_shoulder"] == 40.0


def test_an_mjcf_with_a_free_joint_is_a_floating_base(tmp_path):
    path = tmp_path / "free.xml"
    path.write_text(
        '<mujoco><worldbody><body name="b"><freejoint/><geom size="0.1"/></body>'
        "</worldbody></mujoco>"
    )
    with pytest.raises(ValueError, match="floating base"):
        ic.Robot.from_mjcf(path)
