"""Plotting functions return Axes and Figures and draw on a given Axes."""

from __future__ import annotations

import pytest
import sailform
from sailform import plotting


def test_plot_functions_return_axes(paper_result: sailform.SimulationResult) -> None:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    run = paper_result.runs["kept"]
    spr = paper_result.samples_per_rev
    fig = Figure()
    ax = fig.add_subplot()
    assert plotting.plot_projection(run, "equal_time", (0, 2), ax, samples_per_rev=spr) is ax
    assert ax.get_xlabel() == "along-track X1 [m]" and ax.get_ylabel() == "radial X3 [m]"
    assert isinstance(plotting.plot_deviation(run, "equal_u", samples_per_rev=spr), Axes)
    assert isinstance(plotting.plot_sail_acceleration(run), Axes)
    ax3 = plotting.plot_trajectory_3d(run, "equal_u", samples_per_rev=spr)
    assert ax3.name == "3d"
    for f in (
        plotting.figure_relative_motion(run, spr),
        plotting.figure_sail_acceleration(run),
        plotting.figure_trajectory_3d(run, spr),
    ):
        assert isinstance(f, Figure)


def test_bad_view_is_refused(paper_result: sailform.SimulationResult) -> None:
    with pytest.raises(ValueError, match="view"):
        plotting.plot_projection(
            paper_result.runs["kept"],
            "sideways",
            samples_per_rev=72,  # type: ignore[arg-type]
        )


