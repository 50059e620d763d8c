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
    seen: list[float] = []
    timer = threading.Timer(0.3, _thread.interrupt_main)
    started = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sailform.simulate(long_scenario(3650.0, samples_per_rev=4), progress=seen.append)
    finally:
        timer.cancel()
    assert time.perf_counter() - started < 2.0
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
