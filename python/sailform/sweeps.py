"""Parameter sweeps: many scenarios, one row of metrics each, at native speed.

:func:`sweep` runs a list of scenarios, or a grid of values over the fields of a base scenario,
in the Rust core with the GIL released: on this machine's cores (``threads``), or split into
chunks over a :class:`concurrent.futures.Executor` or a Dask ``distributed.Client``
(``executor``). The result holds one numpy array per column, in input order, bit-identical
whatever the thread count, executor or chunking; a scenario that fails is a row with its error.

Columns and their units (SI and radians; "/rev" is per orbital revolution, "/period" per
Keplerian period of the chief, "0/1" a flag stored as 0.0 or 1.0, NaN where not defined):

- ``index`` (int64): the scenario's position in the input; ``wall_time`` [s]: its run time;
  for a grid, one column per axis with its value, in the axis' unit (``deputy.inc_deg`` in
  deg, ``radius_m`` in m, ...).
- The design at t = 0: ``feasible`` (0/1), ``required_area_to_mass`` A cos(beta)/m0 [m^2/kg],
  ``sail_acceleration`` [m/s^2], ``on_arc_start`` [rad], ``sun_normal_angle`` [rad],
  ``shadow_free`` (0/1), ``sail_suffices`` (0/1, NaN without a given sail),
  ``pred_no_sail_raan_per_rev`` and ``pred_with_sail_raan_per_rev`` [rad/rev],
  ``pred_sail_p_per_rev`` [m/rev], ``pred_sail_q_per_rev`` and ``pred_sail_k_per_rev``
  [1/rev], ``pred_et_along_per_rev`` and ``pred_eu_along_no_sail_per_rev`` [m/rev].
- Per strategy, prefixed by its label (``no_sail.``, ``kept.``, ``retargeted.``): the mean
  drift of the relative position per period at equal time (``et_along_per_rev``,
  ``et_cross_per_rev``, ``et_radial_per_rev``) and at equal u (``eu_*``) [m/period], the
  largest deviation from the first revolution (``et_max_deviation``, ``eu_max_deviation``)
  [m], the integrated differential node drift ``raan_drift_per_rev`` [rad/rev], the
  differential p drift ``p_drift_per_rev`` [m/rev], ``raan_ratio`` (integrated / averaged,
  -), ``first_eclipse`` [s], ``first_worse_than_no_sail`` [s] and ``n_evals`` (right-hand-side
  evaluations of both satellites, -).
- For a closed loop (``maintain``, ``maintain_black``, ``maintain_reflective``), also: the
  days it held, ``held_days`` [days] (until a component of the equal-time deviation from the
  first revolution first exceeds ``limit_m``, or the duration if it never does), the largest
  such component ``max_deviation_m`` [m], ``first_exceeded_days`` [days] (NaN: never), the sail
  it used, ``mean_area_to_mass`` (revolution-averaged effective A cos(beta)/m0, averaged over
  the run) and ``max_area_to_mass`` (largest on any arc) [m^2/kg], ``duty`` (fraction of the
  run with the sail on, -), ``plans`` (revolutions planned, -), and the text column
  ``reason_code``: ``held``, or the planner limit reported in the most revolutions up to the
  first exceedance (``missed:a``, ``sail_too_small``, ``shadow``, ...), or
  ``no_limit_reported``; empty for a failed row.

The names and units are the core's (:func:`column_unit`).
"""

from __future__ import annotations

import csv
import importlib
import json
import math
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from concurrent.futures import as_completed as futures_as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from . import _native
from ._native import ScenarioError
from ._progress import ProgressBar
from .scenario import Scenario, ScenarioLike, as_scenario, read_text

__all__ = [
    "sweep",
    "SweepResult",
    "GridFile",
    "load_grid",
    "STRATEGIES",
    "column_unit",
    "check_worker_versions",
]

STRATEGIES: tuple[str, ...] = (
    "no_sail",
    "kept",
    "retargeted",
    "maintain",
    "maintain_black",
    "maintain_reflective",
)
"""The strategies a sweep can run: ``maintain`` is the closed loop with each scenario's own
``[maintain]`` settings and sail, ``maintain_black`` and ``maintain_reflective`` the same with a
black or a reflective sail (as the scenario's ``maintain.sails``)."""

_F64 = npt.NDArray[np.float64]
_Native = tuple[
    list[str],
    _F64,
    npt.NDArray[np.int64],
    list[str | None],
    _F64,
    bool,
    list[str],
    list[list[str]],
]
ProgressCallback = Callable[[int, int], object]
"""``progress(done, total)``: scenarios finished so far and in all."""


