"""Closed-loop maps: how long the closed loop holds a formation, over sail size and inclination
difference.

:func:`hold_map` runs the closed loop (the ``maintain`` strategy, with a reflective sail by
default) on every point of a grid of sail area-to-mass ratio A/m0 x inclination difference
delta i of a base scenario (the shipped ``scenarios/maintain-sso.toml`` or
``scenarios/maintain-paper.toml``), as one native sweep (:func:`sailform.sweep`), and maps

- the days it held: until a component of the equal-time deviation from the first revolution
  first exceeded ``limit_m``, or the duration if it never did;
- the largest such component over the run [m];
- the sail it used and the planner's reason when it failed.

The result writes a CSV (one row per grid point, units in the header) and a PNG of both maps.
Inputs are in the scenario file's units at this edge: A/m0 in m^2/kg, delta i in degrees, the
duration in days; every other quantity is SI.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .maintain import format_length
from .maps import _axis
from .scenario import Scenario, ScenarioLike, as_scenario
from .sweeps import STRATEGIES, column_unit, sweep

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["HoldMap", "hold_map", "figure_hold_map", "HOLD_COLUMNS", "LOOP_STRATEGIES"]

_F64 = npt.NDArray[np.float64]

LOOP_STRATEGIES: tuple[str, ...] = tuple(s for s in STRATEGIES if s.startswith("maintain"))
"""The closed-loop strategies a hold map can fly."""

HOLD_COLUMNS: tuple[str, ...] = (
    "held_days",
    "max_deviation_m",
    "first_exceeded_days",
    "mean_area_to_mass",
    "max_area_to_mass",
    "duty",
    "plans",
)
"""The numeric columns of a map, per grid point (units from :func:`sailform.column_unit`)."""


@dataclass(frozen=True)
class HoldMap:
    """The closed loop's hold over sail size x inclination difference.

    Attributes
    ----------
    name : str
        The base scenario's name.
    strategy : str
        The closed loop flown (``maintain_reflective``, ``maintain_black`` or ``maintain``).
    area_to_mass : numpy.ndarray
        The sail's A/m0 axis [m^2/kg], shape (n,).
    dinc_deg : numpy.ndarray
        The inclination difference axis, deputy minus chief [deg], shape (m,).
    duration_days : float
        The duration of every run [days].
    limit_m : float
        The limit judged against [m].
    values : dict of str to numpy.ndarray
        :data:`HOLD_COLUMNS` by name, each of shape (n, m) (NaN for a failed point).
    reason_code : numpy.ndarray
        Per point, ``held`` or the planner's reason for the first exceedance, shape (n, m)
        (empty for a failed point).
    errors : list of str or None
        Per point (row-major, A/m0 slowest), the error of a failed run.
    wall_time : float
        Wall-clock time of the sweep [s].
    """

    name: str
    strategy: str
    area_to_mass: _F64
    dinc_deg: _F64
    duration_days: float
    limit_m: float
    values: dict[str, _F64]
    reason_code: npt.NDArray[np.str_]
    errors: list[str | None]
    wall_time: float

    def __getitem__(self, name: str) -> _F64:
        """The map ``name`` of :data:`HOLD_COLUMNS`, shape (n, m)."""
        return self.values[name]

    @property
    def held_days(self) -> _F64:
        """Days held per point [days], shape (n, m)."""
        return self.values["held_days"]

    @property
    def max_deviation_m(self) -> _F64:
        """Largest deviation component per point [m], shape (n, m)."""
        return self.values["max_deviation_m"]

    def __repr__(self) -> str:
        held = int(np.sum(self.reason_code == "held"))
        return (
            f"HoldMap({self.name!r}, {self.strategy}, {self.area_to_mass.size} x "
            f"{self.dinc_deg.size} points, {self.duration_days:g} days: {held} held within "
            f"{self.limit_m:g} m)"
        )

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write one row per grid point: ``area_to_mass [m^2/kg]``, ``dinc_deg [deg]``, the
        :data:`HOLD_COLUMNS` with their units, ``reason_code`` and ``error``."""
        p = Path(path)
        with p.open("w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(
                ["area_to_mass [m^2/kg]", "dinc_deg [deg]"]
                + [f"{c} [{_unit(self.strategy, c)}]" for c in HOLD_COLUMNS]
                + ["reason_code", "error"]
            )
            m = self.dinc_deg.size
            for i, am in enumerate(self.area_to_mass):
                for j, d in enumerate(self.dinc_deg):
                    err = self.errors[i * m + j]
                    w.writerow(
                        [float(am), float(d)]
                        + [float(self.values[c][i, j]) for c in HOLD_COLUMNS]
                        + [str(self.reason_code[i, j]), "" if err is None else err]
                    )
        return p


