"""Adaptive cruise control: a car that wants to drive at 24 m/s behind a slower
car. The third problem of a CBF library's examples, written for this project with
the plant in NumPy and the filter through `OutputFilter.step_outputs`.

    python python/examples/adaptive_cruise_control.py

Ego speed v, gap D to the lead car driving at v_0 = 14 m/s:
m v' = u - F_r(v), F_r = f_0 + f_1 v + f_2 v^2 (rolling resistance and drag),
D' = v_0 - v, the force bounded by |u| <= 0.3 m g (input limits, SPEC 10).

The peer states the constraint as a time headway, 1.8 v - D <= 0, of relative
degree 1. Within this force bound it cannot be held at these speeds: on its
boundary it needs v' = (v_0 - v) / 1.8, -5.6 m/s^2 at 24 m/s, beyond the 2.94
m/s^2 the brakes give (every law crosses it, by 1.2 to 2.3 m). Here the
constraint is the gap itself, D >= D_min = 1.8 v_0 + 5 m (the headway at the lead
car's speed with 5 m to spare), of relative degree 2:

    y = D_min - D,   y' = v - v_0,   y'' = (u - F_r) / m = a u + b,
    a = 1 / m,       b = -F_r(v) / m.

Its invariance function includes the braking distance at gamma = -2.5 m/s^2, so
the filter starts braking where braking at gamma still ends before the bound. The
nominal controller is a proportional speed loop. RK4 at 100 Hz sampling with 10
sub-steps, the constraint checked at each sub-step.
"""

import time

import numpy as np

import invariance_control as ic

MASS, GRAVITY = 1650.0, 9.81
F0, F1, F2 = 0.1, 5.0, 0.25
V_LEAD, V_WANTED = 14.0, 24.0
GAP_MIN = 1.8 * V_LEAD + 5.0  # m
DT, SUBSTEPS = 0.01, 10
GAMMA = -2.5  # m/s^2: a deceleration the brakes always give, within 0.3 g
U_MAX = 0.3 * MASS * GRAVITY
LAWS = ["unfiltered", "standard", "novel", "smooth", "cbf_qp"]


def resistance(v):
    return F0 + F1 * v + F2 * v * v


def dynamics(x, u):
    v, gap = x
    return np.array([(u - resistance(v)) / MASS, V_LEAD - v])


def outputs(x):
    v, gap = x
    xi = np.array([GAP_MIN - gap, v - V_LEAD])
    a = np.array([[1.0 / MASS]])
    b = np.array([-resistance(v) / MASS])
    return xi, a, b


def simulate(law="smooth", duration=30.0):
    limits = (np.array([-U_MAX]), np.array([U_MAX]))
    flt = None
    if law != "unfiltered":
        chosen = ic.law(law, lam=0.5) if law in ("smooth", "cbf_qp") else law
        flt = ic.OutputFilter([2], GAMMA, 1, chosen, input_limits=limits)
    x = np.array([20.0, 100.0])
    u = np.zeros(1)
    worst, switches, variation, corrected, previous, times = -np.inf, 0, 0.0, False, None, []
    h = DT / SUBSTEPS
    for k in range(int(round(duration / DT))):
        u_nominal = np.clip([400.0 * (V_WANTED - x[0]) + resistance(x[0])], -U_MAX, U_MAX)
        if flt is None:
            u[:] = u_nominal
        else:
            xi, a, b = outputs(x)
            begin = time.perf_counter_ns()
            flt.step_outputs(xi, a, b, u_nominal, DT, out=u)
            times.append(time.perf_counter_ns() - begin)
        now = bool(abs(u[0] - u_nominal[0]) > 1e-9)
        switches += int(k > 0 and now != corrected)
        corrected = now
        if previous is not None:
            variation += abs(u[0] - previous)
        previous = u[0]
        for _ in range(SUBSTEPS):
            k1 = dynamics(x, u[0])
            k2 = dynamics(x + 0.5 * h * k1, u[0])
            k3 = dynamics(x + 0.5 * h * k2, u[0])
            k4 = dynamics(x + h * k3, u[0])
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            worst = max(worst, GAP_MIN - x[1])
    return {
        "max_violation": max(worst, 0.0),
        "switches": switches,
        "total_variation_u": variation,
        "step_time_median_us": float(np.median(times)) / 1e3 if times else 0.0,
        "final_speed": x[0],
    }


def main():
    print("| law | max_violation [m] | switches | total_variation_u [N] | median time per call [us] |")
    print("|---|---:|---:|---:|---:|")
    for law in LAWS:
        m = simulate(law)
        print(f"| {law} | {m['max_violation']:.3e} | {m['switches']} | "
              f"{m['total_variation_u']:.1f} | {m['step_time_median_us']:.2f} |")


if __name__ == "__main__":
    main()
