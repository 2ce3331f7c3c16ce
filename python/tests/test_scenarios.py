"""Scenario files from Python against `invctl`, and the recorded trajectories of
a paper run replayed through the Python filter."""

import csv
import json
import subprocess
import threading
import time

import numpy as np
import pytest

import invariance_control as ic
from conftest import SCENARIOS

TIMING = {"step_time_median_s", "step_time_p99_s", "step_time_p999_s", "step_time_max_s"}


def without_timing(records):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in records]


def test_run_scenario_gives_the_metrics_of_invctl_run(invctl, tmp_path):
    path = SCENARIOS / "paper-fig3.toml"
    subprocess.run(
        [invctl, "run", path, "--out", tmp_path, "--no-csv", "--no-figures", "--quiet"],
        check=True,
        capture_output=True,
    )
    expected = json.loads((tmp_path / "metrics.json").read_text())
    records = ic.run_scenario(path)
    assert len(records) == 12
    assert [set(r) for r in records] == [set(r) for r in expected]
    assert without_timing(records) == without_timing(expected)
    novel = [r for r in records if r["law"] == "novel"]
    assert all(r["max_violation"] == 0.0 and r["corrective_steps"] > 0 for r in novel)


def test_out_writes_what_invctl_writes(invctl, fast_paper_scenario, tmp_path):
    ours, theirs = tmp_path / "ours", tmp_path / "theirs"
    ic.run_scenario(fast_paper_scenario, ours)
    subprocess.run(
        [invctl, "run", fast_paper_scenario, "--out", theirs, "--quiet"],
        check=True,
        capture_output=True,
    )
    names = sorted(p.name for p in theirs.iterdir())
    assert sorted(p.name for p in ours.iterdir()) == names
    assert "fig3.png" in names or any(n.endswith(".svg") for n in names)
    for name in names:
        if name.endswith(".csv"):
            # Identical simulations: identical CSV files.
            assert (ours / name).read_bytes() == (theirs / name).read_bytes(), name
    assert without_timing(json.loads((ours / "metrics.json").read_text())) == without_timing(
        json.loads((theirs / "metrics.json").read_text())
    )


def test_a_robot_run_writes_what_invctl_writes_arm_figures_included(invctl, tmp_path):
    """One pipeline for both: the same files (the arm's tool, joint and torque
    figures too) and the same metrics."""
    text = (SCENARIOS / "panda-moving-obstacle.toml").read_text()
    urdf = 'urdf = "../robots/panda/panda.urdf"'
    assert "end_time = 10.0 " in text and urdf in text
    text = text.replace("end_time = 10.0 ", "end_time = 0.2 ")
    text = text.replace(urdf, f'urdf = "{SCENARIOS.parent / "robots" / "panda" / "panda.urdf"}"')
    path = tmp_path / "panda-short.toml"
    path.write_text(text)
    ours, theirs = tmp_path / "ours", tmp_path / "theirs"
    records = ic.run_scenario(path, ours, csv=False)
    subprocess.run(
        [invctl, "run", path, "--out", theirs, "--quiet", "--no-csv"],
        check=True,
        capture_output=True,
    )
    names = sorted(p.name for p in theirs.iterdir())
    assert sorted(p.name for p in ours.iterdir()) == names
    for figure in ["tool", "joints", "torques"]:
        assert f"arm-{figure}.png" in names and f"arm-{figure}.svg" in names, names
    expected = json.loads((theirs / "metrics.json").read_text())
    assert without_timing(records) == without_timing(expected)
    assert without_timing(json.loads((ours / "metrics.json").read_text())) == without_timing(expected)
    assert all("arm" in r for r in records)


def test_check_scenario_dry_runs_and_returns_the_warnings_of_invctl_check(invctl, tmp_path):
    text = (SCENARIOS / "paper-fig3.toml").read_text()
    old = tmp_path / "old.toml"
    old.write_text(text.replace('kind = "unfiltered"', 'kind = "nominal"'))
    info = ic.check_scenario(old)
    assert info["laws"][0] == "unfiltered"
    assert info["warnings"] == [
        'law[0]: kind = "nominal" is deprecated: write kind = "unfiltered" (read as '
        "`unfiltered` until 0.2)"
    ]
    printed = subprocess.run([invctl, "check", old], check=True, capture_output=True, text=True)
    assert [f"warning: {old}: {w}" for w in info["warnings"]] == [
        line for line in printed.stdout.splitlines() if line.startswith("warning:")
    ]
    # What only running finds: a stiffness of 1e300 makes the state infinite.
    huge = tmp_path / "huge.toml"
    huge.write_text(text.replace("stiffness = [600.0, 600.0, 600.0]", "stiffness = [1e300, 1e300, 1e300]"))
    assert "stiffness = [1e300, 1e300, 1e300]" in huge.read_text()
    with pytest.raises(ic.ScenarioError, match="the first 100 samples do not run: the plant state"):
        ic.check_scenario(huge)


