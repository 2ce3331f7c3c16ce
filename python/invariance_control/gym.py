"""A Gymnasium wrapper that filters the actions of a torque-driven MuJoCo
environment through the library (issue 25, section 4).

>>> import gymnasium
>>> from invariance_control.gym import SafetyFilter
>>> env = SafetyFilter(
...     gymnasium.make("Reacher-v5"),
...     [{"kind": "plane", "body": "fingertip", "normal": [1, 0, 0], "offset": 0.1}],
...     law="smooth",
... )

The robot model is built from the environment's own MJCF file
(``env.unwrapped.fullpath``): every joint that no motor drives (a target's or an
object's slide joints) is held at its reference position, so it does not belong to
the arm, and every remaining joint must be driven by exactly one ``motor`` on it.
An action ``a`` is the joint torque ``gear * a``; the box of the command is
``gear * ctrlrange`` (and the motor's ``forcerange`` where it has one). The
filter's sampling interval is the environment's control interval ``dt = timestep *
frame_skip``: MuJoCo holds ``ctrl`` over the ``frame_skip`` sub-steps, as the
filter's zero-order hold assumes.

The filter's model is the arm's continuous-time dynamics ``(M + armature) q'' + c
+ g + D q' = tau`` from the same file; the robot constraints of the Python package
carry no damping, so the wrapper moves the damping torque ``D q'(t_k)`` of the
sample into the command (the filter decides ``tau - D q'(t_k)``, within the box
shifted by it). What the model does not see is how the damping changes inside the
interval and the environment's integrator (``info["safety_filter"]["integrator"]``
names it): with ``RK4`` the integration error is small next to the drift of
SPEC 12, with ``Euler`` (MuJoCo integrates the damping implicitly there) and long
time steps it may not be. ``guarantee_holds`` in ``info`` is the law's report for
that model, not a statement about the simulated state.

Constraints are a list of small descriptions (``gamma`` defaults to the wrapper's
``gamma``):

* ``{"kind": "plane", "body": NAME, "normal": [nx, ny, nz], "offset": d,
  "point": [px, py, pz]}``: ``normal . p <= d`` for the point ``point`` (default
  the origin) of body ``NAME`` in world coordinates;
* ``{"kind": "joint_limits", "margin": 0.0}``: every finite position limit of the
  arm's joints (the MJCF ``range`` of a ``limited`` joint).
"""

from __future__ import annotations

from typing import Any, Sequence

import gymnasium
import numpy as np

from ._core import Filter, Robot, RobotConstraints, law as registered_law

__all__ = ["SafetyFilter"]


def _mujoco():
    import mujoco

    return mujoco


