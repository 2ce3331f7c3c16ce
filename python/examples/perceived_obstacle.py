"""A point robot that a perception system tells, every sample, where an obstacle
is: the second problem of a CBF library's examples, written for this project.

    python python/examples/perceived_obstacle.py

A 1 kg point robot on a plane (double integrator) under a PD controller driving
it to (1, 0), kept inside the square -1.2 <= p_i <= 1.2 and outside an obstacle of
radius 0.2 that crosses its path at 0.8 m/s. The filter knows the obstacle only
from what is measured at each sample (`Filter.set_obstacle`, SPEC 13): its centre,
with 1e-4 m of noise, and its velocity. The constraints (planes and the keep-out
sphere on `PositionConstraints`) are differentiated in Rust. 1 kHz, the plant
stepped exactly, the true obstacle checked at 10 points inside every interval.
Prints, for every law, the worst value of h = R - |p - c| (positive: inside the
obstacle), the switches, the total variation and the time per filter call.
"""

import time

import numpy as np

import invariance_control as ic

DT = 1e-3
RADIUS = 0.2
START = np.array([0.5, -0.3])
VELOCITY = np.array([0.0, 0.8])
NOISE = 1e-4
GAMMA = -4.0  # m/s^2
LAWS = ["unfiltered", "standard", "novel", "smooth", "cbf_qp"]


def model():
    walls = ic.PositionConstraints.cartesian_robot([1.0, 1.0])
    for normal in ([1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]):
        walls.plane(normal, -1.2, gamma=GAMMA)
    return walls.keep_out_sphere(START, RADIUS, gamma=GAMMA)


def simulate(law="smooth", duration=3.0, seed=3):
    rng = np.random.default_rng(seed)
    flt = None if law == "unfiltered" else ic.Filter(model(), ic.law(law, lam=5.0)
                                                     if law in ("smooth", "cbf_qp") else law)
    p, v, u = np.zeros(2), np.zeros(2), np.zeros(2)
    worst, switches, variation, corrected, previous, times = -np.inf, 0, 0.0, False, None, []
    for k in range(int(round(duration / DT))):
        t = k * DT
        u_nominal = 20.0 * (np.array([1.0, 0.0]) - p) - 9.0 * v
        if flt is None:
            u[:] = u_nominal
        else:
            begin = time.perf_counter_ns()
            flt.set_obstacle(4, START + VELOCITY * t + rng.normal(0.0, NOISE, 2), VELOCITY, t=t)
            flt.step_at(t, np.concatenate([p, v]), u_nominal, DT, out=u)
            times.append(time.perf_counter_ns() - begin)
        now = bool(np.any(np.abs(u - u_nominal) > 1e-9))
        switches += int(k > 0 and now != corrected)
        corrected = now
        if previous is not None:
            variation += np.abs(u - previous).sum()
        previous = u.copy()
        for j in range(11):
            s = DT * j / 10.0
            q = p + v * s + 0.5 * u * s * s
            worst = max(worst, RADIUS - np.linalg.norm(q - (START + VELOCITY * (t + s))))
        p, v = p + v * DT + 0.5 * u * DT * DT, v + u * DT
    return {
        "worst_h": worst,
        "switches": switches,
        "total_variation_u": variation,
        "step_time_median_us": float(np.median(times)) / 1e3 if times else 0.0,
    }


def main():
    print("| law | worst h [m] | switches | total_variation_u [N] | median time per call [us] |")
    print("|---|---:|---:|---:|---:|")
    for law in LAWS:
        m = simulate(law)
        print(f"| {law} | {m['worst_h']:.3e} | {m['switches']} | "
              f"{m['total_variation_u']:.2f} | {m['step_time_median_us']:.2f} |")


if __name__ == "__main__":
    main()
