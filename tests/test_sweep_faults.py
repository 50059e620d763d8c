"""Sweeps on executors that lose nothing: a chunk that fails (a killed worker, an exception)
becomes error rows for its index range with the exception's text, retries are passed
through, and the other chunks' rows are kept, equal to a local sweep's."""

from __future__ import annotations

import os
import signal
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest
import sailform
from sailform import sweeps

GRID = {"dinc_deg": [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]}
STRATEGIES = ["no_sail"]


def _base() -> dict[str, Any]:
    d = sailform.Scenario.paper().to_dict()
    d["simulation"]["duration_periods"] = 1
    return d


def _local() -> sweeps.SweepResult:
    return sailform.sweep(grid=GRID, base=_base(), strategies=STRATEGIES, progress=False)


def _kill_worker(*args: Any) -> Any:
    os.kill(os.getpid(), signal.SIGKILL)


class _Failing:
    """An executor wrapper that runs the chunk starting at scenario ``bad`` with ``func``
    (the first ``times`` times), every other chunk as given."""

    def __init__(self, inner: Any, bad_first: str, func: Any, times: int = 10**9) -> None:
        self.inner = inner
        self.bad_first = bad_first
        self.func = func
        self.times = times
        self.calls = 0

    def submit(self, fn: Any, texts: list[str], *args: Any, **kw: Any) -> Any:
        if texts and self.bad_first in texts[0] and self.times > 0:
            self.times -= 1
            self.calls += 1
            return self.inner.submit(self.func, texts, *args, **kw)
        return self.inner.submit(fn, texts, *args, **kw)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


def _raise(*args: Any) -> Any:
    raise MemoryError("worker out of memory")


def _marker() -> str:
    """Text found only in the third scenario's JSON (its deputy inclination)."""
    return f"{-69.9 + 0.15}"


def test_a_failed_chunk_is_error_rows_and_the_others_are_kept() -> None:
    local = _local()
    with ThreadPoolExecutor(2) as pool:
        ex = _Failing(pool, _marker(), _raise)
        result = sailform.sweep(
            grid=GRID,
            base=_base(),
            strategies=STRATEGIES,
            progress=False,
            executor=ex,
            chunk_size=2,
        )
    assert len(result) == 6 and not result.cancelled
    failed = [i for i, e in enumerate(result.errors) if e is not None]
    assert failed == [2, 3]
    assert all("MemoryError: worker out of memory" in str(result.errors[i]) for i in failed)
    for i in (0, 1, 4, 5):
        assert result.errors[i] is None
        np.testing.assert_array_equal(
            result["no_sail.et_along_per_rev"][i], local["no_sail.et_along_per_rev"][i]
        )


def test_retries_run_a_failed_chunk_again() -> None:
    local = _local()
    with ThreadPoolExecutor(2) as pool:
        ex = _Failing(pool, _marker(), _raise, times=1)
        result = sailform.sweep(
            grid=GRID,
            base=_base(),
            strategies=STRATEGIES,
            progress=False,
            executor=ex,
            chunk_size=2,
            retries=1,
        )
    assert ex.calls == 1
    assert all(e is None for e in result.errors)
    np.testing.assert_array_equal(
        result["no_sail.et_along_per_rev"], local["no_sail.et_along_per_rev"]
    )


def test_a_killed_dask_worker_costs_only_its_chunk() -> None:
    distributed = pytest.importorskip("distributed")
    dask = pytest.importorskip("dask")
    local = _local()
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        ex = _Failing(client, _marker(), _kill_worker)
        result = sailform.sweep(
            grid=GRID,
            base=_base(),
            strategies=STRATEGIES,
            progress=False,
            executor=ex,
            chunk_size=2,
        )
    assert len(result) == 6
    failed = [i for i, e in enumerate(result.errors) if e is not None]
    assert failed == [2, 3]
    assert all("KilledWorker" in str(result.errors[i]) for i in failed)
    for i in (0, 1, 4, 5):
        np.testing.assert_array_equal(
            result["no_sail.et_along_per_rev"][i], local["no_sail.et_along_per_rev"][i]
        )


def test_a_time_limit_is_a_row_error() -> None:
    d = _base()
    d["simulation"]["duration_periods"] = 2000
    d["simulation"]["samples_per_rev"] = 8
    result = sailform.sweep(
        [d, _base()], strategies=STRATEGIES, progress=False, time_limit=0.05, threads=1
    )
    assert result.errors[0] is not None and "time limit" in result.errors[0]
    assert result.errors[1] is None
