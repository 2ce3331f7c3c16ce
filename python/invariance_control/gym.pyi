from typing import Any, Sequence

import gymnasium
import numpy as np
import numpy.typing as npt

from ._core import Robot, RobotConstraints

__all__ = ["SafetyFilter"]

class SafetyFilter(gymnasium.Wrapper):
    """Filters every action of a torque-driven MuJoCo environment so that the
    constraints hold."""

    robot: Robot
    constraints: RobotConstraints
    law: str
    dt: float
    integrator: str
    def __init__(
        self,
        env: gymnasium.Env,
        constraints: Sequence[dict[str, Any]],
        law: str = "smooth",
        *,
        gamma: float = -20.0,
        law_parameters: dict[str, Any] | None = None,
    ) -> None: ...
    def state(self) -> npt.NDArray[np.float64]:
        """The arm's state (q, q') in the order of robot.joint_names."""
    def step(
        self, action: npt.ArrayLike
    ) -> tuple[Any, float, bool, bool, dict[str, Any]]: ...