def test_long_runs_are_drawn_as_whole_spaced_revolutions() -> None:
    import numpy as np

    rows, k = plotting._drawn_rows(5 * 72 + 1, 72)
    assert k == 1 and len(rows) == 5 * 72 + 1
    n = 1000 * 72 + 1
    rows, k = plotting._drawn_rows(n, 72)
    assert k == -(-1000 // plotting.MAX_DRAWN_REVOLUTIONS)
    assert rows[0] == 0 and rows[-1] == n - 1
    # Each drawn revolution is whole: 73 consecutive rows from a node passage to the next.
    starts = rows[rows % 72 == 0]
    assert np.all(np.isin(np.arange(starts[0], starts[0] + 73), rows))
    assert len(rows) < n / 10


def _png_size(fig: object, tmp_path: object) -> tuple[int, int]:
    import struct
    from pathlib import Path

    path = Path(str(tmp_path)) / "f.png"
    plotting.save_figure(fig, path)  # type: ignore[arg-type]
    raw = path.read_bytes()
    assert raw[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", raw[16:24])
    return width, height


def test_figures_drawn_from_python_are_titled_and_sized(
    paper_result: sailform.SimulationResult, tmp_path: object
) -> None:
    run = paper_result.runs["kept"]
    # The run knows its samples per revolution: no need to pass them.
    for fig in (
        plotting.figure_relative_motion(run),
        plotting.figure_sail_acceleration(run),
        plotting.figure_trajectory_3d(run),
    ):
        title = fig.get_suptitle()
        assert title.startswith("kept: "), title
        w, h = fig.get_size_inches()
        assert _png_size(fig, tmp_path) == (round(150 * w), round(150 * h))
    assert plotting.figure_relative_motion(run, title="").get_suptitle() == ""
    # The closed-form sizing of the design names the sail flown.
    text = plotting.figure_sail_acceleration(run).get_suptitle()
    assert "on for u in [0, 180] deg" in text and "9.30 m²/kg" in text


def test_text_is_readable() -> None:
    import matplotlib

    with matplotlib.rc_context(plotting._RC):  # type: ignore[arg-type]
        assert matplotlib.rcParams["legend.fontsize"] >= 9
        assert matplotlib.rcParams["axes.titlesize"] >= 11


def test_lengths_go_to_km_from_5_km() -> None:
    import numpy as np

    assert plotting._length_scale(np.array([0.0, -4999.0])) == (1.0, "m")
    assert plotting._length_scale(np.array([0.0, 12_800.0])) == (1e-3, "km")


def test_a_long_run_is_drawn_in_days_as_envelopes_and_marks_the_lost_formation() -> None:
    import numpy as np
    from matplotlib.collections import PolyCollection

    d = sailform.paper_scenario().to_dict()
    d["simulation"].update(duration_days=6.0, duration_periods=None, samples_per_rev=12)
    run = sailform.simulate(d).runs["kept"]
    # Lost when the equal-time separation first exceeds 100 km, from the samples themselves.
    sep = np.linalg.norm(run.rel_equal_time, axis=1)
    assert sep.max() > plotting.FORMATION_LOST_M
    lost = plotting.formation_lost_at(run)
    assert lost == run.t[np.argmax(sep > plotting.FORMATION_LOST_M)]
    ax = plotting.plot_deviation(run, "equal_time")
    assert ax.get_xlabel() == "time [days]"
    assert any(isinstance(c, PolyCollection) for c in ax.collections)
    assert any("formation lost" in t for t in ax.get_legend_handles_labels()[1])
    assert "formation lost" in plotting.figure_relative_motion(run).get_suptitle()


def test_the_figure_of_a_strategy_not_run_says_so_once() -> None:
    from pathlib import Path

    # The SSO scenario's 8 m^2/kg sail is smaller than the kept design needs (10.3 m^2/kg).
    sso = Path(__file__).resolve().parent.parent / "scenarios" / "maintain-sso.toml"
    d = sailform.load_scenario(sso).to_dict()
    d["simulation"].update(strategies=["no_sail", "kept"], samples_per_rev=12)
    r = sailform.maintain(d, days=0.2, limit_m=50.0)
    kept = r.outcomes["kept"]
    assert not kept.ran
    fig = plotting.figure_maintain_outcome(kept)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert sum("NOT RUN" in t for t in texts) == 1
    comparison = plotting.figure_maintain_comparison(r)
    labels = comparison.axes[0].get_legend_handles_labels()[1]
    assert "not run: kept" in labels
    assert any(lab.startswith("no_sail (max ") for lab in labels)


def test_formats_and_dpi_are_checked(
    paper_result: sailform.SimulationResult, tmp_path: object
) -> None:
    from pathlib import Path

    out = Path(str(tmp_path))
    files = plotting.save_figures(paper_result, out, fmt="pdf", dpi=72)
    assert files and all(f.suffix == ".pdf" and f.read_bytes()[:5] == b"%PDF-" for f in files)
    with pytest.raises(ValueError, match="format = 'gif' is invalid"):
        plotting.save_figures(paper_result, out, fmt="gif")


def test_figures_drawn_in_processes_equal_those_drawn_here(
    paper_result: sailform.SimulationResult,
    tmp_path: pytest.TempPathFactory,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The same figures, drawn serially in this process and (where the platform allows) in
    # forked processes, are the same files byte for byte; progress counts every figure.
    from pathlib import Path

    base = Path(str(tmp_path))
    seen: dict[str, list[tuple[int, int]]] = {"serial": [], "forked": []}
    monkeypatch.setenv("SAILFORM_FIGURE_PROCESSES", "0")
    serial = plotting.save_figures(
        paper_result,
        base / "serial",
        paper_names=True,
        dpi=40,
        progress=lambda d, t: seen["serial"].append((d, t)),
    )
    monkeypatch.delenv("SAILFORM_FIGURE_PROCESSES")
    forked = plotting.save_figures(
        paper_result,
        base / "forked",
        paper_names=True,
        dpi=40,
        progress=lambda d, t: seen["forked"].append((d, t)),
    )
    assert [p.name for p in serial] == [p.name for p in forked]
    for a, b in zip(serial, forked, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name
    n = len(serial)
    for calls in seen.values():
        assert [d for d, _ in calls] == list(range(1, n + 1))
        assert all(t == n for _, t in calls)