def read_run(path):
    with open(path, newline="") as file:
        rows = list(csv.DictReader(file))
    return rows[:-1]  # the last row is the final state, without a command


def test_the_python_filter_replays_recorded_paper_runs_bit_for_bit(fast_paper_scenario, tmp_path):
    """The CSV files hold every number in its shortest round-trip form, so the
    recorded states and nominal commands are exactly those the Rust filter saw."""
    ic.run_scenario(fast_paper_scenario, tmp_path, figures=False)
    scenario = fast_paper_scenario.read_text()
    assert "sampling_interval = 0.001" in scenario
    shared = ([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]], [0.57, 0.13, -0.70])
    tilted = {"h1": ([0.86, 1.0, 0.0], -1.0), "h2": ([0.0, 1.0, 0.0], -0.4), "h3": ([-2.0, 1.0, 0.0], 1.0)}
    corrected = 0
    for variant, (normal, offset) in tilted.items():
        model = ic.cartesian_robot([15.0] * 3, shared[0] + [normal], shared[1] + [offset], -18.0)
        for law in ["standard", "euler", "novel"]:
            rows = read_run(tmp_path / f"{variant}-{law}.csv")
            f = ic.Filter(model, law)
            for row in rows:
                x = np.array([float(row[k]) for k in ("q1", "q2", "q3", "dq1", "dq2", "dq3")])
                u_no = np.array([float(row[f"u_no{i}"]) for i in (1, 2, 3)])
                u = f.step(x, u_no, 0.001)
                recorded = [float(row[f"u{i}"]) for i in (1, 2, 3)]
                assert u.tolist() == recorded, (variant, law, row["t"])
                report = f.report()
                assert report.cases == [row[f"case{i}"] for i in (1, 2, 3, 4)]
                assert report.command_source == row["solution"]
                active = sorted(i + 1 for i in report.active)
                assert ";".join(map(str, active)) == row["active"]
                corrected += bool(report.active)
    assert corrected > 10_000


def test_check_scenario_and_its_errors(tmp_path):
    info = ic.check_scenario(SCENARIOS / "paper-fig3.toml")
    assert info == {
        "name": "paper-fig3",
        "variants": ["h1", "h2", "h3"],
        "laws": ["unfiltered", "standard", "euler", "novel"],
        "samples": 60000,
        "warnings": [],
    }
    with pytest.raises(FileNotFoundError, match="cannot read the scenario"):
        ic.check_scenario(tmp_path / "missing.toml")
    with pytest.raises(FileNotFoundError):
        ic.run_scenario(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text((SCENARIOS / "paper-fig3.toml").read_text().replace("gamma = -18.0", "gamma = 18.0"))
    with pytest.raises(ic.ScenarioError, match="gamma") as info:
        ic.check_scenario(bad)
    assert "bad.toml" in str(info.value)
    assert isinstance(info.value, ValueError)
    with pytest.raises(ic.ScenarioError, match="bad.toml"):
        ic.run_scenario(bad)
    broken = tmp_path / "broken.toml"
    broken.write_text("name = [")
    with pytest.raises(ic.ScenarioError, match="broken.toml"):
        ic.check_scenario(broken)


def test_run_scenario_releases_the_gil():
    done = threading.Event()
    thread = threading.Thread(
        target=lambda: (ic.run_scenario(SCENARIOS / "paper-fig3.toml"), done.set())
    )
    ticks = 0
    thread.start()
    start = time.perf_counter()
    while not done.is_set():
        ticks += 1
    elapsed = time.perf_counter() - start
    thread.join()
    # With the GIL held for the whole run this loop could not run meanwhile.
    assert elapsed > 0.1 and ticks > 10_000, (elapsed, ticks)
