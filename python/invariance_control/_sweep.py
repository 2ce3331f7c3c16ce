"""Sweeps of a scenario file, on the local cores or on a Dask cluster.

The runs are expanded by the Rust sweep (the one ``invctl sweep`` runs), so the
rows are the same whichever way they are computed: each is a dict with the
axes' values, ``scenario``, ``variant``, ``law``, ``error`` (None when the run
ran), ``run_time_s`` and every metric of ``metrics.json``.
"""

from __future__ import annotations

from os import PathLike
from typing import Any, Iterable, Optional, Sequence, Union

from . import _core

__all__ = ["sweep", "sweep_runs", "as_dataframe"]


def _sets(sets: Union[str, Iterable[str], None]) -> list:
    if sets is None:
        return []
    if isinstance(sets, str):
        return [sets]
    return [str(s) for s in sets]


def sweep_runs(
    path: Union[str, PathLike],
    sets: Union[str, Iterable[str], None] = (),
    *,
    laws: Optional[Sequence[str]] = None,
) -> dict:
    """The runs of a sweep without running them: ``{"path", "text", "runs"}``
    with one ``{"values", "variant", "law"}`` per run, in the order of the rows
    (the Rust expansion of ``invctl sweep``)."""
    return _core.sweep_plan(path, _sets(sets), None if laws is None else list(laws))


def _run_task(text: str, path: str, run: dict) -> dict:
    # A module-level function, so that a Dask worker imports it by name.
    return _core.sweep_run(text, path, [tuple(v) for v in run["values"]], run["variant"], run["law"])


def sweep(
    path: Union[str, PathLike],
    sets: Union[str, Iterable[str], None] = (),
    client: Any = None,
    *,
    laws: Optional[Sequence[str]] = None,
    jobs: Optional[int] = None,
) -> list:
    """Runs the scenario file at ``path`` over the cross product of ``sets``,
    every variant with every law, and returns one dict per run.

    ``sets`` are axes as in ``invctl sweep --set``: ``"KEY=V1,V2,..."`` with a
    key path into the file (``"sampling_interval=0.001,0.002"``,
    ``"law.cbf_qp.lambda=20,200"``, ``"law.*.lambda=20,200"``,
    ``"constraint[0].offset=0.57,0.6"``, ``"plant.mass[0]=10,15"``); a
    ``[sweep]`` table in the file adds its own. ``laws`` runs only those laws of
    the file.

    With ``client=None`` the runs use the local cores (``jobs`` threads, default
    all) in one call into Rust. With a ``dask.distributed.Client`` every run is
    one task (``client.map``) that returns its row; the scenario text is
    scattered to the workers once, so they need the package installed but not
    the file. Rows come in the same order either way.

    Raises FileNotFoundError, or ScenarioError (a ValueError) for an invalid
    file, axis or key path, before anything runs; a run that fails is a row
    whose ``"error"`` says why.
    """
    sets = _sets(sets)
    laws = None if laws is None else list(laws)
    if client is None:
        return list(_core.sweep_local(path, sets, laws, jobs))
    plan = _core.sweep_plan(path, sets, laws)
    runs = plan["runs"]
    if not runs:
        return []
    [text] = client.scatter([plan["text"]], broadcast=True)
    futures = client.map(
        _run_task,
        [text] * len(runs),
        [plan["path"]] * len(runs),
        runs,
        pure=False,
    )
    return list(client.gather(futures))


def as_dataframe(rows: Sequence[dict]) -> Any:
    """The rows as a pandas DataFrame, one row per run (needs pandas)."""
    try:
        import pandas
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise ImportError("as_dataframe needs pandas: pip install pandas") from error
    return pandas.DataFrame(list(rows))
