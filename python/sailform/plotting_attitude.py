"""The sail's attitude history: the angle between the sail normal and the Sun, and the slew
rate, against time (one figure per closed-loop run)."""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .plotting import DEFAULT_DPI, _suffix, write_figures
from .results import Run

if TYPE_CHECKING:
    from collections.abc import Callable

    from matplotlib.figure import Figure

    from .maintain import MaintainResult

__all__ = ["figure_attitude", "save_attitude_figures"]

_DAY = 86400.0


def figure_attitude(run: Run, *, title: str | None = None) -> Figure:
    """The sail normal's history of ``run``: above, the angle between the lit face's normal
    and the Sun direction [deg] (90: edge-on; gaps while the sail has no area), below, the
    normal's slew rate [deg/s], against time [days].

    Parameters
    ----------
    run : Run
        A run that kept its trajectory and flew a sail (:attr:`Run.attitude` is set).
    title : str, optional
        The figure's title (default: the run's label).

    Returns
    -------
    Figure
        The figure (matplotlib's object-oriented API; not registered with pyplot).

    Raises
    ------
    ValueError
        The run has no attitude history (naming the run).
    """
    from matplotlib.figure import Figure

    history = run.attitude
    if history is None:
        raise ValueError(f"run {run.strategy!r} has no attitude history (no sail, or not kept)")
    t = np.asarray(history["t"]) / _DAY
    angle = np.degrees(np.asarray(history["sun_angle"]))
    rate = np.degrees(np.asarray(history["slew_rate"]))
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(t, angle, lw=0.8)
    top.set_ylabel("sail normal to Sun [deg]")
    top.set_ylim(-2.0, 92.0)
    bottom.plot(t, rate, lw=0.8, color="tab:red")
    bottom.set_ylabel("slew rate [deg/s]")
    bottom.set_xlabel("time [days]")
    fig.suptitle(title if title is not None else f"attitude, {run.strategy}")
    return fig


def save_attitude_figures(
    result: MaintainResult,
    out_dir: str | os.PathLike[str],
    *,
    dpi: int = DEFAULT_DPI,
    fmt: str = "png",
) -> list[Path]:
    """Write ``attitude_<label>.<fmt>`` for every closed-loop run of ``result`` that has an
    attitude history.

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

    Returns
    -------
    list of Path
        The files written.
    """
    ext = _suffix(fmt)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    jobs: list[tuple[Path, Callable[[], Figure]]] = []
    for label, outcome in result.outcomes.items():
        run = outcome.run
        if not label.startswith("maintain") or run is None or run.attitude is None:
            continue
        title = f"{result.name or 'scenario'}, {label}: attitude"
        jobs.append(
            (out / f"attitude_{label}.{ext}", functools.partial(figure_attitude, run, title=title))
        )
    return write_figures(jobs, dpi=dpi)
