"""Per-call cost of the filter from Python on the busy panda-obstacles sample (428
constraints: 8 link spheres against 50 obstacles, the URDF joint position and
velocity limits), the chattering-reduction law, without input limits.

    cargo bench -p invariance-sim --bench panda      # writes the sample
    python python/benchmarks/panda_obstacles.py [--sample FILE] [--calls N]
        [--batches B] [--repeats R]

The state, the nominal command and the constraint set are those the panda bench
of invariance-sim writes to target/panda-obstacles-sample.json (the busiest
sample of a 3 s unbounded run of the novel law); the set is built from the URDF
as crates/invariance-capi/benches/capi.rs builds it for the Rust filter and the
C API, in the same order, so the three time the same sample. It prints the
command, to compare with the one the capi bench prints for the Rust filter.

Every batch times N calls of `Filter.step` in a plain loop with perf_counter_ns
(wall clock) and process_time_ns (this process's CPU time); the B batches are
repeated R times. The table gives the median per call over all batches and the
smallest of the R medians, the figure least disturbed by other work on the
machine.

With --only-calls N it makes the same set-up, calls `Filter.step` N times and
prints nothing else, for a counter of instructions: under
`valgrind --tool=callgrind`, the difference between two values of N divided by
their difference is the instructions of one call from the Python loop, to put
beside those of the Rust filter (CAPI_BENCH_CALLS in the capi bench).
"""

import argparse
import json
import os
import platform
import statistics

import numpy as np

import invariance_control as ic
from step import batches_of  # the batches of the paper plant's script, beside this one

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def build_filter(sample):
    robot = ic.Robot.from_urdf(os.path.join(ROOT, sample["urdf"]))
    constraints = ic.RobotConstraints(robot)
    # Spheres link by link, then the position and the velocity limits (the
    # order of the capi bench).
    for link in sample["links"]:
        for x, y, z, r in sample["obstacles"]:
            constraints = constraints.keep_out_sphere(
                link,
                radius=sample["radius"],
                obstacle_center=[x, y, z],
                obstacle_radius=r,
                gamma=sample["gamma"],
            )
    constraints = constraints.joint_limits(sample["gamma"], margin=0.0)
    constraints = constraints.joint_velocity_limits(sample["velocity_gamma"], fraction=1.0)
    return ic.Filter(constraints, ic.ChatteringReductionLaw())


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--sample", default=os.path.join(ROOT, "target", "panda-obstacles-sample.json")
    )
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--batches", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--only-calls", type=int, default=None)
    args = parser.parse_args()

    with open(args.sample) as f:
        sample = json.load(f)
    f = build_filter(sample)
    x = np.array(sample["x"])
    u_no = np.array(sample["u_no"])
    dt = sample["sampling_interval"]
    if args.only_calls is not None:
        for _ in range(args.only_calls):
            f.step(x, u_no, dt)
        return
    u = f.step(x, u_no, dt)
    report = f.report()
    print(
        f"busy sample: {len(report.targets)} constraints, {len(report.active)} active, "
        f"rounds {report.rounds}, command {[float(v) for v in u]}"
    )
    for _ in range(2_000):  # warm-up
        f.step(x, u_no, dt)

    walls, cpus = [], []
    for _ in range(args.repeats):
        wall, cpu = batches_of(f.step, (x, u_no, dt), args.calls, args.batches)
        walls.append(wall)
        cpus.append(cpu)
    print(
        f"Python {platform.python_version()}, numpy {np.__version__}, "
        f"{args.repeats} x {args.batches} batches of {args.calls} calls"
    )
    print("| `Filter.step` per call | median, all batches | least median of a repeat |")
    print("|---|---:|---:|")
    for name, runs in (("wall (perf_counter_ns)", walls), ("CPU (process_time_ns)", cpus)):
        every = [t for run in runs for t in run]
        least = min(statistics.median(run) for run in runs)
        print(f"| {name} | {statistics.median(every) / 1000:.2f} us | {least / 1000:.2f} us |")


if __name__ == "__main__":
    main()
