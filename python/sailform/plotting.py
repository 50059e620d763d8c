"""Plots of simulation results: the paper's Figures 5-9, the long-run comparison and the
design-space maps.

matplotlib is imported inside the functions and only its object-oriented API is used (a
``matplotlib.figure.Figure`` renders with Agg when saved), so ``import sailform`` stays fast and
no global pyplot state or backend is touched. Each ``plot_*`` function takes a result and an
optional ``ax`` and returns the Axes; each ``figure_*`` function returns a Figure, titled.

Relative positions are in the chief's orbital frame: X1 along-track, X2 cross-track (orbit
normal), X3 radial; an axis is in metres, or in kilometres where its values reach 5 km. Both
views are drawn and labelled: **equal u** (the deputy at the chief's argument of latitude, as
the paper plots) and **equal time** (the physical separation). Runs longer than
:data:`MAX_DRAWN_REVOLUTIONS` revolutions are drawn as whole, evenly spaced revolutions in the
projections and as per-revolution envelopes (range per revolution) against days elsewhere.
"""

from __future__ import annotations

import functools
import os
import textwrap
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, ParamSpec, TypeVar

import numpy as np

from .results import Run, SimulationResult, View

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from .maintain import MaintainResult, StrategyOutcome
    from .maps import RequirementCurve, RequirementMap

__all__ = [
    "VIEW_TITLES",
    "FORMATS",
    "DEFAULT_DPI",
    "FORMATION_LOST_M",
    "MAX_DRAWN_REVOLUTIONS",
    "plot_projection",
    "plot_deviation",
    "plot_sail_acceleration",
    "plot_trajectory_3d",
    "figure_relative_motion",
    "figure_sail_acceleration",
    "figure_trajectory_3d",
    "save_figures",
    "shared_limits",
    "formation_lost_at",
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
    "save_figure",
    "write_figures",
    "PNG_COMPRESS_LEVEL",
]

VIEW_TITLES: Mapping[str, str] = {
    "equal_u": "equal u (as the paper plots)",
    "equal_time": "equal time (physical separation)",
}
FORMATS: tuple[str, ...] = ("png", "svg", "pdf")
"""File formats the ``save_*`` functions write (the file's suffix)."""
DEFAULT_DPI = 150
"""Resolution of written raster figures [dots per inch]."""
FORMATION_LOST_M = 100e3
"""Separation [m] beyond which a run is marked "formation lost": 100 km, where the pair no
longer flies as a formation and the chief's orbital frame no longer describes it well."""
MAX_DRAWN_REVOLUTIONS = 60
"""Longer runs are drawn as whole revolutions, every k-th, in the projections, and as
per-revolution envelopes against time elsewhere."""

_NAMES = {0: "along-track X1", 1: "cross-track X2", 2: "radial X3"}
_HOUR = 3600.0
_DAY = 86400.0
_VIEWS: tuple[View, View] = ("equal_u", "equal_time")
_ORBIT_CMAP = "viridis"
Limits = Mapping[str, tuple[float, float]]

# Text sizes [pt] readable in a report at the default size of each figure.
_RC: dict[str, Any] = {
    "font.size": 10.0,
    "axes.titlesize": 11.0,
    "axes.labelsize": 10.0,
    "legend.fontsize": 9.0,
    "xtick.labelsize": 9.0,
    "ytick.labelsize": 9.0,
    "figure.titlesize": 12.0,
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-4, 5),
}

_P = ParamSpec("_P")
_R = TypeVar("_R")


def _styled(func: Callable[_P, _R]) -> Callable[_P, _R]:
    """Draw with the package's text sizes (set while the artists are made)."""

    @functools.wraps(func)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        import matplotlib

        with matplotlib.rc_context(_RC):  # type: ignore[arg-type]
            return func(*args, **kwargs)

    return wrapper


def _new_axes(projection: str | None = None) -> Axes:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    return fig.add_subplot(projection=projection)


def _set_title(ax: Axes, text: str, **kw: Any) -> None:
    """The Axes title, at the top of the Axes (y = 1 plus the title padding).

    Given no ``y``, matplotlib works out at every draw whether tick labels or an offset text
    on top push the title up, which measures every tick label of the Axes and took up to half
    of a figure's drawing time. None of these Axes puts tick labels or an axis label on top,
    and an offset text (a power of ten, only for values beyond ``axes.formatter.limits``)
    sits at the left end, clear of the centred title: the title goes where matplotlib would
    have put it, and the figures are pixel for pixel the same.
    """
    ax.set_title(text, y=1.0, **kw)


def _spr(run: Run, samples_per_rev: int | None) -> int:
    spr = int(samples_per_rev or run.samples_per_rev)
    if spr <= 0:
        raise ValueError(
            f"samples_per_rev = {samples_per_rev!r} is invalid: give the scenario's samples "
            "per revolution (this run does not carry it)"
        )
    return spr


def _length_scale(values: np.ndarray) -> tuple[float, str]:
    """Factor and unit for lengths [m]: km where the values reach 5 km."""
    finite = np.abs(values[np.isfinite(values)])
    big = float(finite.max()) if finite.size else 0.0
    return (1e-3, "km") if big >= 5e3 else (1.0, "m")


def _time_scale(t_end: float) -> tuple[float, str]:
    """Factor and unit for times [s]: days for runs of more than two days, else hours."""
    return (1.0 / _DAY, "days") if t_end > 2.0 * _DAY else (1.0 / _HOUR, "h")


