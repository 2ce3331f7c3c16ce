"""Invariance control with chattering reduction, from Python at Rust speed.

A real-time safety filter between a nominal controller and a plant: it passes the
nominal command through while no constraint ``h_i(x) <= 0`` is threatened and
otherwise emits the corrective command closest to it, so that the constraints
hold at the samples and between them. The numbers are computed by the Rust crate
``invariance-control``; arrays go in and out as float64 NumPy arrays.

>>> import numpy as np
>>> import invariance_control as ic
>>> model = ic.cartesian_robot(mass=[15.0, 15.0, 15.0], normals=[[1.0, 0.0, 0.0]],
...                            offsets=[-0.70], gammas=-18.0)
>>> f = ic.Filter(model, "novel")
>>> u = f.step([0.6974, 0.3, 0.0, 0.3, 0.0, 0.0], [100.0, 0.0, 0.0], 1e-3)
>>> bool(u[0] < 0.0), f.report().active, f.report().cases
(True, [0], ['2b'])

Contents:

* constraint models: ``cartesian_robot`` (planes on the Cartesian robot
  ``M q'' = u``, the paper's case; ``mechanical`` is its deprecated name),
  ``linear`` (linear constraints on ``x' = F x + B u``),
  ``RobotConstraints(robot)`` (planes, boxes, keep-out spheres, joint limits
  and orientation cones on a URDF arm), ``PositionConstraints`` (planes,
  keep-out spheres and keep-in balls on the position of a point mass or a
  linear plant, derivatives computed in Rust);
* run-time data: ``Filter.set_obstacle``, ``set_offset`` and
  ``clear_measurement`` set what a sensor measured before a sample;
* laws: ``ChatteringReductionLaw`` ("novel"), ``StandardLaw`` ("standard"),
  ``EulerLookAheadLaw`` ("euler"), ``CbfQpLaw`` ("cbf_qp"),
  ``SmoothBrakingLaw`` ("smooth", with ``fitted_pole`` and its inverse
  ``fitted_gamma``); ``law(name, **p)``
  for every law the library registers, ``laws()`` to list them;
* ``Filter(model, law)`` with ``step(x, u_nominal, dt)`` and ``report()``;
  ``OutputFilter(relative_degrees, gammas, input_dim, law)`` with
  ``step_outputs(xi, a, b, u_nominal, dt)`` for your own dynamics;
* robot arms: ``Robot.from_urdf(path)`` with ``frame_pose``, ``jacobian``,
  ``jacobian_dot_times_qd``, ``mass_matrix``, ``bias``, ``gravity``,
  ``inverse_dynamics`` and ``forward_dynamics``;
* scenario files: ``run_scenario(path, out=None)``, ``check_scenario(path)``;
* sweeps: ``sweep(path, sets, client=None)`` over the cross product of values
  of numeric fields, locally or on a Dask cluster; ``sweep_runs``,
  ``as_dataframe``;
* exceptions: ``ValueError`` for bad arguments, ``ScenarioError`` (a
  ``ValueError``) for invalid scenario files, ``InvarianceError`` for the rest.
"""

import warnings

from ._core import (
    CbfQpLaw,
    ChatteringReductionLaw,
    EulerLookAheadLaw,
    Filter,
    InvarianceError,
    LinearConstraints,
    OutputFilter,
    PositionConstraints,
    RegisteredLaw,
    Report,
    Robot,
    RobotConstraints,
    ScenarioError,
    SmoothBrakingLaw,
    StandardLaw,
    __version__,
    check_scenario,
    fitted_gamma,
    fitted_pole,
    cartesian_robot,
    law,
    laws,
    linear,
    run_scenario,
)
from ._sweep import as_dataframe, sweep, sweep_runs

def mechanical(mass, normals, offsets, gammas):
    """Deprecated name of ``cartesian_robot`` (until 0.2)."""
    warnings.warn(
        "invariance_control.mechanical is deprecated: use cartesian_robot",
        DeprecationWarning,
        stacklevel=2,
    )
    return cartesian_robot(mass, normals, offsets, gammas)


__all__ = [
    "CbfQpLaw",
    "ChatteringReductionLaw",
    "EulerLookAheadLaw",
    "Filter",
    "InvarianceError",
    "LinearConstraints",
    "OutputFilter",
    "PositionConstraints",
    "RegisteredLaw",
    "Report",
    "Robot",
    "RobotConstraints",
    "ScenarioError",
    "SmoothBrakingLaw",
    "StandardLaw",
    "__version__",
    "check_scenario",
    "fitted_gamma",
    "fitted_pole",
    "cartesian_robot",
    "law",
    "laws",
    "linear",
    "mechanical",
    "run_scenario",
    "as_dataframe",
    "sweep",
    "sweep_runs",
]
