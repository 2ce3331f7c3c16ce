"""Per-call cost of the filter from Python on the paper's plant with four
constraints (M = 15 kg I3, the planes of Table I with h1, gamma = -18).

    python python/benchmarks/step.py [--calls N] [--batches B]

Times `Filter.step` and `OutputFilter.step_outputs` with the chattering-reduction
law, each with a new result array and with `out=`, at a state far from every
constraint (the nominal command passes) and at one near the upper right corner
(two constraints active). Every batch times N calls of the bound method in a
plain loop; the figure is the median over B batches of the time per call, as
wall clock (perf_counter) and as this process's CPU time (process_time), which a
machine shared with other work disturbs less.
"""

import argparse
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


def per_call(fn, args, calls, batches):
    wall, cpu = [], []
    for _ in range(batches):
        w, c = time.perf_counter_ns(), time.process_time_ns()
        for _ in range(calls):
            fn(*args)
        cpu.append((time.process_time_ns() - c) / calls)
        wall.append((time.perf_counter_ns() - w) / calls)
    return statistics.median(wall) / 1e3, statistics.median(cpu) / 1e3


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20_000)
    parser.add_argument("--batches", type=int, default=25)
    args = parser.parse_args()

    model = ic.mechanical(MASS, NORMALS, OFFSETS, -18.0)
    f = ic.Filter(model, ic.ChatteringReductionLaw())
    low = ic.OutputFilter.for_model(model, ic.ChatteringReductionLaw())
    out = np.empty(3)
    f.step(CORNER, U_NOMINAL, DT)
    active = f.report().active
    assert len(active) == 2, active

    print(f"invariance_control {ic.__version__}, Python {platform.python_version()}, "
          f"NumPy {np.__version__}, {args.batches} batches of {args.calls} calls")
    print("| call | state | median wall [us] | median CPU [us] |")
    print("|---|---|---:|---:|")
    for state_name, x in [("free", FREE), ("corner, 2 active", CORNER)]:
        xi, a, b = model.evaluate(x)
        cases = [
            ("step(x, u, dt)", f.step, (x, U_NOMINAL, DT)),
            ("step(x, u, dt, out)", f.step, (x, U_NOMINAL, DT, out)),
            ("step_outputs(xi, a, b, u, dt)", low.step_outputs, (xi, a, b, U_NOMINAL, DT)),
            ("step_outputs(xi, a, b, u, dt, out)", low.step_outputs, (xi, a, b, U_NOMINAL, DT, out)),
        ]
        for name, fn, fn_args in cases:
            wall, cpu = per_call(fn, fn_args, args.calls, args.batches)
            print(f"| `{name}` | {state_name} | {wall:.2f} | {cpu:.2f} |")


if __name__ == "__main__":
    main()
