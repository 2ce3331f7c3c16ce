"""Input limits (SPEC 10) and the step at a time (SPEC 11) from Python: the
closed forms of the library's unit tests on a double integrator against a wall,
and bad input."""

import math

import numpy as np
import pytest

import invariance_control as ic

# q'' = u (mass 1) and the wall q <= 0 with gamma = -18; 1 cm from it at 1 m/s
# the state is outside the invariant set (Phi = -0.01 + 1/36 > 0), so every law
# asks for z = u = -18.
OUTSIDE = [-0.01, 1.0]


def wall():
    return ic.cartesian_robot([1.0], [[1.0]], [0.0], -18.0)


def test_a_box_exactly_enough_changes_nothing_bit_for_bit():
    free = ic.Filter(wall(), "standard")
    boxed = ic.Filter(wall(), "standard", input_limits=([-18.0], [18.0]))
    u = boxed.step(OUTSIDE, [100.0], 1e-3)
    np.testing.assert_array_equal(u, free.step(OUTSIDE, [100.0], 1e-3))
    assert u[0] == pytest.approx(-18.0)
    # The box meets the target; the state starts outside the invariant set, so
    # the report claims no guarantee for it.
    report = boxed.report()
    assert not report.input_saturated and report.shortfall[0] == 0.0
    assert report.guarantee_loss == ["outside"] and not report.guarantee_holds
    lower, upper = boxed.input_limits
    np.testing.assert_array_equal(lower, [-18.0])
    np.testing.assert_array_equal(upper, [18.0])


def test_a_box_not_enough_gives_the_least_shortfall_and_says_so():
    f = ic.Filter(wall(), "standard")
    f.set_input_limits([-10.0], [10.0])
    u = f.step(OUTSIDE, [100.0], 1e-3)
    report = f.report()
    assert u[0] == pytest.approx(-10.0, abs=1e-9) and u[0] >= -10.0
    assert report.command_source == "missed"
    assert report.shortfall[0] == pytest.approx(8.0, abs=1e-6)
    assert report.input_saturated and not report.guarantee_holds
    # Removing the limits gives the law's command again.
    f.set_input_limits()
    assert f.input_limits is None
    assert f.step(OUTSIDE, [100.0], 1e-3)[0] == pytest.approx(-18.0)


def test_a_nominal_command_outside_the_box_is_clipped_and_reported():
    f = ic.Filter(wall(), "novel", input_limits=([-5.0], [5.0]))
    u = f.step([-1.0, 0.0], [100.0], 1e-3)
    assert u[0] == 5.0
    assert f.report().command_source == "clip" and f.report().input_saturated


def test_step_at_a_time_is_step_for_constraints_that_do_not_move():
    f, g = ic.Filter(wall(), "novel"), ic.Filter(wall(), "novel")
    np.testing.assert_array_equal(
        f.step_at(2.5, OUTSIDE, [100.0], 1e-3), g.step(OUTSIDE, [100.0], 1e-3)
    )
    with pytest.raises(ValueError, match="time"):
        f.step_at(math.nan, OUTSIDE, [100.0], 1e-3)


def test_bad_input_limits_raise_value_error():
    f = ic.Filter(wall(), "novel")
    for lower, upper in (([1.0], [-1.0]), ([math.nan], [1.0]), ([-1.0, -1.0], [1.0, 1.0])):
        with pytest.raises(ValueError):
            f.set_input_limits(lower, upper)
        with pytest.raises(ValueError):
            ic.Filter(wall(), "novel", input_limits=(lower, upper))
    with pytest.raises(ValueError, match="both"):
        f.set_input_limits([-1.0])
    assert f.input_limits is None
