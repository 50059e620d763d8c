"""Design-space maps: the sail area-to-mass ratio A/m0 a formation needs.

For a chief and a deputy on close circular orbits, the deputy's sail must cancel the
differential J2 drift of the mean node (and of the eccentricity vector) every revolution while
leaving the inclination and the semi-major axis alone. Because every sail force scales with
A/m0, the smallest sufficient A/m0 is a linear programme over the fractions of each arc of the
orbit flown with each candidate sail normal; the Rust core solves one per point (no
propagation), in parallel.

- :func:`required_area_to_mass` gives it for a scenario at t = 0.
- :func:`required_area_map` maps it over dawn-dusk Sun-synchronous formations: radius,
  inclination difference and season (day of the year; the node follows the Sun, local time of
  the ascending node 18:00).
- :func:`required_area_vs_sun_angle` gives it for a fixed orbit (the paper's, by default)
  against the angle between the Sun and the deputy's orbit normal.

A **black** sail (reflectivity 0, the paper's eq. 7) pushes only along -S, so once the Sun is
off the orbit normal, cancelling the node also changes p and e every revolution: it cannot
hold the formation (``reason`` 1). For it the maps also give the A/m0 that cancels the node
alone (the paper's A cos(beta)/m0) and the drift of p and e it leaves. A **reflective** sail
tilts its normal and escapes both.

Units: SI and radians in and out (A/m0 in m^2/kg); the days count from January 1, 00:00 TT
(day 1.0) of ``year``. The plots and the command line use km and degrees.
"""

from __future__ import annotations

import csv
import importlib
import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _native
from .scenario import ScenarioLike, as_scenario, paper_scenario

__all__ = [
    "requirement_defaults",
    "SEASONS_2026",
    "REASONS",
    "RequirementMap",
    "RequirementCurve",
    "required_area_to_mass",
    "required_area_map",
    "required_area_vs_sun_angle",
    "RequirementGrid",
    "required_area_sweep",
]

_F64 = npt.NDArray[np.float64]

SEASONS_2026: Mapping[str, float] = {
    "March equinox": 79.615,
    "June solstice": 172.350,
    "September equinox": 266.004,
    "December solstice": 355.868,
}
"""The 2026 equinoxes and solstices as days of the year (day 1.0 = January 1, 00:00):
March 20 14:46, June 21 08:24, September 23 00:05, December 21 20:50 (UTC, within a minute of
TT for the Sun's position)."""

REASONS: Mapping[int, str] = {
    0: "feasible",
    1: "black sail cannot hold: Sun off normal",
    2: "Sun in the orbit plane: no normal force",
    3: "no profile within the sail's tilt limit",
}
"""The ``reason`` codes of the requirement tables."""

_SHADOWS = ("none", "cylindrical", "conical")


def _axis(name: str, values: npt.ArrayLike, *, positive: bool = False) -> _F64:
    arr = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"`{name}` must be a non-empty 1-D array of values, got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr) | ((arr <= 0) if positive else False))
    if bad.size:
        j = int(bad[0])
        need = "finite and > 0" if positive else "finite"
        raise ValueError(f"`{name}` value {arr[j]} at position {j} is invalid: must be {need}")
    return arr


def requirement_defaults() -> dict[str, float | int]:
    """The requirement LP's default settings, the core's: ``tolerance`` [-], ``bins``,
    ``tilts``, ``normal_azimuths`` [-] and ``max_tilt`` [rad], taken for an argument left at
    None by :func:`required_area_to_mass` and the maps."""
    d = _native.requirement_defaults()
    return {
        "tolerance": d["tolerance"],
        "bins": d["bins"],
        "tilts": d["tilts"],
        "normal_azimuths": d["azimuths"],
        "max_tilt": d["max_tilt"],
    }


def _settings(
    tolerance: float | None,
    bins: int | None,
    tilts: int | None = None,
    normal_azimuths: int | None = None,
    max_tilt: float | None = None,
) -> dict[str, Any]:
    """The LP's settings as keyword arguments of the native functions (None: the core's
    default), their types checked; the core checks their ranges."""
    for name, value in [("tolerance", tolerance), ("max_tilt", max_tilt)]:
        if value is not None and not isinstance(value, (int, float)):
            raise ValueError(f"`{name}` = {value!r} is invalid: must be a number")
    for name, value in [("bins", bins), ("tilts", tilts), ("normal_azimuths", normal_azimuths)]:
        if value is not None and not (isinstance(value, int) and value >= 0):
            raise ValueError(f"`{name}` = {value!r} is invalid: must be an integer >= 0")
    return {
        "tolerance": None if tolerance is None else float(tolerance),
        "bins": bins,
        "tilts": tilts,
        "azimuths": normal_azimuths,
        "max_tilt": None if max_tilt is None else float(max_tilt),
    }