class SafetyFilter(gymnasium.Wrapper):
    """Filters every action of a torque-driven MuJoCo environment so that the
    constraints hold (see the module's documentation)."""

    def __init__(
        self,
        env: gymnasium.Env,
        constraints: Sequence[dict[str, Any]],
        law: str = "smooth",
        *,
        gamma: float = -20.0,
        law_parameters: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(env)
        mujoco = _mujoco()
        base = env.unwrapped
        model = getattr(base, "model", None)
        path = getattr(base, "fullpath", None)
        if model is None or path is None:
            raise ValueError(
                "SafetyFilter needs a MuJoCo environment (env.unwrapped.model and "
                ".fullpath)"
            )
        if not (np.isfinite(gamma) and gamma < 0.0):
            raise ValueError(f"gamma must be finite and negative, got {gamma}")

        def joint_name(j: int) -> str:
            return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j)

        # The motors: one per arm joint, the joint's torque gear * ctrl.
        motors: dict[str, int] = {}
        for a in range(model.nu):
            if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
                raise ValueError(f"actuator {a} does not drive a joint")
            if model.actuator_biastype[a] != 0 or model.actuator_gaintype[a] != 0:
                raise ValueError(f"actuator {a} is not a motor (gain fixed, no bias)")
            name = joint_name(int(model.actuator_trnid[a, 0]))
            if name in motors:
                raise ValueError(f"joint {name!r} is driven by more than one motor")
            motors[name] = a

        # Every joint without a motor is held at its reference position.
        lock = {}
        for j in range(model.njnt):
            name = joint_name(j)
            if name in motors:
                continue
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                raise ValueError(f"joint {name!r} is a free joint without a motor")
            lock[name] = float(model.qpos0[model.jnt_qposadr[j]])
        robot = Robot.from_mjcf(path, lock=lock)
        if sorted(robot.joint_names) != sorted(motors):
            raise ValueError(
                f"the arm's joints {robot.joint_names} are not the motors' joints "
                f"{sorted(motors)}"
            )
        self.robot = robot
        actuators = [motors[name] for name in robot.joint_names]
        joints = [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names
        ]
        self._qpos = np.array([model.jnt_qposadr[j] for j in joints])
        self._qvel = np.array([model.jnt_dofadr[j] for j in joints])
        self._actuators = np.array(actuators)
        self._gear = np.array([model.actuator_gear[a, 0] for a in actuators])
        if np.any(self._gear == 0.0):
            raise ValueError("a motor has gear 0")
        ctrl_lo = np.full(len(actuators), -np.inf)
        ctrl_hi = np.full(len(actuators), np.inf)
        for k, a in enumerate(actuators):
            if model.actuator_ctrllimited[a]:
                ctrl_lo[k], ctrl_hi[k] = model.actuator_ctrlrange[a]
        self._ctrl = (ctrl_lo, ctrl_hi)
        torque = np.sort(np.stack([self._gear * ctrl_lo, self._gear * ctrl_hi]), axis=0)
        for k, a in enumerate(actuators):
            if model.actuator_forcelimited[a]:
                lo, hi = model.actuator_forcerange[a]
                torque[0, k], torque[1, k] = max(torque[0, k], lo), min(torque[1, k], hi)
        # An unlimited motor: no bound on that joint (the filter takes a finite box).
        self._torque = (
            np.nan_to_num(torque[0], neginf=-1e300),
            np.nan_to_num(torque[1], posinf=1e300),
        )
        self.dt = float(model.opt.timestep) * int(getattr(base, "frame_skip", 1))
        self.integrator = mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_")

        self.constraints = _constraints(robot, constraints, gamma)
        parameters = dict(law_parameters or {})
        self.law = law
        self._filter = Filter(self.constraints, registered_law(law, **parameters))

    def state(self) -> np.ndarray:
        """The arm's state ``(q, q')`` in the order of ``robot.joint_names``."""
        data = self.env.unwrapped.data
        return np.concatenate([data.qpos[self._qpos], data.qvel[self._qvel]])

    def step(self, action):
        nominal = np.asarray(action, dtype=float)
        x = self.state()
        n = self.robot.dof
        damping = np.asarray(self.robot.damping) * x[n:]
        lo, hi = self._torque
        self._filter.set_input_limits(lo - damping, hi - damping)
        tau_nominal = self._gear * np.clip(nominal, *self._ctrl)
        u = self._filter.step(x, tau_nominal - damping, self.dt)
        filtered = np.clip((u + damping) / self._gear, *self._ctrl)
        observation, reward, terminated, truncated, info = self.env.step(
            filtered.astype(self.env.action_space.dtype)
        )
        report = self._filter.report()
        info = dict(info)
        info["safety_filter"] = {
            "action": filtered,
            "nominal_action": nominal,
            "active": list(report.active),
            "cases": list(report.cases),
            "command_source": report.command_source,
            "guarantee_holds": report.guarantee_holds,
            "input_saturated": report.input_saturated,
            "law": self.law,
            "dt": self.dt,
            "integrator": self.integrator,
        }
        return observation, reward, terminated, truncated, info


def _constraints(robot: Robot, described: Sequence[dict[str, Any]], gamma: float):
    model = RobotConstraints(robot)
    if len(described) == 0:
        raise ValueError("give at least one constraint")
    for i, c in enumerate(described):
        c = dict(c)
        kind = c.pop("kind", None)
        g = float(c.pop("gamma", gamma))
        try:
            if kind == "plane":
                point = c.pop("point", None)
                model = model.plane(
                    c.pop("body"), c.pop("normal"), float(c.pop("offset")), g, point=point
                )
            elif kind == "joint_limits":
                model = model.joint_limits(g, margin=float(c.pop("margin", 0.0)))
            else:
                raise ValueError(f"kind {kind!r}: the kinds are 'plane' and 'joint_limits'")
        except KeyError as e:
            raise ValueError(f"constraint {i} ({kind}): missing {e}") from None
        except ValueError as e:
            raise ValueError(f"constraint {i} ({kind}): {e}") from None
        if c:
            raise ValueError(f"constraint {i} ({kind}): unknown keys {sorted(c)}")
    return model