def column_unit(name: str) -> str:
    """The unit of a sweep column (``"-"`` if dimensionless or unknown, e.g. a grid axis).

    Parameters
    ----------
    name : str
        A column name, e.g. ``"kept.et_along_per_rev"`` (gives ``"m/period"``).
    """
    return _native.sweep_column_unit(name)


@dataclass(frozen=True)
class SweepResult:
    """The rows of a sweep, as one numpy array per column (see the module doc for units).

    Attributes
    ----------
    columns : dict of str to numpy.ndarray
        ``index`` (int64, the input position), the grid axes (for a grid, in their own
        units), the design and per-strategy columns (float64) and ``wall_time`` [s], each of
        length ``len(result)``, rows in input order. The arrays are read-only.
    errors : list of str or None
        Each row's error (``None`` if it succeeded; its values are then NaN where they could
        not be computed).
    cancelled : bool
        Whether the sweep stopped early (Ctrl-C): then only the finished rows are present.
    n_scenarios : int
        Number of scenarios asked for.
    """

    columns: dict[str, npt.NDArray[Any]]
    errors: list[str | None]
    cancelled: bool
    n_scenarios: int

    def __len__(self) -> int:
        return len(self.errors)

    def __getitem__(self, name: str) -> npt.NDArray[Any]:
        """The column ``name``."""
        return self.columns[name]

    @property
    def failed(self) -> npt.NDArray[np.bool_]:
        """Which rows failed (boolean array)."""
        return np.array([e is not None for e in self.errors], dtype=bool)

    @property
    def units(self) -> dict[str, str]:
        """The unit of every column (see :func:`column_unit`)."""
        return {name: column_unit(name) for name in self.columns}

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame`` (the columns, then ``error``).

        pandas is optional: it is imported here, and an ``ImportError`` says how to install it.
        """
        try:
            pd = importlib.import_module("pandas")
        except ImportError as e:
            raise ImportError(
                "SweepResult.to_pandas() needs pandas, which sailform does not install: "
                "pip install pandas"
            ) from e
        return pd.DataFrame({**self.columns, "error": self.errors})

    def __repr__(self) -> str:
        failed = int(self.failed.sum())
        state = ", cancelled" if self.cancelled else ""
        names = list(self.columns)
        shown = ", ".join(names[:6]) + (f", ... ({len(names)} in all)" if len(names) > 6 else "")
        return f"SweepResult({len(self)} rows, {failed} failed{state}; columns: {shown})"

    def _repr_html_(self) -> str:
        import html

        failed = int(self.failed.sum())
        head = "".join(
            f"<th>{html.escape(n)}<br><small>{html.escape(column_unit(n))}</small></th>"
            for n in self.columns
        )
        body = []
        for j in range(min(len(self), 10)):
            cells = "".join(
                f"<td>{html.escape(str(col[j]))}</td>"
                if col.dtype.kind == "U"
                else f"<td>{col[j]:.6g}</td>"
                for col in self.columns.values()
            )
            body.append(f"<tr>{cells}</tr>")
        more = f"<p>... {len(self) - 10} more rows</p>" if len(self) > 10 else ""
        return (
            f"<p>SweepResult: {len(self)} rows, {failed} failed</p>"
            f"<table><tr>{head}</tr>{''.join(body)}</table>{more}"
        )

    def header(self) -> list[str]:
        """The CSV header: ``name [unit]`` per column (``index`` bare), then ``error``."""
        return [
            name if name == "index" else f"{name} [{column_unit(name)}]" for name in self.columns
        ] + ["error"]

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the rows as CSV: a header of column names with units, ``name [unit]`` (then
        ``error``), one line a row."""
        p = Path(path)
        lists = [col.tolist() for col in self.columns.values()]
        with p.open("w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(self.header())
            for row, err in zip(zip(*lists, strict=True), self.errors, strict=True):
                w.writerow([*row, "" if err is None else err])
        return p

    def write_json(self, path: str | os.PathLike[str]) -> Path:
        """Write the rows as JSON: columns (NaN as null), units, errors and the counts."""

        def plain(col: npt.NDArray[Any]) -> list[Any]:
            return [None if isinstance(x, float) and math.isnan(x) else x for x in col.tolist()]

        doc = {
            "n_scenarios": self.n_scenarios,
            "n_rows": len(self),
            "cancelled": self.cancelled,
            "units": self.units,
            "columns": {name: plain(col) for name, col in self.columns.items()},
            "errors": self.errors,
        }
        p = Path(path)
        p.write_text(json.dumps(doc) + "\n", encoding="utf-8")
        return p

    def to_parquet(self, path: str | os.PathLike[str]) -> Path:
        """Write the rows as an Apache Parquet file: one column per column, then ``error``
        (null when the row succeeded); each field's unit in its metadata (``unit``).

        pyarrow is optional (``pip install pyarrow``): it is imported here, and an
        ``ImportError`` says how to install it.
        """
        try:
            pa = importlib.import_module("pyarrow")
            pq = importlib.import_module("pyarrow.parquet")
        except ImportError as e:
            raise ImportError(
                "SweepResult.to_parquet() needs pyarrow, which sailform does not install: "
                "pip install pyarrow"
            ) from e
        fields = [
            pa.field(name, pa.from_numpy_dtype(col.dtype), metadata={"unit": column_unit(name)})
            for name, col in self.columns.items()
        ]
        fields.append(pa.field("error", pa.string(), metadata={"unit": "-"}))
        schema = pa.schema(
            fields,
            metadata={
                "sailform_version": _native.version(),
                "n_scenarios": str(self.n_scenarios),
                "cancelled": str(self.cancelled).lower(),
            },
        )
        arrays = [pa.array(col) for col in self.columns.values()]
        arrays.append(pa.array(self.errors, type=pa.string()))
        p = Path(path)
        pq.write_table(pa.Table.from_arrays(arrays, schema=schema), p)
        return p


def _worker_version() -> str:
    """The sailform version a worker imports (run on each Dask worker)."""
    return _native.version()


def check_worker_versions(client: Any, expected: str | None = None) -> dict[str, str]:
    """Check that every worker of a Dask ``client`` runs this sailform version.

    Rows from a worker with another core would not be comparable (or would fail to
    unpickle), so :func:`sweep` refuses to start on a mixed cluster.

    Parameters
    ----------
    client : distributed.Client
        The cluster's client.
    expected : str, optional
        The version to require (default: this process's, ``sailform.__version__``).

    Returns
    -------
    dict
        Worker address to version.

    Raises
    ------
    RuntimeError
        Naming the workers that differ and their versions, or if a worker cannot import
        sailform.
    """
    want = expected if expected is not None else _native.version()
    try:
        versions: dict[str, str] = dict(client.run(_worker_version))
    except Exception as e:  # a worker without sailform fails to unpickle the function
        raise RuntimeError(f"a Dask worker cannot run sailform: {type(e).__name__}: {e}") from e
    wrong = {w: v for w, v in versions.items() if v != want}
    if wrong:
        listed = ", ".join(f"{w} has {v}" for w, v in sorted(wrong.items()))
        raise RuntimeError(
            f"Dask workers run another sailform version than {want}: {listed}; install the "
            "same version on every worker"
        )
    return versions


class _DaskClient(Protocol):
    """What :func:`sweep` uses of a ``distributed.Client``."""

    def submit(self, func: Callable[..., Any], *args: Any, **kwargs: Any) -> Any: ...
    def gather(self, futures: Any) -> Any: ...


def _as_scenario(item: ScenarioLike) -> Scenario:
    """A scenario from a Scenario, a dict, TOML or JSON text, or a file path."""
    if isinstance(item, str) and ("\n" in item or item.lstrip().startswith("{")):
        text = item.lstrip()
        return Scenario.from_json(text) if text.startswith("{") else Scenario.from_toml(item)
    return as_scenario(item)


def _convert(items: Sequence[ScenarioLike]) -> tuple[list[str], dict[int, str]]:
    """Scenario JSON texts of the valid items, and the errors of the others by position."""
    texts: list[str] = []
    errors: dict[int, str] = {}
    for i, item in enumerate(items):
        try:
            texts.append(_as_scenario(item).to_json())
        except ValueError as e:  # ScenarioError, ElementsError, ...: a row, not a stop
            errors[i] = str(e)
    return texts, errors


MAX_THREADS = 256
"""Largest ``threads`` a sweep accepts (the core's bound on worker threads)."""


def _max_points(base: Scenario) -> int:
    """The base scenario's bound on grid points (``limits.max_grid_points``)."""
    limits = base.data.get("limits") or {}
    value = limits.get("max_grid_points") if isinstance(limits, Mapping) else None
    if isinstance(value, int) and value > 0:
        return value
    return int(_native.default_limits()["max_grid_points"])


def _check_points(where: str, sizes: Sequence[int], limit: int) -> None:
    """Refuse a grid of more than ``limit`` points before anything is allocated."""
    n = math.prod(sizes)
    if n > limit:
        dims = " x ".join(str(k) for k in sizes)
        raise ScenarioError(
            f"{where}: {dims} = {n} grid points is too many: more than "
            f"limits.max_grid_points = {limit} (raise it in the base scenario's [limits])"
        )


def _grid_axes(grid: Mapping[str, npt.ArrayLike], limit: int | None = None) -> dict[str, _F64]:
    axes: dict[str, _F64] = {}
    if not grid:
        raise ScenarioError("grid is empty: give at least one axis, e.g. {'dinc_deg': [0.1]}")
    if limit is not None:
        sizes = [int(np.size(v)) for v in grid.values()]
        _check_points("grid", sizes, limit)
    for name, values in grid.items():
        arr = np.atleast_1d(np.asarray(values, dtype=np.float64))
        if arr.ndim != 1 or arr.size == 0:
            raise ScenarioError(
                f"grid axis `{name}` must be a non-empty 1-D array of values, got shape {arr.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            j = int(bad[0])
            raise ScenarioError(
                f"grid axis `{name}` value {arr[j]} at position {j} is invalid: must be finite"
            )
        axes[str(name)] = arr
    return axes


_SUN_LONGITUDES = ("sun.longitude_deg", "sun.longitude0_deg")


def _clear_from_13a(base: Mapping[str, Any], fields: Sequence[str]) -> dict[str, Any]:
    """A copy of the scenario dict ``base``, without ``sun.from_13a`` when ``fields`` set the
    Sun longitude instead.

    The two are exclusive in a scenario, and the paper's base takes th from (13a): an axis
    over the longitude means "this longitude, not (13a)'s".
    """
    d = json.loads(json.dumps(base))
    if any(f in _SUN_LONGITUDES for f in fields) and isinstance(d.get("sun"), dict):
        d["sun"]["from_13a"] = None
    return d  # type: ignore[no-any-return]


def _expand(axes: Mapping[str, _F64], base: Scenario) -> list[str]:
    # The core's grid clears `sun.from_13a` for an axis over the Sun's longitude.
    d = base.data
    doc = [{"field": name, "values": arr.tolist()} for name, arr in axes.items()]
    return _native.expand_grid(json.dumps({"base": d, "axes": doc}))


def _sweep_chunk(
    texts: list[str],
    threads: int,
    strategies: list[str],
    time_limit: float | None = None,
    limit_m: float = 50.0,
    sampling: str = "grid",
) -> _Native:
    """Run one chunk natively (on an executor's worker): the raw result of ``_native.sweep``."""
    return _native.sweep(texts, threads, strategies, None, time_limit, limit_m, sampling)


def _workers(executor: Any, is_dask: bool) -> int:
    try:
        if is_dask:
            return max(1, int(sum(executor.nthreads().values())))
        n = getattr(executor, "_max_workers", None)
        if isinstance(n, int) and n > 0:
            return n
    except Exception:  # an unusual client: fall back to this machine's cores
        pass
    return os.cpu_count() or 1


def _failed_chunk(n: int, n_columns: int, error: BaseException, n_texts: int = 0) -> _Native:
    """A chunk of ``n`` error rows (values NaN) for a chunk whose run raised ``error``."""
    text = " ".join(f"{type(error).__name__}: {error}".split())
    message = f"chunk failed on its worker: {text}"
    return (
        [],
        np.full((n, n_columns), np.nan),
        np.arange(n, dtype=np.int64),
        [message] * n,
        np.zeros(n),
        False,
        [],
        [[""] * n_texts for _ in range(n)],
    )


def _run_executor(
    executor: Any,
    texts: list[str],
    threads: int,
    strategies: list[str],
    chunk_size: int | None,
    report: ProgressCallback | None,
    n_columns: int,
    retries: int = 0,
    time_limit: float | None = None,
    limit_m: float = 50.0,
    n_texts: int = 0,
    sampling: str = "grid",
) -> list[tuple[int, _Native]]:
    """Chunks of ``texts`` run on ``executor``; (chunk start, raw result) in input order.

    Chunks are collected as they complete. A chunk that raises (a killed worker, a worker
    without sailform, out of memory) is retried up to ``retries`` times (by Dask itself on a
    ``distributed.Client``) and then becomes error rows for its index range, with the
    exception's text; the other chunks' rows are kept. On Ctrl-C (or SIGTERM turned into
    ``KeyboardInterrupt``) the pending chunks are cancelled and the finished rows returned,
    with a marker that says the sweep was cancelled.
    """
    is_dask = callable(getattr(executor, "gather", None))
    if is_dask and callable(getattr(executor, "run", None)):
        check_worker_versions(executor)
    n = len(texts)
    size = chunk_size or max(1, math.ceil(n / (4 * _workers(executor, is_dask))))
    starts = list(range(0, n, size))
    per_chunk = threads if threads > 0 else 1
    extra: dict[str, Any] = {"pure": False, "retries": retries} if is_dask else {}
    completed_iter: Any = (
        importlib.import_module("distributed").as_completed if is_dask else futures_as_completed
    )

    def submit(k: int) -> Any:
        chunk = texts[starts[k] : starts[k] + size]
        return executor.submit(
            _sweep_chunk, chunk, per_chunk, strategies, time_limit, limit_m, sampling, **extra
        )

    futures = {k: submit(k) for k in range(len(starts))}
    attempts = dict.fromkeys(futures, 0)
    results: dict[int, _Native] = {}
    done = 0
    try:
        while len(results) < len(starts):
            by_future = {id(f): k for k, f in futures.items() if k not in results}
            for future in completed_iter([futures[k] for k in by_future.values()]):
                k = by_future[id(future)]
                try:
                    value = future.result()
                except KeyboardInterrupt:
                    raise
                except BaseException as e:  # the chunk failed, not the sweep
                    if not is_dask and attempts[k] < retries:
                        attempts[k] += 1
                        futures[k] = submit(k)
                        continue
                    count = min(size, n - starts[k])
                    value = _failed_chunk(count, n_columns, e, n_texts)
                results[k] = value
                done += len(value[3])
                if report is not None:
                    report(done, n)
    except KeyboardInterrupt:
        for k, f in futures.items():
            if k not in results:
                f.cancel()
        # Chunks already running finish on their workers; their rows are not waited for.
        chunks = [(starts[k], results[k]) for k in sorted(results)]
        return [*chunks, (-1, _interrupted())]
    except BaseException:
        for k, f in futures.items():
            if k not in results:
                f.cancel()
        raise
    return [(starts[k], results[k]) for k in sorted(results)]


def _interrupted() -> _Native:
    """A marker chunk with no rows that says the sweep was cancelled."""
    empty = np.zeros((0, 0))
    return [], empty, np.zeros(0, dtype=np.int64), [], np.zeros(0), True, [], []


def sweep(
    scenarios: Sequence[ScenarioLike] | None = None,
    *,
    grid: Mapping[str, npt.ArrayLike] | None = None,
    base: ScenarioLike | None = None,
    threads: int = 0,
    strategies: Sequence[str] = ("no_sail", "kept"),
    progress: bool | ProgressCallback | None = True,
    executor: Executor | _DaskClient | None = None,
    chunk_size: int | None = None,
    retries: int = 0,
    time_limit: float | None = None,
    limit_m: float = 50.0,
    sampling: str = "grid",
) -> SweepResult:
    """Run many scenarios natively, in parallel, one row of metrics each.

    Give either ``scenarios`` or ``grid``. Each scenario is designed at t = 0 and simulated
    with every strategy of ``strategies`` (overriding the scenarios' own lists); trajectories
    are not kept. The GIL is released for the whole run. Ctrl-C stops the sweep promptly
    (running scenarios stop at their next revolution) and returns the rows finished so far,
    with ``cancelled=True`` and a message on stderr.

    Parameters
    ----------
    scenarios : sequence of Scenario, Mapping, str or os.PathLike, optional
        Scenarios in the file format (degrees, metres): :class:`Scenario` objects,
        dictionaries, TOML or JSON text, or file paths. One that cannot be read as a
        scenario (say a NaN inclination [deg]) gives a row with its error.
    grid : Mapping of str to array_like, optional
        Axes over fields of ``base``: a dotted field name of the scenario file (for example
        ``"deputy.inc_deg"`` [deg], ``"sun.longitude_deg"`` [deg], ``"sail.area_to_mass"``
        [m^2/kg], ``"integrator.rtol"`` [-]) or a derived axis, ``"radius_m"`` (both orbits'
        p [m]) or ``"dinc_deg"`` (deputy inclination = chief inclination + value [deg]),
        mapped to a 1-D array of values in the field's unit. The sweep runs the cartesian
        product, the last axis varying fastest; the axis values are added as columns.
    base : Scenario, Mapping, str or os.PathLike, optional
        The scenario a grid varies (default: the paper's, :func:`paper_scenario`).
    threads : int
        Threads on this machine (0: one per core). With an ``executor``: threads per chunk
        on its worker (0: 1).
    strategies : sequence of str
        From ``"no_sail"``, ``"kept"``, ``"retargeted"`` and the closed loop, ``"maintain"``
        (each scenario's ``[maintain]`` settings and sail; it needs ``sail.area_to_mass``),
        ``"maintain_black"`` and ``"maintain_reflective"`` (the same with a black or a
        reflective sail), each at most once.
    progress : bool or callable
        ``True`` draws a progress bar on stderr (for sweeps longer than a second); a callable
        is called as ``progress(done, total)`` [scenarios] about every 50 ms (per finished
        chunk with an executor); an exception it raises stops the sweep (a
        ``KeyboardInterrupt`` keeps the finished rows, others propagate).
    executor : concurrent.futures.Executor or distributed.Client, optional
        Run the scenarios in chunks on this executor's workers (threads, processes or a Dask
        cluster; each worker needs sailform installed) instead of on this machine's threads.
        The rows are gathered in input order and equal the local sweep's.
    chunk_size : int, optional
        Scenarios per chunk with an executor (default: about 4 chunks per worker).
    retries : int
        With an executor: times a failed chunk is run again (passed to Dask's ``submit``)
        before its rows become errors naming the exception; the other rows are kept.
    time_limit : float, optional
        Wall-clock limit of one scenario [s]: a scenario that takes longer stops within a
        few milliseconds of it and is a row with the error (default: no limit).
    limit_m : float
        The limit on each component of the equal-time deviation from the first revolution
        that a closed loop's ``held_days`` is judged against [m] (default 50, as
        :func:`sailform.maintain`).
    sampling : {"grid", "nodes"}
        Which samples each run computes. ``"grid"`` (default): both views at every sample of
        the scenario's grid (``samples_per_rev`` per revolution of the chief's u [rad]), every
        column. ``"nodes"``: both views at the chief's node passages u = 2 pi n only, the
        same values there bit for bit: the per-period columns (``*_per_rev`` [m/period,
        rad/rev, m/rev], ``raan_ratio``) equal the grid's, the columns that need the samples
        in between (``*_max_deviation`` [m], ``first_eclipse``, ``first_worse_than_no_sail``
        [s]) are NaN and ``n_evals`` is smaller. Rows with a closed-loop strategy keep the
        grid (their hold columns judge every sample).

    Returns
    -------
    SweepResult
        One array per column (units in the module doc and :func:`column_unit`), the
        errors, whether it was cancelled.

    Raises
    ------
    ScenarioError
        A ``ValueError`` for an unknown or repeated strategy, a bad grid axis (not a
        scenario field, not finite) or a bad base scenario.
    ValueError
        ``threads``, ``retries``, ``time_limit``, ``chunk_size``, ``limit_m`` or
        ``sampling`` out of range, naming the argument and the value.
    """
    if (scenarios is None) == (grid is None):
        raise ValueError("sweep() needs either scenarios or grid=, not both")
    if base is not None and grid is None:
        raise ValueError("base= is the scenario a grid= varies: give grid= too")
    if not (isinstance(threads, int) and 0 <= threads <= MAX_THREADS):
        raise ValueError(
            f"threads = {threads!r} must be an integer in [0, {MAX_THREADS}] (0: one per core)"
        )
    if not (isinstance(retries, int) and retries >= 0):
        raise ValueError(f"retries = {retries!r} must be an integer >= 0")
    if time_limit is not None and not (
        isinstance(time_limit, (int, float)) and math.isfinite(time_limit) and time_limit > 0
    ):
        raise ValueError(f"time_limit = {time_limit!r} must be finite and > 0 s (or None)")
    if chunk_size is not None and not (isinstance(chunk_size, int) and chunk_size > 0):
        raise ValueError(f"chunk_size = {chunk_size!r} must be a positive integer")
    if not (
        isinstance(limit_m, (int, float))
        and not isinstance(limit_m, bool)
        and math.isfinite(limit_m)
        and limit_m > 0
    ):
        raise ValueError(f"limit_m = {limit_m!r} must be finite and > 0 m")
    limit = float(limit_m)
    if sampling not in ("grid", "nodes"):
        raise ValueError(f'sampling = {sampling!r} must be "grid" or "nodes"')
    labels = [str(s) for s in strategies]
    # Checks the strategies natively and gives the column names.
    empty = _native.sweep([], 1, labels, None)
    names, text_names = empty[0], empty[6]

    axes: dict[str, _F64] = {}
    pre_errors: dict[int, str] = {}
    if grid is not None:
        base_scenario = Scenario.paper() if base is None else _as_scenario(base)
        axes = _grid_axes(grid, _max_points(base_scenario))
        texts = _expand(axes, base_scenario)
    else:
        assert scenarios is not None
        texts, pre_errors = _convert(scenarios)
    n_total = len(texts) + len(pre_errors)

    bar = ProgressBar(label="sweeping") if progress is True else None
    user = None if isinstance(progress, bool) or progress is None else progress
    n_pre = len(pre_errors)

    def report(done: int, total: int) -> None:
        if bar is not None:
            bar((done + n_pre) / max(n_total, 1))
        if user is not None:
            user(done + n_pre, n_total)

    callback = report if (bar is not None or user is not None) else None
    try:
        if executor is None:
            chunks = [
                (0, _native.sweep(texts, threads, labels, callback, time_limit, limit, sampling))
            ]
        else:
            chunks = _run_executor(
                executor,
                texts,
                threads,
                labels,
                chunk_size,
                callback,
                len(names),
                retries,
                time_limit,
                limit,
                len(text_names),
                sampling,
            )
    finally:
        if bar is not None:
            bar.close()

    cancelled = any(c[1][5] for c in chunks)
    parts = [(start, c) for start, c in chunks if start >= 0]
    values = np.concatenate(
        [np.asarray(c[1]).reshape(-1, len(names)) for _, c in parts] or [np.zeros((0, len(names)))]
    )
    index = np.concatenate([c[2] + start for start, c in parts] or [np.zeros(0, np.int64)])
    wall = np.concatenate([c[4] for _, c in parts] or [np.zeros(0)])
    errors: list[str | None] = [e for _, c in parts for e in c[3]]
    texts_rows: list[list[str]] = [t for _, c in parts for t in c[7]]
    if pre_errors:
        # Native rows are numbered among the valid scenarios: map them to input positions.
        valid = np.array([i for i in range(n_total) if i not in pre_errors], dtype=np.int64)
        index = valid[index]
        bad = np.array(sorted(pre_errors), dtype=np.int64)
        index = np.concatenate([index, bad])
        values = np.concatenate([values, np.full((bad.size, len(names)), np.nan)])
        wall = np.concatenate([wall, np.zeros(bad.size)])
        errors += [pre_errors[int(i)] for i in bad]
        texts_rows += [[""] * len(text_names) for _ in bad]
        order = np.argsort(index, kind="stable")
        index, values, wall = index[order], values[order], wall[order]
        errors = [errors[int(k)] for k in order]
        texts_rows = [texts_rows[int(k)] for k in order]

    columns: dict[str, npt.NDArray[Any]] = {"index": index.astype(np.int64)}
    if axes:
        picks = np.unravel_index(index, tuple(a.size for a in axes.values()))
        for (name, arr), pick in zip(axes.items(), picks, strict=True):
            columns[name] = arr[pick]
    for j, name in enumerate(names):
        columns[name] = np.ascontiguousarray(values[:, j])
    for j, name in enumerate(text_names):
        columns[name] = np.array([t[j] for t in texts_rows], dtype=np.str_)
    columns["wall_time"] = wall.astype(np.float64)
    for col in columns.values():
        col.flags.writeable = False
    if cancelled:
        print(
            f"sailform: sweep interrupted: kept the {len(errors)} of {n_total} scenarios "
            "that finished",
            file=sys.stderr,
        )
    return SweepResult(columns=columns, errors=errors, cancelled=cancelled, n_scenarios=n_total)


@dataclass(frozen=True)
class GridFile:
    """A grid file (``sailform sweep GRID.toml``; the format is in the README, "Sweeps").

    Attributes
    ----------
    base : Scenario
        The scenario the axes vary, with the file's ``[set]`` fields applied.
    axes : dict of str to numpy.ndarray
        The axes in file order, values in each field's unit.
    strategies : tuple of str or None
        The file's strategies, if it gives them.
    """

    base: Scenario
    axes: dict[str, _F64]
    strategies: tuple[str, ...] | None


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested TOML tables as dotted names; a table with ``start``/``num`` is a leaf."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and not ({"start", "stop", "num"} & set(value)):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def _axis_values(where: str, name: str, spec: Any, limit: int) -> _F64:
    if isinstance(spec, Mapping):
        if set(spec) != {"start", "stop", "num"}:
            raise ScenarioError(
                f"{where}: axis `{name}` must be a list of numbers or "
                f"{{start, stop, num}}, got the keys {sorted(spec)}"
            )
        num = spec["num"]
        if not (isinstance(num, int) and not isinstance(num, bool) and num >= 1):
            raise ScenarioError(f"{where}: axis `{name}`: num = {num!r} must be an integer >= 1")
        if num > limit:
            raise ScenarioError(
                f"{where}: axis `{name}`: num = {num} is too large: more than "
                f"limits.max_grid_points = {limit}"
            )
        try:
            return np.linspace(float(spec["start"]), float(spec["stop"]), num)
        except (TypeError, ValueError):
            raise ScenarioError(f"{where}: axis `{name}`: start and stop must be numbers") from None
    if (
        isinstance(spec, list)
        and spec
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in spec)
    ):
        return np.asarray(spec, dtype=np.float64)
    raise ScenarioError(
        f"{where}: axis `{name}` must be a non-empty list of numbers or {{start, stop, num}}"
    )


def _merge(into: dict[str, Any], fields: Mapping[str, Any]) -> None:
    for key, value in fields.items():
        if isinstance(value, Mapping) and isinstance(into.get(key), dict):
            _merge(into[key], value)
        else:
            into[key] = value


def load_grid(path: str | os.PathLike[str]) -> GridFile:
    """Read a grid file: ``base``, optional ``strategies``, ``[set]`` and ``[axes]``.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file. ``base`` is ``"paper"`` (the default), a scenario file's path
        (relative to the grid file) or an inline ``[base]`` table in the scenario layout.

    Raises
    ------
    ScenarioError
        A ``ValueError`` naming the file and what is wrong with it (one line).
    OSError
        If a file cannot be read.
    """
    p = Path(path)
    where = f"grid file {p}"
    text = read_text(p, "grid file")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{where}: {e}") from None
    except RecursionError:
        raise ScenarioError(f"{where}: tables or arrays nested too deeply") from None
    try:
        return _grid_from_doc(p, where, doc)
    except RecursionError:
        raise ScenarioError(f"{where}: tables or arrays nested too deeply") from None


def _grid_from_doc(p: Path, where: str, doc: dict[str, Any]) -> GridFile:
    unknown = sorted(set(doc) - {"base", "strategies", "set", "axes"})
    if unknown:
        raise ScenarioError(
            f"{where}: unknown key {unknown[0]!r}: use base, strategies, [set] and [axes]"
        )
    spec = doc.get("base", "paper")
    try:
        if spec == "paper":
            base = Scenario.paper()
        elif isinstance(spec, str):
            base = Scenario.load(p.parent / spec)
        elif isinstance(spec, Mapping):
            base = Scenario.from_dict(spec)
        else:
            raise ScenarioError('`base` must be "paper", a scenario file or a [base] table')
        fields = doc.get("set", {})
        if not isinstance(fields, Mapping):
            raise ScenarioError("`set` must be a table of scenario fields")
        if fields:
            flat = list(_flatten(fields))
            d = _clear_from_13a(base.data, flat)
            _merge(d, fields)
            base = Scenario.from_dict(d)
    except ScenarioError as e:
        raise ScenarioError(f"{where}: {e}") from None
    axes_doc = doc.get("axes")
    if not isinstance(axes_doc, Mapping) or not axes_doc:
        raise ScenarioError(f"{where}: needs an [axes] table with at least one axis")
    limit = _max_points(base)
    axes = {name: _axis_values(where, name, v, limit) for name, v in _flatten(axes_doc).items()}
    _check_points(where, [a.size for a in axes.values()], limit)
    strategies = doc.get("strategies")
    if strategies is not None and not (
        isinstance(strategies, list) and all(isinstance(x, str) for x in strategies)
    ):
        raise ScenarioError(f"{where}: `strategies` must be a list of strategy names")
    return GridFile(
        base=base,
        axes=axes,
        strategies=None if strategies is None else tuple(strategies),
    )
