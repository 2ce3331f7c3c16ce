"""Type stubs of the native module ``invariance_control._core``."""

from __future__ import annotations

from os import PathLike
from typing import Any, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]
Law = Union[
    "StandardLaw",
    "EulerLookAheadLaw",
    "ChatteringReductionLaw",
    "CbfQpLaw",
    "SmoothBrakingLaw",
    "RegisteredLaw",
    str,
]
Model = Union["LinearConstraints", "RobotConstraints", "PositionConstraints"]
# One axis of an obstacle motion: (knots, coefficients) or
# {"knots": ..., "coefficients": ...}.
MotionSpec = Union[tuple[ArrayLike, Sequence[ArrayLike]], dict[str, Any]]

__version__: str

class InvarianceError(Exception):
    """A failure that is not a bad argument: an overflowing corrective command,
    a plant state that becomes non-finite."""

class ScenarioError(ValueError):
    """A scenario file that cannot be parsed or used."""

class LinearConstraints:
    """Linear constraints c_i^T x + d_i <= 0 on a linear plant x' = F x + B u."""

    @property
    def state_dim(self) -> int: ...
    @property
    def input_dim(self) -> int: ...
    @property
    def relative_degrees(self) -> list[int]: ...
    @property
    def gammas(self) -> Vector: ...
    def __len__(self) -> int: ...
    @property
    def is_time_varying(self) -> bool: ...
    def evaluate(self, x: ArrayLike, t: float = 0.0) -> tuple[Vector, Vector, Vector]:
        """(xi, a, b) at state x and time t (default 0; only moving constraints
        depend on it): output states (length sum r_i), rows a_i^T (shape (l, m)),
        drift terms b_i (length l)."""
    def with_motion(
        self, i: int, knots: ArrayLike, coefficients: Sequence[ArrayLike]
    ) -> LinearConstraints:
        """A copy in which constraint i moves: offset d_i + m(t), m the piecewise
        polynomial with `knots` (strictly increasing) and one coefficient list per
        piece (1 to 8 numbers, ascending powers of t - t_j). Constant speed v:
        ``with_motion(i, [t0, t1], [[0.0, v]])``. Raises ValueError for a bad
        index or motion."""

def cartesian_robot(
    mass: ArrayLike, normals: ArrayLike, offsets: ArrayLike, gammas: ArrayLike | float
) -> LinearConstraints:
    """Planes normals[i] . q + offsets[i] <= 0 on the Cartesian robot M q'' = u,
    state x = (q, q')."""

def linear(
    drift: ArrayLike,
    input: ArrayLike,
    normals: ArrayLike,
    offsets: ArrayLike,
    gammas: ArrayLike | float,
) -> LinearConstraints:
    """Constraints normals[i] . x + offsets[i] <= 0 on x' = drift @ x + input @ u."""

class StandardLaw:
    """Standard invariance control (13)(17)(18)."""

    def __init__(self) -> None: ...
    @property
    def name(self) -> str: ...

