"""A pendulum written in NumPy with the filter in its loop through
`OutputFilter.step_outputs`: the plant and its constraint outputs live in Python,
the filter's numbers in Rust.

    python python/examples/pendulum.py [--plot]

m l^2 theta'' = u - m g l sin(theta) - c theta'. A PD controller swings the
pendulum towards references beyond the joint limits theta_min <= theta <=
theta_max; the filter keeps the angle inside them, between the samples too.
With y1 = theta - theta_max and y2 = theta_min - theta (relative degree 2), the
pseudo inputs are z_i = y_i'' = a_i u + b_i with

    a_1 = 1 / (m l^2),   b_1 = -(g / l) sin(theta) - c theta' / (m l^2),
    a_2 = -a_1,          b_2 = -b_1.
"""

import argparse

import numpy as np

import invariance_control as ic

MASS, LENGTH, GRAVITY, DAMPING = 1.2, 0.5, 9.81, 0.05
THETA_MIN, THETA_MAX = -0.6, 0.9
GAMMA = -20.0  # rad/s^2: the deceleration the filter may ask for
DT = 1e-3  # sampling interval T_A, s
SUBSTEPS = 10  # RK4 steps per interval, each also a point where h is checked
INERTIA = MASS * LENGTH**2


def dynamics(x, u):
    theta, omega = x
    return np.array(
        [omega, (u - MASS * GRAVITY * LENGTH * np.sin(theta) - DAMPING * omega) / INERTIA]
    )


def outputs(x):
    """(xi, a, b) of the two joint limits at state x."""
    theta, omega = x
    drift = -(GRAVITY / LENGTH) * np.sin(theta) - DAMPING * omega / INERTIA
    xi = np.array([[theta - THETA_MAX, omega], [THETA_MIN - theta, -omega]])
    a = np.array([[1.0 / INERTIA], [-1.0 / INERTIA]])
    b = np.array([drift, -drift])
    return xi, a, b


def reference(t):
    """Swings of growing amplitude around 0.2 rad, far beyond both limits."""
    return 0.2 + 1.5 * np.sin(1.2 * t) * min(1.0, t / 3.0)


def simulate(duration=10.0, law="novel"):
    """Runs the closed loop; returns the time, the angles, the commands and the
    largest constraint value over the samples and the RK4 points between them."""
    flt = None if law == "nominal" else ic.OutputFilter([2, 2], GAMMA, 1, law)
    samples = int(round(duration / DT))
    x = np.array([0.2, 0.0])
    u = np.empty(1)
    times, angles, commands = np.arange(samples) * DT, np.empty(samples), np.empty(samples)
    worst = -np.inf
    h = DT / SUBSTEPS
    for k, t in enumerate(times):
        u_nominal = np.array([40.0 * (reference(t) - x[0]) - 4.0 * x[1]])
        if flt is None:
            u[:] = u_nominal
        else:
            xi, a, b = outputs(x)
            flt.step_outputs(xi, a, b, u_nominal, DT, out=u)
        angles[k], commands[k] = x[0], u[0]
        for _ in range(SUBSTEPS):  # zero-order hold: u constant over the interval
            k1 = dynamics(x, u[0])
            k2 = dynamics(x + 0.5 * h * k1, u[0])
            k3 = dynamics(x + 0.5 * h * k2, u[0])
            k4 = dynamics(x + h * k3, u[0])
            x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            worst = max(worst, x[0] - THETA_MAX, THETA_MIN - x[0])
    return times, angles, commands, worst


def main():
    parser = argparse.ArgumentParser(description="pendulum between joint limits")
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--plot", action="store_true", help="draw with matplotlib")
    args = parser.parse_args()
    runs = {law: simulate(args.duration, law) for law in ["nominal", "standard", "novel"]}
    for law, (_, _, u, worst) in runs.items():
        switches = np.count_nonzero(np.abs(np.diff(u)) > 1.0)
        print(f"{law:>8}: largest constraint value {max(worst, 0.0):.3e} rad, "
              f"command jumps > 1 N m: {switches}")
    if args.plot:
        import matplotlib.pyplot as plt

        fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        for law, (t, theta, u, _) in runs.items():
            top.plot(t, theta, label=law)
            bottom.plot(t, u, label=law)
        top.plot(t, [reference(s) for s in t], "k--", lw=0.8, label="reference")
        for limit in (THETA_MIN, THETA_MAX):
            top.axhline(limit, color="grey", lw=0.8)
        top.set_ylabel("theta [rad]")
        bottom.set_ylabel("u [N m]")
        bottom.set_xlabel("t [s]")
        top.legend()
        plt.show()


if __name__ == "__main__":
    main()
