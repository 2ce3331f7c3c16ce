"""The example with the plant in Python runs and keeps its limits."""

import importlib.util
import pathlib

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
