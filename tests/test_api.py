"""The Python surface: shapes, dtypes, views, progress, the GIL and interrupts."""

from __future__ import annotations

import _thread
import math
import threading
import time

import numpy as np
import pytest
import sailform
from conftest import long_scenario


def test_runs_have_the_documented_arrays(paper_result: sailform.SimulationResult) -> None:
    assert list(paper_result.runs) == ["no_sail", "kept"]
    spr = paper_result.samples_per_rev
    for run in paper_result.runs.values():
        n = len(run.t)
        # 5 periods sampled every 2 pi / spr of the chief's u, both ends included.
        assert n == 5 * spr + 1
        assert run.data.shape == (n, len(sailform.COLUMNS)) == (n, 40)
        for name in ("rel_equal_time", "rel_equal_u", "sail_accel"):
            arr = getattr(run, name)
            assert arr.shape == (n, 3), name
            assert arr.dtype == np.float64
        assert run.d_elements.shape == (n, 5)
        for name in (
            "t",
            "u_chief",
            "t_deputy_equal_u",
            "sail_accel_norm",
            "sail_accel_along_sun",
            "illumination",
            "sun_normal_angle",
        ):
            arr = getattr(run, name)
            assert arr.shape == (n,), name
            assert arr.dtype == np.float64
        # Every column is filled but the Julian date: the paper's fixed Sun has no date.
        jd = sailform.COLUMNS.index("jd_tt")
        assert np.all(np.isfinite(np.delete(run.data, jd, axis=1)))
        assert np.all(np.isnan(run.data[:, jd]))
        assert np.all(np.diff(run.t) > 0)
        assert not run.data.flags.writeable
        with pytest.raises(ValueError):
            run.t[0] = 1.0


def test_columns_and_units_match() -> None:
    assert len(sailform.COLUMNS) == len(sailform.COLUMN_UNITS) == 40
    assert sailform.COLUMNS[0] == "t" and sailform.COLUMN_UNITS[0] == "s"


def test_arrays_are_views_of_the_data(paper_result: sailform.SimulationResult) -> None:
    run = paper_result.runs["kept"]
    j = sailform.COLUMNS.index("rel_equal_u_x1")
    assert np.shares_memory(run.rel_equal_u, run.data)
    np.testing.assert_array_equal(run.rel_equal_u[:, 0], run.data[:, j])


def test_the_sail_is_on_half_of_each_orbit(paper_result: sailform.SimulationResult) -> None:
    kept = paper_result.runs["kept"]
    on = kept.sail_accel_norm > 0
    # Away from the Sun when on (negative along S), zero when off, on about half the time.
    assert np.all(kept.sail_accel_along_sun[on] < 0)
    assert 0.4 < on.mean() < 0.6
    assert np.all(paper_result.runs["no_sail"].sail_accel_norm == 0)
    np.testing.assert_allclose(
        np.linalg.norm(kept.sail_accel, axis=1), kept.sail_accel_norm, rtol=1e-12, atol=0
    )


def test_metrics_and_design(paper_result: sailform.SimulationResult) -> None:
    kept = paper_result.runs["kept"]
    assert kept.design is not None and kept.design.feasible
    assert paper_result.runs["no_sail"].design is None
    for view in ("equal_u", "equal_time"):
        assert kept.drift_per_period(view).shape == (3,)
        assert kept.node_positions(view).shape == (6, 3)
    with pytest.raises(ValueError, match="view"):
        kept.drift_per_period("sideways")  # type: ignore[arg-type]
    assert paper_result.period == pytest.approx(
        2 * math.pi * math.sqrt(7.4e6**3 / sailform.EARTH.mu), rel=1e-12
    )


def test_deviation_is_zero_over_the_first_revolution(
    paper_result: sailform.SimulationResult,
) -> None:
    spr = paper_result.samples_per_rev
    dev = paper_result.runs["no_sail"].deviation("equal_u", spr)
    assert dev.shape == (5 * spr + 1, 3)
    np.testing.assert_array_equal(dev[:spr], 0.0)


def test_without_trajectory(paper: sailform.Scenario) -> None:
    result = sailform.simulate(paper, keep_trajectory=False)
    for run in result.runs.values():
        assert run.data.shape == (0, 40)
        assert run.rel_equal_u.shape == (0, 3)
        assert np.isfinite(run.drift_per_period("equal_u")).all()


def test_progress_fractions_increase(paper: sailform.Scenario) -> None:
    seen: list[float] = []
    sailform.simulate(paper, progress=seen.append)
    assert len(seen) >= 5
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert all(b > a for a, b in zip(seen, seen[1:], strict=False))
    assert seen[-1] > 0.95


def test_an_exception_in_the_callback_stops_the_run(paper: sailform.Scenario) -> None:
    calls: list[float] = []

    def callback(fraction: float) -> None:
        calls.append(fraction)
        raise ZeroDivisionError("stop here")

    with pytest.raises(ZeroDivisionError, match="stop here"):
        sailform.simulate(paper, progress=callback)
    assert len(calls) == 1


def test_keyboard_interrupt_stops_a_long_run_promptly() -> None:
    # A simulated Ctrl-C (the SIGINT handler is run on the main thread) 0.3 s into a run that
    # takes several seconds: the native loop checks for signals about once per revolution.
    # Promptly is measured in work, not in seconds: the run reported less than half of its
    # revolutions before it stopped.
    seen: list[float] = []
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sailform.simulate(long_scenario(3650.0, samples_per_rev=4), progress=seen.append)
    finally:
        timer.cancel()
    assert seen and seen[-1] < 0.5


