"""The filter from Python: closed forms, the report, arguments in every accepted
form, and the low-level entry against the model-based one."""

from pathlib import Path

import numpy as np
import pytest

import invariance_control as ic
from conftest import states_near_the_corner

WALL_X = [0.6974, 0.3, 0.0, 0.3, 0.0, 0.0]
PUSH = [100.0, 0.0, 0.0]


def wall():
    # x1 <= 0.70 on M = 15 kg I3, gamma = -18.
    return ic.cartesian_robot([15.0, 15.0, 15.0], [[1.0, 0.0, 0.0]], [-0.70], -18.0)


def test_the_library_example_brakes_in_case_2b():
    f = ic.Filter(wall(), ic.ChatteringReductionLaw())
    u = f.step(np.array(WALL_X), np.array(PUSH), 1e-3)
    assert isinstance(u, np.ndarray) and u.dtype == np.float64 and u.shape == (3,)
    assert u[0] < 0.0 and u[1] == 0.0 and u[2] == 0.0
    report = f.report()
    assert report.active == [0]
    assert report.cases == ["2b"]
    assert report.command_source == "pinv"
    assert not report.is_fallback
    assert report.rounds == 1
    # One active row a = M^-1 n = (1/15, 0, 0), b = 0: corrective control (17)
    # gives the target exactly, z_c = a . u.
    assert report.targets[0] == pytest.approx(u[0] / 15.0, rel=1e-15)
    np.testing.assert_array_equal(f.command, u)


