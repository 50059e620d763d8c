"""Sweeps: order and bit-identity across threads and executors, failures as rows, the GIL,
progress, cancellation, Dask, and the ``sailform sweep`` command."""

from __future__ import annotations

import _thread
import csv
import json
import math
import multiprocessing
import sys
import threading
import time
import types
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sailform
from sailform.cli import main
from sailform.sweeps import column_unit


def paper(**sections: dict[str, Any]) -> dict[str, Any]:
    """The paper's scenario with some fields changed, at a tolerance that runs fast."""
    d = sailform.paper_scenario().to_dict()
    d["integrator"].update(rtol=1e-9, atol=1e-9)
    for name, fields in sections.items():
        d[name].update(fields)
    return d


def varied(n: int, periods: float = 5.0) -> list[dict[str, Any]]:
    """``n`` different paper-like scenarios (inclination differences and radii)."""
    out = []
    for k in range(n):
        d = paper(simulation={"duration_periods": periods})
        d["deputy"]["inc_deg"] = d["chief"]["inc_deg"] + 0.02 + 0.18 * (k % 10) / 9
        for sat in ("chief", "deputy"):
            d[sat]["p_m"] = 7.0e6 + 1.0e5 * (k // 10 % 10)
        out.append(d)
    return out


def assert_rows_identical(a: sailform.SweepResult, b: sailform.SweepResult) -> None:
    """Same columns, same errors, and every value bit for bit (wall times aside)."""
    assert list(a.columns) == list(b.columns)
    assert a.errors == b.errors
    for name, col in a.columns.items():
        if name == "wall_time":
            continue
        other = b.columns[name]
        assert col.dtype == other.dtype, name
        if col.dtype == np.float64:
            np.testing.assert_array_equal(col.view(np.uint64), other.view(np.uint64), name)
        else:
            np.testing.assert_array_equal(col, other, name)


@pytest.fixture(scope="module")
def scenarios() -> list[dict[str, Any]]:
    out = varied(23)
    out.insert(5, paper(deputy={"inc_deg": float("nan")}))  # refused before the core
    out.insert(9, paper(integrator={"max_steps": 10}))  # the integrator gives up
    out.insert(14, paper(sail={"area_to_mass": 0.01}))  # too small for the kept design
    return out


@pytest.fixture(scope="module")
def local(scenarios: list[dict[str, Any]]) -> sailform.SweepResult:
    return sailform.sweep(scenarios, threads=1, progress=False)


def test_result_shape_columns_and_units(local: sailform.SweepResult) -> None:
    n = 26
    assert len(local) == local.n_scenarios == n and not local.cancelled
    names = list(local.columns)
    assert names[0] == "index" and names[-1] == "wall_time"
    assert names[1:15] == [
        "feasible",
        "required_area_to_mass",
        "sail_acceleration",
        "on_arc_start",
        "sun_normal_angle",
        "shadow_free",
        "sail_suffices",
        "pred_no_sail_raan_per_rev",
        "pred_with_sail_raan_per_rev",
        "pred_sail_p_per_rev",
        "pred_sail_q_per_rev",
        "pred_sail_k_per_rev",
        "pred_et_along_per_rev",
        "pred_eu_along_no_sail_per_rev",
    ]
    assert "no_sail.et_along_per_rev" in names and "kept.eu_max_deviation" in names
    assert len(names) == 1 + 14 + 2 * 14 + 1
    np.testing.assert_array_equal(local["index"], np.arange(n))
    assert local["index"].dtype == np.int64
    for name, col in local.columns.items():
        assert col.shape == (n,), name
        assert not col.flags.writeable, name
    assert column_unit("required_area_to_mass") == "m^2/kg"
    assert column_unit("kept.et_along_per_rev") == "m/period"
    assert column_unit("no_sail.raan_drift_per_rev") == "rad/rev"
    assert column_unit("wall_time") == "s"
    assert local.units["on_arc_start"] == "rad"
    # Grid axes take the unit their scenario field's name gives, or the field's known one.
    assert column_unit("dinc_deg") == "deg" and column_unit("radius_m") == "m"
    assert column_unit("sail.area_to_mass") == "m^2/kg"
    assert column_unit("integrator.rtol") == "-"
    text = repr(local)
    assert text.startswith(f"SweepResult({n} rows") and len(text) < 300


def test_failures_are_rows_and_the_others_survive(local: sailform.SweepResult) -> None:
    errors = dict(enumerate(local.errors))
    assert "deputy.inc_deg" in str(errors[5]) and "finite" in str(errors[5])
    assert "max_steps" in str(errors[9])
    assert "infeasible" in str(errors[14])
    assert np.flatnonzero(local.failed).tolist() == [5, 9, 14]
    ok = ~local.failed
    assert np.isfinite(local["kept.et_along_per_rev"][ok]).all()
    assert np.isnan(local["kept.et_along_per_rev"][~ok]).all()
    # The design of the too-small sail is still reported.
    assert local["required_area_to_mass"][14] == pytest.approx(9.3, abs=0.05)
    assert local["sail_suffices"][14] == 0.0


def test_rows_match_single_simulations(local: sailform.SweepResult, scenarios: list[Any]) -> None:
    for i in (0, 7, 25):
        one = sailform.simulate(scenarios[i], keep_trajectory=False)
        for label, run in one.runs.items():
            drift = run.drift_per_period("equal_time")
            assert local[f"{label}.et_along_per_rev"][i] == drift[0]
            assert local[f"{label}.eu_along_per_rev"][i] == run.drift_per_period("equal_u")[0]


def test_two_threads_give_the_same_rows_in_input_order(
    local: sailform.SweepResult, scenarios: list[Any]
) -> None:
    two = sailform.sweep(scenarios, threads=2, progress=False)
    assert_rows_identical(local, two)
    again = sailform.sweep(scenarios, threads=0, progress=False)
    assert_rows_identical(local, again)


def test_scenario_inputs_of_every_kind(tmp_path: Path) -> None:
    toml = sailform._native.paper_scenario_toml()
    path = tmp_path / "paper.toml"
    path.write_text(toml)
    s = sailform.paper_scenario()
    r = sailform.sweep([s, s.to_dict(), s.to_json(), toml, str(path), path], progress=False)
    assert r.errors == [None] * 6
    for name, col in r.columns.items():
        if name not in ("index", "wall_time"):
            assert (col.view(np.uint64) == col[0].view(np.uint64)).all() or np.isnan(col).all()


def test_grid_over_a_base_adds_the_axis_columns() -> None:
    r = sailform.sweep(
        grid={"radius_m": np.array([7.2e6, 7.4e6]), "dinc_deg": [0.05, 0.1, 0.2]},
        base=paper(),
        strategies=["no_sail"],
        progress=False,
    )
    assert len(r) == 6 and r.errors == [None] * 6
    np.testing.assert_array_equal(r["radius_m"], [7.2e6] * 3 + [7.4e6] * 3)
    np.testing.assert_array_equal(r["dinc_deg"], [0.05, 0.1, 0.2] * 2)
    assert list(r.columns)[:3] == ["index", "radius_m", "dinc_deg"]
    assert "kept.et_along_per_rev" not in r.columns
    # The differential J2 node drift grows with the inclination difference.
    drift = np.abs(r["pred_no_sail_raan_per_rev"][:3])
    assert drift[0] < drift[1] < drift[2]


def test_a_sun_longitude_axis_replaces_the_paper_13a_longitude() -> None:
    r = sailform.sweep(grid={"sun.longitude_deg": [59.984, 70.0]}, base=paper(), progress=False)
    assert r.errors == [None, None]
    assert r["sun_normal_angle"][0] < r["sun_normal_angle"][1]


def test_bad_grids_and_options_raise() -> None:
    with pytest.raises(sailform.ScenarioError, match="bogus"):
        sailform.sweep(grid={"chief.bogus": [1.0]}, progress=False)
    with pytest.raises(sailform.ScenarioError, match="finite"):
        sailform.sweep(grid={"deputy.inc_deg": [-69.8, np.nan]}, progress=False)
    with pytest.raises(sailform.ScenarioError, match="non-empty"):
        sailform.sweep(grid={"dinc_deg": []}, progress=False)
    with pytest.raises(sailform.ScenarioError, match="unknown"):
        sailform.sweep([paper()], strategies=["sideways"], progress=False)
    with pytest.raises(sailform.ScenarioError, match="repeated"):
        sailform.sweep([paper()], strategies=["kept", "kept"], progress=False)
    with pytest.raises(sailform.ScenarioError, match="empty"):
        sailform.sweep([paper()], strategies=[], progress=False)
    with pytest.raises(ValueError, match="either"):
        sailform.sweep()
    with pytest.raises(ValueError, match="threads"):
        sailform.sweep([paper()], threads=-1)


def test_the_gil_is_released_for_the_whole_sweep() -> None:
    batch = varied(200)
    for d in batch:
        d["integrator"].update(rtol=1e-12, atol=1e-12)
    ticks: list[float] = []
    stop = threading.Event()

    def ticker() -> None:
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        time.sleep(0.01)
        start = time.perf_counter()
        r = sailform.sweep(batch, progress=False)
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    assert len(r) == 200
    assert end - start > 0.05, "the sweep is too short to tell"
    during = [t for t in ticks if start < t < end]
    assert len(during) >= 0.2 * (end - start) / 0.001
    # No long gap: the ticker was never held up for more than a fraction of the run.
    gaps = np.diff([start, *during, end])
    assert gaps.max() < max(0.05, 0.25 * (end - start))


def test_progress_callback_counts_increase_to_the_total() -> None:
    seen: list[tuple[int, int]] = []
    batch = varied(300)
    r = sailform.sweep(batch, progress=lambda done, total: seen.append((done, total)))
    assert not r.cancelled and len(r) == 300
    assert seen and all(total == 300 for _, total in seen)
    counts = [d for d, _ in seen]
    assert counts == sorted(counts) and counts[-1] == 300
    assert all(0 <= d <= 300 for d in counts)


def test_a_keyboard_interrupt_from_progress_keeps_the_finished_rows(
    capsys: pytest.CaptureFixture[str],
) -> None:
    batch = varied(400, periods=20.0)
    calls = []

    def progress(done: int, total: int) -> None:
        calls.append(done)
        if len(calls) >= 2:
            raise KeyboardInterrupt

    r = sailform.sweep(batch, progress=progress)
    # Stopped at once: the rows kept are fewer than the batch (the work done, not seconds).
    assert r.cancelled and 0 < len(r) < len(batch)
    assert r.n_scenarios == len(batch)
    assert r.errors == [None] * len(r)
    assert np.all(np.diff(r["index"]) > 0)
    assert np.isfinite(r["kept.et_along_per_rev"]).all()
    err = capsys.readouterr().err
    assert "sweep interrupted" in err and f"kept the {len(r)} of 400" in err
    # The finished rows equal a full run's, and the process carries on.
    again = sailform.sweep([batch[int(i)] for i in r["index"][:3]], progress=False)
    np.testing.assert_array_equal(again["kept.et_along_per_rev"], r["kept.et_along_per_rev"][:3])


def test_ctrl_c_stops_a_sweep_promptly() -> None:
    # Ctrl-C arrives, from another thread, once the first rows are done (not at a fixed time,
    # which under load can fall before the sweep has started); the sweep must then stop well
    # before its 400 rows. The first progress call waits (a generous minute at most) until
    # the other thread is about to send it, so that a loaded machine, which may keep that
    # thread from running for a while, cannot let the sweep finish first.
    batch = varied(400, periods=20.0)
    started = threading.Event()
    sending = threading.Event()

    def progress(done: int, total: int) -> None:
        if done > 0 and not started.is_set():
            started.set()
            sending.wait(timeout=60.0)

    def interrupt() -> None:
        if started.wait(timeout=60.0):
            sending.set()
            _thread.interrupt_main()

    t = threading.Thread(target=interrupt, daemon=True)
    t.start()
    r = sailform.sweep(batch, progress=progress)
    t.join(timeout=60.0)
    assert started.is_set() and sending.is_set()
    assert r.cancelled and len(r) < len(batch)


def test_another_exception_from_progress_propagates() -> None:
    def progress(done: int, total: int) -> None:
        raise ZeroDivisionError("stop here")

    with pytest.raises(ZeroDivisionError, match="stop here"):
        sailform.sweep(varied(300), progress=progress)


def test_node_sampling_gives_the_grids_per_period_columns_bit_for_bit(
    local: sailform.SweepResult, scenarios: list[Any]
) -> None:
    # The reference is the grid run itself: the node passages are grid points, so the
    # per-period columns must be the same numbers; the columns that need the samples in
    # between are NaN; both on the local threads and on an executor.
    nodes = sailform.sweep(scenarios, threads=1, progress=False, sampling="nodes")
    with ThreadPoolExecutor(2) as pool:
        chunked = sailform.sweep(
            scenarios, executor=pool, chunk_size=5, progress=False, sampling="nodes"
        )
    assert_rows_identical(nodes, chunked)
    assert nodes.errors == local.errors
    ok = np.array([e is None for e in local.errors])
    assert ok.sum() >= 20
    for name, col in local.columns.items():
        if name.endswith(("_max_deviation", "first_eclipse", "first_worse_than_no_sail")):
            assert np.isnan(nodes[name][ok]).all(), name
        elif name.endswith("n_evals"):
            assert (nodes[name][ok] < col[ok]).all(), name
        elif name != "wall_time" and col.dtype == np.float64:
            np.testing.assert_array_equal(nodes[name].view(np.uint64), col.view(np.uint64), name)
    with pytest.raises(ValueError, match="sampling = 'every'"):
        sailform.sweep([paper()], progress=False, sampling="every")


def test_thread_pool_executor_equals_the_local_sweep(
    local: sailform.SweepResult, scenarios: list[Any]
) -> None:
    seen: list[int] = []
    with ThreadPoolExecutor(2) as pool:
        r = sailform.sweep(
            scenarios, executor=pool, chunk_size=4, progress=lambda d, t: seen.append(d)
        )
    assert_rows_identical(local, r)
    assert seen[-1] == len(scenarios)


def test_process_pool_executor_equals_the_local_sweep(
    local: sailform.SweepResult, scenarios: list[Any]
) -> None:
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(2, mp_context=ctx) as pool:
        r = sailform.sweep(scenarios, executor=pool, progress=False)
    assert_rows_identical(local, r)


def test_dask_local_cluster_equals_the_local_sweep(
    local: sailform.SweepResult, scenarios: list[Any]
) -> None:
    distributed = pytest.importorskip(
        "distributed", reason="Dask's distributed is not installed (pip install 'sailform[dask]')"
    )
    with (
        distributed.LocalCluster(
            n_workers=2,
            processes=True,
            threads_per_worker=1,
            dashboard_address=None,
            silence_logs=40,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        r = sailform.sweep(scenarios, executor=client, chunk_size=5, progress=False)
        workers = client.nthreads()
    assert len(workers) == 2
    assert_rows_identical(local, r)


def test_to_pandas(local: sailform.SweepResult, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        local.to_pandas()
    fake = types.ModuleType("pandas")
    fake.DataFrame = lambda data: data  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "pandas", fake)
    frame = local.to_pandas()
    assert list(frame) == [*local.columns, "error"]
    assert frame["error"] == local.errors


GRID = """\
# a small grid over the paper's case
base = "paper"
strategies = ["no_sail", "kept"]

[set]
integrator.rtol = 1e-9
integrator.atol = 1e-9

[axes]
dinc_deg = [0.05, 0.1]
sun.longitude_deg = { start = 58.0, stop = 62.0, num = 3 }
"""


def test_cli_sweep_writes_csv_and_json(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID)
    out, doc = tmp_path / "rows.csv", tmp_path / "rows.json"
    assert main(["sweep", str(grid), "--out", str(out), "--json", str(doc), "--quiet"]) == 0
    assert "6 scenarios" in capsys.readouterr().out
    with out.open() as f:
        rows = list(csv.reader(f))
    header = rows[0]
    # The units are those of the fields the axes set (their names carry them) and of the
    # columns documented in sailform.sweeps.
    assert header[:3] == ["index", "dinc_deg [deg]", "sun.longitude_deg [deg]"]
    assert header[-2:] == ["wall_time [s]", "error"]
    assert "kept.et_along_per_rev [m/period]" in header and len(header) == 3 + 14 + 28 + 2
    assert len(rows) == 1 + 6
    assert [float(x[2]) for x in rows[1:]] == [58.0, 60.0, 62.0] * 2
    assert all(x[-1] == "" for x in rows[1:])
    data = json.loads(doc.read_text())
    assert data["n_rows"] == 6 and data["units"]["kept.et_along_per_rev"] == "m/period"
    assert data["columns"]["dinc_deg"] == [0.05] * 3 + [0.1] * 3


def test_cli_sweep_sampling_nodes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # The grid run is the reference: the node rows repeat its per-period columns exactly.
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID)
    cols = {}
    for sampling in ("grid", "nodes"):
        doc = tmp_path / f"{sampling}.json"
        args = ["sweep", str(grid), "--out", str(tmp_path / f"{sampling}.csv"), "--quiet"]
        assert main([*args, "--json", str(doc), "--sampling", sampling]) == 0
        cols[sampling] = json.loads(doc.read_text())["columns"]
    assert cols["nodes"]["kept.et_along_per_rev"] == cols["grid"]["kept.et_along_per_rev"]
    assert all(x is None or math.isnan(x) for x in cols["nodes"]["kept.et_max_deviation"])
    assert not any(x is None or math.isnan(x) for x in cols["grid"]["kept.et_max_deviation"])
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["sweep", str(grid), "--quiet", "--sampling", "every"])
    assert "--sampling" in capsys.readouterr().err


def test_cli_sweep_threads_and_strategies(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID)
    out = tmp_path / "rows.csv"
    args = ["sweep", str(grid), "--out", str(out), "--quiet", "--threads", "1"]
    assert main([*args, "--strategies", "no_sail"]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert not any(h.startswith("kept.") for h in header)
    # A folder --out (the default scheme) is created and holds sweep.csv and sweep.json.
    folder = tmp_path / "new" / "sweep-out"
    assert main(["sweep", str(grid), "--out", str(folder), "--quiet", "--strategies", "kept"]) == 0
    assert (folder / "sweep.csv").exists() and (folder / "sweep.json").exists()
    capsys.readouterr()


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("base = 'paper'\n[axes]\ndinc_deg = [0.1\n", "grid file"),
        ("[axes]\n", "[axes]"),
        ("colour = 'red'\n[axes]\ndinc_deg = [0.1]\n", "unknown key 'colour'"),
        ("[axes]\ndinc_deg = 'many'\n", "dinc_deg"),
        ("[axes]\ndinc_deg = { start = 0, stop = 1 }\n", "start, stop, num"),
        ("[axes]\n'chief.bogus' = [1.0]\n", "bogus"),
        ("[set]\nchief.inc_deg = 0.0\n[axes]\ndinc_deg = [0.1]\n", "inc_deg"),
        ("base = 'missing.toml'\n[axes]\ndinc_deg = [0.1]\n", "missing.toml"),
    ],
)
def test_cli_bad_grid_file_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, needle: str
) -> None:
    grid = tmp_path / "grid.toml"
    grid.write_text(text)
    assert main(["sweep", str(grid), "--out", str(tmp_path / "o.csv"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sailform: error: ") and err.count("\n") == 1, err
    assert needle in err
    assert not (tmp_path / "o.csv").exists()


def test_the_example_grid_file_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    example = Path(__file__).parent.parent / "scenarios" / "sweep-paper.toml"
    spec = sailform.sweeps.load_grid(example)
    assert list(spec.axes) == ["dinc_deg", "radius_m"] and spec.strategies == ("no_sail", "kept")
    assert spec.base.data["integrator"]["rtol"] == 1e-10
    out = tmp_path / "rows.csv"
    assert main(["sweep", str(example), "--out", str(out), "--quiet"]) == 0
    assert len(out.read_text().splitlines()) == 1 + 12
    assert "12 rows (0 failed)" in capsys.readouterr().out


def test_native_propagate_shapes_threads_and_errors() -> None:
    mu, radius, j2 = sailform.EARTH.mu, sailform.EARTH.radius, sailform.EARTH.j2
    rows = np.array([[2.58, 1.2 + 0.01 * k, 7.4e6, 0.0, 0.0, 0.0] for k in range(7)])
    t_end = 5 * 2 * np.pi * np.sqrt(7.4e6**3 / mu)
    one = sailform._native.propagate(rows, t_end, "cowell", 1e-10, 1e-10, mu, radius, j2)
    states, t, evals, steps = one
    assert states.shape == (7, 6) and states.dtype == np.float64
    assert t.shape == evals.shape == steps.shape == (7,) and evals.dtype == np.int64
    np.testing.assert_array_equal(t, t_end)
    two = sailform._native.propagate(rows, t_end, "cowell", 1e-10, 1e-10, mu, radius, j2, threads=2)
    np.testing.assert_array_equal(states.view(np.uint64), two[0].view(np.uint64))
    # The three forms agree, and the sail moves the orbit.
    for form, end in (("gauss_t", t_end), ("gauss_u", 10 * np.pi)):
        other = sailform._native.propagate(rows[:1], end, form, 1e-12, 1e-12, mu, radius, j2)
        if form == "gauss_t":
            assert np.linalg.norm(other[0][0, :3] - states[0, :3]) < 0.01
    sail = (0.0, 9.3, 1.047, sailform.OBLIQUITY_PAPER, sailform.SOLAR_PRESSURE)
    pushed = sailform._native.propagate(
        rows[:1], t_end, "cowell", 1e-10, 1e-10, mu, radius, j2, sail=sail
    )
    assert np.linalg.norm(pushed[0][0, :3] - states[0, :3]) > 10.0
    with pytest.raises(ValueError, match="form"):
        sailform._native.propagate(rows, t_end, "kepler", 1e-10, 1e-10, mu, radius, j2)
    with pytest.raises(sailform.ElementsError):
        sailform._native.propagate(
            [[0, 1, -1, 0, 0, 0]], t_end, "cowell", 1e-9, 1e-9, mu, radius, j2
        )
    with pytest.raises(ValueError, match="6 components"):
        sailform._native.propagate([[0, 1]], t_end, "cowell", 1e-9, 1e-9, mu, radius, j2)