def _unit(strategy: str, column: str) -> str:
    return column_unit(f"{strategy}.{column}")


def hold_map(
    scenario: ScenarioLike,
    *,
    area_to_mass: Any = (4.0, 8.0, 12.0),
    dinc_deg: Any = (0.05, 0.1, 0.2),
    days: float | None = None,
    strategy: str = "maintain_reflective",
    limit_m: float = 50.0,
    threads: int = 0,
    progress: bool | Callable[[int, int], object] | None = True,
) -> HoldMap:
    """Map the days the closed loop holds a formation over sail A/m0 x inclination difference.

    Every point is the base ``scenario`` with ``sail.area_to_mass`` and the deputy's
    inclination (the chief's + delta i) set, flown by the closed loop with the scenario's
    ``[maintain]`` settings, all points in one native sweep on ``threads`` threads.

    Parameters
    ----------
    scenario : Scenario, Mapping or path
        The base scenario, e.g. ``scenarios/maintain-sso.toml`` (the dawn-dusk SSO, a year) or
        ``scenarios/maintain-paper.toml`` (the paper's orbit, 30 days).
    area_to_mass : array_like
        Sail A/m0 values [m^2/kg], each > 0.
    dinc_deg : array_like
        Inclination differences, deputy minus chief [deg].
    days : float, optional
        Duration of every run [days] (default: the scenario's).
    strategy : str
        ``"maintain_reflective"`` (default), ``"maintain_black"`` or ``"maintain"`` (the
        scenario's sail as it is).
    limit_m : float
        The limit on each component of the equal-time deviation [m] (default 50).
    threads : int
        Threads (0: one per core).
    progress : bool or callable
        ``True`` draws a progress bar on stderr; a callable gets ``(done, total)`` [points].

    Returns
    -------
    HoldMap
        The maps, shape (len(area_to_mass), len(dinc_deg)).

    Raises
    ------
    ValueError
        An axis not finite (A/m0 not > 0), ``days`` or ``limit_m`` not finite and > 0, or an
        unknown ``strategy``, naming the argument and value; a :class:`ScenarioError` (a
        ``ValueError``) for a bad scenario.
    """
    import time

    am = _axis("area_to_mass", area_to_mass, positive=True)
    di = _axis("dinc_deg", dinc_deg, positive=False)
    if strategy not in LOOP_STRATEGIES:
        raise ValueError(
            f"strategy = {strategy!r} is invalid: must be one of {', '.join(LOOP_STRATEGIES)}"
        )
    base = as_scenario(scenario)
    data = base.to_dict()
    if days is not None:
        if not (
            isinstance(days, (int, float))
            and not isinstance(days, bool)
            and math.isfinite(days)
            and days > 0
        ):
            raise ValueError(f"days = {days!r} is invalid: must be finite and > 0 days")
        data["simulation"].update(duration_days=float(days), duration_periods=None, duration_s=None)
    base = Scenario.from_dict(data)
    duration = float(base.resolve()["formation"]["duration"]) / 86400.0
    started = time.perf_counter()
    result = sweep(
        grid={"sail.area_to_mass": am, "dinc_deg": di},
        base=base,
        threads=threads,
        strategies=[strategy],
        progress=progress,
        limit_m=limit_m,
    )
    wall = time.perf_counter() - started
    shape = (am.size, di.size)
    n = am.size * di.size
    # Rows come in input order, last axis fastest; a cancelled sweep leaves NaN points.
    index = np.asarray(result["index"], dtype=np.int64)
    values: dict[str, _F64] = {}
    for c in HOLD_COLUMNS:
        full = np.full(n, np.nan)
        full[index] = result[f"{strategy}.{c}"]
        values[c] = full.reshape(shape)
    codes = np.full(n, "", dtype=object)
    codes[index] = result[f"{strategy}.reason_code"]
    errors: list[str | None] = [None] * n
    for k, e in zip(index.tolist(), result.errors, strict=True):
        errors[k] = e
    if result.cancelled:
        for k in set(range(n)) - set(index.tolist()):
            errors[k] = "not run: the map was interrupted"
    return HoldMap(
        name=str(data.get("name", "")),
        strategy=strategy,
        area_to_mass=am,
        dinc_deg=di,
        duration_days=duration,
        limit_m=float(limit_m),
        values=values,
        reason_code=codes.astype(np.str_).reshape(shape),
        errors=errors,
        wall_time=wall,
    )