def _reflectivities(values: Sequence[float]) -> _F64:
    arr = _axis("reflectivities", values)
    bad = np.flatnonzero((arr < 0.0) | (arr > 1.0))
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"`reflectivities` value {arr[j]} at position {j} is invalid: must be in [0, 1]"
        )
    return arr


@dataclass(frozen=True)
class Requirement:
    """The requirement for one formation, Sun and sail (SI units, radians).

    Attributes
    ----------
    area_to_mass : float
        Smallest A/m0 that cancels the drift [m^2/kg] (NaN when infeasible).
    feasible : bool
        Whether some sail holds the formation.
    reason : str
        Why not, with the numbers (empty when feasible).
    sun_normal_angle : float
        Angle between the Sun and the deputy's orbit normal [rad].
    shadow_fraction : float
        Fraction of the orbit in shadow [-].
    node_only_area_to_mass : float
        Black sails: the A/m0 that cancels the node alone [m^2/kg] (NaN otherwise).
    node_only_p_per_rev, node_only_e_per_rev : float
        Black sails: the change of p [m/rev] and of e [1/rev] that it leaves.
    raw : dict
        The core's full report.
    """

    area_to_mass: float
    feasible: bool
    reason: str
    sun_normal_angle: float
    shadow_fraction: float
    node_only_area_to_mass: float
    node_only_p_per_rev: float
    node_only_e_per_rev: float
    raw: dict[str, Any]

    def __repr__(self) -> str:
        head = f"A/m0 = {self.area_to_mass:.4g} m^2/kg" if self.feasible else "cannot hold"
        node = (
            f", node only {self.node_only_area_to_mass:.4g} m^2/kg"
            if math.isfinite(self.node_only_area_to_mass)
            else ""
        )
        return (
            f"Requirement({head}{node}; Sun {math.degrees(self.sun_normal_angle):.3g} deg off "
            f"the orbit normal, {100 * self.shadow_fraction:.0f}% of the orbit in shadow)"
        )


def _reason_text(doc: Mapping[str, Any]) -> str:
    inf = doc.get("infeasible")
    if not inf:
        return ""
    kind = inf["kind"]
    if kind == "black_sail_off_normal":
        return (
            f"black sail cannot hold: the Sun is {math.degrees(inf['sun_normal_angle']):.3f} deg"
            f" off the orbit normal (A = {inf['a']:.4f}, B = {inf['b']:.4f}, D = {inf['d']:.4f});"
            f" cancelling the node also changes p by {inf['p_per_rev']:.3e} m and e by"
            f" {inf['e_per_rev']:.3e} per revolution"
        )
    if kind == "sun_in_orbit_plane":
        return f"the Sun is in the orbit plane (D = {inf['d']:.2e}): no normal force"
    return (
        "no profile within the sail's tilt limit cancels the drift "
        f"({100 * inf['shadow_fraction']:.0f}% of the orbit in shadow)"
    )


def _nan(x: Any) -> float:
    return math.nan if x is None else float(x)