class EulerLookAheadLaw:
    """The Euler look-ahead reconstruction of [9] (SPEC 5)."""

    def __init__(
        self, alpha_1: float = 0.25, alpha_2: float = 0.75, k: float = 50.0
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def parameters(self) -> tuple[float, float, float]: ...

class ChatteringReductionLaw:
    """The chattering-reduction law (26)-(28)."""

    def __init__(self) -> None: ...
    @property
    def name(self) -> str: ...

class CbfQpLaw:
    """The CBF-QP baseline with poles at -lam (rad/s)."""

    def __init__(
        self, lam: float | Sequence[float] = 20.0, *, reuse_solver: bool = False
    ) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def reuse_solver(self) -> bool: ...

class SmoothBrakingLaw:
    """Smooth braking (SPEC 9): the novel law's targets capped by the barrier
    bound of (s + lam)^r, combined by the inequality projection."""

    def __init__(self, lam: float | Sequence[float] = 20.0) -> None: ...
    @property
    def name(self) -> str: ...

def fitted_pole(
    gamma: float, relative_degree: int, distance: float, sampling_interval: float
) -> float:
    """The barrier pole that fits gamma (SPEC 9.5)."""

def fitted_gamma(lam: float, relative_degree: int, distance: float) -> float:
    """The gamma a barrier pole corresponds to: the inverse of fitted_pole."""

class RegisteredLaw:
    """A law of the library's registry with its parameters (`law(...)`)."""

    @property
    def name(self) -> str: ...

def law(name: str, **parameters: float | bool | Sequence[float]) -> RegisteredLaw:
    """The law called `name` in scenario files with its parameters by keyword
    (`lam` for `lambda`)."""

def laws() -> dict[str, tuple[str, list[tuple[str, str, bool, str]]]]:
    """Every registered law: name -> (summary, [(parameter, kind, required,
    doc), ...])."""

class Report:
    """What the law did at one sample."""

    @property
    def active(self) -> list[int]: ...
    @property
    def unenforced(self) -> list[int]: ...
    @property
    def cases(self) -> list[str]: ...
    @property
    def targets(self) -> Vector: ...
    @property
    def command_source(self) -> str: ...
    @property
    def is_fallback(self) -> bool: ...
    @property
    def rounds(self) -> int: ...
    @property
    def guarantee_holds(self) -> bool: ...
    @property
    def input_saturated(self) -> bool: ...
    @property
    def shortfall(self) -> Vector: ...
    @property
    def outside_invariant_set(self) -> list[bool]: ...
    @property
    def guarantee_loss(self) -> list[str | None]: ...

class Filter:
    """The invariance filter: a constraint model and a law, one call per sample."""

    def __init__(
        self,
        model: Model,
        law: Law,
        *,
        input_limits: tuple[ArrayLike, ArrayLike] | None = None,
        model_error: float | ArrayLike | dict[str, Any] | None = None,
        actuation_delay: bool = False,
        constraint_margin: float | ArrayLike | None = None,
    ) -> None: ...
    def set_input_limits(
        self, lower: ArrayLike | None = None, upper: ArrayLike | None = None
    ) -> None:
        """The box lower <= u <= upper on the command, or none."""
    @property
    def model_error(self) -> Vector:
        """The bound eps_i the law ran on at the last sample (SPEC 14.1); zeros where it fell back to the plain law (SPEC 14.6)."""
    @property
    def model_error_at_command(self) -> Vector:
        """The declared bound at the last sample's command (SPEC 14.6)."""
    @property
    def actuation_delay(self) -> bool:
        """Whether the filter predicts through one sample of delay (SPEC 14.3)."""
    @property
    def input_limits(self) -> tuple[Vector, Vector] | None: ...
    def step_at(
        self,
        t: float,
        x: ArrayLike,
        u_nominal: ArrayLike,
        dt: float,
        out: Vector | None = None,
    ) -> Vector:
        """One sample at time t, for constraints that move."""
    def step(
        self,
        x: ArrayLike,
        u_nominal: ArrayLike,
        dt: float,
        out: Vector | None = None,
    ) -> Vector:
        """The command for state x and nominal command u_nominal over dt."""
    def set_obstacle(
        self,
        row: int,
        position: ArrayLike,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
        *,
        t: float = 0.0,
    ) -> None:
        """The obstacle of constraint `row` as measured at time t (SPEC 13)."""
    def set_offset(
        self,
        row: int,
        offset: float,
        rate: float = 0.0,
        acceleration: float = 0.0,
        *,
        t: float = 0.0,
    ) -> None:
        """The offset of the plane of constraint `row` as measured at time t."""
    def clear_measurement(self, row: int) -> None:
        """Back to the model's own geometry for constraint `row`."""
    def report(self) -> Report: ...
    @property
    def command(self) -> Vector: ...
    @property
    def law(self) -> str: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def input_dim(self) -> int: ...

class OutputFilter:
    """The filter for your own dynamics: you pass xi, a, b at every sample."""

    def __init__(
        self,
        relative_degrees: Sequence[int],
        gammas: ArrayLike | float,
        input_dim: int,
        law: Law,
        *,
        input_limits: tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None: ...
    @staticmethod
    def for_model(model: Model, law: Law) -> OutputFilter: ...
    def set_input_limits(
        self, lower: ArrayLike | None = None, upper: ArrayLike | None = None
    ) -> None:
        """The box lower <= u <= upper on the command, or none."""
    @property
    def input_limits(self) -> tuple[Vector, Vector] | None: ...
    def step_outputs(
        self,
        xi: ArrayLike,
        a: ArrayLike,
        b: ArrayLike,
        u_nominal: ArrayLike,
        dt: float,
        out: Vector | None = None,
    ) -> Vector:
        """The command from the constraints' outputs xi, a, b."""
    def report(self) -> Report: ...
    @property
    def command(self) -> Vector: ...
    @property
    def law(self) -> str: ...
    @property
    def relative_degrees(self) -> list[int]: ...
    @property
    def input_dim(self) -> int: ...
    def __len__(self) -> int: ...

class PositionConstraints:
    """Planes, keep-out spheres and keep-in balls on the position of a plant,
    derivatives by automatic differentiation in Rust."""

    @staticmethod
    def cartesian_robot(mass: ArrayLike) -> PositionConstraints:
        """On M q'' = u, position q (1 to 3 axes)."""
    @staticmethod
    def linear(drift: ArrayLike, input: ArrayLike, output: ArrayLike) -> PositionConstraints:
        """On x' = drift @ x + input @ u, position output @ x."""
    def plane(self, normal: ArrayLike, offset: float, gamma: float) -> PositionConstraints:
        """normal . p + offset <= 0."""
    def keep_out_sphere(
        self, center: ArrayLike, radius: float, gamma: float
    ) -> PositionConstraints:
        """R - |p - c| <= 0 (radius >= 0)."""
    def keep_in_ball(self, center: ArrayLike, radius: float, gamma: float) -> PositionConstraints:
        """|p - c| - R <= 0 (radius > 0)."""
    @property
    def kinds(self) -> list[str]: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def input_dim(self) -> int: ...
    @property
    def relative_degrees(self) -> list[int]: ...
    @property
    def gammas(self) -> Vector: ...
    def __len__(self) -> int: ...
    def evaluate(self, x: ArrayLike, t: float = 0.0) -> tuple[Vector, Matrix, Vector]: ...

def run_scenario(
    path: str | PathLike[str],
    out: str | PathLike[str] | None = None,
    *,
    csv: bool = True,
    figures: bool = True,
) -> list[dict[str, Any]]:
    """Every variant with every law of a scenario file, as `invctl run`."""

def check_scenario(path: str | PathLike[str]) -> dict[str, Any]:
    """Validates a scenario file, as `invctl check`."""

class Robot:
    """A fixed-base robot (serial arm or tree) from URDF or MJCF: kinematics,
    Jacobians and dynamics in the base frame."""

    @staticmethod
    def from_urdf(
        path: str | PathLike[str],
        lock: dict[str, float] | None = None,
        accept_nonphysical_inertia: bool = False,
    ) -> Robot:
        """Loads a URDF file, `lock` holding joints at positions (FileNotFoundError,
        or ValueError naming the element)."""
    @staticmethod
    def from_mjcf(
        path: str | PathLike[str],
        lock: dict[str, float] | None = None,
        accept_nonphysical_inertia: bool = False,
    ) -> Robot:
        """Loads an MJCF file (FileNotFoundError, or ValueError naming the element)."""
    @property
    def warnings(self) -> list[str]: ...
    @property
    def locked_joints(self) -> dict[str, float]: ...
    @property
    def parents(self) -> list[int]:
        """Per joint, the joint its body hangs from (-1: the base)."""
    @property
    def armature(self) -> Vector: ...
    @property
    def damping(self) -> Vector: ...
    @property
    def effort_box(self) -> tuple[Vector, Vector]:
        """(-effort, effort), infinite where the file gives no effort limit."""
    @property
    def dof(self) -> int: ...
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def link_names(self) -> list[str]: ...
    @property
    def tool(self) -> str: ...
    @property
    def lower(self) -> Vector: ...
    @property
    def upper(self) -> Vector: ...
    @property
    def velocity_limits(self) -> Vector: ...
    @property
    def effort_limits(self) -> Vector: ...
    def frame_pose(self, q: ArrayLike, link: str) -> tuple[Vector, Matrix]:
        """The link's origin, shape (3,), and rotation, shape (3, 3), in the base frame."""
    def jacobian(
        self, q: ArrayLike, link: str, point: ArrayLike | None = None
    ) -> Matrix:
        """The (6, n) Jacobian [linear; angular] of a point on the link, base frame."""
    def jacobian_dot_times_qd(
        self, q: ArrayLike, qd: ArrayLike, link: str, point: ArrayLike | None = None
    ) -> Vector:
        """J'(q, q') q', shape (6,), [linear; angular], base frame."""
    def mass_matrix(self, q: ArrayLike) -> Matrix:
        """M(q), shape (n, n)."""
    def bias(self, q: ArrayLike, qd: ArrayLike) -> Vector:
        """c(q, q') + g(q), shape (n,)."""
    def gravity(self, q: ArrayLike) -> Vector:
        """g(q), shape (n,)."""
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Vector:
        """tau = M(q) q'' + c(q, q') + g(q) (RNEA)."""
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> Vector:
        """q'' = M(q)^-1 (tau - c - g)."""

class RobotConstraints:
    """Constraints on a robot arm M(q) q'' + c + g = tau, state x = (q, q')."""

    def __init__(self, robot: Robot) -> None: ...
    def joint_limits(self, gamma: float, *, margin: float = 0.0) -> RobotConstraints:
        """Every finite URDF position limit, narrowed by `margin` on each side."""
    def joint_velocity_limits(
        self, gamma: float, *, fraction: float = 1.0
    ) -> RobotConstraints:
        """|q'_j| <= fraction * v_j for every URDF velocity limit v_j > 0."""
    def joint_position_limit(
        self, joint: int | str, lower: float, upper: float, gamma: float
    ) -> RobotConstraints: ...
    def joint_velocity_limit(
        self, joint: int | str, limit: float, gamma: float
    ) -> RobotConstraints: ...
    def plane(
        self,
        link: str,
        normal: ArrayLike,
        offset: float,
        gamma: float,
        point: ArrayLike | None = None,
        motion: MotionSpec | None = None,
    ) -> RobotConstraints:
        """normal . p <= offset for a point of `link`; `motion` moves the plane
        along its unit normal by m(t) metres."""
    def plane_motion_at(self, i: int, t: float = 0.0) -> tuple[float, float, float]:
        """(m, m', m'') of the plane in row i at time t."""
    def box(
        self,
        link: str,
        lower: ArrayLike,
        upper: ArrayLike,
        gamma: float,
        point: ArrayLike | None = None,
    ) -> RobotConstraints: ...
    def keep_out_sphere(
        self,
        link: str,
        *,
        radius: float,
        obstacle_center: ArrayLike,
        obstacle_radius: float,
        gamma: float,
        center: ArrayLike | None = None,
        obstacle_motion: Sequence[MotionSpec] | None = None,
    ) -> RobotConstraints:
        """A sphere (radius >= 0; 0 for a point) on `link` outside the obstacle
        sphere; every argument after `link` by name; `obstacle_motion`
        (three motions, x, y, z) moves the obstacle's centre to
        obstacle_center + m(t)."""
    def obstacle_center_at(self, i: int, t: float = 0.0) -> Vector:
        """The obstacle centre of keep-out sphere row i at time t."""
    @property
    def is_time_varying(self) -> bool: ...
    def orientation_cone(
        self,
        link: str,
        axis: ArrayLike,
        direction: ArrayLike,
        angle: float,
        gamma: float,
    ) -> RobotConstraints: ...
    @property
    def state_dim(self) -> int: ...
    @property
    def input_dim(self) -> int: ...
    @property
    def relative_degrees(self) -> list[int]: ...
    @property
    def gammas(self) -> Vector: ...
    @property
    def kinds(self) -> list[str]: ...
    def __len__(self) -> int: ...
    def evaluate(self, x: ArrayLike, t: float = 0.0) -> tuple[Vector, Matrix, Vector]:
        """(xi, a, b) at state x and time t, the layout of
        OutputFilter.step_outputs."""

def sweep_plan(
    path: str | PathLike[str], sets: list[str], laws: list[str] | None = None
) -> dict[str, Any]:
    """The runs of a sweep: {"path", "text", "runs"} (the Rust expansion)."""

def sweep_run(
    text: str,
    path: str | PathLike[str],
    values: list[tuple[str, float]],
    variant: str,
    law: str,
) -> dict[str, Any]:
    """One run of a sweep from the text of `sweep_plan`: its row."""

def sweep_local(
    path: str | PathLike[str],
    sets: list[str],
    laws: list[str] | None = None,
    jobs: int | None = None,
) -> list[dict[str, Any]]:
    """Every run of a sweep on the local cores: one row per run."""