def test_far_from_every_constraint_the_nominal_command_passes_unchanged(paper_model):
    f = ic.Filter(paper_model, "novel")
    u_no = np.array([3.0, -2.0, 1.0])
    u = f.step(np.array([0.62, 0.25, 0.0, 0.0, 0.0, 0.0]), u_no, 1e-3)
    np.testing.assert_array_equal(u, u_no)
    r = f.report()
    assert r.active == [] and r.cases == ["none"] * 4 and r.command_source == "nominal"
    # Without correction the targets are the pseudo inputs a_i . u.
    _, a, b = paper_model.evaluate([0.62, 0.25, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(r.targets, a @ u_no + b, rtol=1e-15)


def test_the_standard_law_corrects_to_gamma_on_the_boundary():
    f = ic.Filter(wall(), ic.StandardLaw())
    # On the boundary y = 0 at rest: Phi(gamma) = 0, z_no = 100/15 > gamma: (13).
    u = f.step([0.70, 0.3, 0.0, 0.0, 0.0, 0.0], PUSH, 1e-3)
    assert f.report().cases == ["boundary"]
    assert u[0] == pytest.approx(15.0 * -18.0, rel=1e-14)


@pytest.mark.parametrize(
    "law,name",
    [
        (ic.StandardLaw(), "standard"),
        (ic.EulerLookAheadLaw(), "euler"),
        (ic.ChatteringReductionLaw(), "novel"),
        (ic.CbfQpLaw(20.0), "cbf_qp"),
    ],
)
def test_a_law_by_name_and_by_class_give_the_same_commands(paper_model, law, name):
    assert law.name == name
    by_class, by_name = ic.Filter(paper_model, law), ic.Filter(paper_model, name)
    helper = ic.Filter(paper_model, ic.law(name))
    assert by_class.law == name
    for x in states_near_the_corner(50):
        u = by_class.step(x, PUSH, 1e-3)
        np.testing.assert_array_equal(u, by_name.step(x, PUSH, 1e-3))
        np.testing.assert_array_equal(u, helper.step(x, PUSH, 1e-3))


def test_law_parameters_change_the_command():
    f_default = ic.Filter(wall(), ic.EulerLookAheadLaw())
    f_other = ic.Filter(wall(), ic.law("euler", alpha_1=0.5, alpha_2=0.5, k=10.0))
    assert ic.EulerLookAheadLaw(0.5, 0.5, 10.0).parameters == (0.5, 0.5, 10.0)
    x = [0.6995, 0.3, 0.0, 0.3, 0.0, 0.0]
    assert f_default.step(x, PUSH, 1e-3)[0] != f_other.step(x, PUSH, 1e-3)[0]
    assert ic.CbfQpLaw([10.0]).name == "cbf_qp"
    assert ic.CbfQpLaw(5.0, reuse_solver=True).reuse_solver


def test_lists_integers_and_strided_views_give_the_same_command(paper_model):
    f = ic.Filter(paper_model, "novel")
    x = states_near_the_corner(1)[0]
    expected = f.step(x, PUSH, 1e-3).copy()
    np.testing.assert_array_equal(f.step(list(x), PUSH, 1e-3), expected)
    np.testing.assert_array_equal(f.step(tuple(x), (100, 0, 0), 1e-3), expected)
    np.testing.assert_array_equal(f.step(x, np.array([100, 0, 0]), 1e-3), expected)
    strided = np.zeros(12)
    strided[::2] = x
    np.testing.assert_array_equal(f.step(strided[::2], PUSH, 1e-3), expected)
    # Arrays the descriptor-pointer fast path does not take (arrays.rs): another
    # byte order, a Fortran-ordered matrix, an unaligned buffer, and `out` in
    # another byte order.
    np.testing.assert_array_equal(f.step(x.astype(">f8"), PUSH, 1e-3), expected)
    unaligned = np.frombuffer(b"\0" + np.asarray(x, "<f8").tobytes(), "<f8", offset=1)
    assert not unaligned.flags.aligned
    np.testing.assert_array_equal(f.step(unaligned, PUSH, 1e-3), expected)
    with pytest.raises(TypeError, match="out must be"):
        f.step(x, PUSH, 1e-3, out=np.zeros(3, ">f8"))
    out = np.zeros(3)
    assert f.step(x, PUSH, 1e-3, out=out) is out
    np.testing.assert_array_equal(out, expected)
    np.testing.assert_array_equal(
        f.step(x.astype(np.float32).astype(np.float64), PUSH, 1e-3),
        f.step(x.astype(np.float32), PUSH, 1e-3),
    )


def test_out_receives_the_command_and_is_returned(paper_model):
    f = ic.Filter(paper_model, "novel")
    x = states_near_the_corner(1)[0]
    expected = f.step(x, PUSH, 1e-3).copy()
    out = np.full(3, np.nan)
    returned = f.step(x, PUSH, 1e-3, out=out)
    assert returned is out
    np.testing.assert_array_equal(out, expected)
    # out may be the nominal command itself.
    u = np.array(PUSH)
    f.step(x, u, 1e-3, out=u)
    np.testing.assert_array_equal(u, expected)


def test_output_filter_gives_the_filter_commands_bit_for_bit(paper_model):
    for name in ["standard", "euler", "novel", "cbf_qp"]:
        f = ic.Filter(paper_model, name)
        low = ic.OutputFilter.for_model(paper_model, name)
        by_hand = ic.OutputFilter([2, 2, 2, 2], -18.0, 3, name)
        assert low.relative_degrees == [2, 2, 2, 2] and len(low) == 4
        for x in states_near_the_corner(100, seed=3):
            u = f.step(x, PUSH, 1e-3)
            xi, a, b = paper_model.evaluate(x)
            np.testing.assert_array_equal(low.step_outputs(xi, a, b, PUSH, 1e-3), u)
            # xi as (l, r) and a as nested lists.
            np.testing.assert_array_equal(
                by_hand.step_outputs(xi.reshape(4, 2), a.tolist(), b, PUSH, 1e-3), u
            )
            assert low.report().cases == f.report().cases
            assert low.report().active == f.report().active
            np.testing.assert_array_equal(low.report().targets, f.report().targets)


def test_output_filter_with_mixed_relative_degrees():
    # y1 = x1 - 1 with x1' = u1 (r = 1); y2 = x2 - 1 with x2'' = u2 (r = 2).
    low = ic.OutputFilter([1, 2], [-1.0, -2.0], 2, "novel")
    xi = np.array([-1e-4, -0.01, 0.5])
    a = np.eye(2)
    u = low.step_outputs(xi, a, np.zeros(2), [1.0, 0.0], 1e-2)
    # r = 1 (SPEC 4): one step of z must not cross zero: z <= -y / T_A.
    assert u[0] <= 1e-4 / 1e-2 + 1e-12
    assert 0 in low.report().active


def test_general_linear_model_matches_the_mechanical_one():
    # M q'' = u with M = 2: x' = [[0, 1], [0, 0]] x + [[0], [0.5]] u.
    mech = ic.cartesian_robot([2.0], [[1.0]], [-1.0], -3.0)
    lin = ic.linear([[0.0, 1.0], [0.0, 0.0]], [[0.0], [0.5]], [[1.0, 0.0]], [-1.0], -3.0)
    assert lin.relative_degrees == [2] and lin.state_dim == 2 and lin.input_dim == 1
    # Equal up to the rounding of M^-1 through a Cholesky factor.
    for x in ([0.99, 0.2], [0.5, 1.0], [1.01, 0.0]):
        np.testing.assert_allclose(
            ic.Filter(mech, "novel").step(x, [4.0], 1e-3),
            ic.Filter(lin, "novel").step(x, [4.0], 1e-3),
            rtol=1e-14,
        )
    # A first-order plant x' = -x + u: relative degree 1, b = -x.
    first = ic.linear([[-1.0]], [[1.0]], [[1.0]], [-2.0], -1.0)
    xi, a, b = first.evaluate([1.5])
    assert first.relative_degrees == [1]
    np.testing.assert_array_equal(xi, [-0.5])
    np.testing.assert_array_equal(a, [[1.0]])
    np.testing.assert_array_equal(b, [-1.5])


def test_reprs_and_help_name_the_contents(paper_model):
    assert "relative_degrees=[2, 2, 2, 2]" in repr(paper_model)
    assert "novel" in repr(ic.Filter(paper_model, "novel"))
    assert repr(ic.EulerLookAheadLaw()) == "EulerLookAheadLaw(alpha_1=0.25, alpha_2=0.75, k=50.0)"
    assert "sampling interval" in ic.Filter.step.__doc__
    assert "pseudo input" in ic.OutputFilter.__doc__
    assert ic.__version__.count(".") == 2


def test_the_report_says_when_a_constraint_is_outside_its_invariant_set():
    # 1 cm beyond x1 <= 0.70 at rest: Phi(gamma) > 0, case 1. The target drives the
    # mass back, but no law promises h <= 0 from there: the guarantee is lost for
    # that constraint, and only for it.
    f = ic.Filter(wall(), ic.ChatteringReductionLaw())
    f.step([0.71, 0.3, 0.0, 0.0, 0.0, 0.0], PUSH, 1e-3)
    report = f.report()
    assert report.cases == ["1"]
    assert report.outside_invariant_set == [True]
    assert report.guarantee_loss == ["outside"]
    assert not report.guarantee_holds
    f.step(WALL_X, PUSH, 1e-3)
    report = f.report()
    assert report.outside_invariant_set == [False]
    assert report.guarantee_loss == [None]
    assert report.guarantee_holds


def test_the_cbf_qp_program_is_its_normal_path_not_a_fallback():
    f = ic.Filter(wall(), ic.CbfQpLaw())
    f.step(WALL_X, PUSH, 1e-3)
    report = f.report()
    assert report.cases == ["barrier"]
    assert report.command_source == "cbf_qp"
    assert not report.is_fallback


def test_a_declared_model_error_tightens_the_target_by_eps():
    # On the boundary at rest the standard law asks z = gamma; with the bound eps
    # it asks a u + b + eps = gamma, so u = M (gamma - eps) (SPEC 14.1).
    at_rest = [0.70, 0.3, 0.0, 0.0, 0.0, 0.0]
    exact = ic.Filter(wall(), ic.StandardLaw())
    robust = ic.Filter(wall(), ic.StandardLaw(), model_error=[2.0])
    assert exact.step(at_rest, PUSH, 1e-3)[0] == pytest.approx(15.0 * -18.0, rel=1e-14)
    assert robust.step(at_rest, PUSH, 1e-3)[0] == pytest.approx(15.0 * -20.0, rel=1e-14)
    np.testing.assert_array_equal(robust.model_error, [2.0])
    np.testing.assert_array_equal(exact.model_error, [0.0])
    with pytest.raises(ValueError, match="one bound per constraint"):
        ic.Filter(wall(), ic.StandardLaw(), model_error=[1.0, 2.0])
    with pytest.raises(ValueError):
        ic.Filter(wall(), ic.StandardLaw(), model_error=[-1.0])


def test_predicting_through_one_sample_of_delay_brakes_for_the_next_state():
    # 2.6 mm from the wall at 0.3 m/s. Without the delay the novel law brakes
    # within one step (case 2b). With one sample of delay it computes the command
    # for the state one interval later under the held (zero) command, y = -2.3 mm
    # at 0.3 m/s, where Phi(gamma) = -0.0023 + 0.3^2 / 36 > 0: case 1, braking at
    # gamma, u = M gamma, and the report claims no guarantee (SPEC 14.3).
    plain = ic.Filter(wall(), ic.ChatteringReductionLaw())
    delayed = ic.Filter(wall(), ic.ChatteringReductionLaw(), actuation_delay=True)
    assert delayed.actuation_delay and not plain.actuation_delay
    plain.step(WALL_X, PUSH, 1e-3)
    assert plain.report().cases == ["2b"]
    u = delayed.step(WALL_X, PUSH, 1e-3)
    assert delayed.report().cases == ["1"]
    assert u[0] == pytest.approx(15.0 * -18.0, rel=1e-12)
    assert delayed.report().guarantee_loss == ["outside"]


def test_a_constraint_margin_moves_the_boundary_inward():
    # The standard law corrects on Phi(gamma) >= 0 (13): at rest 1 mm inside the
    # wall it does nothing; with a margin of 2 mm the tightened output is 1 mm
    # beyond the tightened wall, so it brakes at gamma (SPEC 12).
    inside = [0.699, 0.3, 0.0, 0.0, 0.0, 0.0]
    plain = ic.Filter(wall(), ic.StandardLaw())
    tight = ic.Filter(wall(), ic.StandardLaw(), constraint_margin=0.002)
    per_row = ic.Filter(wall(), ic.StandardLaw(), constraint_margin=[0.002])
    np.testing.assert_array_equal(plain.step(inside, PUSH, 1e-3), PUSH)
    for f in (tight, per_row):
        u = f.step(inside, PUSH, 1e-3)
        assert u[0] == pytest.approx(15.0 * -18.0, rel=1e-14)
        assert f.report().cases == ["boundary"]
    with pytest.raises(ValueError):
        ic.Filter(wall(), ic.StandardLaw(), constraint_margin=-1e-3)
    with pytest.raises(ValueError):
        ic.Filter(wall(), ic.StandardLaw(), constraint_margin=[1e-3, 1e-3])


def test_a_gain_error_is_bounded_at_the_filter_command():
    # model_error={"gain": rho}: |e| <= rho |a u| at the command itself (SPEC 14.6),
    # with no box of input limits; the law runs on that bound, so the truth for
    # every gain within rho meets the target.
    rho = 0.2
    f = ic.Filter(wall(), ic.ChatteringReductionLaw(), model_error={"gain": rho})
    u = f.step(WALL_X, PUSH, 1e-3)
    report = f.report()
    assert report.active == [0] and report.guarantee_holds
    a_u = u[0] / 15.0
    assert f.model_error_at_command[0] == pytest.approx(rho * abs(a_u), rel=1e-12)
    assert f.model_error_at_command[0] <= f.model_error[0]
    for gain in (1.0 - rho, 1.0 + rho):
        assert gain * a_u <= report.targets[0] + 1e-12
    plain = ic.Filter(wall(), ic.ChatteringReductionLaw())
    assert plain.step(WALL_X, PUSH, 1e-3)[0] > u[0]
    # A number is one bound for every constraint; sources add.
    both = ic.Filter(wall(), ic.ChatteringReductionLaw(), model_error={"gain": rho, "constant": 1.0})
    both.step(WALL_X, PUSH, 1e-3)
    assert both.model_error_at_command[0] > f.model_error_at_command[0]
    with pytest.raises(ValueError, match="unknown field"):
        ic.Filter(wall(), ic.StandardLaw(), model_error={"gian": 0.2})
    with pytest.raises(ValueError, match="RobotConstraints"):
        ic.Filter(wall(), ic.StandardLaw(), model_error={"relative_inertia": 0.1})


def test_a_robot_payload_and_inertia_error_from_python():
    # The robot helpers of SPEC 14.4 from a dict on a RobotConstraints model: the
    # bound at the command is positive, finite, and grows with the declared mass.
    panda = ic.Robot.from_urdf(Path(__file__).parents[2] / "robots" / "panda" / "panda.urdf")
    model = ic.RobotConstraints(panda).plane(panda.tool, [1.0, 0.0, 0.0], -0.6, -10.0)
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])
    x = np.concatenate([q, np.zeros(7)])
    tau = panda.gravity(q)  # holds the arm: the payload's weight is what it adds
    bounds = []
    for mass in (0.25, 0.5):
        declared = {
            "payload": {"link": "panda_hand", "mass": mass, "point": [0.0, 0.0, 0.1]},
            "relative_inertia": 0.1,
        }
        f = ic.Filter(model, "smooth", model_error=declared)
        f.step(x, tau, 1e-3)
        eps = f.model_error_at_command
        assert eps.shape == (1,) and np.isfinite(eps).all() and eps[0] > 0.0
        bounds.append(eps[0])
    assert bounds[1] > bounds[0]
    with pytest.raises(ValueError, match="panda_nowhere"):
        ic.Filter(model, "smooth", model_error={"payload": {"link": "panda_nowhere", "mass": 0.5, "point": [0.0, 0.0, 0.0]}})
