"""Plots of simulation results: the paper's Figures 5-9 and their building blocks.

matplotlib is imported inside the functions and only its object-oriented API is used (a
``matplotlib.figure.Figure`` renders with Agg when saved), so ``import sailform`` stays fast and
no global pyplot state or backend is touched. Each ``plot_*`` function takes a :class:`Run` and
an optional ``ax`` and returns the Axes; each ``figure_*`` function returns a Figure.

Relative positions are in the chief's orbital frame: X1 along-track, X2 cross-track (orbit
normal), X3 radial, in metres. Both views are drawn and labelled: **equal u** (the deputy at
the chief's argument of latitude, as the paper plots) and **equal time** (the physical
separation).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .results import Run, SimulationResult, View

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .maintain import MaintainResult, StrategyOutcome
    from .maps import RequirementCurve, RequirementMap

__all__ = [
    "VIEW_TITLES",
    "plot_projection",
    "plot_deviation",
    "plot_sail_acceleration",
    "plot_trajectory_3d",
    "figure_relative_motion",
    "figure_sail_acceleration",
    "figure_trajectory_3d",
    "save_figures",
    "shared_limits",
    "plot_envelopes",
    "plot_sail_use",
    "plot_attitude",
    "figure_maintain_outcome",
    "figure_maintain_comparison",
    "save_maintain_figures",
    "REAL_SAIL_LEVELS",
    "plot_requirement_map",
    "figure_requirement_map",
    "figure_requirement_vs_sun_angle",
]

VIEW_TITLES: Mapping[str, str] = {
    "equal_u": "equal u (as the paper plots)",
    "equal_time": "equal time (physical separation)",
}
_AXIS = {
    0: "along-track X1 [m]",
    1: "cross-track X2 [m]",
    2: "radial X3 [m]",
}
_COMPONENT = {0: "X1 along-track", 1: "X2 cross-track", 2: "X3 radial"}
_HOUR = 3600.0
_VIEWS: tuple[View, View] = ("equal_u", "equal_time")
Limits = Mapping[str, tuple[float, float]]


def _new_axes(projection: str | None = None) -> Axes:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    return fig.add_subplot(projection=projection)


def _nodes(rows: np.ndarray, samples_per_rev: int) -> np.ndarray:
    """The drawn rows that are node passages of the chief (u = 2 pi n)."""
    nodes: np.ndarray = rows[rows % samples_per_rev == 0]
    return nodes


MAX_DRAWN_REVOLUTIONS = 60
"""Longer runs are drawn as whole revolutions, every k-th, so that each keeps its shape."""


def _drawn_rows(n: int, samples_per_rev: int) -> tuple[np.ndarray, int]:
    """Rows to draw and the stride k in revolutions (1: every row).

    Short runs are drawn whole. Long ones are drawn as evenly spaced whole revolutions (every
    k-th, and the last), which keeps the shape of each and the drift between them, and keeps
    the figures fast.
    """
    revs = max(1, -(-(n - 1) // samples_per_rev))
    k = -(-revs // MAX_DRAWN_REVOLUTIONS)
    if k <= 1:
        return np.arange(n), 1
    starts = [*range(0, revs, k), revs - 1]
    rows = np.unique(
        np.concatenate(
            [
                np.arange(a * samples_per_rev, min((a + 1) * samples_per_rev, n - 1) + 1)
                for a in starts
            ]
        )
    )
    return rows, k


def _gapped(rows: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values[rows]`` with NaN inserted where rows jump, so that lines break there."""
    gaps = np.flatnonzero(np.diff(rows) > 1) + 1
    return np.insert(values[rows].astype(np.float64), gaps, np.nan, axis=0)