def required_area_to_mass(
    scenario: ScenarioLike | None = None,
    reflectivity: float = 0.0,
    *,
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    normal_azimuths: int | None = None,
    max_tilt: float | None = None,
) -> Requirement:
    """The smallest sail A/m0 [m^2/kg] that cancels a scenario's differential J2 drift.

    Parameters
    ----------
    scenario : Scenario, dict, str or path, optional
        The formation, Sun, shadow model and pressure at t = 0 (its elements are taken as
        mean elements); default the paper's case.
    reflectivity : float
        The sail's specular reflectivity eps' in [0, 1] [-] (0: black, the paper's sail).
    tolerance : float, optional
        Residual allowed on i, a, q and k per revolution, as a fraction of the largest
        weighted target element [-] (the node is cancelled exactly).
    bins : int, optional
        Arcs of the argument of latitude per revolution [-].
    tilts, normal_azimuths, max_tilt : optional
        A reflective sail's candidate normals, as the closed loop's planner flies them:
        ``tilts`` tilts k max_tilt / tilts [rad] from the Sun (k = 1..tilts) in
        ``normal_azimuths`` directions about it. The LP's A/m0 is the best over this finite
        set, an upper bound on the best over every normal within ``max_tilt``.

        Each setting left at None takes the core's default (:func:`requirement_defaults`);
        the core checks the ranges, as for the closed loop's planner.

    Examples
    --------
    >>> import sailform
    >>> r = sailform.required_area_to_mass()
    >>> round(r.node_only_area_to_mass, 2)  # the paper's A cos(beta)/m0
    9.3
    """
    lp = _settings(tolerance, bins, tilts, normal_azimuths, max_tilt)
    if not (isinstance(reflectivity, (int, float)) and 0.0 <= reflectivity <= 1.0):
        raise ValueError(f"`reflectivity` = {reflectivity} is invalid: must be in [0, 1]")
    sc = as_scenario(scenario) if scenario is not None else paper_scenario()
    doc = _native.requirement(sc.to_json(), float(reflectivity), **lp)
    node = doc.get("node_only") or {}
    return Requirement(
        area_to_mass=_nan(doc["area_to_mass"]),
        feasible=doc.get("infeasible") is None,
        reason=_reason_text(doc),
        sun_normal_angle=float(doc["sun_normal_angle"]),
        shadow_fraction=float(doc["shadow_fraction"]),
        node_only_area_to_mass=_nan(node.get("area_to_mass")),
        node_only_p_per_rev=_nan(node.get("p_per_rev")),
        node_only_e_per_rev=_nan(node.get("e_per_rev")),
        raw=doc,
    )


def _table(names: list[str], values: _F64, shape: tuple[int, ...]) -> dict[str, _F64]:
    """The columns of a native table, each reshaped and read-only."""
    cols = {n: values[:, k].reshape(shape) for k, n in enumerate(names)}
    for c in cols.values():
        c.flags.writeable = False
    return cols


def _units(names: list[str]) -> dict[str, str]:
    return dict(zip(names, _native.requirement_units(), strict=True))


def _write_csv(
    path: str | os.PathLike[str],
    columns: Mapping[str, _F64],
    units: Mapping[str, str],
    header: str,
) -> Path:
    p = Path(path)
    names = list(columns)
    flat = [np.asarray(columns[n]).ravel().tolist() for n in names]
    units_row = [units.get(n, "-") for n in names]
    with p.open("w", newline="", encoding="utf-8") as f:
        f.write(f"# {header}\n")
        w = csv.writer(f)
        w.writerow([f"{n} [{u}]" for n, u in zip(names, units_row, strict=True)])
        for row in zip(*flat, strict=True):
            w.writerow(["" if isinstance(x, float) and math.isnan(x) else x for x in row])
    return p


