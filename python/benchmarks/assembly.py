"""What assembling the constraint outputs in NumPy costs against the filter call:
a point robot (1 kg, 3 axes) in the box -1 <= p_i <= 1 with one keep-out sphere
whose centre moves, as a user with their own dynamics writes it (xi, a, b by hand
calculus in NumPy, then OutputFilter.step_outputs), against the same constraints
differentiated in Rust (PositionConstraints, Filter.set_obstacle + step_at).

    .venv/bin/python python/benchmarks/assembly.py

Each case: 5 repetitions of 200 batches of 200 calls, median and min of medians
per call, in microseconds.
"""

import statistics
import time

import numpy as np

import invariance_control as ic

DT = 1e-3
RADIUS, CENTRE, VELOCITY = 0.2, np.array([0.5, 0.1, 0.0]), np.array([0.0, 0.3, 0.0])
X = np.array([0.1, 0.2, 0.0, 0.5, -0.1, 0.0])
U = np.array([1.0, 0.5, 0.0])
GAMMA = -5.0
NORMALS = np.vstack([np.eye(3), -np.eye(3)])


def assemble(x, t):
    """(xi, a, b) of the keep-out sphere R - |p - c(t)| and the six walls."""
    p, v = x[:3], x[3:]
    c = CENTRE + VELOCITY * t
    e = p - c
    d = np.linalg.norm(e)
    n = e / d
    rel = v - VELOCITY
    xi = np.empty(14)
    xi[0], xi[1] = RADIUS - d, -n @ rel
    xi[2::2] = NORMALS @ p - 1.0
    xi[3::2] = NORMALS @ v
    a = np.vstack([-n, NORMALS])
    b = np.zeros(7)
    b[0] = -(rel @ rel - (n @ rel) ** 2) / d
    return xi, a, b


def timed(call, batches=200, per_batch=200, repeats=5):
    medians = []
    for _ in range(repeats):
        samples = []
        for _ in range(batches):
            begin = time.perf_counter_ns()
            for _ in range(per_batch):
                call()
            samples.append((time.perf_counter_ns() - begin) / per_batch / 1e3)
        medians.append(statistics.median(samples))
    return statistics.median(medians), min(medians)


def main():
    by_hand = ic.OutputFilter([2] * 7, GAMMA, 3, "novel")
    xi, a, b = assemble(X, 0.0)
    model = ic.PositionConstraints.cartesian_robot([1.0, 1.0, 1.0]).keep_out_sphere(
        CENTRE, RADIUS, gamma=GAMMA
    )
    for normal in NORMALS:
        model.plane(normal, -1.0, gamma=GAMMA)
    in_rust = ic.Filter(model, "novel")
    out = np.empty(3)

    def rust():
        in_rust.set_obstacle(0, CENTRE, VELOCITY, t=0.0)
        in_rust.step_at(0.0, X, U, DT, out=out)

    # The same command both ways (the ordering of the rows differs only).
    by_hand.step_outputs(xi, a, b, U, DT)
    rust()
    assert np.allclose(by_hand.command, out, atol=1e-12), (by_hand.command, out)
    cases = [
        ("assemble xi, a, b in NumPy", lambda: assemble(X, 0.0)),
        ("OutputFilter.step_outputs (assembled)", lambda: by_hand.step_outputs(xi, a, b, U, DT, out=out)),
        ("both: assemble + step_outputs", lambda: by_hand.step_outputs(*assemble(X, 0.0), U, DT, out=out)),
        ("PositionConstraints: set_obstacle + step_at", rust),
    ]
    print("| call | median [us] | min of medians [us] |")
    print("|---|---:|---:|")
    for name, call in cases:
        median, best = timed(call)
        print(f"| {name} | {median:.2f} | {best:.2f} |")


if __name__ == "__main__":
    main()
