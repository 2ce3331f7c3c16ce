"""Every bad argument raises the right exception with the library's message;
none crashes the interpreter."""

import numpy as np
import pytest

import invariance_control as ic
from conftest import MASS, NORMALS, OFFSETS

X = np.array([0.62, 0.25, 0.0, 0.0, 0.0, 0.0])
U = np.array([1.0, 0.0, 0.0])


@pytest.fixture
def f(paper_model):
    return ic.Filter(paper_model, "novel")


@pytest.mark.parametrize(
    "x,exc,message",
    [
        (np.zeros(5), ValueError, "state: expected length 6, got 5"),
        (np.zeros((2, 3)), ValueError, "x must be one-dimensional"),
        (np.array([np.nan, 0, 0, 0, 0, 0]), ValueError, "state[0] is not finite: NaN"),
        (np.array([0, 0, np.inf, 0, 0, 0]), ValueError, "state[2] is not finite: inf"),
        (np.zeros(6, dtype=complex), TypeError, "dtype complex128"),
        (np.zeros(6, dtype=np.longdouble), TypeError, "without loss"),
        (["a"] * 6, TypeError, "x must be an array of real numbers"),
        ("abcdef", TypeError, "x must be an array of real numbers"),
        ([[0.0, 1.0], [2.0]], TypeError, "x must be an array of real numbers"),
        (None, TypeError, "x must be an array of real numbers"),
        (1.0, ValueError, "x must be one-dimensional"),
    ],
)
def test_bad_states(f, x, exc, message):
    with pytest.raises(exc) as info:
        f.step(x, U, 1e-3)
    assert message in str(info.value)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_bad_sampling_intervals(f, dt):
    with pytest.raises(ValueError, match="sampling interval T_A must be finite and > 0"):
        f.step(X, U, dt)


def test_bad_nominal_commands_and_out(f):
    with pytest.raises(ValueError, match="u_no: expected length 3, got 2"):
        f.step(X, [1.0, 2.0], 1e-3)
    with pytest.raises(ValueError, match=r"u_no\[1\] is not finite"):
        f.step(X, [1.0, np.nan, 0.0], 1e-3)
    with pytest.raises(TypeError, match="dtype float64"):
        f.step(X, U, 1e-3, out=np.zeros(3, dtype=np.float32))
    with pytest.raises(TypeError, match="dtype float64"):
        f.step(X, U, 1e-3, out=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="out: expected length 3, got 4"):
        f.step(X, U, 1e-3, out=np.zeros(4))
    with pytest.raises(ValueError, match="C-contiguous"):
        f.step(X, U, 1e-3, out=np.zeros(6)[::2])
    readonly = np.zeros(3)
    readonly.flags.writeable = False
    with pytest.raises(ValueError, match="writable"):
        f.step(X, U, 1e-3, out=readonly)
    with pytest.raises(TypeError):
        f.step(X, U, "0.001")