def test_the_gil_is_released_during_a_simulation() -> None:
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
        sailform.simulate(long_scenario(365.0))
        end = time.perf_counter()
    finally:
        stop.set()
        thread.join()
    during = [t for t in ticks if start < t < end]
    assert end - start > 0.05, "the run is too short to tell"
    # Held, the GIL would let the ticker run only at the progress callbacks; released, it
    # ticks about every millisecond.
    assert len(during) >= 0.2 * (end - start) / 0.001


def test_progress_bar_draws_on_a_stream() -> None:
    import io

    out = io.StringIO()
    bar = sailform.ProgressBar(stream=out, delay=0.0)
    for f in (0.0, 0.25, 0.5, 1.0):
        bar(f)
    bar.close()
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("simulating   0.0%")
    assert "100.0%" in lines[-1]


def test_results_explain_themselves(paper_result: sailform.SimulationResult) -> None:
    run = paper_result.runs["kept"]
    for obj in (paper_result, run, run.design, sailform.paper_scenario()):
        text = repr(obj)
        assert len(text) < 400 and "\n" not in text, text
    assert repr(run).startswith("Run('kept': 361 samples")
    assert "9.303 m^2/kg" in repr(run.design) and "[0, 180] deg" in repr(run.design)
    assert "<table>" in run._repr_html_()
    # The typed metrics carry the same numbers as the core's JSON object they are read from.
    m = run.metrics
    assert m.equal_time.max_deviation == m["equal_time"]["max_deviation"]
    assert m.equal_u.node_positions.shape == (m.revolutions + 1, 3)
    assert list(m.equal_time.mean_change_per_period) == m["equal_time"]["mean_change_per_period"]
    assert m.deputy_stats is not None and m.deputy_stats.n_evals > 0
    assert set(dict(m)) >= {"equal_time", "equal_u", "revolutions"}


def test_scenario_replace_changes_fields_and_checks_them() -> None:
    s = sailform.paper_scenario()
    t = s.replace(duration_days=2.0, area_to_mass=12.0, **{"deputy.inc_deg": -69.85})
    assert t.data["simulation"]["duration_days"] == 2.0
    assert t.data["simulation"]["duration_periods"] is None  # one duration at a time
    assert t.data["sail"]["area_to_mass"] == 12.0 and t.data["deputy"]["inc_deg"] == -69.85
    assert s.data["sail"]["area_to_mass"] is None  # the original is unchanged
    with pytest.raises(sailform.ScenarioError, match="`inc_deg` is ambiguous.*chief, deputy"):
        s.replace(inc_deg=-69.0)
    with pytest.raises(sailform.ScenarioError, match="chief.inc_deg"):
        s.replace(**{"chief.inc_deg": 0.0})


def test_run_to_pandas_names_columns_with_units(paper_result: sailform.SimulationResult) -> None:
    run = paper_result.runs["kept"]
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            run.to_pandas()
        return
    df = run.to_pandas()
    assert list(df.columns)[:3] == ["t [s]", "u_chief [rad]", "rel_equal_time_x1 [m]"]
    assert df.shape == run.data.shape


def test_every_public_return_type_is_importable_from_sailform() -> None:
    for name in ("Requirement", "RunMetrics", "ViewMetrics", "SailHistory", "GridFile"):
        assert hasattr(sailform, name), name
    assert isinstance(sailform.required_area_to_mass(), sailform.Requirement)


def test_progress_follows_the_expected_cost_not_the_simulated_time() -> None:
    from sailform._progress import run_cost, weighted_runs

    # Two runs of one day: no sail, and the closed loop with a reflective sail, whose
    # per-revolution re-plans make it far dearer (the rates of docs/benchmarks.md).
    resolved = {
        "formation": {"duration": 86400.0},
        "runs": [
            {"label": "no_sail", "strategy": "no_sail", "sail": {"reflectivity": 0.0}},
            {"label": "m", "strategy": {"maintain": {}}, "sail": {"reflectivity": 1.0}},
        ],
    }
    seen: list[float] = []
    callback, total = weighted_runs(resolved, seen.append)
    cheap, dear = run_cost("no_sail", 0.0, 1.0), run_cost("maintain", 1.0, 1.0)
    assert dear > 100 * cheap and total > cheap + dear
    # The core's fractions: the chief in [0, 0.15], run 1 in [0.15, 0.5], run 2 in [0.65, 1].
    for x in (0.0, 0.15, 0.5, 0.65, 0.8, 1.0):
        callback(x)
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0)
    # Done with the chief and the cheap run: still under 1 % of the cost.
    assert seen[2] == pytest.approx((total - dear) / total) and seen[2] < 0.01


def test_the_built_in_bar_ends_at_100_percent() -> None:
    import io

    out = io.StringIO()  # not a terminal: one line per tenth
    bar = sailform.ProgressBar(label="working", stream=out, delay=0.0, use_tqdm=False)
    for x in (0.05, 0.31, 0.97):
        bar(x)
    bar.finish()
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("working   5.0%") and lines[-1].startswith("working 100.0%")
