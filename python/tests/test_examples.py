"""The example with the plant in Python runs and keeps its limits."""

import importlib.util
import pathlib

import numpy as np
import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_pendulum_keeps_its_joint_limits_between_the_samples():
    pendulum = load("pendulum")
    *_, nominal_worst = pendulum.simulate(duration=4.0, law="nominal")
    t, theta, u, novel_worst = pendulum.simulate(duration=4.0, law="novel")
    assert nominal_worst > 0.1  # the reference leaves the limits
    # The pseudo input drifts inside an interval (b depends on the state), so
    # allow rounding-level excursions only.
    assert novel_worst <= 1e-9, novel_worst
    assert len(t) == len(theta) == len(u) == 4000
    assert theta.min() < pendulum.THETA_MIN + 1e-3  # it slides along the lower limit


def test_the_readme_example_runs_and_brakes(capsys):
    import re

    text = (EXAMPLES.parent / "README.md").read_text()
    code = re.search(r"## Ten lines\n\n```python\n(.*?)```", text, re.S).group(1)
    assert len(code.strip().splitlines()) <= 10
    namespace = {}
    exec(code, namespace)
    assert namespace["u"][0] < 0.0
    assert "[0] ['2b']" in capsys.readouterr().out


def test_the_paper_example_writes_its_figure_and_table(fast_paper_scenario, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    example = load("paper_fig3")
    out = tmp_path / "out"
    records, figure = example.main(["--out", str(out), "--scenario", str(fast_paper_scenario)])
    assert len(records) == 12  # 3 variants x 4 laws
    table = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| h")]
    assert len(table) == 12
    # A PNG of the three panels, and the CSV files it was drawn from.
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 20_000
    assert (out / "h3-novel.csv").is_file() and (out / "metrics.json").is_file()
    novel = [r for r in records if r["law"] == "novel"]
    assert all(r["max_violation"] <= 0.0 for r in novel)


def test_the_point_robot_stays_in_its_box():
    box = load("point_robot_box")
    unfiltered, _ = box.simulate("unfiltered", duration=6.0)
    assert unfiltered["max_violation"] > 1.0
    for law in ("novel", "smooth", "cbf_qp"):
        metrics, state = box.simulate(law, duration=6.0)
        assert metrics["max_violation"] == 0.0, law
        assert np.all(np.abs(state[:3]) <= 1.0)
    smooth, _ = box.simulate("smooth", duration=6.0)
    standard, _ = box.simulate("standard", duration=6.0)
    assert standard["max_violation"] > 0.0 and standard["switches"] > 100
    assert smooth["switches"] <= 2 and smooth["total_variation_u"] < 0.01 * standard["total_variation_u"]


def test_the_perceived_obstacle_is_avoided_from_its_measurements():
    example = load("perceived_obstacle")
    assert example.simulate("unfiltered")["worst_h"] > 0.19  # run over
    for law in ("novel", "smooth", "cbf_qp"):
        assert example.simulate(law)["worst_h"] <= 0.0, law


def test_adaptive_cruise_control_keeps_its_gap():
    acc = load("adaptive_cruise_control")
    assert acc.simulate("unfiltered")["max_violation"] > 100.0
    for law in ("novel", "smooth", "cbf_qp"):
        m = acc.simulate(law)
        assert m["max_violation"] == 0.0, law
        assert abs(m["final_speed"] - acc.V_LEAD) < 0.5  # it follows the lead car