def test_bad_models():
    with pytest.raises(ValueError, match="gamma must be finite and <="):
        ic.cartesian_robot(MASS, NORMALS, OFFSETS, 1.0)
    with pytest.raises(ValueError, match="gammas must be a number or have one entry"):
        ic.cartesian_robot(MASS, NORMALS, OFFSETS, [-1.0, -1.0])
    with pytest.raises(ValueError, match="symmetric positive definite"):
        ic.cartesian_robot([[1.0, 2.0], [0.0, 1.0]], [[1.0, 0.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="symmetric positive definite"):
        ic.cartesian_robot([-1.0, 1.0], [[1.0, 0.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="plane normal: expected length 3, got 2"):
        ic.cartesian_robot(MASS, [[1.0, 0.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="must not be zero"):
        ic.cartesian_robot(MASS, [[0.0, 0.0, 0.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="admissible set of the linear constraints is empty"):
        ic.cartesian_robot([1.0], [[1.0], [-1.0]], [-1.0, 2.0], -1.0)
    with pytest.raises(ValueError, match="not finite"):
        ic.cartesian_robot(MASS, [[np.nan, 0.0, 0.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="normals must be two-dimensional"):
        ic.cartesian_robot(MASS, [1.0, 0.0, 0.0], [0.0], -1.0)
    with pytest.raises(ValueError, match="mass must be a"):
        ic.cartesian_robot(np.ones((1, 1, 1)), [[1.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="no relative degree"):
        ic.linear([[0.0]], [[0.0]], [[1.0]], [0.0], -1.0)
    with pytest.raises(ValueError, match="drift matrix F columns"):
        ic.linear([[0.0, 1.0]], [[1.0]], [[1.0]], [0.0], -1.0)
    with pytest.raises(TypeError, match="constraint model"):
        ic.Filter("not a model", "novel")


def test_bad_laws(paper_model):
    known = "known: standard, euler, novel, cbf_qp, smooth"
    with pytest.raises(ValueError, match=f"law fast: no law of that name; {known}"):
        ic.Filter(paper_model, "fast")
    with pytest.raises(TypeError, match="law must be a law name"):
        ic.Filter(paper_model, 3)
    with pytest.raises(ValueError, match=f"law fast: no law of that name; {known}"):
        ic.law("fast")
    with pytest.raises(ValueError, match="law novel: unknown parameter lambda; the law takes none"):
        ic.law("novel", lam=3.0)
    with pytest.raises(ValueError, match="law euler: parameter k takes a number"):
        ic.law("euler", k=[1.0, 2.0])
    with pytest.raises(ValueError, match="law cbf_qp: parameter reuse_solver takes true or false"):
        ic.law("cbf_qp", reuse_solver=1.0)
    with pytest.raises(ValueError, match="parameter k = -1 is invalid"):
        ic.EulerLookAheadLaw(k=-1.0)
    with pytest.raises(ValueError, match="alpha_1 \\+ alpha_2"):
        ic.EulerLookAheadLaw(0.0, 0.0)
    with pytest.raises(ValueError, match="pole location must be finite and > 0"):
        ic.CbfQpLaw(0.0)
    with pytest.raises(ValueError, match="poles must not be empty"):
        ic.CbfQpLaw([])
    f = ic.Filter(paper_model, ic.CbfQpLaw([1.0, 2.0]))
    with pytest.raises(ValueError, match="poles: expected length 4, got 2"):
        f.step(X, U, 1e-3)


def test_bad_outputs():
    low = ic.OutputFilter([2, 2], -1.0, 3, "novel")
    xi, a, b = np.zeros(4) - 1.0, np.ones((2, 3)), np.zeros(2)
    low.step_outputs(xi, a, b, U, 1e-3)
    with pytest.raises(ValueError, match=r"xi: expected shape \(4,\) or \(2, 2\), got \[3\]"):
        low.step_outputs(np.zeros(3), a, b, U, 1e-3)
    with pytest.raises(ValueError, match=r"a: expected shape \(2, 3\), got \[3, 2\]"):
        low.step_outputs(xi, np.ones((3, 2)), b, U, 1e-3)
    with pytest.raises(ValueError, match="b: expected length 2, got 3"):
        low.step_outputs(xi, a, np.zeros(3), U, 1e-3)
    with pytest.raises(ValueError, match="model evaluated to a non-finite a"):
        low.step_outputs(xi, np.full((2, 3), np.inf), b, U, 1e-3)
    with pytest.raises(ValueError, match="constraint 1: the model evaluated to a non-finite xi"):
        low.step_outputs([-1.0, 0.0, np.nan, 0.0], a, b, U, 1e-3)
    with pytest.raises(ValueError, match="relative_degrees\\[0\\] must be a positive integer"):
        ic.OutputFilter([-1], -1.0, 3, "novel")
    with pytest.raises(ValueError, match="relative degree 0 is outside"):
        ic.OutputFilter([0], -1.0, 3, "novel")
    with pytest.raises(ValueError, match="relative degree 99 is outside"):
        ic.OutputFilter([99], -1.0, 3, "novel")
    with pytest.raises(ValueError, match="input must not be empty"):
        ic.OutputFilter([1], -1.0, 0, "novel")
    with pytest.raises(ValueError, match="constraint set must not be empty"):
        ic.OutputFilter([], -1.0, 1, "novel")
    mixed = ic.OutputFilter([1, 2], -1.0, 1, "novel")
    with pytest.raises(ValueError, match=r"xi: expected shape \(3,\), got \[2, 2\]"):
        mixed.step_outputs(np.zeros((2, 2)), np.ones((2, 1)), np.zeros(2), [0.0], 1e-3)


def test_an_overflowing_command_raises_the_project_exception():
    # The library's fuzz finding F2 (tests/bad_input.rs): more active constraints
    # than inputs, two vanishing rows, one half-size row with b = f64 max and a
    # nominal command of 1e305: the correction overflows.
    for law in ["standard", "euler", "novel"]:
        low = ic.OutputFilter([1, 1, 1], -1.0, 2, law)
        a = [[0.0, 0.0], [0.0, 0.0], [-0.5, 0.0]]
        b = [1.0, 1.0, np.finfo(np.float64).max]
        with pytest.raises(ic.InvarianceError, match="not finite \\(overflow\\)"):
            low.step_outputs(np.zeros(3), a, b, [1e305, 0.0], 1e-3)
    # A correction finer than the spacing of a huge nominal command
    # (tests/hardening.rs): the target cannot be met by any float command.
    wall = ic.cartesian_robot([15.0] * 3, [[1.0, 1.0, 1.0]], [-0.70], -18.0)
    f = ic.Filter(wall, "novel")
    with pytest.raises(ic.InvarianceError, match="misses its target pseudo input"):
        f.step([0.6974, 0.0, 0.0, 0.3, 0.0, 0.0], [1e18, -1e18, 3e17], 1e-3)
    assert issubclass(ic.ScenarioError, ValueError)
    assert not issubclass(ic.InvarianceError, ValueError)


def test_sizes_that_would_exhaust_the_memory_are_refused():
    with pytest.raises(ValueError, match="at most 256 plant inputs"):
        ic.OutputFilter([1], -1.0, 10**12, "novel")
    with pytest.raises(ValueError, match="at most 100000 are supported"):
        ic.OutputFilter([1] * 100_001, -1.0, 1, "novel")
    big = ic.cartesian_robot(np.ones(300), np.eye(300)[:1], [-1.0], -1.0)
    with pytest.raises(ValueError, match="input_dim = 300"):
        ic.Filter(big, "novel")
    with pytest.raises(ValueError, match="input_dim = 300"):
        ic.OutputFilter.for_model(big, "novel")