@dataclass(frozen=True)
class RequirementMap:
    """The requirement over dawn-dusk Sun-synchronous formations (SI units, radians).

    Attributes
    ----------
    days : numpy.ndarray
        Days of the year (1.0 = January 1, 00:00 TT) of ``year``, shape (n_days,).
    radii : numpy.ndarray
        Orbit radii [m], shape (n_radii,).
    dincs : numpy.ndarray
        Inclination differences deputy - chief [rad], shape (n_dincs,).
    reflectivities : numpy.ndarray
        Sail reflectivities [-] (0: black), shape (n_sails,).
    year : int
        The year of ``days``.
    columns : dict of str to numpy.ndarray
        Each column of the core's table, shaped (n_days, n_radii, n_dincs, n_sails):
        ``area_to_mass`` [m^2/kg, NaN when infeasible], ``feasible`` (0/1), ``reason``
        (code, see :data:`REASONS`), ``sun_normal_angle`` [rad], ``shadow_fraction`` [-],
        ``duty`` [-], ``node_only_area_to_mass`` [m^2/kg], ``node_only_p_per_rev`` [m/rev],
        ``node_only_e_per_rev`` [1/rev] (black sails), ``chief_inc`` and ``raan`` [rad],
        ``sun_a``, ``sun_b`` [-] and the axes ``day``, ``radius``, ``dinc``,
        ``reflectivity``.
    units : dict of str to str
        The unit of each column.
    wall_time : float
        Time the evaluation took [s].
    """

    days: _F64
    radii: _F64
    dincs: _F64
    reflectivities: _F64
    year: int
    columns: dict[str, _F64]
    units: dict[str, str]
    wall_time: float

    def __repr__(self) -> str:
        shape = " x ".join(str(x.size) for x in (self.days, self.radii, self.dincs))
        return (
            f"RequirementMap({shape} x {self.reflectivities.size} sails (days x radii x "
            f"inclination differences x sails) of {self.year}; columns: "
            f"{', '.join(list(self.columns)[:5])}, ...)"
        )

    def __getitem__(self, name: str) -> _F64:
        """The column ``name``, shaped (n_days, n_radii, n_dincs, n_sails)."""
        return self.columns[name]

    def to_xarray(self) -> Any:
        """The map as an ``xarray.Dataset`` with dimensions ``day``, ``radius``, ``dinc``,
        ``reflectivity`` (their coordinates: days of :attr:`year`, metres, radians, -) and one
        variable per other column, each with its unit in ``attrs["units"]``.

        xarray is optional (``pip install xarray``): it is imported here, and an
        ``ImportError`` says how to install it.
        """
        try:
            xr = importlib.import_module("xarray")
        except ImportError as e:
            raise ImportError(
                "RequirementMap.to_xarray() needs xarray, which sailform does not install: "
                "pip install xarray"
            ) from e
        dims = ("day", "radius", "dinc", "reflectivity")
        coords = {
            "day": ("day", self.days, {"units": self.units.get("day", "d")}),
            "radius": ("radius", self.radii, {"units": "m"}),
            "dinc": ("dinc", self.dincs, {"units": "rad"}),
            "reflectivity": ("reflectivity", self.reflectivities, {"units": "-"}),
        }
        data = {
            name: (dims, values, {"units": self.units.get(name, "-")})
            for name, values in self.columns.items()
            if name not in dims
        }
        return xr.Dataset(
            data,
            coords=coords,
            attrs={"year": self.year, "sailform_version": _native.version()},
        )

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write one line per point (a comment line, then the header with units)."""
        return _write_csv(
            path,
            self.columns,
            self.units,
            f"sailform {_native.version()}: required sail A/m0 of dawn-dusk Sun-synchronous "
            f"formations, {self.year} (day 1.0 = Jan 1 00:00 TT); reason codes: "
            + ", ".join(f"{k} {v}" for k, v in REASONS.items()),
        )


def required_area_map(
    radii: npt.ArrayLike | None = None,
    dincs: npt.ArrayLike | None = None,
    days: npt.ArrayLike | None = None,
    reflectivities: Sequence[float] = (0.0, 0.9),
    *,
    year: int = 2026,
    shadow: str = "cylindrical",
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    normal_azimuths: int | None = None,
    max_tilt: float | None = None,
    threads: int = 0,
    progress: Callable[[int, int], object] | None = None,
) -> RequirementMap:
    """Map the required sail A/m0 [m^2/kg] of dawn-dusk Sun-synchronous formations.

    The chief is on a circular orbit at the Sun-synchronous inclination of its radius with
    its ascending node 90 deg east of the Sun (local time 18:00) on each day; the deputy has
    the same node and radius and inclination + ``dinc``.

    Parameters
    ----------
    radii : array_like, optional
        Orbit radii [m] (default 7000 to 8000 km in 50 km steps).
    dincs : array_like, optional
        Inclination differences [rad] (default 25 values from 0.005 to 0.2 deg, geometric).
    days : array_like, optional
        Days of the year (1.0 = January 1, 00:00 TT) [day] (default the equinoxes and
        solstices, :data:`SEASONS_2026`).
    reflectivities : sequence of float
        Sail reflectivities eps' in [0, 1] [-] (default black and 0.9).
    year : int
        The year the days count in (the analytic Sun's epoch).
    shadow : str
        Shadow model: "none", "cylindrical" or "conical".
    tolerance, bins, tilts, normal_azimuths, max_tilt
        As :func:`required_area_to_mass`.
    threads : int
        Threads (0: one per core).
    progress : callable, optional
        ``progress(done, total)`` [points] after each (day, radius) slice of the map, each
        computed by one native call (the values are the same as in one call: every point is
        its own LP).

    Raises
    ------
    ValueError
        For a bad value, naming the argument and the value.
    """
    import time

    r = _axis("radii", np.arange(7.0e6, 8.0e6 + 1.0, 5.0e4) if radii is None else radii)
    di = _axis(
        "dincs",
        np.radians(np.geomspace(0.005, 0.2, 25)) if dincs is None else dincs,
    )
    d = _axis("days", list(SEASONS_2026.values()) if days is None else days)
    e = _reflectivities(reflectivities)
    lp = _settings(tolerance, bins, tilts, normal_azimuths, max_tilt)
    if shadow not in _SHADOWS:
        raise ValueError(f"`shadow` = {shadow!r} is invalid: must be one of {_SHADOWS}")
    if not (isinstance(threads, int) and threads >= 0):
        raise ValueError(f"`threads` = {threads} is invalid: must be an integer >= 0")
    started = time.perf_counter()
    names: list[str] = []
    parts = []
    if progress is None:
        names, values = _native.requirement_map(
            d.tolist(), r.tolist(), di.tolist(), e.tolist(), year, shadow, threads=threads, **lp
        )
    else:
        total = d.size * r.size * di.size * e.size
        for day in d:
            for radius in r:
                names, part = _native.requirement_map(
                    [float(day)],
                    [float(radius)],
                    di.tolist(),
                    e.tolist(),
                    year,
                    shadow,
                    threads=threads,
                    **lp,
                )
                parts.append(part)
                progress(len(parts) * di.size * e.size, total)
        values = np.concatenate(parts)
    wall = time.perf_counter() - started
    return RequirementMap(
        days=d,
        radii=r,
        dincs=di,
        reflectivities=e,
        year=year,
        columns=_table(names, values, (d.size, r.size, di.size, e.size)),
        units=_units(names),
        wall_time=wall,
    )


@dataclass(frozen=True)
class RequirementCurve:
    """The requirement of a fixed orbit against the Sun-normal angle (SI units, radians).

    Attributes
    ----------
    angles : numpy.ndarray
        Angles between the Sun and the deputy's orbit normal [rad], shape (n_angles,).
    sun_azimuths : numpy.ndarray
        Directions of the Sun's in-plane component, from the node [rad], shape (n_az,).
    reflectivities : numpy.ndarray
        Sail reflectivities [-], shape (n_sails,).
    columns : dict of str to numpy.ndarray
        As :class:`RequirementMap`'s, shaped (n_az, n_angles, n_sails) (``day`` is NaN).
    units : dict of str to str
        The unit of each column.
    """

    angles: _F64
    sun_azimuths: _F64
    reflectivities: _F64
    columns: dict[str, _F64]
    units: dict[str, str]

    def __repr__(self) -> str:
        return (
            f"RequirementCurve({self.sun_azimuths.size} azimuths x {self.angles.size} angles x "
            f"{self.reflectivities.size} sails; columns: {', '.join(list(self.columns)[:5])}, ...)"
        )

    def __getitem__(self, name: str) -> _F64:
        """The column ``name``, shaped (n_az, n_angles, n_sails)."""
        return self.columns[name]

    def write_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write one line per point (a comment line, then the header with units)."""
        az = np.broadcast_to(self.sun_azimuths[:, None, None], self.columns["area_to_mass"].shape)
        return _write_csv(
            path,
            {"sun_azimuth": np.ascontiguousarray(az), **self.columns},
            {"sun_azimuth": "rad", **self.units},
            f"sailform {_native.version()}: required sail A/m0 against the Sun-normal angle "
            "(fixed Sun; sun_azimuth [rad] is the direction of its in-plane part from the node)",
        )


def required_area_vs_sun_angle(
    scenario: ScenarioLike | None = None,
    angles: npt.ArrayLike | None = None,
    sun_azimuths: npt.ArrayLike = (0.0, 0.5 * math.pi),
    reflectivities: Sequence[float] = (0.0, 0.9),
    *,
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    normal_azimuths: int | None = None,
    max_tilt: float | None = None,
    threads: int = 0,
) -> RequirementCurve:
    """The required sail A/m0 [m^2/kg] of a fixed orbit against the Sun-normal angle.

    The Sun is fixed at each angle from the deputy's orbit normal, its in-plane part pointing
    at each of ``sun_azimuths`` from the ascending node (0: along the node line, the paper's
    A; pi/2: the paper's B).

    Parameters
    ----------
    scenario : Scenario, dict, str or path, optional
        The formation (default the paper's case; its own Sun is not used).
    angles : array_like, optional
        Sun-normal angles [rad] (default 0 to 60 deg in 2.5 deg steps).
    sun_azimuths : array_like
        Directions of the Sun's in-plane component from the node [rad].
    reflectivities, tolerance, bins, tilts, normal_azimuths, max_tilt, threads
        As :func:`required_area_map`.
    """
    sc = as_scenario(scenario) if scenario is not None else paper_scenario()
    a = _axis("angles", np.radians(np.arange(0.0, 60.01, 2.5)) if angles is None else angles)
    az = _axis("sun_azimuths", sun_azimuths)
    e = _reflectivities(reflectivities)
    lp = _settings(tolerance, bins, tilts, normal_azimuths, max_tilt)
    if not (isinstance(threads, int) and threads >= 0):
        raise ValueError(f"`threads` = {threads} is invalid: must be an integer >= 0")
    text = sc.to_json()
    names: list[str] = []
    parts = []
    for phi in az:
        names, values = _native.requirement_curve(
            text, a.tolist(), float(phi), e.tolist(), threads=threads, **lp
        )
        parts.append(values)
    return RequirementCurve(
        angles=a,
        sun_azimuths=az,
        reflectivities=e,
        columns=_table(names, np.concatenate(parts), (az.size, a.size, e.size)),
        units=_units(names),
    )


@dataclass(frozen=True)
class RequirementGrid:
    """The requirement over a sweep grid of scenarios (SI units, radians).

    Attributes
    ----------
    axes : dict of str to numpy.ndarray
        The grid's axes, in their own units (``dinc_deg`` in deg, ``radius_m`` in m, ...).
    reflectivities : numpy.ndarray
        Sail reflectivities [-], shape (n_sails,).
    columns : dict of str to numpy.ndarray
        As :class:`RequirementMap`'s, shaped (*axis sizes, n_sails) (``day`` is NaN).
    units : dict of str to str
        The unit of each column.
    """

    axes: dict[str, _F64]
    reflectivities: _F64
    columns: dict[str, _F64]
    units: dict[str, str]

    def __repr__(self) -> str:
        axes = " x ".join(f"{k} ({v.size})" for k, v in self.axes.items())
        return f"RequirementGrid({axes} x {self.reflectivities.size} sails)"

    def __getitem__(self, name: str) -> _F64:
        """The column ``name``, shaped (*axis sizes, n_sails)."""
        return self.columns[name]


def required_area_sweep(
    grid: Mapping[str, npt.ArrayLike],
    base: ScenarioLike | None = None,
    reflectivities: Sequence[float] = (0.0, 0.9),
    *,
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    normal_azimuths: int | None = None,
    max_tilt: float | None = None,
    threads: int = 0,
) -> RequirementGrid:
    """The required sail A/m0 [m^2/kg] of every scenario of a sweep grid, as
    :func:`required_area_to_mass` (one LP each, no propagation, in parallel).

    Parameters
    ----------
    grid : mapping of str to array_like
        Axes over the base scenario's fields, as :func:`sailform.sweep` takes them (e.g.
        ``{"dinc_deg": [...], "sun.longitude_deg": [...]}``), the last varying fastest.
    base : Scenario, dict, str or path, optional
        The base scenario (default the paper's case).
    reflectivities, tolerance, bins, tilts, normal_azimuths, max_tilt, threads
        As :func:`required_area_map`.
    """
    from .sweeps import _clear_from_13a, _grid_axes

    axes = _grid_axes(grid)
    sc = as_scenario(base) if base is not None else paper_scenario()
    e = _reflectivities(reflectivities)
    lp = _settings(tolerance, bins, tilts, normal_azimuths, max_tilt)
    if not (isinstance(threads, int) and threads >= 0):
        raise ValueError(f"`threads` = {threads} is invalid: must be an integer >= 0")
    doc = {
        "base": _clear_from_13a(sc.data, list(axes)),
        "axes": [{"field": name, "values": arr.tolist()} for name, arr in axes.items()],
    }
    names, values = _native.requirement_grid(json.dumps(doc), e.tolist(), threads=threads, **lp)
    shape = (*(a.size for a in axes.values()), e.size)
    return RequirementGrid(
        axes=axes, reflectivities=e, columns=_table(names, values, shape), units=_units(names)
    )
