"""Nonlinear constraints from Python without hand derivation (PositionConstraints)
and constraint data measured at run time (Filter.set_obstacle, set_offset): the
outputs against closed forms, a linear plant with an output matrix, a point robot
kept out of an obstacle whose state a perception system reports every sample,
and fitted_gamma against fitted_pole."""

import math

import numpy as np
import pytest

import invariance_control as ic

DT = 1e-3


def test_the_geometries_have_their_closed_forms():
    model = (
        ic.PositionConstraints.cartesian_robot([2.0, 2.0, 2.0])
        .plane([1.0, 0.0, 0.0], -0.5, gamma=-1.0)
        .keep_out_sphere([0.0, 0.0, 0.0], 0.2, gamma=-1.0)
        .keep_in_ball([0.0, 0.0, 0.0], 1.0, gamma=-1.0)
    )
    assert model.kinds == ["plane", "keep_out_sphere", "keep_in_ball"]
    assert model.relative_degrees == [2, 2, 2] and model.state_dim == 6
    xi, a, b = model.evaluate([0.3, 0.4, 0.0, 1.0, 0.0, 0.0])
    # Plane: y = 0.3 - 0.5, y' = 1, a = n / M. Sphere: |p| = 0.5, u = (0.6, 0.8, 0),
    # y = 0.2 - 0.5, y' = -0.6, a = -u / M, b = -(|p'|^2 - (u.p')^2) / |p|.
    np.testing.assert_allclose(xi, [-0.2, 1.0, -0.3, -0.6, -0.5, 0.6], atol=1e-15)
    np.testing.assert_allclose(a[1], [-0.3, -0.4, 0.0], atol=1e-15)
    np.testing.assert_allclose(b, [0.0, -1.28, 1.28], atol=1e-14)


def test_a_linear_plant_with_an_output_matrix():
    # x = (v, p): p' = v, v' = u; the position is the second state.
    model = ic.PositionConstraints.linear(
        [[0.0, 0.0], [1.0, 0.0]], [[1.0], [0.0]], [[0.0, 1.0]]
    ).plane([1.0], -1.0, gamma=-2.0)
    assert model.relative_degrees == [2]
    xi, a, b = model.evaluate([0.3, 0.4])
    np.testing.assert_allclose(xi, [-0.6, 0.3], atol=1e-15)
    np.testing.assert_allclose(a, [[1.0]])
    with pytest.raises(ValueError, match="expected 1 entries"):
        model.plane([1.0, 0.0], 0.0, gamma=-1.0)
    assert len(model) == 1


def test_bad_geometries_raise_and_leave_the_model_as_it_was():
    model = ic.PositionConstraints.cartesian_robot([1.0, 1.0])
    with pytest.raises(ValueError, match="no constraint yet"):
        ic.Filter(model, "novel")
    with pytest.raises(ValueError, match="ball radius"):
        model.keep_in_ball([0.0, 0.0], 0.0, gamma=-1.0)
    with pytest.raises(ValueError, match="must not be zero"):
        model.plane([0.0, 0.0], 0.0, gamma=-1.0)
    with pytest.raises(ValueError, match="gamma"):
        model.keep_out_sphere([0.0, 0.0], 0.1, gamma=1.0)
    with pytest.raises(ValueError, match="1 to 3 axes"):
        ic.PositionConstraints.cartesian_robot([1.0] * 4)
    assert len(model) == 0
    model.keep_out_sphere([0.0, 0.0], 0.0, gamma=-1.0)  # a point obstacle
    assert len(model) == 1