def _revolutions(n: int, spr: int) -> int:
    return max(1, -(-(n - 1) // spr))


def _nodes(rows: np.ndarray, samples_per_rev: int) -> np.ndarray:
    """The drawn rows that are node passages of the chief (u = 2 pi n)."""
    nodes: np.ndarray = rows[rows % samples_per_rev == 0]
    return nodes


def _drawn_rows(n: int, samples_per_rev: int) -> tuple[np.ndarray, int]:
    """Rows to draw and the stride k in revolutions (1: every row).

    Short runs are drawn whole. Long ones are drawn as evenly spaced whole revolutions (every
    k-th, and the last), which keeps the shape of each and the drift between them, and keeps
    the figures fast.
    """
    revs = _revolutions(n, samples_per_rev)
    k = -(-revs // MAX_DRAWN_REVOLUTIONS)
    if k <= 1:
        return np.arange(n), 1
    starts = np.array([*range(0, revs, k), revs - 1])
    offsets = np.arange(samples_per_rev + 1)
    rows = np.unique((starts[:, None] * samples_per_rev + offsets[None, :]).ravel())
    return rows[rows < n], k


def _segments(points: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Line segments between consecutive drawn rows, and the row each starts at."""
    start = rows[:-1][np.diff(rows) == 1]
    ok = np.all(np.isfinite(points[start]), axis=1) & np.all(np.isfinite(points[start + 1]), axis=1)
    start = start[ok]
    return np.stack([points[start], points[start + 1]], axis=1), start


def _plain_text(text: str) -> str:
    """``text`` (a scenario name) with ``$`` escaped, so that matplotlib shows it as typed
    instead of parsing it as mathtext."""
    return text.replace("$", r"\$")


def _stride_note(k: int) -> str:
    return "" if k == 1 else f", every {k}th revolution"


def _per_revolution(values: np.ndarray, spr: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per whole revolution of ``values`` (n,) or (n, m): the starting row, the smallest and
    the largest finite value (NaN where a revolution has none)."""
    revs = (len(values) - 1) // spr
    if revs < 1:
        empty = np.zeros((0, *values.shape[1:]))
        return np.zeros(0, dtype=np.int64), empty, empty
    block = values[: revs * spr].reshape(revs, spr, *values.shape[1:]).astype(np.float64)
    finite = np.isfinite(block).any(axis=1)
    lo = np.where(finite, np.nanmin(np.where(np.isfinite(block), block, np.inf), axis=1), np.nan)
    hi = np.where(finite, np.nanmax(np.where(np.isfinite(block), block, -np.inf), axis=1), np.nan)
    return np.arange(revs) * spr, lo, hi


def formation_lost_at(run: Run) -> float | None:
    """The first time [s] the equal-time separation exceeds :data:`FORMATION_LOST_M`, or
    None."""
    if len(run.t) == 0:
        return None
    sep = np.linalg.norm(run.rel_equal_time, axis=1)
    over = np.flatnonzero(sep > FORMATION_LOST_M)
    return float(run.t[over[0]]) if len(over) else None


def _mark_lost(ax: Axes, t_lost: float | None, scale: float, unit: str) -> None:
    if t_lost is None:
        return
    ax.axvline(
        t_lost * scale,
        color="tab:red",
        linestyle="--",
        linewidth=1.2,
        label=f"formation lost (> {FORMATION_LOST_M / 1e3:g} km apart), "
        f"{t_lost * scale:.1f} {unit}",
    )


def _colored_line(ax: Axes, points: np.ndarray, rows: np.ndarray, spr: int, **kw: Any) -> Any:
    from matplotlib.collections import LineCollection

    segs, start = _segments(points, rows)
    lc = LineCollection(list(segs), array=start / spr, cmap=_ORBIT_CMAP, **kw)
    ax.add_collection(lc)
    ax.autoscale_view()
    return lc


def _few_ticks(ax: Axes, n: int = 6) -> None:
    """At most about ``n`` ticks per axis, so that labels such as -1500 never touch."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(n))
    ax.yaxis.set_major_locator(MaxNLocator(n))


def _label_nodes(ax: Axes, xy: np.ndarray, first: int, last: int) -> None:
    """Number the first and last node passages; one label when they coincide."""
    x0, y0 = xy[0]
    x1, y1 = xy[-1]
    xlo, xhi = ax.get_xlim()
    ylo, yhi = ax.get_ylim()
    close = abs(x1 - x0) < 0.04 * (xhi - xlo) and abs(y1 - y0) < 0.04 * (yhi - ylo)
    style: dict[str, Any] = {"textcoords": "offset points", "fontsize": 9}
    if close or first == last:
        text = f"rev. {first}" if first == last else f"rev. {first} and {last}"
        ax.annotate(text, (x0, y0), xytext=(6, 6), **style)
        return
    ax.annotate(f"rev. {first}", (x0, y0), xytext=(6, 6), **style)
    ax.annotate(f"rev. {last}", (x1, y1), xytext=(6, -12), **style)


@_styled
def plot_projection(
    run: Run,
    view: View = "equal_u",
    plane: tuple[int, int] = (0, 1),
    ax: Axes | None = None,
    *,
    samples_per_rev: int | None = None,
    limits: Limits | None = None,
    legend: bool = True,
) -> Axes:
    """A 2-D projection of the deputy's relative trajectory, coloured by revolution.

    Node passages of the chief (u = 2 pi n) are marked and the first and last numbered; the
    chief is the star at the origin. Each axis is in m, or km where its values reach 5 km.

    Parameters
    ----------
    run : Run
        The run.
    view : {"equal_u", "equal_time"}
        Which comparison.
    plane : tuple of int
        Components on the horizontal and vertical axes: 0 = X1 along-track, 1 = X2
        cross-track, 2 = X3 radial.
    ax : Axes, optional
        Where to draw (a new figure if omitted).
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    limits : Mapping, optional
        Axis limits [m] by component name ``"x1"``, ``"x2"``, ``"x3"``, to compare figures
        (default: each axis fits what it shows).
    legend : bool
        Draw the legend (a figure may draw one for all its panels instead).
    """
    ax = ax if ax is not None else _new_axes()
    spr = _spr(run, samples_per_rev)
    rel = run.rel(view)
    h, v = plane
    rows, k = _drawn_rows(len(rel), spr)
    sh, uh = _length_scale(rel[rows, h])
    sv, uv = _length_scale(rel[rows, v])
    pts = rel[:, [h, v]] * np.array([sh, sv])
    _colored_line(ax, pts, rows, spr, linewidth=1.2)
    nodes = _nodes(rows, spr)
    few = len(nodes) <= 2 * MAX_DRAWN_REVOLUTIONS
    if len(nodes):
        ax.plot(
            pts[nodes, 0],
            pts[nodes, 1],
            "o" if few else ".",
            color="black",
            markersize=4 if few else 2,
            label="node passages of the chief",
        )
    ax.plot([0.0], [0.0], "*", color="tab:red", markersize=11, label="chief", zorder=5)
    if limits is not None:
        if f"x{h + 1}" in limits:
            ax.set_xlim(*(x * sh for x in limits[f"x{h + 1}"]))
        if f"x{v + 1}" in limits:
            ax.set_ylim(*(y * sv for y in limits[f"x{v + 1}"]))
    else:
        ax.margins(0.06)
    if len(nodes):
        _label_nodes(ax, pts[nodes], int(nodes[0]) // spr, int(nodes[-1]) // spr)
    ax.set_xlabel(f"{_NAMES[h]} [{uh}]")
    ax.set_ylabel(f"{_NAMES[v]} [{uv}]")
    _few_ticks(ax)
    _set_title(ax, VIEW_TITLES[view] + _stride_note(k))
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(loc="best")
    return ax


def _small_components(dev: np.ndarray) -> list[int]:
    """The components below 5 % of the largest one (too small to read beside it)."""
    if not len(dev):
        return []
    peak = np.nanmax(np.abs(dev), axis=0)
    if not np.isfinite(peak).all() or peak.max() <= 0:
        return []
    big = int(np.argmax(peak))
    return [c for c in range(3) if c != big and 0 < peak[c] < 0.05 * peak[big]]


def _draw_small(zoom: Axes, x: np.ndarray, dev: np.ndarray, small: list[int], inset: bool) -> None:
    s, unit = _length_scale(dev[:, small])
    for c in small:
        zoom.plot(x, dev[:, c] * s, color=f"C{c}", linewidth=1.0)
    names = ", ".join(_NAMES[c].split()[-1] for c in small)
    zoom.axhline(0.0, color="grey", linewidth=0.6)
    zoom.grid(True, alpha=0.3)
    if inset:
        _set_title(zoom, f"{names} zoomed [{unit}]", fontsize=9)
        zoom.tick_params(labelsize=8)
    else:
        zoom.set_ylabel(f"{names} zoomed\n[{unit}]")


@_styled
def plot_deviation(
    run: Run,
    view: View = "equal_u",
    ax: Axes | None = None,
    *,
    samples_per_rev: int | None = None,
    ylim: tuple[float, float] | None = None,
    legend: bool = True,
    zoom: Axes | bool = True,
) -> Axes:
    """Deviation from the first revolution, rel(u) - rel(u - 2 pi n), against time.

    This is the drift: zero over the first revolution by construction, then growing where the
    relative orbit does not close. Runs of more than two days are in days; runs of more than
    :data:`MAX_DRAWN_REVOLUTIONS` revolutions are drawn as each revolution's range. When
    components stay below 5 % of the largest, ``zoom`` shows them on their own scale. A run
    whose satellites end
    more than :data:`FORMATION_LOST_M` apart is marked "formation lost".

    Parameters
    ----------
    run : Run
        The run.
    view : {"equal_u", "equal_time"}
        Which comparison.
    ax : Axes, optional
        Where to draw.
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    ylim : tuple of float, optional
        Vertical limits [m].
    legend : bool
        Draw the legend.
    zoom : Axes or bool
        Where to draw the small components on their own scale: an Axes (e.g. below this
        one, sharing its time axis), True for an inset, False for nowhere.
    """
    ax = ax if ax is not None else _new_axes()
    spr = _spr(run, samples_per_rev)
    dev = run.deviation(view, spr)
    t_end = float(np.nanmax(run.t)) if len(run.t) else 0.0
    ts, tu = _time_scale(t_end)
    x = run.t * ts
    ls, lu = _length_scale(dev)
    revs = _revolutions(len(x), spr)
    if revs <= MAX_DRAWN_REVOLUTIONS:
        for c in range(3):
            ax.plot(x, dev[:, c] * ls, color=f"C{c}", label=_NAMES[c], linewidth=1.1)
        nodes = np.arange(0, len(x), spr)
        ax.plot(x[nodes], dev[nodes, 0] * ls, "o", color="black", markersize=3.5, zorder=4)
        small = _small_components(dev) if zoom is not False else []
        if small:
            if zoom is True:
                end = dev[np.isfinite(dev[:, 0]), 0]
                box = (
                    (0.08, 0.56, 0.38, 0.34)
                    if len(end) and end[-1] >= 0
                    else (0.08, 0.1, 0.38, 0.34)
                )
                _draw_small(ax.inset_axes(box), x, dev, small, True)
            elif zoom is not False:
                _draw_small(zoom, x, dev, small, False)
    else:
        starts, lo, hi = _per_revolution(dev, spr)
        for c in range(3):
            ax.fill_between(
                x[starts],
                lo[:, c] * ls,
                hi[:, c] * ls,
                step="post",
                color=f"C{c}",
                alpha=0.45,
                linewidth=0,
                label=f"{_NAMES[c]} (range per rev.)",
            )
            for edge in (lo, hi):
                ax.step(x[starts], edge[:, c] * ls, where="post", color=f"C{c}", linewidth=0.7)
    ax.axhline(0.0, color="grey", linewidth=0.6)
    _mark_lost(ax, formation_lost_at(run), ts, tu)
    ax.set_xlabel(f"time [{tu}]")
    ax.set_ylabel(f"deviation from revolution 1 [{lu}]")
    _set_title(ax, f"drift, {VIEW_TITLES[view]}")
    if ylim is not None:
        ax.set_ylim(*(y * ls for y in ylim))
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(loc="best")
    return ax


def _u_axis(ax: Axes, run: Run, u_deg: np.ndarray) -> None:
    """Ticks at multiples of 180 deg of u and time [h] as a secondary axis on top."""
    from matplotlib.ticker import MultipleLocator

    span = float(np.nanmax(u_deg)) if len(u_deg) else 360.0
    step = 180.0 * max(1, int(np.ceil(span / 180.0 / 12.0)))
    ax.xaxis.set_major_locator(MultipleLocator(step))
    ok = np.isfinite(u_deg) & np.isfinite(run.t)
    if ok.sum() < 2:
        return
    uu, tt = u_deg[ok], run.t[ok] / _HOUR
    rate = (tt[-1] - tt[0]) / (uu[-1] - uu[0]) if uu[-1] > uu[0] else 1.0

    def to_t(u: Any) -> Any:
        # Within the run, interpolated; beyond it, at the mean rate (ticks off the ends).
        x = np.asarray(u, dtype=np.float64)
        inside = np.interp(x, uu, tt)
        return np.where(
            x < uu[0],
            tt[0] + (x - uu[0]) * rate,
            np.where(x > uu[-1], tt[-1] + (x - uu[-1]) * rate, inside),
        )

    def to_u(t: Any) -> Any:
        x = np.asarray(t, dtype=np.float64)
        inside = np.interp(x, tt, uu)
        return np.where(
            x < tt[0],
            uu[0] + (x - tt[0]) / rate,
            np.where(x > tt[-1], uu[-1] + (x - tt[-1]) / rate, inside),
        )

    top = ax.secondary_xaxis("top", functions=(to_t, to_u))
    top.set_xlabel("time [h]")


def _switched(x: np.ndarray, y: np.ndarray, on: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples with a vertical edge where the sail switches: the sail switches at samples
    (the design at u = k pi, the closed loop at its bins' edges) and each sample holds the
    value just after, so the value before is repeated at the switching sample."""
    jumps = np.flatnonzero(on[1:] != on[:-1]) + 1
    return np.insert(x, jumps, x[jumps]), np.insert(y, jumps, y[jumps - 1])


def _sail_on(ax: Axes, x: np.ndarray, on: np.ndarray) -> None:
    """Shade the lit arcs: each run of samples with the sail on, to the next sample (the
    samples hold until the next one, as the lines are drawn)."""
    flags = np.concatenate([[False], np.asarray(on, dtype=bool), [False]])
    starts = np.flatnonzero(~flags[:-1] & flags[1:])
    ends = np.flatnonzero(flags[:-1] & ~flags[1:])  # one past the last sample on
    last = len(x) - 1
    spans = [
        (float(x[int(a)]), float(x[min(int(e), last)] - x[int(a)]))
        for a, e in zip(starts, ends, strict=True)
    ]
    ax.broken_barh(
        spans,
        (0.0, 1.0),
        transform=ax.get_xaxis_transform(),
        color="gold",
        alpha=0.18,
        linewidth=0,
        label="sail on",
    )


@_styled
def plot_sail_acceleration(
    run: Run,
    ax: Axes | None = None,
    *,
    components: bool | Sequence[int] = False,
    samples_per_rev: int | None = None,
    secondary_time: bool = True,
    legend: bool = True,
) -> Axes:
    """The sail acceleration against the chief's argument of latitude u (the paper's Fig. 7).

    The lit on-arcs are shaded. Runs of more than :data:`MAX_DRAWN_REVOLUTIONS` revolutions
    are drawn against days instead, as each revolution's range and mean.

    Parameters
    ----------
    run : Run
        A run with a sail.
    ax : Axes, optional
        Where to draw.
    components : bool or sequence of int
        Draw the components in the deputy's orbital frame (0 = X1 along-track, 1 = X2
        cross-track, 2 = X3 radial; True: all three) instead of the component along the Sun
        direction (negative = away from the Sun). Drawn in µm/s^2.
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    secondary_time : bool
        Add time [h] as a secondary axis on top (short runs).
    legend : bool
        Draw the legend.
    """
    ax = ax if ax is not None else _new_axes()
    n = len(run.t)
    spr = int(samples_per_rev or run.samples_per_rev or 0)
    picked = [0, 1, 2] if components is True else list(components or [])
    if picked:
        values = run.sail_accel[:, picked]
        names = [_NAMES[c] for c in picked]
        colors = [f"C{c}" for c in picked]
    else:
        values = run.sail_accel_along_sun[:, None]
        names = ["along the Sun direction"]
        colors = ["tab:orange"]
    long_run = spr > 0 and _revolutions(n, spr) > MAX_DRAWN_REVOLUTIONS
    scale, unit = 1e6, "µm/s²"
    if long_run:
        starts, lo, hi = _per_revolution(values, spr)
        revs = len(starts)
        block = values[: revs * spr].reshape(revs, spr, -1)
        mean = np.nanmean(block, axis=1) if revs else np.zeros((0, values.shape[1]))
        x = run.t[starts] / _DAY
        for c, (name, color) in enumerate(zip(names, colors, strict=True)):
            ax.fill_between(
                x,
                lo[:, c] * scale,
                hi[:, c] * scale,
                step="post",
                color=color,
                alpha=0.3,
                linewidth=0,
            )
            ax.step(x, mean[:, c] * scale, where="post", color=color, linewidth=1.0, label=name)
        ax.set_xlabel("time [days] (line: mean over each revolution; band: its range)")
    else:
        u = np.degrees(run.u_chief - (run.u_chief[0] if n else 0.0))
        on = run.sail_accel_norm > 0
        _sail_on(ax, u, on)
        # The last sample is a node passage, where the sail may switch: draw up to it.
        end = n - 1 if spr > 0 and n > 1 and (n - 1) % spr == 0 else n
        for c, (name, color) in enumerate(zip(names, colors, strict=True)):
            xs, ys = _switched(u[:end], values[:end, c] * scale, on[:end])
            ax.plot(xs, ys, color=color, linewidth=1.2, label=name)
        ax.set_xlabel("argument of latitude of the chief u [deg]")
        if n:
            ax.set_xlim(0.0, float(np.nanmax(u)))
        if secondary_time:
            _u_axis(ax, run, u)
    ax.axhline(0.0, color="grey", linewidth=0.6)
    if picked:
        what = ", ".join(_NAMES[c].split()[-1] for c in picked)
    else:
        what = "along the Sun\n(negative = away from the Sun)"
    ax.set_ylabel(f"sail acceleration {what}\n[{unit}]")
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def _sail_schedule(run: Run) -> str:
    """One line on the run's own sail and schedule."""
    if run.plan_events:
        ev = run.plan_events
        duty = float(np.mean([float(e["duty"]) for e in ev]))
        am = [float(e["mean_effective_area_to_mass"]) for e in ev]
        return (
            f"closed loop: re-planned at each of {len(ev)} node passages; mean duty "
            f"{duty:.2f}, revolution-mean A cos(beta)/m0 {np.mean(am):.2f} m²/kg "
            f"(largest {np.max(am):.2f})"
        )
    d = run.design
    if d is None:
        return "no sail"
    u1, u2 = (float(np.degrees(x)) % 360.0 for x in d.on_arc)
    which = (
        "design re-run at each node passage; at t = 0"
        if run.strategy == "retargeted"
        else "design at t = 0, kept"
    )
    return (
        f"{which}: on for u in [{u1:.0f}, {u2 if u2 > u1 else u2 + 360:.0f}] deg, "
        f"A cos(beta)/m0 = {d.required_area_to_mass:.2f} m²/kg, "
        f"P A cos(beta)/m0 = {1e6 * d.sail_acceleration:.3g} µm/s²"
    )


def _title(fig: Figure, title: str | None, default: str, *lines: str) -> None:
    """The title (``default`` when None; none when ``""``), then the subtitle lines."""
    if title == "":
        return
    text = default if title is None else title
    body = "\n".join(x for x in (text, *lines) if x)
    if body:
        fig.suptitle(body)


@_styled
def figure_sail_acceleration(
    run: Run, *, title: str | None = None, samples_per_rev: int | None = None
) -> Figure:
    """The sail acceleration against u (the paper's Fig. 7): along the Sun direction, then
    its components in the deputy's orbital frame (cross-track; along-track and radial, each
    panel on its own scale), with the run's own sail and schedule in the title.

    Parameters
    ----------
    run : Run
        A run with a sail.
    title : str, optional
        Figure title (default: the strategy; ``""`` for none).
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 9.0))
    fig.subplots_adjust(left=0.1, right=0.8, top=0.86, bottom=0.065, hspace=0.1)
    top, middle, bottom = fig.subplots(3, 1, sharex=True)
    plot_sail_acceleration(run, top, samples_per_rev=samples_per_rev)
    kw: dict[str, Any] = {"samples_per_rev": samples_per_rev, "secondary_time": False}
    plot_sail_acceleration(run, middle, components=(1,), **kw)
    plot_sail_acceleration(run, bottom, components=(0, 2), **kw)
    top.set_xlabel("")
    middle.set_xlabel("")
    _title(
        fig,
        title,
        f"{run.strategy}: sail acceleration, {_duration_text(run)}",
        _sail_schedule(run),
    )
    return fig


@_styled
def plot_trajectory_3d(
    run: Run,
    view: View = "equal_u",
    ax: Axes | None = None,
    *,
    samples_per_rev: int | None = None,
    limits: Limits | None = None,
    legend: bool = True,
) -> Axes:
    """The deputy's relative trajectory in 3-D (X1 along-track, X2 cross-track, X3 radial),
    coloured by revolution. The three axes are scaled independently, each to what it shows,
    each in m or km.

    Parameters
    ----------
    run : Run
        The run.
    view : {"equal_u", "equal_time"}
        Which comparison.
    ax : Axes, optional
        A 3-D Axes to draw in (``projection="3d"``).
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    limits : Mapping, optional
        Axis limits [m] by component name ``"x1"``, ``"x2"``, ``"x3"``.
    legend : bool
        Draw the legend.
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection  # type: ignore[import-untyped]

    ax = ax if ax is not None else _new_axes("3d")
    spr = _spr(run, samples_per_rev)
    rel = run.rel(view)
    rows, k = _drawn_rows(len(rel), spr)
    scales = [_length_scale(rel[rows, c]) for c in range(3)]
    s = np.array([x for x, _ in scales])
    pts = rel * s
    segs, start = _segments(pts, rows)
    lc = Line3DCollection(list(segs), cmap=_ORBIT_CMAP, linewidth=1.1)
    lc.set_array(start / spr)
    ax.add_collection3d(lc)  # type: ignore[attr-defined]
    nodes = _nodes(rows, spr)
    ax.plot(
        pts[nodes, 0],
        pts[nodes, 1],
        pts[nodes, 2],
        "o",
        color="black",
        markersize=3,
        label="node passages of the chief",
    )
    ax.plot([0.0], [0.0], [0.0], "*", color="tab:red", markersize=10, label="chief")
    lim = dict(limits or {})
    for c, setter in enumerate(("set_xlim", "set_ylim", "set_zlim")):
        key = f"x{c + 1}"
        lo, hi = lim.get(key, _padded(rel[rows, c]))
        getattr(ax, setter)(lo * s[c], hi * s[c])
    ax.set_xlabel(f"{_NAMES[0]} [{scales[0][1]}]", labelpad=8)
    ax.set_ylabel(f"{_NAMES[1]} [{scales[1][1]}]", labelpad=8)
    ax.set_zlabel(f"{_NAMES[2]} [{scales[2][1]}]", labelpad=8)  # type: ignore[attr-defined]
    ax.set_title(VIEW_TITLES[view] + _stride_note(k))  # a 3-D Axes places its own
    if legend:
        ax.legend(loc="upper left")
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


def _drift_line(run: Run, view: View) -> str:
    d = run.drift_per_period(view)
    name = view.replace("_", " ")
    return f"{name}: {np.linalg.norm(d):.1f} m/period (along-track {d[0]:+.1f})"


def _run_summary(run: Run) -> str:
    """The drifts at the node passages, or when the formation was lost."""
    lost = formation_lost_at(run)
    if lost is not None:
        ts, tu = _time_scale(float(np.nanmax(run.t)))
        return (
            f"formation lost: more than {FORMATION_LOST_M / 1e3:g} km apart from "
            f"{lost * ts:.1f} {tu}"
        )
    return (
        f"drift at the node passages, {_drift_line(run, 'equal_u')}; "
        f"{_drift_line(run, 'equal_time')}"
    )


def _duration_text(run: Run, period: float | None = None) -> str:
    if not len(run.t):
        return ""
    t = float(np.nanmax(run.t))
    if period:
        revs = t / period
        if revs < 20:
            return f"{revs:.0f} periods"
    return f"{t / _DAY:.1f} days" if t > 2 * _DAY else f"{t / _HOUR:.1f} h"


def _figure_legend(
    fig: Figure,
    ax: Axes,
    extra: Sequence[Any] = (),
    *,
    loc: str = "outside lower center",
    anchor: tuple[float, float] | None = None,
    ncol: int = 6,
) -> None:
    handles, labels = ax.get_legend_handles_labels()
    for a in extra:
        h, lab = a.get_legend_handles_labels()
        for hh, ll in zip(h, lab, strict=True):
            if ll not in labels:
                handles.append(hh)
                labels.append(ll)
    if handles:
        kw: dict[str, Any] = {"loc": loc, "ncol": min(len(handles), ncol)}
        if anchor is not None:
            kw["bbox_to_anchor"] = anchor
        fig.legend(handles, labels, **kw)


@_styled
def figure_relative_motion(
    run: Run,
    samples_per_rev: int | None = None,
    *,
    title: str | None = None,
    compare_with: Sequence[Run] = (),
) -> Figure:
    """Relative motion in 2-D projections, both views (the paper's Figs. 5 and 6).

    One row per view (equal u, then equal time), with three panels: along-track against
    cross-track, along-track against radial, and the deviation from the first revolution
    against time. Each panel fits what it shows, unless ``compare_with`` asks for common
    limits.

    Parameters
    ----------
    run : Run
        The run.
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    title : str, optional
        Figure title (default: the strategy and its drifts; ``""`` for none).
    compare_with : sequence of Run
        Other runs whose ranges the projections' limits also cover, so that figures compare.
    """
    from matplotlib.figure import Figure

    # A fixed layout: constrained layout would cost about as much as drawing.
    fig = Figure(figsize=(15, 9.4))
    grid = fig.add_gridspec(
        2,
        3,
        width_ratios=[1.0, 1.0, 1.15],
        left=0.055,
        right=0.985,
        top=0.89,
        bottom=0.185,
        wspace=0.27,
        hspace=0.33,
    )
    spr = _spr(run, samples_per_rev)
    first: list[Axes] = []
    drift: list[Axes] = []
    for row, view in enumerate(_VIEWS):
        lim = shared_limits([run, *compare_with], view) if compare_with else None
        kw: dict[str, Any] = {"samples_per_rev": spr, "limits": lim, "legend": False}
        a = fig.add_subplot(grid[row, 0])
        b = fig.add_subplot(grid[row, 1])
        plot_projection(run, view, (0, 1), a, **kw)
        plot_projection(run, view, (0, 2), b, **kw)
        first += [a, b]
        long_run = _revolutions(len(run.t), spr) > MAX_DRAWN_REVOLUTIONS
        small = [] if long_run else _small_components(run.deviation(view, spr))
        if small:
            cell = grid[row, 2].subgridspec(2, 1, height_ratios=[2.2, 1.0], hspace=0.12)
            d = fig.add_subplot(cell[0])
            z = fig.add_subplot(cell[1], sharex=d)
            plot_deviation(run, view, d, samples_per_rev=spr, legend=False, zoom=z)
            d.tick_params(labelbottom=False)
            z.set_xlabel(d.get_xlabel())
            d.set_xlabel("")
            d.set_ylabel(d.get_ylabel().replace("from revolution 1", "from\nrevolution 1"))
            fig.align_ylabels([d, z])
        else:
            d = fig.add_subplot(grid[row, 2])
            plot_deviation(run, view, d, samples_per_rev=spr, legend=False, zoom=False)
        drift.append(d)
    colored = first[0].collections[0]
    cax = fig.add_axes((0.07, 0.075, 0.36, 0.016))
    cb = fig.colorbar(colored, cax=cax, orientation="horizontal")
    cb.set_label("line colour: revolution of the chief")
    _figure_legend(fig, first[0], drift, loc="lower left", anchor=(0.47, 0.01), ncol=3)
    _title(fig, title, f"{run.strategy}: relative motion, {_duration_text(run)}", _run_summary(run))
    return fig


@_styled
def figure_trajectory_3d(
    run: Run,
    samples_per_rev: int | None = None,
    *,
    title: str | None = None,
    compare_with: Sequence[Run] = (),
) -> Figure:
    """3-D relative trajectories in both views (the paper's Figs. 8 and 9), with one colour
    bar for the revolutions.

    Parameters
    ----------
    run : Run
        The run.
    samples_per_rev : int, optional
        Samples per revolution (default: the run's).
    title : str, optional
        Figure title (default: the strategy; ``""`` for none).
    compare_with : sequence of Run
        Other runs whose ranges the axis limits also cover.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 6.2))
    spr = _spr(run, samples_per_rev)
    axes = []
    for j, view in enumerate(_VIEWS):
        ax = fig.add_subplot(1, 2, j + 1, projection="3d")
        lim = shared_limits([run, *compare_with], view) if compare_with else None
        plot_trajectory_3d(run, view, ax, samples_per_rev=spr, limits=lim, legend=j == 0)
        axes.append(ax)
    fig.subplots_adjust(left=0.0, right=0.9, bottom=0.02, top=0.86, wspace=0.05)
    cax = fig.add_axes((0.92, 0.18, 0.012, 0.6))
    cb = fig.colorbar(axes[0].collections[0], cax=cax)
    cb.set_label("line colour: revolution of the chief")
    _title(
        fig,
        title,
        f"{run.strategy}: relative trajectory, {_duration_text(run)}",
        "each axis scaled to what it shows (not to a common scale)"
        + ("; " + _run_summary(run) if formation_lost_at(run) is not None else ""),
    )
    return fig


def _suffix(fmt: str) -> str:
    f = fmt.lower().lstrip(".")
    if f not in FORMATS:
        raise ValueError(f"format = {fmt!r} is invalid: must be one of {', '.join(FORMATS)}")
    return f


PNG_COMPRESS_LEVEL = 1
"""zlib level of written PNGs: against the default 6, a figure such as Fig. 6 at 150 dpi
saves in about 15 % less time for a file about 13 % larger (the pixels are the same)."""


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: int = DEFAULT_DPI) -> Path:
    """Write a figure (the format from the suffix: png, svg or pdf) at ``dpi`` [dots per
    inch] and return its path."""
    p = Path(path)
    fmt = _suffix(p.suffix or ".png")
    if dpi <= 0:
        raise ValueError(f"dpi = {dpi!r} is invalid: must be > 0")
    if fmt == "png":
        fig.savefig(p, dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL})
    else:
        fig.savefig(p, dpi=dpi)
    return p


_Job = tuple[Path, Callable[[], "Figure"]]
MAX_FIGURE_PROCESSES = 4
"""Most processes :func:`save_figures` draws in at once (one per core up to this)."""


def _figure_processes(n_jobs: int) -> int:
    """How many forked processes to draw ``n_jobs`` figures in: 0 (draw here) unless the
    platform forks cheaply (Linux), no other Python thread runs (whose locks a child could
    inherit held), and there are cores to share. ``SAILFORM_FIGURE_PROCESSES=0`` turns it off.
    """
    import multiprocessing
    import sys
    import threading

    if os.environ.get("SAILFORM_FIGURE_PROCESSES") == "0":
        return 0
    if (
        not sys.platform.startswith("linux")
        or "fork" not in multiprocessing.get_all_start_methods()
    ):
        return 0
    if threading.active_count() != 1:
        return 0
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    n = min(n_jobs, cores or 1, MAX_FIGURE_PROCESSES)
    return n if n >= 2 else 0


def _draw_share(jobs: Sequence[_Job], k: int, n: int, dpi: int, queue: Any) -> None:
    """In a forked child: draw jobs k, k + n, ... and report each (index, error text)."""
    try:
        for j in range(k, len(jobs), n):
            path, make = jobs[j]
            try:
                save_figure(make(), path, dpi=dpi)
                queue.put((j, ""))
            except Exception as e:  # reported to the parent, which draws it again
                queue.put((j, f"{type(e).__name__}: {e}"))
    except KeyboardInterrupt:  # Ctrl-C (or SIGTERM from the parent): stop quietly
        return


def _draw_all(
    jobs: Sequence[_Job], dpi: int, progress: Callable[[int, int], object] | None
) -> list[Path]:
    """Draw and write every job, in forked processes when :func:`_figure_processes` allows
    (each figure is independent, and most of the time goes to matplotlib's layout and PNG
    encoding), else here; ``progress(done, total)`` after each figure. A figure a child could
    not write is drawn again here, so that its exception is raised as it would be serially."""
    import multiprocessing
    import time
    import warnings

    total = len(jobs)
    n = _figure_processes(total)
    pending = set(range(total))
    done = 0
    if n:
        ctx = multiprocessing.get_context("fork")
        queue = ctx.SimpleQueue()
        procs = [ctx.Process(target=_draw_share, args=(jobs, k, n, dpi, queue)) for k in range(n)]
        try:
            with warnings.catch_warnings():
                # Python >= 3.12 warns about any fork of a process with several OS threads;
                # the only others here are idle native pools (numpy's BLAS), which the child
                # never uses: it only draws with matplotlib and exits.
                warnings.simplefilter("ignore", DeprecationWarning)
                for proc in procs:
                    proc.start()
            while pending:
                if queue.empty():
                    if not any(p.is_alive() for p in procs) and queue.empty():
                        break  # every child has finished; what is left is drawn here
                    time.sleep(0.01)
                    continue
                j, error = queue.get()
                if not error:
                    pending.discard(j)
                    done += 1
                    if progress is not None:
                        progress(done, total)
        finally:
            for proc in procs:
                if proc.is_alive() and pending:
                    proc.terminate()
                proc.join()
    for j in sorted(pending):
        path, make = jobs[j]
        save_figure(make(), path, dpi=dpi)
        done += 1
        if progress is not None:
            progress(done, total)
    return [path for path, _ in jobs]


def write_figures(
    figures: Sequence[tuple[str | os.PathLike[str], Callable[[], Figure]]],
    *,
    dpi: int = DEFAULT_DPI,
    progress: Callable[[int, int], object] | None = None,
) -> list[Path]:
    """Draw and write figures, each ``(path, make)`` with ``make()`` returning the Figure (the
    format from the path's suffix, as :func:`save_figure`), in forked processes where the
    platform allows (see :func:`save_figures`); ``progress(done, total)`` after each.

    Returns
    -------
    list of Path
        The files written, in the order given.
    """
    return _draw_all([(Path(path), make) for path, make in figures], dpi, progress)


def save_figures(
    result: SimulationResult,
    out_dir: str | os.PathLike[str],
    *,
    paper_names: bool = False,
    dpi: int = DEFAULT_DPI,
    fmt: str = "png",
    progress: Callable[[int, int], object] | None = None,
) -> list[Path]:
    """Write the relative-motion, 3-D and sail-acceleration figures of every run.

    Parameters
    ----------
    result : SimulationResult
        The simulation.
    out_dir : str or os.PathLike
        Folder (created if missing).
    paper_names : bool
        Name the files after the paper's figures (``fig5_...`` to ``fig9_...``): Fig. 5 and 8
        from the ``no_sail`` run, Figs. 6, 7 and 9 from the first run with a sail. Otherwise
        every run gets its own ``relative_motion_``, ``trajectory_3d_`` and (with a sail)
        ``sail_acceleration_`` figure. Each panel fits what it shows.
    dpi : int
        Resolution of raster formats [dots per inch].
    fmt : {"png", "svg", "pdf"}
        File format.
    progress : callable, optional
        ``progress(done, total)`` [figures] after each figure written.

    Returns
    -------
    list of Path
        The files written.
    """
    ext = _suffix(fmt)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = list(result.runs.values())
    name = _plain_text(result.name or "scenario")
    jobs: list[tuple[str, Callable[[], Figure]]] = []

    def periods(r: Run) -> str:
        return _duration_text(r, result.period)

    if paper_names:
        plain = result.runs.get("no_sail")
        sails = [r for r in runs if r.strategy != "no_sail"]
        sail = sails[0] if sails else None
        if plain is not None:
            p = plain
            jobs.append(
                (
                    "fig5_relative_motion_no_sail",
                    lambda: figure_relative_motion(
                        p, title=f"Fig. 5: relative motion without the sail, {periods(p)}"
                    ),
                )
            )
        if sail is not None:
            s = sail
            jobs.append(
                (
                    "fig6_relative_motion_sail",
                    lambda: figure_relative_motion(
                        s,
                        title=f"Fig. 6: relative motion with the sail ({s.strategy}), {periods(s)}",
                    ),
                )
            )
            jobs.append(
                (
                    "fig7_sail_acceleration",
                    lambda: figure_sail_acceleration(
                        s, title=f"Fig. 7: sail acceleration ({s.strategy}), {periods(s)}"
                    ),
                )
            )
        if plain is not None:
            p = plain
            jobs.append(
                (
                    "fig8_trajectory_3d_no_sail",
                    lambda: figure_trajectory_3d(
                        p, title=f"Fig. 8: relative trajectory without the sail, {periods(p)}"
                    ),
                )
            )
        if sail is not None:
            s = sail
            jobs.append(
                (
                    "fig9_trajectory_3d_sail",
                    lambda: figure_trajectory_3d(
                        s,
                        title=f"Fig. 9: relative trajectory with the sail ({s.strategy}), "
                        f"{periods(s)}",
                    ),
                )
            )
    else:
        for r in runs:

            def rm(r: Run = r) -> Figure:
                return figure_relative_motion(
                    r, title=f"{name}, {r.strategy}: relative motion, {periods(r)}"
                )

            def t3(r: Run = r) -> Figure:
                return figure_trajectory_3d(
                    r, title=f"{name}, {r.strategy}: relative trajectory, {periods(r)}"
                )

            def sa(r: Run = r) -> Figure:
                return figure_sail_acceleration(
                    r, title=f"{name}, {r.strategy}: sail acceleration, {periods(r)}"
                )

            jobs.append((f"relative_motion_{r.strategy}", rm))
            jobs.append((f"trajectory_3d_{r.strategy}", t3))
            if r.strategy != "no_sail":
                jobs.append((f"sail_acceleration_{r.strategy}", sa))
    return _draw_all([(out / f"{stem}.{ext}", make) for stem, make in jobs], dpi, progress)


# Keeping a formation for months (sailform.maintain): one figure per strategy, one comparison.


def _positive_or_nan(values: np.ndarray) -> np.ndarray:
    """Values for a log axis: non-positive ones become NaN (gaps)."""
    out = np.array(values, dtype=np.float64)
    out[~(out > 0.0)] = np.nan
    return out


def _not_run_note(ax: Axes, outcome: StrategyOutcome) -> None:
    ax.text(
        0.5,
        0.5,
        textwrap.fill(outcome.verdict, 90),
        ha="center",
        va="center",
        transform=ax.transAxes,
    )
    ax.set_axis_off()


@_styled
def plot_envelopes(outcome: StrategyOutcome, ax: Axes | None = None) -> Axes:
    """Per-revolution envelopes of the equal-time deviation from revolution 1 against days.

    Log scale [m], with the limit drawn as a dashed line, its first crossing marked and the
    loss of the formation (more than :data:`FORMATION_LOST_M` apart) marked.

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
            color=f"C{c}",
            label=_NAMES[c],
            linewidth=1.1,
        )
    ax.axhline(
        outcome.limit_m,
        color="black",
        linestyle="--",
        linewidth=0.9,
        label=f"limit {outcome.limit_m:g} m",
    )
    if outcome.first_exceeded_days is not None:
        ax.axvline(
            outcome.first_exceeded_days,
            color="tab:purple",
            linewidth=0.9,
            alpha=0.8,
            label=f"limit first exceeded, day {outcome.first_exceeded_days:.1f}",
        )
    if outcome.run is not None:
        _mark_lost(ax, formation_lost_at(outcome.run), 1.0 / _DAY, "days")
    ax.set_yscale("log")
    ax.set_xlabel("time [days]")
    ax.set_ylabel("largest |deviation| per\nrevolution [m]")
    _set_title(ax, "equal-time separation: deviation from revolution 1")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="lower right", ncol=2)
    return ax


@_styled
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
    end = outcome.duration / _DAY
    ax.set_xlabel("time [days]")
    if len(h) == 0:
        ax.text(
            0.5,
            0.5,
            "no sail" if outcome.ran else "not run",
            ha="center",
            va="center",
            transform=ax.transAxes,
        )
        ax.set_yticks([])
        return ax
    x = np.append(h.t_days, max(end, float(h.t_days[-1])))
    ax.step(x, np.append(h.duty, h.duty[-1]), where="post", color="C0", linewidth=1.1)
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("duty: fraction of the\nrevolution on [-]", color="C0")
    twin = ax.twinx()
    am = h.mean_effective_area_to_mass
    twin.step(x, np.append(am, am[-1]), where="post", color="C1", linewidth=1.1)
    twin.set_ylabel("revolution-mean\nA cos(beta)/m0 [m²/kg]", color="C1")
    twin.set_ylim(bottom=0.0)
    _set_title(
        ax,
        f"sail use: mean A cos(beta)/m0 {outcome.mean_area_to_mass:.2f} m²/kg, largest on an "
        f"arc {outcome.max_area_to_mass:.2f} m²/kg",
    )
    ax.grid(True, alpha=0.3)
    return ax


@_styled
def plot_attitude(outcome: StrategyOutcome, ax: Axes | None = None) -> Axes:
    """The Sun's angle from the deputy's orbit normal and the sail normal's largest tilt from
    the Sun [deg] against days, with the fraction of each revolution in eclipse on its own
    axis (right, [-]).

    Parameters
    ----------
    outcome : StrategyOutcome
        One strategy of :func:`sailform.maintain`.
    ax : Axes, optional
        Where to draw.
    """
    ax = ax if ax is not None else _new_axes()
    h = outcome.history
    r = outcome.run
    lines: list[Any] = []
    if len(h) >= 2:
        lines += ax.plot(
            h.t_days,
            np.degrees(h.sun_normal_angle),
            linewidth=1.1,
            color="C3",
            label="Sun from the deputy's orbit normal",
        )
    elif r is not None and len(r.t):
        spr = max(1, r.samples_per_rev)
        rows = np.arange(0, len(r.t), max(1, spr // 8))
        lines += ax.plot(
            r.t[rows] / _DAY,
            np.degrees(r.sun_normal_angle[rows]),
            linewidth=1.1,
            color="C3",
            label="Sun from the deputy's orbit normal",
        )
    tilt = np.degrees(h.max_tilt) if len(h) else np.zeros(0)
    label = "largest tilt of the sail normal from the Sun"
    if len(h) == 1 and np.isfinite(tilt[0]):
        # One plan (the kept design): its tilt holds for the whole run.
        end = max(outcome.duration / _DAY, float(h.t_days[0]))
        lines += ax.plot([h.t_days[0], end], [tilt[0], tilt[0]], color="C2", label=label)
    elif np.isfinite(tilt).any() and np.nanmax(tilt) > 0.05:
        lines += ax.plot(h.t_days, tilt, ".", markersize=3, color="C2", label=label)
    ax.set_xlabel("time [days]")
    ax.set_ylabel("angle [deg]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    if len(outcome.t_rev):
        twin = ax.twinx()
        fill = twin.fill_between(
            outcome.t_rev_days,
            0.0,
            np.nan_to_num(outcome.eclipse_per_rev),
            step="post",
            color="grey",
            alpha=0.3,
            linewidth=0,
            label=f"eclipse, fraction of the revolution (right; overall "
            f"{outcome.eclipse_fraction:.3f})",
        )
        lines.append(fill)
        twin.set_ylim(0.0, 1.0)
        twin.set_ylabel("eclipse: fraction of\nthe revolution [-]")
        ax.set_zorder(twin.get_zorder() + 1)
        ax.patch.set_visible(False)
    _set_title(ax, "Sun geometry, sail attitude and eclipses")
    if lines:
        top = max((float(np.nanmax(ln.get_ydata())) for ln in ax.get_lines()), default=1.0)
        ax.set_ylim(0.0, 1.5 * max(top, 1.0))  # headroom for the legend above the data
        ax.legend(lines, [str(x.get_label()) for x in lines], loc="upper left")
    return ax


@_styled
def figure_maintain_outcome(outcome: StrategyOutcome, *, title: str | None = None) -> Figure:
    """One strategy's figure: envelopes, sail use, attitude with eclipses (three panels), the
    verdict in the title. A strategy that was not run gets one line saying so."""
    from matplotlib.figure import Figure

    head = outcome.strategy if title is None else title
    verdict = textwrap.fill(outcome.verdict, 105)
    if not outcome.ran:
        fig = Figure(figsize=(9.0, 2.2), layout="constrained")
        ax = fig.add_subplot()
        _not_run_note(ax, outcome)
        if head:
            fig.suptitle(head)
        return fig
    fig = Figure(figsize=(10.0, 10.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    plot_envelopes(outcome, axes[0])
    plot_sail_use(outcome, axes[1])
    plot_attitude(outcome, axes[2])
    for a in axes[:2]:
        a.set_xlabel("")
    fig.suptitle(f"{head}\n{verdict}" if head else verdict, fontsize=11)
    return fig


@_styled
def figure_maintain_comparison(result: MaintainResult, *, title: str | None = None) -> Figure:
    """All strategies' largest envelope component per revolution [m] against days (log),
    with the loss of the formation marked and the strategies not run listed."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 6.0), layout="constrained")
    ax = fig.add_subplot()
    not_run: list[str] = []
    any_lost = False
    for j, (label, o) in enumerate(result.outcomes.items()):
        color = f"C{j}"
        if not o.ran:
            not_run.append(label)
            continue
        if not len(o.t_rev):
            continue  # shorter than two revolutions: no envelope to draw
        ax.plot(
            o.t_rev_days,
            _positive_or_nan(np.max(o.envelope, axis=1)),
            linewidth=1.1,
            color=color,
            label=f"{label} (max {_length(o.max_deviation)})",
        )
        lost = formation_lost_at(o.run) if o.run is not None else None
        if lost is not None:
            k = int(np.searchsorted(o.t_rev, lost))
            k = min(k, len(o.t_rev) - 1)
            ax.plot(o.t_rev_days[k], np.max(o.envelope[k]), "X", color=color, markersize=9)
            any_lost = True
    if any_lost:
        ax.plot(
            [],
            [],
            "X",
            color="0.3",
            linestyle="none",
            label=f"formation lost (> {FORMATION_LOST_M / 1e3:g} km apart)",
        )
    ax.axhline(
        result.limit_m,
        color="black",
        linestyle="--",
        linewidth=0.9,
        label=f"limit {result.limit_m:g} m",
    )
    if not_run:
        ax.plot([], [], " ", label=f"not run: {', '.join(not_run)}")
    ax.set_yscale("log")
    ax.set_xlabel("time [days]")
    ax.set_ylabel("largest |deviation| component per revolution [m]")
    _set_title(ax, "equal-time separation: deviation from revolution 1")
    ax.grid(True, which="both", alpha=0.3)
    fig.legend(loc="outside right upper")
    default = (
        f"{_plain_text(result.name or 'scenario')}: strategies over {result.duration_days:.1f} days"
    )
    fig.suptitle(default if title is None else title)
    return fig


def _length(x: float) -> str:
    from .maintain import format_length

    return format_length(x)


def save_maintain_figures(
    result: MaintainResult,
    out_dir: str | os.PathLike[str],
    *,
    dpi: int = DEFAULT_DPI,
    fmt: str = "png",
    progress: Callable[[int, int], object] | None = None,
) -> list[Path]:
    """Write ``<strategy>.<fmt>`` for every strategy that ran (e.g. ``maintain_black.png``)
    and ``comparison.<fmt>`` (which lists the strategies not run).

    Parameters
    ----------
    result : MaintainResult
        The comparison.
    out_dir : str or os.PathLike
        Folder (created if missing).
    dpi : int
        Resolution of raster formats [dots per inch].
    fmt : {"png", "svg", "pdf"}
        File format.
    progress : callable, optional
        ``progress(done, total)`` [figures] after each figure written.

    Returns
    -------
    list of Path
        The files written.
    """
    ext = _suffix(fmt)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ran = [(label, o) for label, o in result.outcomes.items() if o.ran]
    name = _plain_text(result.name or "scenario")
    jobs: list[_Job] = []
    for label, o in ran:

        def one(o: StrategyOutcome = o, label: str = label) -> Figure:
            return figure_maintain_outcome(o, title=f"{name}, {label}")

        jobs.append((out / f"{label}.{ext}", one))
    jobs.append((out / f"comparison.{ext}", lambda: figure_maintain_comparison(result)))
    return _draw_all(jobs, dpi, progress)


REAL_SAIL_LEVELS: tuple[float, ...] = (0.5, 1.0, 2.5)
"""A/m0 [m^2/kg] of real sails (drawn as contour lines): 0.5 to 2.5 m^2/kg spans the sails
flown or built so far, from CubeSat sails to the largest; 1 m^2/kg is a good one."""
_AM_LEVELS = np.geomspace(0.05, 50.0, 19)
_PAPER_POINT = (7400.0, 0.1)  # the paper's radius [km] and inclination difference [deg]


def _season_name(day: float) -> str:
    from .maps import SEASONS_2026

    for name, d in SEASONS_2026.items():
        if abs(d - day) < 0.5:
            return name
    return f"day {day:g}"


def _sail_name(reflectivity: float) -> str:
    if reflectivity == 0.0:
        return "black sail (absorbs all light)"
    return f"reflective sail (specular reflectivity {reflectivity:g})"


@_styled
def plot_requirement_map(
    m: RequirementMap, day_index: int = 0, sail_index: int = 0, ax: Axes | None = None
) -> Axes:
    """Filled contours of the required A/m0 [m^2/kg] over radius [km] and inclination
    difference [deg, log scale] for one day and one sail of a :class:`RequirementMap`.

    Contour lines mark :data:`REAL_SAIL_LEVELS`; the paper's radius and inclination
    difference are marked. Where no sail holds the formation, the colours are faded and the
    dashed lines give, for a black sail, the A/m0 that cancels the node alone; a box says
    so, with the drift of p and e it leaves.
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
    label_box = {"boxstyle": "round,pad=0.1", "facecolor": "white", "alpha": 0.7, "linewidth": 0}
    cannot = ""
    if feasible.any():
        ax.contourf(x, y, np.where(feasible, am, np.nan), **kw)
        lines = ax.contour(
            x, y, np.where(feasible, am, np.nan), levels=REAL_SAIL_LEVELS, colors="white"
        )
        for t in ax.clabel(lines, fmt="%g m²/kg", fontsize=9):
            t.set_color("black")
            t.set_bbox(label_box)
    if (~feasible).any():
        if np.isfinite(node[~feasible]).any():
            faded = np.where(~feasible, node, np.nan)
            ax.contourf(x, y, faded, alpha=0.35, **kw)
            lines = ax.contour(
                x, y, faded, levels=REAL_SAIL_LEVELS, colors="k", linestyles="dashed"
            )
            for t in ax.clabel(lines, fmt="node only: %g m²/kg", fontsize=9):
                t.set_bbox(label_box)
        reason = m["reason"][day_index, :, :, sail_index].T
        if (reason[~feasible] == 1).any():
            dp = np.nanmax(np.abs(m["node_only_p_per_rev"][day_index, :, :, sail_index]))
            # The growth of e as metres of relative-orbit size, a de.
            ade = np.nanmax(
                m["node_only_e_per_rev"][day_index, :, :, sail_index] * m.radii[:, None]
            )
            cannot = (
                "cannot hold: the Sun is off the orbit normal; dashed: A/m0 for the node\n"
                f"alone, which leaves |dp| up to {dp:.2g} m/rev and a de up to {ade:.2g} m/rev"
            )
        else:
            cannot = "no sail holds the formation where faded"
    ax.plot(*_PAPER_POINT, "P", color="tab:red", markersize=9, markeredgecolor="white")
    ax.annotate(
        "paper's radius and di",
        _PAPER_POINT,
        xytext=(6, 4),
        textcoords="offset points",
        color="tab:red",
        fontsize=9,
    )
    ax.set_yscale("log")
    ax.set_xlabel("orbit radius [km]")
    ax.set_ylabel("inclination difference [deg]")
    ang = np.degrees(m["sun_normal_angle"][day_index, :, :, sail_index])
    shadow = m["shadow_fraction"][day_index, :, :, sail_index]
    season = _season_name(float(m.days[day_index]))
    _set_title(
        ax,
        f"{season}, {_sail_name(float(m.reflectivities[sail_index]))}"
        f"\nSun {ang.min():.1f}-{ang.max():.1f} deg off the normal, "
        f"shadow up to {100 * shadow.max():.0f}% of the orbit" + (f"\n{cannot}" if cannot else ""),
        fontsize=10,
    )
    return ax


@_styled
def figure_requirement_map(m: RequirementMap, *, title: str | None = None) -> Figure:
    """The required sail A/m0 of a :class:`RequirementMap`: one panel per day (rows) and per
    sail (columns), with one log colour scale [m^2/kg] (see :func:`plot_requirement_map`)."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    nd, ne = m.days.size, m.reflectivities.size
    width, height = 5.4 * ne + 1.4, 4.0 * nd + 1.0
    fig = Figure(figsize=(width, height))
    # A fixed layout [in] (constrained layout took half of the figure's time): room for the
    # suptitle and four lines of panel title above each row, the tick labels and axis labels
    # left and below, and the colour bar with its label on the right.
    top, bottom, left, right, gap_h, gap_w = 1.3, 0.55, 0.8, 1.5, 0.95, 0.45
    panel_h = (height - top - bottom - (nd - 1) * gap_h) / nd
    panel_w = (width - left - right - (ne - 1) * gap_w) / ne
    fig.subplots_adjust(
        left=left / width,
        right=1.0 - right / width,
        top=1.0 - top / height,
        bottom=bottom / height,
        hspace=gap_h / panel_h,
        wspace=gap_w / panel_w,
    )
    axes = fig.subplots(nd, ne, squeeze=False, sharex=True, sharey=True)
    for i in range(nd):
        for j in range(ne):
            plot_requirement_map(m, i, j, axes[i][j])
            if i < nd - 1:
                axes[i][j].set_xlabel("")
            if j > 0:
                axes[i][j].set_ylabel("")
    norm = LogNorm(vmin=float(_AM_LEVELS[0]), vmax=float(_AM_LEVELS[-1]))
    # Half the height of the panels, centred on them (as colorbar(shrink=0.5) places it).
    span = height - top - bottom
    cax = fig.add_axes(
        (1.0 - 1.0 / width, (bottom + 0.25 * span) / height, 0.22 / width, 0.5 * span / height)
    )
    fig.colorbar(
        ScalarMappable(norm=norm, cmap="viridis"),
        cax=cax,
        label="colour: required sail area-to-mass ratio A/m0 [m²/kg]",
    )
    default = (
        f"Sail A/m0 that cancels the differential J2 drift, dawn-dusk Sun-synchronous "
        f"formation, {m.year}"
    )
    fig.suptitle(default if title is None else title)
    _minor_ticks_as_markers(axes[0][0])
    return fig


def _minor_ticks_as_markers(ax: Axes) -> None:
    """Draw the y axis's minor ticks (of ``ax`` and the Axes sharing its y axis) as one line
    of tick markers each instead of one matplotlib Tick each: a Tick is five artists, made
    anew for every draw, and the log axes' minor ticks were a third of the requirement map's
    drawing time. The marker, size, width, colour and place are the Tick's own."""
    import matplotlib as mpl
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullLocator

    locs = list(ax.yaxis.get_minorticklocs())
    lo, hi = sorted(ax.get_ylim())
    locs = [y for y in locs if lo <= y <= hi]
    # matplotlib.markers.TICKLEFT (0) for ticks pointing out of a left axis, else TICKRIGHT.
    marker: Literal[0, 1] = 0 if mpl.rcParams["ytick.direction"] != "in" else 1
    siblings = ax.get_shared_y_axes().get_siblings(ax)
    ax.yaxis.set_minor_locator(NullLocator())
    for a in siblings:
        a.add_artist(
            Line2D(
                [0.0] * len(locs),
                locs,
                linestyle="none",
                marker=marker,
                markersize=mpl.rcParams["ytick.minor.size"],
                markeredgewidth=mpl.rcParams["ytick.minor.width"],
                color=mpl.rcParams["ytick.color"],
                transform=a.get_yaxis_transform("tick1"),
                clip_on=False,
                zorder=a.yaxis.get_zorder(),
            )
        )


@_styled
def figure_requirement_vs_sun_angle(c: RequirementCurve, *, title: str | None = None) -> Figure:
    """The required sail A/m0 [m^2/kg] of a :class:`RequirementCurve` against the angle
    between the Sun and the deputy's orbit normal [deg], for each sail and Sun azimuth. For a
    black sail the dashed line is the A/m0 that cancels the node alone (the paper's
    A cos(beta)/m0), which leaves p and e drifting once the Sun is off the normal; the
    thin grey lines are the A/m0 of real sails."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 7.5))
    ax = fig.add_subplot()
    ang = np.degrees(c.angles)
    styles = ["-", (0, (5, 2)), "-.", ":"]
    markers = ["o", "x", "s", "^"]
    for level in REAL_SAIL_LEVELS:
        ax.axhline(level, color="0.75", linewidth=0.8, zorder=0)
        ax.annotate(
            f"{level:g} m²/kg",
            (1.0, level),
            xycoords=("axes fraction", "data"),
            xytext=(-4, 2),
            textcoords="offset points",
            ha="right",
            fontsize=8,
            color="0.45",
        )
    for j, refl in enumerate(c.reflectivities):
        color = f"C{j}"
        for k, az in enumerate(c.sun_azimuths):
            am = c["area_to_mass"][k, :, j]
            kind = "black" if refl == 0.0 else "reflective"
            label = f"{kind}, eps' = {refl:g}, azimuth {np.degrees(az):.0f} deg"
            if refl == 0.0:
                if k == 0:
                    ax.plot(
                        ang,
                        c["node_only_area_to_mass"][k, :, j],
                        "--",
                        color="0.35",
                        label="black, node only (leaves p and e drifting)",
                    )
                ok = np.isfinite(am)
                ax.plot(
                    ang[ok],
                    am[ok],
                    markers[k % len(markers)],
                    color=color,
                    markersize=9 - 3 * k,
                    markerfacecolor="none" if k == 0 else color,
                    label=f"{label}: holds",
                )
            else:
                ax.plot(
                    ang,
                    am,
                    linestyle=styles[k % len(styles)],
                    color=color,
                    linewidth=1.3,
                    label=label,
                )
    ax.plot([], [], color="0.75", linewidth=0.8, label="real sails (0.5, 1, 2.5 m²/kg)")
    ax.set_yscale("log")
    ax.set_xlabel("angle between the Sun and the deputy's orbit normal [deg]")
    ax.set_ylabel("required A/m0 [m²/kg]")
    ax.grid(True, which="major", alpha=0.25)
    # A fixed layout [in]: the legend's rows (two columns, a title) below the axes.
    rows = -(-len(ax.get_legend_handles_labels()[1]) // 2) + 1
    fig.subplots_adjust(
        left=0.08, right=0.985, top=1.0 - 0.5 / 7.5, bottom=(0.65 + 0.2 * rows) / 7.5
    )
    fig.legend(
        loc="lower center",
        bbox_to_anchor=(0.5, 0.005),
        ncol=2,
        title="sail (eps': specular reflectivity; black: eps' = 0, absorbs all light) and "
        "the azimuth of the Sun's in-plane part from the node",
    )
    fig.suptitle(
        "Required sail against the Sun-normal angle, the paper's orbit" if title is None else title
    )
    return fig