def figure_hold_map(m: HoldMap, *, title: str | None = None) -> Figure:
    """Two panels over A/m0 [m^2/kg] x delta i [deg]: the days held, and the largest
    deviation component [m] on a log scale, each cell labelled with its value.

    A point that never exceeded the limit is labelled in bold; a failed run says so. The
    figure has a fixed layout (no tight layout), so it renders fast.
    """
    from matplotlib.colors import LogNorm
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 4.6))
    axes = fig.subplots(1, 2)
    fig.subplots_adjust(left=0.07, right=0.97, bottom=0.13, top=0.86, wspace=0.28)
    # One equal cell per grid point, labelled with its values (the axes need not be uniform).
    xe = np.arange(m.dinc_deg.size + 1) - 0.5
    ye = np.arange(m.area_to_mass.size + 1) - 0.5
    held = m.held_days
    dev = m.max_deviation_m
    panels = (
        (axes[0], held, f"days held within {m.limit_m:g} m", None, "viridis"),
        (
            axes[1],
            dev,
            "largest deviation component [m]",
            LogNorm(
                vmin=max(1e-3, float(np.nanmin(dev))) if np.isfinite(dev).any() else 1.0,
                vmax=max(1e-3, float(np.nanmax(dev))) * 1.0001 if np.isfinite(dev).any() else 10.0,
            ),
            "magma_r",
        ),
    )
    for ax, z, label, norm, cmap in panels:
        kw: dict[str, Any] = {"cmap": cmap, "shading": "flat"}
        if norm is not None:
            kw["norm"] = norm
        else:
            kw["vmin"] = 0.0
            kw["vmax"] = m.duration_days
        mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(z), **kw)
        fig.colorbar(mesh, ax=ax, label=label)
        for i in range(m.area_to_mass.size):
            for j in range(m.dinc_deg.size):
                v = z[i, j]
                if not math.isfinite(v):
                    text = "failed"
                elif norm is None:
                    text = f"{v:.1f} d"
                else:
                    text = format_length(v)
                bold = m.reason_code[i, j] == "held"
                ax.text(
                    j,
                    i,
                    text,
                    ha="center",
                    va="center",
                    fontsize=8,
                    fontweight="bold" if bold else "normal",
                    color="white",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "black", "alpha": 0.35, "lw": 0},
                )
        ax.set_xlabel("inclination difference, deputy - chief [deg]")
        ax.set_ylabel("sail A/m0 [m^2/kg]")
        ax.set_xticks(np.arange(m.dinc_deg.size), [f"{d:g}" for d in m.dinc_deg])
        ax.set_yticks(np.arange(m.area_to_mass.size), [f"{a:g}" for a in m.area_to_mass])
    n_held = int(np.sum(m.reason_code == "held"))
    fig.suptitle(
        title
        or (
            f"{m.name}: closed loop ({m.strategy}), {m.duration_days:g} days; "
            f"held within {m.limit_m:g} m at {n_held} of {m.reason_code.size} points "
            "(bold: held for the whole run)"
        ),
        fontsize=10,
    )
    return fig
