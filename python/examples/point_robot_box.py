"""A point robot kept inside a box: the problem a CBF library's first example
solves, written for this project.

    python python/examples/point_robot_box.py

A 1 kg point robot in 3D (double integrator, x = (p, v), u = force) under a PD
controller that drives it towards a target outside the box -1 <= p_i <= 1. The
box is six planes on the Cartesian robot `M q'' = u` (`cartesian_robot`, exact
derivatives). Sampled at 240 Hz, the plant stepped exactly under the held force;
the constraints are checked at the samples and at 10 points inside every interval.
Prints, for every law, the largest violation, the switches between passing and
correcting, the total variation of the command and the time per filter call.
"""

import time

import numpy as np

import invariance_control as ic

MASS = 1.0
DT = 1.0 / 240.0
TARGET = np.array([3.0, 1.0, 1.0])
KP, KD = 1.0, 1.0  # the PD gains of the nominal controller
GAMMA = -1.0  # m/s^2: the braking the filter may always ask for
LAM = 1.0  # rad/s: the barrier pole of cbf_qp and smooth, (s + 1)^2
LAWS = ["unfiltered", "standard", "novel", "smooth", "cbf_qp"]


def box_model():
    """The six faces p_i - 1 <= 0 and -p_i - 1 <= 0."""
    normals = np.vstack([np.eye(3), -np.eye(3)])
    return ic.cartesian_robot([MASS] * 3, normals, [-1.0] * 6, GAMMA)


def law_of(name):
    return ic.law(name, lam=LAM) if name in ("smooth", "cbf_qp") else name


def simulate(law="smooth", duration=10.0, start=(0.0, 0.0, 0.0)):
    """The closed loop; returns the metrics and the final state."""
    flt = None if law == "unfiltered" else ic.Filter(box_model(), law_of(law))
    x = np.concatenate([np.asarray(start, float), np.zeros(3)])
    u = np.zeros(3)
    worst, switches, variation, corrected = -np.inf, 0, 0.0, False
    previous, times = None, []
    for k in range(int(round(duration / DT))):
        p, v = x[:3], x[3:]
        u_nominal = KP * (TARGET - p) - KD * v
        if flt is None:
            u[:] = u_nominal
        else:
            begin = time.perf_counter_ns()
            flt.step(x, u_nominal, DT, out=u)
            times.append(time.perf_counter_ns() - begin)
        now = bool(np.any(np.abs(u - u_nominal) > 1e-9))
        switches += int(k > 0 and now != corrected)
        corrected = now
        if previous is not None:
            variation += np.abs(u - previous).sum()
        previous = u.copy()
        acceleration = u / MASS
        for j in range(11):
            s = DT * j / 10.0
            q = p + v * s + 0.5 * acceleration * s * s
            worst = max(worst, np.max(np.abs(q)) - 1.0)
        x = np.concatenate([p + v * DT + 0.5 * acceleration * DT * DT, v + acceleration * DT])
    metrics = {
        "max_violation": max(worst, 0.0),
        "switches": switches,
        "total_variation_u": variation,
        "step_time_median_us": float(np.median(times)) / 1e3 if times else 0.0,
    }
    return metrics, x


def main():
    print("| law | max_violation [m] | switches | total_variation_u [N] | median time per call [us] |")
    print("|---|---:|---:|---:|---:|")
    for law in LAWS:
        m, x = simulate(law)
        print(f"| {law} | {m['max_violation']:.3e} | {m['switches']} | "
              f"{m['total_variation_u']:.2f} | {m['step_time_median_us']:.2f} |")


if __name__ == "__main__":
    main()