def _segments(points: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Line segments between consecutive drawn rows, and the row each starts at."""
    start = rows[:-1][np.diff(rows) == 1]
    return np.stack([points[start], points[start + 1]], axis=1), start


def _plain_text(text: str) -> str:
    """``text`` (a scenario name) with ``$`` escaped, so that matplotlib shows it as typed
    instead of parsing it as mathtext."""
    return text.replace("$", r"\$")


def _stride_note(k: int) -> str:
    return "" if k == 1 else f", every {k}th rev. drawn"


def _colored_line(ax: Axes, points: np.ndarray, rows: np.ndarray, spr: int, **kw: Any) -> Any:
    from matplotlib.collections import LineCollection

    segs, start = _segments(points, rows)
    lc = LineCollection(list(segs), array=start / spr, cmap="viridis", **kw)
    ax.add_collection(lc)
    ax.autoscale_view()
    return lc


def plot_projection(
    run: Run,
    view: View = "equal_u",
    plane: tuple[int, int] = (0, 1),
    ax: Axes | None = None,
    *,
    samples_per_rev: int,
    limits: Limits | None = None,
) -> Axes:
    """A 2-D projection of the deputy's relative trajectory, coloured by revolution.

    Node passages of the chief (u = 2 pi n) are marked and numbered; the chief is the star at
    the origin.

    Parameters
    ----------
    run : Run
        The run.
    view : {"equal_u", "equal_time"}
        Which comparison.
    plane : tuple of int
        Components on the horizontal and vertical axes: 0 = X1 along-track, 1 = X2
        cross-track, 2 = X3 radial [m].
    ax : Axes, optional
        Where to draw (a new figure if omitted).
    samples_per_rev : int
        Samples per revolution (:attr:`SimulationResult.samples_per_rev`).
    limits : Mapping, optional
        Axis limits [m] by component name ``"x1"``, ``"x2"``, ``"x3"``, to compare figures.
    """
    ax = ax if ax is not None else _new_axes()
    rel = run.rel(view)
    h, v = plane
    rows, k = _drawn_rows(len(rel), samples_per_rev)
    _colored_line(ax, rel[:, [h, v]], rows, samples_per_rev, linewidth=1.2)
    nodes = _nodes(rows, samples_per_rev)
    ax.plot(
        rel[nodes, h],
        rel[nodes, v],
        "o",
        color="black",
        markersize=4,
        label="node passages (first, last numbered)",
    )
    for j in {int(nodes[0]), int(nodes[-1])} if len(nodes) else ():
        n = j // samples_per_rev
        ax.annotate(
            str(n), (rel[j, h], rel[j, v]), textcoords="offset points", xytext=(4, 4), fontsize=7
        )
    ax.plot([0.0], [0.0], "*", color="tab:red", markersize=10, label="chief")
    ax.set_xlabel(_AXIS[h])
    ax.set_ylabel(_AXIS[v])
    ax.set_title(VIEW_TITLES[view] + _stride_note(k), fontsize=9)
    if limits is not None:
        if f"x{h + 1}" in limits:
            ax.set_xlim(*limits[f"x{h + 1}"])
        if f"x{v + 1}" in limits:
            ax.set_ylim(*limits[f"x{v + 1}"])
    ax.grid(True, alpha=0.3)
    ax.ticklabel_format(style="sci", scilimits=(-3, 4), useOffset=False)
    ax.legend(fontsize=7, loc="best")
    return ax


def plot_deviation(
    run: Run,
    view: View = "equal_u",
    ax: Axes | None = None,
    *,
    samples_per_rev: int,
    ylim: tuple[float, float] | None = None,
) -> Axes:
    """Deviation from the first revolution, rel(u) - rel(u - 2 pi n), against time.

    This is the drift: zero over the first revolution by construction, then growing where the
    relative orbit does not close.

    Parameters
    ----------
    run : Run
        The run.
    view : {"equal_u", "equal_time"}
        Which comparison.
    ax : Axes, optional
        Where to draw.
    samples_per_rev : int
        Samples per revolution.
    ylim : tuple of float, optional
        Vertical limits [m].
    """
    ax = ax if ax is not None else _new_axes()
    dev = run.deviation(view, samples_per_rev)
    t = run.t / _HOUR
    rows, k = _drawn_rows(len(t), samples_per_rev)
    for c in range(3):
        ax.plot(_gapped(rows, t), _gapped(rows, dev[:, c]), label=_COMPONENT[c], linewidth=1.0)
    nodes = _nodes(rows, samples_per_rev)
    ax.plot(t[nodes], dev[nodes, 0], "o", color="black", markersize=3, label="X1 at node passages")
    ax.axhline(0.0, color="grey", linewidth=0.5)
    ax.set_xlabel("time [h]")
    ax.set_ylabel("deviation from revolution 1 [m]")
    ax.set_title(f"drift, {VIEW_TITLES[view]}{_stride_note(k)}", fontsize=9)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    return ax


def plot_sail_acceleration(
    run: Run, ax: Axes | None = None, *, components: bool = False, samples_per_rev: int = 0
) -> Axes:
    """The sail acceleration against time (the paper's Fig. 7).

    Parameters
    ----------
    run : Run
        A run with a sail.
    ax : Axes, optional
        Where to draw.
    components : bool
        Draw the components on the deputy's OSC axes X1, X2, X3 [m/s^2] instead of the
        component along the Sun direction (negative = away from the Sun).
    samples_per_rev : int
        Samples per revolution; given, long runs are drawn as every k-th revolution.
    """
    ax = ax if ax is not None else _new_axes()
    n = len(run.t)
    rows, k = _drawn_rows(n, samples_per_rev) if samples_per_rev > 0 else (np.arange(n), 1)
    t = _gapped(rows, run.t / _HOUR)
    if components:
        for c in range(3):
            name = _COMPONENT[c]
            ax.plot(
                t,
                _gapped(rows, run.sail_accel[:, c]),
                label=f"{name} (deputy OSC)",
                drawstyle="steps-post",
                linewidth=1.0,
            )
        ax.set_ylabel("sail acceleration components [m/s$^2$]")
        ax.legend(fontsize=7, loc="best")
    else:
        along = _gapped(rows, run.sail_accel_along_sun)
        ax.plot(t, along, drawstyle="steps-post", color="tab:orange", linewidth=1.2)
        ax.set_ylabel("sail acceleration along S [m/s$^2$]\n(negative = away from the Sun)")
    ax.axhline(0.0, color="grey", linewidth=0.5)
    ax.set_xlabel(f"time [h]{_stride_note(k)}")
    ax.grid(True, alpha=0.3)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    return ax


def plot_trajectory_3d(
    run: Run,
    view: View = "equal_u",
    ax: Axes | None = None,
    *,
    samples_per_rev: int,
    limits: Limits | None = None,
) -> Axes:
    """The deputy's relative trajectory in 3-D (X1 along-track, X2 cross-track, X3 radial [m]).

    Parameters
    ----------
    run : Run
        The run.
    view : {"equal_u", "equal_time"}
        Which comparison.
    ax : Axes, optional
        A 3-D Axes to draw in (``projection="3d"``).
    samples_per_rev : int
        Samples per revolution.
    limits : Mapping, optional
        Axis limits [m] by component name ``"x1"``, ``"x2"``, ``"x3"``.
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection  # type: ignore[import-untyped]

    ax = ax if ax is not None else _new_axes("3d")
    rel = run.rel(view)
    rows, k = _drawn_rows(len(rel), samples_per_rev)
    segs, start = _segments(rel, rows)
    lc = Line3DCollection(list(segs), cmap="viridis", linewidth=1.0)
    lc.set_array(start / samples_per_rev)
    ax.add_collection3d(lc)  # type: ignore[attr-defined]
    nodes = _nodes(rows, samples_per_rev)
    ax.plot(
        rel[nodes, 0],
        rel[nodes, 1],
        rel[nodes, 2],
        "o",
        color="black",
        markersize=3,
        label="node passages",
    )
    ax.plot([0.0], [0.0], [0.0], "*", color="tab:red", markersize=9, label="chief")
    lim = dict(limits or {})
    for c, setter in enumerate(("set_xlim", "set_ylim", "set_zlim")):
        key = f"x{c + 1}"
        lo, hi = lim.get(key, _padded(rel[:, c]))
        getattr(ax, setter)(lo, hi)
    ax.set_xlabel(_AXIS[0], fontsize=8)
    ax.set_ylabel(_AXIS[1], fontsize=8)
    ax.set_zlabel(_AXIS[2], fontsize=8)  # type: ignore[attr-defined]
    ax.tick_params(labelsize=7)
    ax.set_title(VIEW_TITLES[view] + _stride_note(k), fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return ax


def _padded(values: np.ndarray) -> tuple[float, float]:
    """Limits covering the finite values and zero (the chief), padded by 6 %."""
    finite = np.append(values[np.isfinite(values)], 0.0)
    lo, hi = float(finite.min()), float(finite.max())
    span = hi - lo
    pad = 0.06 * span if span > 0 else max(1.0, abs(hi))
    return (lo - pad, hi + pad)


def shared_limits(runs: Sequence[Run], view: View) -> dict[str, tuple[float, float]]:
    """Common axis limits [m] for several runs' relative positions in one view."""
    rel = np.concatenate([r.rel(view) for r in runs]) if runs else np.zeros((0, 3))
    return {f"x{c + 1}": _padded(rel[:, c]) for c in range(3)}


def _shared_deviation(runs: Sequence[Run], view: View, spr: int) -> tuple[float, float]:
    dev = np.concatenate([r.deviation(view, spr) for r in runs]) if runs else np.zeros((0, 3))
    return _padded(dev.ravel())


def figure_relative_motion(
    run: Run,
    samples_per_rev: int,
    *,
    title: str = "",
    compare_with: Sequence[Run] = (),
) -> Figure:
    """Relative motion in 2-D projections, both views (the paper's Figs. 5 and 6).

    One row per view (equal u, then equal time), with three panels: along-track against
    cross-track, along-track against radial, and the deviation from the first revolution
    against time.

    Parameters
    ----------
    run : Run
        The run.
    samples_per_rev : int
        Samples per revolution.
    title : str
        Figure title.
    compare_with : sequence of Run
        Other runs whose ranges the axis limits also cover, so that figures compare.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(15, 8.5), layout="constrained")
    axes = fig.subplots(2, 3)
    everything = [run, *compare_with]
    for row, view in enumerate(_VIEWS):
        lim = shared_limits(everything, view)
        spr = samples_per_rev
        plot_projection(run, view, (0, 1), axes[row, 0], samples_per_rev=spr, limits=lim)
        plot_projection(run, view, (0, 2), axes[row, 1], samples_per_rev=spr, limits=lim)
        dev_lim = _shared_deviation(everything, view, spr)
        plot_deviation(run, view, axes[row, 2], samples_per_rev=spr, ylim=dev_lim)
    colored = axes[0, 0].collections[0]
    fig.colorbar(colored, ax=axes[:, 1], label="revolution of the chief", shrink=0.6)
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def figure_sail_acceleration(run: Run, *, title: str = "", samples_per_rev: int = 0) -> Figure:
    """The sail acceleration against time (the paper's Fig. 7), with its OSC components.

    Parameters
    ----------
    run : Run
        A run with a sail.
    title : str
        Figure title.
    samples_per_rev : int
        Samples per revolution; given, long runs are drawn as every k-th revolution.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 6.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    plot_sail_acceleration(run, top, samples_per_rev=samples_per_rev)
    plot_sail_acceleration(run, bottom, components=True, samples_per_rev=samples_per_rev)
    top.set_xlabel("")
    d = run.design
    if d is not None:
        u1, u2 = (float(np.degrees(x)) for x in d.on_arc)
        top.set_title(
            f"design: on for u in [{u1:.0f}, {u2:.0f}] deg (half of each orbit), "
            f"A cos(beta)/m0 = {d.required_area_to_mass:.2f} m$^2$/kg, "
            f"P A cos(beta)/m0 = {d.sail_acceleration:.3g} m/s$^2$",
            fontsize=9,
        )
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def figure_trajectory_3d(
    run: Run,
    samples_per_rev: int,
    *,
    title: str = "",
    compare_with: Sequence[Run] = (),
) -> Figure:
    """3-D relative trajectories in both views (the paper's Figs. 8 and 9).

    Parameters
    ----------
    run : Run
        The run.
    samples_per_rev : int
        Samples per revolution.
    title : str
        Figure title.
    compare_with : sequence of Run
        Other runs whose ranges the axis limits also cover.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(14, 6.5), layout="constrained")
    for j, view in enumerate(_VIEWS):
        ax = fig.add_subplot(1, 2, j + 1, projection="3d")
        lim = shared_limits([run, *compare_with], view)
        plot_trajectory_3d(run, view, ax, samples_per_rev=samples_per_rev, limits=lim)
    if title:
        fig.suptitle(title, fontsize=11)
    return fig


def _drift_line(run: Run, view: View) -> str:
    d = run.drift_per_period(view)
    name = view.replace("_", " ")
    return f"{name}: {np.linalg.norm(d):.1f} m/period (along-track {d[0]:+.1f} m/period)"


def save_figures(
    result: SimulationResult,
    out_dir: str | os.PathLike[str],
    *,
    paper_names: bool = False,
    dpi: int = 80,
) -> list[Path]:
    """Write the relative-motion, 3-D and sail-acceleration figures of every run as PNGs.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    out_dir : str or os.PathLike
        Folder (created if missing).
    paper_names : bool
        Name the files after the paper's figures (``fig5_...`` to ``fig9_...``): Fig. 5 and 8
        from the ``no_sail`` run, Figs. 6, 7 and 9 from the first run with a sail, each pair
        on common axis limits so that they compare. Otherwise every run gets its own
        ``relative_motion_``, ``trajectory_3d_`` and (with a sail) ``sail_acceleration_``
        figure, each on its own limits.
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spr = result.samples_per_rev
    runs = list(result.runs.values())
    periods = (runs[0].t[-1] / result.period) if runs and len(runs[0].t) else 0.0
    written: list[Path] = []

    def save(fig: Figure, name: str) -> None:
        path = out / name
        fig.savefig(path, dpi=dpi)
        written.append(path)

    if paper_names:
        plain = result.runs.get("no_sail")
        sails = [r for r in runs if r.strategy != "no_sail"]
        sail = sails[0] if sails else None
        pair = [r for r in (plain, sail) if r is not None]
        figures: list[tuple[str, Run | None, str]] = [
            ("fig5_relative_motion_no_sail.png", plain, "Fig. 5: relative motion without the sail"),
            ("fig6_relative_motion_sail.png", sail, "Fig. 6: relative motion with the sail"),
        ]
        for name, r, what in figures:
            if r is None:
                continue
            title = (
                f"{what}, {periods:.0f} periods. Drift at the node passages, "
                f"{_drift_line(r, 'equal_u')}; {_drift_line(r, 'equal_time')}"
            )
            save(figure_relative_motion(r, spr, title=title, compare_with=pair), name)
        if sail is not None:
            save(
                figure_sail_acceleration(
                    sail,
                    samples_per_rev=spr,
                    title=f"Fig. 7: sail acceleration ({sail.strategy}), "
                    "negative = away from the Sun",
                ),
                "fig7_sail_acceleration.png",
            )
        for name, r, what in [
            (
                "fig8_trajectory_3d_no_sail.png",
                plain,
                "Fig. 8: relative trajectory without the sail",
            ),
            ("fig9_trajectory_3d_sail.png", sail, "Fig. 9: relative trajectory with the sail"),
        ]:
            if r is not None:
                save(
                    figure_trajectory_3d(
                        r, spr, title=f"{what}, {periods:.0f} periods", compare_with=pair
                    ),
                    name,
                )
        return written

    for r in runs:
        label = r.strategy
        title = (
            f"{_plain_text(result.name or 'scenario')}, {label}: "
            f"{_drift_line(r, 'equal_u')}; {_drift_line(r, 'equal_time')}"
        )
        save(
            figure_relative_motion(r, spr, title=title),
            f"relative_motion_{label}.png",
        )
        save(
            figure_trajectory_3d(
                r, spr, title=f"{_plain_text(result.name or 'scenario')}, {label}"
            ),
            f"trajectory_3d_{label}.png",
        )
        if r.strategy != "no_sail":
            save(
                figure_sail_acceleration(
                    r,
                    samples_per_rev=spr,
                    title=f"{_plain_text(result.name or 'scenario')}, {label}: sail acceleration",
                ),
                f"sail_acceleration_{label}.png",
            )
    return written


# Keeping a formation for months (sailform.maintain): one figure per strategy, one comparison.

_ENVELOPE_LABELS = ("along-track X1", "cross-track X2", "radial X3")


def _positive_or_nan(values: np.ndarray) -> np.ndarray:
    """Values for a log axis: non-positive ones become NaN (gaps)."""
    out = np.array(values, dtype=np.float64)
    out[~(out > 0.0)] = np.nan
    return out


def _not_run_note(ax: Axes, outcome: StrategyOutcome) -> None:
    ax.text(
        0.5,
        0.5,
        outcome.verdict,
        ha="center",
        va="center",
        wrap=True,
        fontsize=8,
        transform=ax.transAxes,
    )


def plot_envelopes(outcome: StrategyOutcome, ax: Axes | None = None) -> Axes:
    """Per-revolution envelopes of the equal-time deviation from revolution 1 against days.

    Log scale [m], with the limit drawn as a dashed line and its first crossing marked.

    Parameters
    ----------
    outcome : StrategyOutcome
        One strategy of :func:`sailform.maintain`.
    ax : Axes, optional
        Where to draw.
    """
    ax = ax if ax is not None else _new_axes()
    if not outcome.ran or len(outcome.t_rev) == 0:
        _not_run_note(ax, outcome)
        return ax
    for c in range(3):
        ax.plot(
            outcome.t_rev_days,
            _positive_or_nan(outcome.envelope[:, c]),
            label=_ENVELOPE_LABELS[c],
            linewidth=1.0,
        )
    ax.axhline(
        outcome.limit_m,
        color="black",
        linestyle="--",
        linewidth=0.8,
        label=f"limit {outcome.limit_m:g} m",
    )
    if outcome.first_exceeded_days is not None:
        ax.axvline(
            outcome.first_exceeded_days,
            color="red",
            linewidth=0.8,
            alpha=0.6,
            label=f"first exceeded, day {outcome.first_exceeded_days:.2f}",
        )
    ax.set_yscale("log")
    ax.set_xlabel("time [days]")
    ax.set_ylabel("max |deviation| per revolution [m]")
    ax.set_title("equal-time separation: deviation from revolution 1", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    return ax


def plot_sail_use(outcome: StrategyOutcome, ax: Axes | None = None) -> Axes:
    """The sail's duty [-] and revolution-mean effective A cos(beta)/m0 [m^2/kg] against days.

    Parameters
    ----------
    outcome : StrategyOutcome
        One strategy of :func:`sailform.maintain`.
    ax : Axes, optional
        Where to draw (the A/m0 curve goes on a twin axis).
    """
    ax = ax if ax is not None else _new_axes()
    h = outcome.history
    end = outcome.duration / 86400.0
    if len(h) == 0:
        ax.text(
            0.5,
            0.5,
            "no sail" if outcome.ran else outcome.verdict,
            ha="center",
            va="center",
            fontsize=8,
            transform=ax.transAxes,
        )
        ax.set_xlabel("time [days]")
        return ax
    x = np.append(h.t_days, max(end, float(h.t_days[-1])))
    ax.step(x, np.append(h.duty, h.duty[-1]), where="post", color="C0", linewidth=1.0, label="duty")
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("duty (fraction of the revolution on) [-]", color="C0")
    ax.set_xlabel("time [days]")
    twin = ax.twinx()
    am = h.mean_effective_area_to_mass
    twin.step(x, np.append(am, am[-1]), where="post", color="C1", linewidth=1.0)
    twin.set_ylabel("mean A cos(beta)/m0 [m^2/kg]", color="C1")
    twin.set_ylim(bottom=0.0)
    ax.set_title(
        f"sail use: mean A/m0 {outcome.mean_area_to_mass:.2f}, "
        f"max {outcome.max_area_to_mass:.2f} m^2/kg",
        fontsize=9,
    )
    ax.grid(True, alpha=0.3)
    return ax


def plot_attitude(outcome: StrategyOutcome, ax: Axes | None = None) -> Axes:
    """The sail normal's largest tilt from the Sun and the Sun-normal angle [deg] against
    days, with the per-revolution fraction of time in eclipse shaded (full height = the whole
    revolution).

    Parameters
    ----------
    outcome : StrategyOutcome
        One strategy of :func:`sailform.maintain`.
    ax : Axes, optional
        Where to draw.
    """
    ax = ax if ax is not None else _new_axes()
    h = outcome.history
    if len(outcome.t_rev):
        ax.fill_between(
            outcome.t_rev_days,
            0.0,
            np.nan_to_num(outcome.eclipse_per_rev),
            step="post",
            color="grey",
            alpha=0.3,
            linewidth=0,
            transform=ax.get_xaxis_transform(),
            label=f"eclipse (fraction of revolution; overall {outcome.eclipse_fraction:.3f})",
        )
    if len(h):
        ax.plot(
            h.t_days,
            np.degrees(h.max_tilt),
            ".",
            markersize=2,
            color="C2",
            label="largest tilt of the normal from the Sun",
        )
        ax.plot(
            h.t_days,
            np.degrees(h.sun_normal_angle),
            linewidth=1.0,
            color="C3",
            label="Sun from the deputy's orbit normal",
        )
    elif outcome.run is not None and len(outcome.run.t):
        r = outcome.run
        ax.plot(
            r.t / 86400.0,
            np.degrees(r.sun_normal_angle),
            linewidth=1.0,
            color="C3",
            label="Sun from the deputy's orbit normal",
        )
    ax.set_xlabel("time [days]")
    ax.set_ylabel("angle [deg]")
    ax.set_ylim(0.0, 180.0)
    ax.set_title("attitude and geometry", fontsize=9)
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="best")
    return ax


def figure_maintain_outcome(outcome: StrategyOutcome, *, title: str = "") -> Figure:
    """One strategy's figure: envelopes, sail use, attitude with eclipses (three panels)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 9.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    plot_envelopes(outcome, axes[0])
    plot_sail_use(outcome, axes[1])
    plot_attitude(outcome, axes[2])
    fig.suptitle(f"{title}\n{outcome.verdict}" if title else outcome.verdict, fontsize=9, wrap=True)
    return fig


def figure_maintain_comparison(result: MaintainResult) -> Figure:
    """All strategies' largest envelope component per revolution [m] against days (log)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 5.0), layout="constrained")
    ax = fig.add_subplot()
    for label, o in result.outcomes.items():
        if o.ran and len(o.t_rev):
            ax.plot(
                o.t_rev_days,
                _positive_or_nan(np.max(o.envelope, axis=1)),
                linewidth=1.0,
                label=f"{label} (max {o.max_deviation:.3g} m)",
            )
    ax.axhline(
        result.limit_m,
        color="black",
        linestyle="--",
        linewidth=0.8,
        label=f"limit {result.limit_m:g} m",
    )
    ax.set_yscale("log")
    ax.set_xlabel("time [days]")
    ax.set_ylabel("largest |deviation| component per revolution [m]")
    ax.set_title(
        f"{_plain_text(result.name or 'scenario')}: equal-time separation, deviation from "
        f"revolution 1, {result.duration_days:.1f} days",
        fontsize=9,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    return fig


def save_maintain_figures(
    result: MaintainResult, out_dir: str | os.PathLike[str], *, dpi: int = 80
) -> list[Path]:
    """Write ``<strategy>.png`` for every strategy (e.g. ``maintain_black.png``) and
    ``comparison.png``.

    Parameters
    ----------
    result : MaintainResult
        The comparison.
    out_dir : str or os.PathLike
        Folder (created if missing).
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    list of Path
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for label, o in result.outcomes.items():
        path = out / f"{label}.png"
        figure_maintain_outcome(
            o, title=f"{_plain_text(result.name or 'scenario')}, {label}"
        ).savefig(path, dpi=dpi)
        written.append(path)
    path = out / "comparison.png"
    figure_maintain_comparison(result).savefig(path, dpi=dpi)
    written.append(path)
    return written


REAL_SAIL_LEVELS: tuple[float, ...] = (0.5, 1.0, 2.5)
"""A/m0 [m^2/kg] of real sails (drawn as contour lines): 0.5 to 2.5 m^2/kg spans the sails
flown or built so far, from CubeSat sails to the largest; 1 m^2/kg is a good one."""
_AM_LEVELS = np.geomspace(0.05, 50.0, 19)
_BLACK_CANNOT = "black sail cannot hold: Sun off normal"


def _season_name(day: float) -> str:
    from .maps import SEASONS_2026

    for name, d in SEASONS_2026.items():
        if abs(d - day) < 0.5:
            return name
    return f"day {day:g}"


def _sail_name(reflectivity: float) -> str:
    if reflectivity == 0.0:
        return "black sail (eps' = 0)"
    return f"reflective sail (eps' = {reflectivity:g})"


def plot_requirement_map(
    m: RequirementMap, day_index: int = 0, sail_index: int = 0, ax: Axes | None = None
) -> Axes:
    """Filled contours of the required A/m0 [m^2/kg] over radius [km] and inclination
    difference [deg, log scale] for one day and one sail of a :class:`RequirementMap`.

    Contour lines mark :data:`REAL_SAIL_LEVELS`. Where no sail holds the formation the panel
    is hatched and labelled; for a black sail there, the colours (faded) and dashed lines are
    the A/m0 that cancels the node alone, and the label gives the drift of p and e it leaves.
    """
    from matplotlib.colors import LogNorm

    if ax is None:
        ax = _new_axes()
    x = m.radii / 1e3
    y = np.degrees(m.dincs)
    am = m["area_to_mass"][day_index, :, :, sail_index].T
    feasible = m["feasible"][day_index, :, :, sail_index].T > 0.5
    node = m["node_only_area_to_mass"][day_index, :, :, sail_index].T
    norm = LogNorm(vmin=float(_AM_LEVELS[0]), vmax=float(_AM_LEVELS[-1]))
    kw: dict[str, Any] = {"levels": _AM_LEVELS, "norm": norm, "cmap": "viridis", "extend": "both"}
    if feasible.any():
        ax.contourf(x, y, np.where(feasible, am, np.nan), **kw)
        lines = ax.contour(
            x, y, np.where(feasible, am, np.nan), levels=REAL_SAIL_LEVELS, colors="white"
        )
        ax.clabel(lines, fmt="%g m²/kg", fontsize=7)
    if (~feasible).any():
        if np.isfinite(node[~feasible]).any():
            faded = np.where(~feasible, node, np.nan)
            ax.contourf(x, y, faded, alpha=0.35, **kw)
            lines = ax.contour(
                x, y, faded, levels=REAL_SAIL_LEVELS, colors="k", linestyles="dashed"
            )
            ax.clabel(lines, fmt="node only %g", fontsize=7)
        ax.contourf(
            x, y, (~feasible).astype(float), levels=[0.5, 1.5], colors="none", hatches=["//"]
        )
        reason = m["reason"][day_index, :, :, sail_index].T
        if (reason[~feasible] == 1).any():
            dp = np.nanmax(np.abs(m["node_only_p_per_rev"][day_index, :, :, sail_index]))
            # The growth of e as metres of relative-orbit size, a de.
            ade = np.nanmax(
                m["node_only_e_per_rev"][day_index, :, :, sail_index] * m.radii[:, None]
            )
            text = (
                f"{_BLACK_CANNOT}\n(dashed: A/m0 for the node alone; it leaves\n"
                f"|dp| up to {dp:.2g} m/rev and a de up to {ade:.2g} m/rev)"
            )
        else:
            text = "no sail holds the formation here"
        ax.text(
            0.5,
            0.96,
            text,
            transform=ax.transAxes,
            ha="center",
            va="top",
            fontsize=7,
            bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.5"},
        )
    ax.set_yscale("log")
    ax.set_xlabel("orbit radius [km]")
    ax.set_ylabel("inclination difference [deg]")
    ang = np.degrees(m["sun_normal_angle"][day_index, :, :, sail_index])
    shadow = m["shadow_fraction"][day_index, :, :, sail_index]
    season = _season_name(float(m.days[day_index]))
    ax.set_title(
        f"{season}, {_sail_name(float(m.reflectivities[sail_index]))}"
        f"\nSun {ang.min():.1f}-{ang.max():.1f} deg off the normal, "
        f"shadow up to {100 * shadow.max():.0f}% of the orbit",
        fontsize=8,
    )
    return ax


def figure_requirement_map(m: RequirementMap, *, title: str = "") -> Figure:
    """The required sail A/m0 of a :class:`RequirementMap`: one panel per day (rows) and per
    sail (columns), with one log colour scale [m^2/kg] (see :func:`plot_requirement_map`)."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    nd, ne = m.days.size, m.reflectivities.size
    fig = Figure(figsize=(4.6 * ne + 1.2, 3.6 * nd + 0.8), layout="constrained")
    axes = fig.subplots(nd, ne, squeeze=False)
    for i in range(nd):
        for j in range(ne):
            plot_requirement_map(m, i, j, axes[i][j])
    norm = LogNorm(vmin=float(_AM_LEVELS[0]), vmax=float(_AM_LEVELS[-1]))
    fig.colorbar(
        ScalarMappable(norm=norm, cmap="viridis"),
        ax=axes,
        label="required sail area-to-mass ratio A/m0 [m²/kg]",
        shrink=0.6,
    )
    fig.suptitle(
        title
        or (
            f"Sail A/m0 that cancels the differential J2 drift, dawn-dusk Sun-synchronous "
            f"formation, {m.year}"
        )
    )
    return fig


def figure_requirement_vs_sun_angle(c: RequirementCurve, *, title: str = "") -> Figure:
    """The required sail A/m0 [m^2/kg] of a :class:`RequirementCurve` against the angle
    between the Sun and the deputy's orbit normal [deg], for each sail and Sun azimuth. For a
    black sail the dashed line is the A/m0 that cancels the node alone (the paper's
    A cos(beta)/m0), which leaves p and e drifting once the Sun is off the normal."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.4, 4.8), layout="constrained")
    ax = fig.add_subplot()
    ang = np.degrees(c.angles)
    styles = ["-", ":", "-.", (0, (5, 1))]
    for j, refl in enumerate(c.reflectivities):
        color = f"C{j}"
        for k, az in enumerate(c.sun_azimuths):
            am = c["area_to_mass"][k, :, j]
            label = f"{_sail_name(float(refl))}, Sun azimuth {np.degrees(az):.0f} deg"
            if refl == 0.0:
                if k == 0:
                    ax.plot(
                        ang,
                        c["node_only_area_to_mass"][k, :, j],
                        "--",
                        color="0.4",
                        label="black sail, node only (leaves p and e drifting)",
                    )
                ok = np.isfinite(am)
                ax.plot(ang[ok], am[ok], "o", color=color, label=f"{label}: holds")
            else:
                ax.plot(ang, am, linestyle=styles[k % len(styles)], color=color, label=label)
    for level in REAL_SAIL_LEVELS:
        ax.axhline(level, color="0.6", linewidth=0.8, linestyle=":")
    ax.set_yscale("log")
    ax.set_xlabel("angle between the Sun and the deputy's orbit normal [deg]")
    ax.set_ylabel("required A/m0 [m²/kg]")
    ax.set_title(
        title or "Required sail against the Sun-normal angle (dotted: 0.5, 1, 2.5 m²/kg)",
        fontsize=9,
    )
    ax.legend(fontsize=7)
    return fig
