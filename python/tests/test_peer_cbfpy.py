"""The box problem against a peer CBF library (cbfpy, from the Python registry):
the same point robot, nominal controller and barrier pole (its default class-K
functions alpha(h) = h give the barrier polynomial (s + 1)^2, `lam = 1`), its QP
hard-constrained and solved tightly. `cbf_qp` and `smooth` must end in the same
state (1e-3) with a total variation within 10 %."""

import importlib.util
import os
import pathlib

import numpy as np
import pytest

os.environ.setdefault("JAX_ENABLE_X64", "True")
os.environ.setdefault("JAX_PLATFORMS", "cpu")
cbfpy = pytest.importorskip("cbfpy")
import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def example():
    spec = importlib.util.spec_from_file_location("box", EXAMPLES / "point_robot_box.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def peer_run(ex, duration):
    class Box(cbfpy.CBFConfig):
        def __init__(self):
            super().__init__(n=6, m=3, relax_qp=False, solver_tol=1e-9)

        def f(self, z):
            return jnp.concatenate([z[3:], jnp.zeros(3)])

        def g(self, z):
            return jnp.vstack([jnp.zeros((3, 3)), jnp.eye(3) / ex.MASS])

        def h_2(self, z):  # the peer's sign: h >= 0 is safe
            return jnp.concatenate([1.0 - z[:3], z[:3] + 1.0])

    safety_filter = jax.jit(cbfpy.CBF.from_config(Box()).safety_filter)
    x, previous, variation = np.zeros(6), None, 0.0
    for _ in range(int(round(duration / ex.DT))):
        p, v = x[:3], x[3:]
        u_nominal = ex.KP * (ex.TARGET - p) - ex.KD * v
        u = np.asarray(safety_filter(jnp.asarray(x), jnp.asarray(u_nominal)))
        if previous is not None:
            variation += np.abs(u - previous).sum()
        previous = u
        acceleration = u / ex.MASS
        x = np.concatenate([p + v * ex.DT + 0.5 * acceleration * ex.DT**2, v + acceleration * ex.DT])
    return x, variation


def test_cbf_qp_and_smooth_reproduce_the_peer_on_the_box_problem():
    ex = example()
    peer_state, peer_variation = peer_run(ex, duration=10.0)
    for law in ("cbf_qp", "smooth"):
        metrics, state = ex.simulate(law, duration=10.0)
        assert metrics["max_violation"] == 0.0
        np.testing.assert_allclose(state, peer_state, rtol=0, atol=1e-3, err_msg=law)
        assert abs(metrics["total_variation_u"] - peer_variation) <= 0.1 * peer_variation, law
