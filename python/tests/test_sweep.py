"""Sweeps from Python: the local sweep gives the rows of `invctl sweep`, and a
real Dask cluster of two worker processes gives the same rows, one task per run."""

import json
import subprocess

import pytest

import invariance_control as ic
from conftest import SCENARIOS

TIMING = {"run_time_s", "step_time_median_s", "step_time_p99_s", "step_time_p999_s", "step_time_max_s"}
SETS = ["sampling_interval=0.005,0.01", "gamma=-18,-9"]
LAWS = ["standard", "novel"]


def without_timing(rows):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in rows]


def test_the_local_sweep_gives_the_rows_of_invctl_sweep(invctl, tmp_path):
    path = SCENARIOS / "paper-fig3.toml"
    args = [invctl, "sweep", path, "--out", tmp_path, "--no-figures", "--quiet"]
    for s in SETS:
        args += ["--set", s]
    subprocess.run(args + ["--laws", ",".join(LAWS)], check=True, capture_output=True)
    expected = json.loads((tmp_path / "sweep.json").read_text())
    rows = ic.sweep(path, SETS, laws=LAWS, jobs=2)
    assert len(rows) == 2 * 2 * 3 * 2
    assert without_timing(rows) == without_timing(expected)
    first = rows[0]
    assert (first["sampling_interval"], first["gamma"]) == (0.005, -18.0)
    assert (first["variant"], first["law"], first["error"]) == ("h1", "standard", None)
    assert {"max_violation", "switches", "total_variation_u"} <= set(first)
    # The expansion alone: the same runs, in the order of the rows.
    plan = ic.sweep_runs(path, SETS, laws=LAWS)
    assert [(r["variant"], r["law"]) for r in plan["runs"]] == [
        (r["variant"], r["law"]) for r in rows
    ]
    assert plan["runs"][-1]["values"] == [("sampling_interval", 0.01), ("gamma", -9.0)]
    assert "[sweep]" not in plan["text"]


def test_bad_axes_raise_before_anything_runs():
    path = SCENARIOS / "paper-fig3.toml"
    with pytest.raises(ic.ScenarioError, match="no field `mas` in plant"):
        ic.sweep(path, "plant.mas[0]=1,2")
    with pytest.raises(ic.ScenarioError, match="index 7 is out of range"):
        ic.sweep(path, ["constraint[7].offset=1"])
    with pytest.raises(ic.ScenarioError, match="is not a number"):
        ic.sweep(path, ["gamma=-18,fast"])
    with pytest.raises(FileNotFoundError):
        ic.sweep(SCENARIOS / "missing.toml", [])


def test_a_point_that_fails_is_a_row_with_its_error():
    rows = ic.sweep(SCENARIOS / "paper-fig3.toml", ["sampling_interval=0.01", "gamma=-18,4"],
                    laws=["novel"])
    assert [r["error"] is None for r in rows] == [True] * 3 + [False] * 3
    assert "gamma" in rows[3]["error"] and "max_violation" not in rows[3]


def test_a_dask_cluster_of_two_processes_gives_the_local_rows():
    from dask import distributed  # installed by scripts/test-python
    path = SCENARIOS / "paper-fig3.toml"
    local = ic.sweep(path, SETS, laws=LAWS)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        remote = ic.sweep(path, SETS, client, laws=LAWS)
        # The tasks ran in the workers' processes, not in this one.
        workers = client.run(lambda: __import__("os").getpid())
    assert len(workers) == 2
    assert without_timing(remote) == without_timing(local)


def test_rows_become_a_dataframe_when_pandas_is_there():
    pandas = pytest.importorskip("pandas")
    rows = ic.sweep(SCENARIOS / "paper-fig3.toml", "sampling_interval=0.01", laws=["novel"])
    frame = ic.as_dataframe(rows)
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame["variant"]) == ["h1", "h2", "h3"]


def test_a_hundred_thousand_jobs_give_the_rows_of_one():
    sets = ["sampling_interval=0.01"]
    many = ic.sweep(SCENARIOS / "paper-fig3.toml", sets, laws=["novel"], jobs=100_000)
    one = ic.sweep(SCENARIOS / "paper-fig3.toml", sets, laws=["novel"], jobs=1)
    assert len(many) == 3
    assert without_timing(many) == without_timing(one)