def perceived_obstacle_run(law, measured, steps=3000, seed=3):
    """A 1 kg point robot on a plane driven to (1, 0) through an obstacle of
    radius 0.2 that crosses its path at 0.8 m/s and would meet it at (0.5, 0)
    (the unfiltered robot runs through its centre); the obstacle's state is
    given to the filter every sample (with 1e-4 m of noise on the position) when
    `measured`, else never (the filter keeps it where it started). Returns the
    largest h = R - |p - c(t)| over the samples and 10 points inside each
    interval (exact flow of the held command), and the switches."""
    rng = np.random.default_rng(seed)
    radius = 0.2
    start = np.array([0.5, -0.3])
    velocity = np.array([0.0, 0.8])
    model = ic.PositionConstraints.cartesian_robot([1.0, 1.0]).keep_out_sphere(
        start, radius, gamma=-4.0
    )
    f = ic.Filter(model, law)
    p, v = np.zeros(2), np.zeros(2)
    worst, switches, corrected = -math.inf, 0, False
    for k in range(steps):
        t = k * DT
        centre = start + velocity * t
        if measured:
            f.set_obstacle(0, centre + rng.normal(0.0, 1e-4, 2), velocity, t=t)
        u_no = 20.0 * (np.array([1.0, 0.0]) - p) - 9.0 * v
        u = f.step_at(t, np.concatenate([p, v]), u_no, DT)
        now = bool(np.any(np.abs(u - u_no) > 1e-9))
        switches += int(k > 0 and now != corrected)
        corrected = now
        for j in range(11):
            s = DT * j / 10
            q = p + v * s + 0.5 * u * s * s
            worst = max(worst, radius - np.linalg.norm(q - (start + velocity * (t + s))))
        p, v = p + v * DT + 0.5 * u * DT * DT, v + u * DT
    return worst, switches


def test_a_perceived_obstacle_is_kept_out_from_its_measurements():
    # Unfiltered the robot runs into the obstacle's path; measured every sample
    # with 1e-4 m of noise the smooth law keeps it out to within the noise.
    worst, switches = perceived_obstacle_run("smooth", measured=True)
    assert worst <= 0.0, worst
    assert switches <= 20, switches
    # A filter that never hears of the motion lets the obstacle run into it.
    blind, _ = perceived_obstacle_run("smooth", measured=False)
    assert blind > 0.19, blind


def test_measurements_are_checked():
    model = ic.PositionConstraints.cartesian_robot([1.0, 1.0]).plane(
        [1.0, 0.0], -1.0, gamma=-1.0
    ).keep_out_sphere([0.0, 0.5], 0.1, gamma=-1.0)
    f = ic.Filter(model, "novel")
    f.set_offset(0, -0.9, rate=0.1, t=0.0)
    with pytest.raises(ValueError, match="evaluate them at the sample's time"):
        f.step([0.0, 0.0, 0.0, 0.0], [0.0, 0.0], DT)
    f.step_at(0.5, [0.0, 0.0, 0.0, 0.0], [0.0, 0.0], DT)
    with pytest.raises(ValueError, match="a plane takes an OffsetState"):
        f.set_obstacle(0, [0.0, 0.0])
    with pytest.raises(ValueError, match="constraint row of a measurement"):
        f.set_obstacle(2, [0.0, 0.0])
    with pytest.raises(ValueError, match="not finite"):
        f.set_obstacle(1, [math.nan, 0.0])
    with pytest.raises(ValueError, match="not finite"):
        f.set_offset(0, 0.0, t=math.inf)
    f.clear_measurement(0)
    f.step([0.0, 0.0, 0.0, 0.0], [0.0, 0.0], DT)
    # A model without geometry takes no measurement.
    linear = ic.Filter(ic.cartesian_robot([1.0], [[1.0]], [-1.0], -1.0), "novel")
    with pytest.raises(ValueError, match="an offset, not an obstacle"):
        linear.set_obstacle(0, [0.0])
    linear.set_offset(0, -0.5, t=0.0)


def test_fitted_gamma_is_the_inverse_of_fitted_pole():
    for r in (2, 3, 4):
        lam = ic.fitted_pole(-18.0, r, 0.09, 1e-9)
        assert ic.fitted_gamma(lam, r, 0.09) == pytest.approx(-18.0, rel=1e-12)
    assert ic.fitted_gamma(20.0, 2, 0.09) == pytest.approx(-math.exp(-2) * 0.09 * 400.0)
    with pytest.raises(ValueError, match="never brakes from rest"):
        ic.fitted_gamma(20.0, 1, 0.09)
