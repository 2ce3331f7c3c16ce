"""invariance_control.gym.SafetyFilter on Gymnasium's MuJoCo reacher: a workspace
plane on the fingertip that a random policy crosses and the filtered one never
does, measured on MuJoCo's own state after every step; the model built from the
environment's MJCF (gear, ctrlrange, dt, the target's joints held); bad
descriptions refused."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")

from invariance_control.gym import SafetyFilter  # noqa: E402

# y <= 0.1 m on the fingertip's origin: the reacher starts near y = 0 and its
# fingertip sweeps a circle of 0.21 m radius.
WALL = 0.1
PLANE = {"kind": "plane", "body": "fingertip", "normal": [0.0, 1.0, 0.0], "offset": WALL}


def make():
    return gymnasium.make("Reacher-v5")


def fingertip_y(env):
    base = env.unwrapped
    return float(base.data.body("fingertip").xpos[1])


def worst_y(env, steps, seed):
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    worst, infos = -np.inf, []
    for _ in range(steps):
        action = rng.uniform(-1.0, 1.0, size=env.action_space.shape)
        _, _, terminated, truncated, info = env.step(action)
        worst = max(worst, fingertip_y(env))
        infos.append(info.get("safety_filter"))
        if terminated or truncated:
            env.reset()
    return worst, infos


def test_the_model_is_the_environments_arm():
    env = SafetyFilter(make(), [PLANE])
    base = env.unwrapped
    assert env.robot.joint_names == ["joint0", "joint1"]
    # dt = timestep * frame_skip; RK4 as the reacher's file says.
    assert env.dt == pytest.approx(base.model.opt.timestep * base.frame_skip)
    assert env.dt == pytest.approx(0.02)
    assert env.integrator == "RK4"
    # The file's armature 1 and damping 1; the gear 200 of the motors.
    assert list(env.robot.armature) == [1.0, 1.0]
    assert list(env.robot.damping) == [1.0, 1.0]
    lo, hi = env._torque
    assert list(hi) == [200.0, 200.0] and list(lo) == [-200.0, -200.0]
    # The arm's mass matrix against MuJoCo's at a configuration.
    env.reset(seed=3)
    import mujoco

    q = env.state()[:2]
    full = np.zeros((base.model.nv, base.model.nv))
    mujoco.mj_forward(base.model, base.data)
    mujoco.mj_fullM(base.model, base.data, full)
    dofs = env._qvel
    np.testing.assert_allclose(
        env.robot.mass_matrix(q), full[np.ix_(dofs, dofs)], rtol=1e-9, atol=1e-12
    )


@pytest.mark.parametrize("law", ["smooth", "novel"])
def test_a_random_policy_crosses_the_plane_and_the_filtered_one_never_does(law):
    steps = 1000
    unfiltered, _ = worst_y(make(), steps, seed=1)
    assert unfiltered > WALL + 0.05, unfiltered
    env = SafetyFilter(make(), [PLANE, {"kind": "joint_limits"}], law=law)
    filtered, infos = worst_y(env, steps, seed=1)
    assert filtered <= WALL, filtered - WALL
    # The filter acted, and said so per step.
    assert any(i["active"] for i in infos)
    assert all(np.all(np.abs(i["action"]) <= 1.0) for i in infos)
    assert {i["integrator"] for i in infos} == {"RK4"}
    assert all(len(i["cases"]) == len(env.constraints.kinds) for i in infos)


def test_bad_descriptions_are_refused_with_the_constraint_named():
    cases = [
        ([], "at least one"),
        ([{"kind": "ball"}], "kind 'ball'"),
        ([{"kind": "plane", "body": "fingertip", "normal": [0, 1, 0]}], "missing 'offset'"),
        ([dict(PLANE, body="nowhere")], "constraint 0"),
        ([dict(PLANE, colour="red")], "unknown keys ['colour']"),
    ]
    for constraints, needle in cases:
        with pytest.raises(ValueError, match=None) as e:
            SafetyFilter(make(), constraints)
        assert needle in str(e.value), str(e.value)
    with pytest.raises(ValueError, match="gamma"):
        SafetyFilter(make(), [PLANE], gamma=1.0)
    with pytest.raises(ValueError, match="MuJoCo"):
        SafetyFilter(gymnasium.make("CartPole-v1"), [PLANE])
