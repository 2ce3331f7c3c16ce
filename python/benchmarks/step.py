"""Per-call cost of the filter from Python on the paper's plant with four
constraints (M = 15 kg I3, the planes of Table I with h1, gamma = -18).

    python python/benchmarks/step.py [--calls N] [--batches B] [--repeats R]

Times `Filter.step` and `OutputFilter.step_outputs` with the chattering-reduction
law, each with a new result array and with `out=`, at a state far from every
constraint (the nominal command passes) and at one near the upper right corner
(two constraints active). Every batch times N calls of the bound method in a
plain loop, timed with perf_counter_ns (wall clock) and process_time_ns (this
process's CPU time, which a machine shared with other work disturbs less). The
B batches are repeated R times, the cases interleaved; the table gives the
median per call over all batches and the smallest of the R medians, which is
the figure least disturbed by other work on the machine.
"""

import argparse
import os
import platform
import statistics
import time

import numpy as np

import invariance_control as ic

MASS = [15.0, 15.0, 15.0]
NORMALS = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.86, 1.0, 0.0]]
OFFSETS = [0.57, 0.13, -0.70, -1.0]
FREE = np.array([0.62, 0.25, 0.0, 0.05, 0.02, 0.0])
CORNER = np.array([0.6995, 0.3963, 0.0, 0.3, 0.2, 0.0])
U_NOMINAL = np.array([100.0, 80.0, 0.0])
DT = 1e-3


def batches_of(fn, args, calls, batches):
    """Wall and CPU time per call [ns] of every batch."""
    wall, cpu = [], []
    for _ in range(batches):
        w, c = time.perf_counter_ns(), time.process_time_ns()
        for _ in range(calls):
            fn(*args)
        cpu.append((time.process_time_ns() - c) / calls)
        wall.append((time.perf_counter_ns() - w) / calls)
    return wall, cpu


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=1_000)
    parser.add_argument("--batches", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()

    model = ic.cartesian_robot(MASS, NORMALS, OFFSETS, -18.0)
    f = ic.Filter(model, ic.ChatteringReductionLaw())
    low = ic.OutputFilter.for_model(model, ic.ChatteringReductionLaw())
    out = np.empty(3)
    f.step(CORNER, U_NOMINAL, DT)
    active = f.report().active
    assert len(active) == 2, active

    print(f"invariance_control {ic.__version__}, Python {platform.python_version()}, "
          f"NumPy {np.__version__}, {args.repeats} x {args.batches} batches of "
          f"{args.calls} calls, load average {os.getloadavg()[0]:.2f}")
    cases = []
    for state_name, x in [("free", FREE), ("corner, 2 active", CORNER)]:
        xi, a, b = model.evaluate(x)
        cases += [
            ("step(x, u, dt)", state_name, f.step, (x, U_NOMINAL, DT)),
            ("step(x, u, dt, out)", state_name, f.step, (x, U_NOMINAL, DT, out)),
            ("step_outputs(xi, a, b, u, dt)", state_name, low.step_outputs,
             (xi, a, b, U_NOMINAL, DT)),
            ("step_outputs(xi, a, b, u, dt, out)", state_name, low.step_outputs,
             (xi, a, b, U_NOMINAL, DT, out)),
        ]
    wall = [[] for _ in cases]
    cpu = [[] for _ in cases]
    for _ in range(args.repeats):
        for i, (_, _, fn, fn_args) in enumerate(cases):
            w, c = batches_of(fn, fn_args, args.calls, args.batches)
            wall[i].append(w)
            cpu[i].append(c)
    print("| call | state | median wall [us] | min of medians, wall [us] | median CPU [us] |")
    print("|---|---|---:|---:|---:|")
    for i, (name, state_name, _, _) in enumerate(cases):
        all_wall = [t for run in wall[i] for t in run]
        all_cpu = [t for run in cpu[i] for t in run]
        least = min(statistics.median(run) for run in wall[i])
        print(f"| `{name}` | {state_name} | {statistics.median(all_wall) / 1e3:.2f} | "
              f"{least / 1e3:.2f} | {statistics.median(all_cpu) / 1e3:.2f} |")


if __name__ == "__main__":
    main()
