"""Typed results: the design report and the simulated runs, holding numpy arrays.

Everything is in SI units and radians. Relative positions are the deputy's position relative
to the chief, resolved in the chief's orbital frame (OSC): component 0 is X1 (transverse,
"along-track"), 1 is X2 (orbit normal, "cross-track"), 2 is X3 (radial), in metres. Two views
are kept side by side (METHOD.md, point 4):

- **equal time** (``rel_equal_time``): the deputy at the chief's time, the physical separation;
- **equal u** (``rel_equal_u``): the deputy when its own argument of latitude equals the
  chief's, which is what the paper plots.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import _native
from .averaged import ElementDrift, _float

__all__ = [
    "DesignReport",
    "DesignWarning",
    "Run",
    "SimulationResult",
    "View",
    "COLUMNS",
    "COLUMN_UNITS",
]

COLUMNS: tuple[str, ...] = tuple(_native.columns())
"""Names of the trajectory columns (:attr:`Run.data`)."""
COLUMN_UNITS: tuple[str, ...] = tuple(_native.column_units())
"""Units of :data:`COLUMNS` ("-" for dimensionless)."""

View = Literal["equal_time", "equal_u"]
"""Which comparison of the two satellites: at equal time or at equal argument of latitude."""

_F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class DesignWarning:
    """A warning of the design report.

    Attributes
    ----------
    code : str
        Stable machine-readable code, e.g. ``sun_in_orbit_plane``.
    severity : str
        ``fatal`` (the design cannot work), ``approximate`` or ``info``.
    message : str
        What is wrong, with the numbers, and what to change.
    """

    code: str
    severity: str
    message: str


@dataclass(frozen=True)
class DesignReport:
    """The paper's design (sec. 4) at the design instant.

    Attributes
    ----------
    feasible : bool
        Whether the design can work (no fatal warning).
    required_area_to_mass : float
        Required effective area-to-mass ratio A cos(beta) / m0 [m^2/kg].
    sail_acceleration : float
        Sail acceleration when on, P A cos(beta) / m0 [m/s^2].
    on_arc : tuple of float
        The on-arc (u1, u2) in the deputy's argument of latitude [rad], in its representation.
    sign_test : float
        The paper's sign-rule expression [m^3/s^2]: negative puts the sail on u in [0, pi].
    sun_longitude : float
        Sun ecliptic longitude th at the design instant [rad].
    sun_normal_angle : float
        Angle between the Sun direction and the deputy's orbit normal [rad] (0 or pi when
        (13a-b) hold).
    shadow_free : bool
        Whether the deputy's orbit is free of Earth's cylindrical shadow now.
    sail_suffices : bool or None
        Whether the sail's actual A/m0 suffices, if it was given.
    cos_beta : float or None
        cos(beta) realising the design with the actual sail, if it suffices.
    drift_no_sail, drift_sail, drift_with_sail : ElementDrift
        Averaged per-revolution drifts: differential J2 alone, the sail alone, and both.
    warnings : tuple of DesignWarning
        Fatal ones first.
    conditions : Mapping
        The orbit conditions (13a-b) and the Sun geometry, as the core reports them [rad].
    raw : Mapping
        The whole report as the core's JSON object.
    """

    feasible: bool
    required_area_to_mass: float
    sail_acceleration: float
    on_arc: tuple[float, float]
    sign_test: float
    sun_longitude: float
    sun_normal_angle: float
    shadow_free: bool
    sail_suffices: bool | None
    cos_beta: float | None
    drift_no_sail: ElementDrift
    drift_sail: ElementDrift
    drift_with_sail: ElementDrift
    warnings: tuple[DesignWarning, ...]
    conditions: Mapping[str, Any] = field(repr=False)
    raw: Mapping[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> DesignReport:
        """From the core's JSON object."""
        c = d["conditions"]
        return cls(
            feasible=bool(d["feasible"]),
            required_area_to_mass=_float(d["required_area_to_mass"]),
            sail_acceleration=_float(d["sail_acceleration"]),
            on_arc=(_float(d["on_arc"][0]), _float(d["on_arc"][1])),
            sign_test=_float(d["sign_test"]),
            sun_longitude=_float(c["sun_longitude"]),
            sun_normal_angle=_float(c["sun_normal_angle"]),
            shadow_free=bool(d["shadow_free"]),
            sail_suffices=d["sail_suffices"],
            cos_beta=None if d["cos_beta"] is None else float(d["cos_beta"]),
            drift_no_sail=ElementDrift.from_dict(d["drift_no_sail"]),
            drift_sail=ElementDrift.from_dict(d["drift_sail"]),
            drift_with_sail=ElementDrift.from_dict(d["drift_with_sail"]),
            warnings=tuple(DesignWarning(**w) for w in d["warnings"]),
            conditions=MappingProxyType(dict(c)),
            raw=MappingProxyType(dict(d)),
        )

    @property
    def sun_off_normal(self) -> float:
        """Angle between the Sun and the orbit normal's line [rad]: 0 when S is along +-X2."""
        return min(self.sun_normal_angle, math.pi - self.sun_normal_angle)

    @property
    def fatal(self) -> tuple[DesignWarning, ...]:
        """The fatal warnings: why the design cannot work (empty when feasible)."""
        return tuple(w for w in self.warnings if w.severity == "fatal")


def _check_view(view: str) -> str:
    if view not in ("equal_time", "equal_u"):
        raise ValueError(f"view must be 'equal_time' or 'equal_u', got {view!r}")
    return view


def _col(data: _F64, name: str, width: int = 1) -> _F64:
    j = COLUMNS.index(name)
    view = data[:, j : j + width]
    return view[:, 0] if width == 1 else view


@dataclass(frozen=True)
class Run:
    """One simulated strategy: time series (read-only numpy views of :attr:`data`) and metrics.

    Arrays have one row per sample of the chief's argument of latitude (``samples_per_rev``
    per revolution, node passages included); with ``keep_trajectory=False`` they have zero
    rows. Samples the run could not fill are NaN.

    Attributes
    ----------
    strategy : str
        ``no_sail``, ``kept`` (the design at t = 0, kept), ``retargeted`` (re-run at every
        node passage of the deputy), or the closed loop: ``maintain``, or ``maintain_black``
        and ``maintain_reflective`` when the scenario's ``maintain.sails`` lists them.
    t : numpy.ndarray
        Chief time [s], shape (n,).
    u_chief : numpy.ndarray
        The chief's argument of latitude [rad] (unwrapped), shape (n,).
    rel_equal_time : numpy.ndarray
        Deputy relative to chief at equal time, chief OSC (X1, X2, X3) [m], shape (n, 3).
    rel_equal_u : numpy.ndarray
        Deputy relative to chief at equal argument of latitude [m], shape (n, 3).
    t_deputy_equal_u : numpy.ndarray
        The deputy's time when its u equals the chief's [s], shape (n,).
    sail_accel : numpy.ndarray
        Sail acceleration in the deputy's OSC frame (X1, X2, X3) [m/s^2], shape (n, 3).
    sail_accel_norm : numpy.ndarray
        Its magnitude [m/s^2], shape (n,).
    sail_accel_along_sun : numpy.ndarray
        Its component along the Sun direction [m/s^2] (negative = away from the Sun, the
        paper's Fig. 7), shape (n,).
    illumination : numpy.ndarray
        The deputy's illumination factor in [0, 1] under the scenario's shadow model, (n,).
    sun_normal_angle : numpy.ndarray
        Angle between the Sun and the deputy's orbit normal [rad], shape (n,).
    d_elements : numpy.ndarray
        Deputy minus chief osculating (Omega [rad], i [rad], p [m], q, k) at equal u, (n, 5).
    data : numpy.ndarray
        All columns (:data:`COLUMNS`, units :data:`COLUMN_UNITS`), shape (n, len(COLUMNS)),
        float64. Beside the paper's axes it holds, at equal time, the absolute epoch
        (``jd_tt``), both satellites' ECI states and the deputy's RTN state: see
        :attr:`chief_state`, :attr:`deputy_state`, :attr:`rel_rtn`, :attr:`rel_rtn_velocity`.
    metrics : Mapping
        Drift metrics per view (``equal_time``, ``equal_u``: node-passage positions [m], mean
        change per period [m/rev], range [m], largest separation and deviation [m]), node drift
        integrated and predicted [rad/rev], eclipse statistics, integrator counters.
    design : DesignReport or None
        The design at t = 0 (None without a sail).
    design_events : tuple of Mapping
        Every run of the design (t [s], feasible, required_area_to_mass [m^2/kg],
        on_arc_start [rad], sun_normal_angle [rad]).
    wall_time : float
        Wall-clock time of the run [s].
    plan_events : tuple of Mapping
        The closed loop's re-plans, one per revolution of the deputy (empty for the other
        strategies): t [s], error, target, achieved, residual_m [m] (per element Omega, i, a,
        q, k), duty [-], mean_effective_area_to_mass [m^2/kg], shadow_fraction [-],
        sun_normal_angle [rad], limits (texts) and arcs (the flown profile: u_start, u_end
        [rad] in the deputy's u, area_to_mass [m^2/kg], attitude). See :func:`sailform.maintain`
        for these as arrays.
    """

    strategy: str
    t: _F64 = field(repr=False)
    u_chief: _F64 = field(repr=False)
    rel_equal_time: _F64 = field(repr=False)
    rel_equal_u: _F64 = field(repr=False)
    t_deputy_equal_u: _F64 = field(repr=False)
    sail_accel: _F64 = field(repr=False)
    sail_accel_norm: _F64 = field(repr=False)
    sail_accel_along_sun: _F64 = field(repr=False)
    illumination: _F64 = field(repr=False)
    sun_normal_angle: _F64 = field(repr=False)
    d_elements: _F64 = field(repr=False)
    data: _F64 = field(repr=False)
    metrics: Mapping[str, Any] = field(repr=False)
    design: DesignReport | None = field(repr=False)
    design_events: tuple[Mapping[str, Any], ...] = field(repr=False)
    wall_time: float
    plan_events: tuple[Mapping[str, Any], ...] = field(default=(), repr=False)

    @classmethod
    def from_native(cls, run: Mapping[str, Any], data: _F64 | None) -> Run:
        """From the core's JSON object of a run and its (n, len(COLUMNS)) array (None: not
        kept)."""
        if data is None:
            data = np.empty((0, len(COLUMNS)), dtype=np.float64)
        data.flags.writeable = False
        design = run.get("design")
        return cls(
            strategy=str(run["strategy"]),
            t=_col(data, "t"),
            u_chief=_col(data, "u_chief"),
            rel_equal_time=_col(data, "rel_equal_time_x1", 3),
            rel_equal_u=_col(data, "rel_equal_u_x1", 3),
            t_deputy_equal_u=_col(data, "t_deputy_equal_u"),
            sail_accel=_col(data, "sail_accel_x1", 3),
            sail_accel_norm=_col(data, "sail_accel_norm"),
            sail_accel_along_sun=_col(data, "sail_accel_along_sun"),
            illumination=_col(data, "illumination"),
            sun_normal_angle=_col(data, "sun_normal_angle"),
            d_elements=_col(data, "d_raan", 5),
            data=data,
            metrics=MappingProxyType(dict(run["metrics"])),
            design=None if design is None else DesignReport.from_dict(design),
            design_events=tuple(MappingProxyType(dict(e)) for e in run["design_events"]),
            wall_time=float(run["wall_time"]),
            plan_events=tuple(MappingProxyType(dict(e)) for e in run.get("plan_events", [])),
        )

    @property
    def jd_tt(self) -> _F64:
        """Julian date (TT) of each sample, shape (n,); NaN when the scenario's Sun model has
        no absolute date (the paper's fixed Sun). See :attr:`SimulationResult.epoch_jd`."""
        return _col(self.data, "jd_tt")

    @property
    def chief_state(self) -> _F64:
        """The chief's inertial (ECI) state, x, y, z [m], vx, vy, vz [m/s], shape (n, 6).

        The frame is sailform's ECI (z along the J2 axis; with the analytic Sun, EME2000: see
        :mod:`sailform.oem`)."""
        return _col(self.data, "chief_x", 6)

    @property
    def deputy_state(self) -> _F64:
        """The deputy's ECI state at the chief's time (equal time) [m, m/s], shape (n, 6)."""
        return _col(self.data, "deputy_x", 6)

    @property
    def rel_rtn(self) -> _F64:
        """The deputy's position relative to the chief in the chief's RTN frame [m], (n, 3).

        R radial, T transverse, N orbit normal (CCSDS's RTN; Vallado's RSW/RIC). It is the
        equal-time view in the paper's axes reordered: R = X3, T = X1, N = X2."""
        return _col(self.data, "rel_rtn_r", 3)

    @property
    def rel_rtn_velocity(self) -> _F64:
        """The deputy's velocity relative to the chief in RTN [m/s], shape (n, 3): the time
        derivative of :attr:`rel_rtn` in the rotating frame, C (v_d - v_c) - omega x rho with
        omega = |h| / |r|^2 about N (Vallado, sec. 6.8)."""
        return _col(self.data, "rel_rtn_vr", 3)

    def rel(self, view: View) -> _F64:
        """Relative position (X1, X2, X3) [m] in the given view, shape (n, 3)."""
        return self.rel_equal_time if _check_view(view) == "equal_time" else self.rel_equal_u

    def node_positions(self, view: View) -> _F64:
        """Relative position [m] at each of the chief's node passages, shape (revs + 1, 3)."""
        _check_view(view)
        return np.array(self.metrics[view]["node_positions"], dtype=np.float64).reshape(-1, 3)

    def drift_per_period(self, view: View) -> _F64:
        """Mean change of the relative position per period, (last - first node) / revs [m/rev].

        Shape (3,): along-track X1, cross-track X2, radial X3.
        """
        _check_view(view)
        return np.array(self.metrics[view]["mean_change_per_period"], dtype=np.float64)

    def drift_total(self, view: View) -> _F64:
        """Change of the relative position from the first to the last node passage [m], (3,)."""
        nodes = self.node_positions(view)
        if len(nodes) < 2:
            return np.full(3, np.nan)
        out: _F64 = nodes[-1] - nodes[0]
        return out

    def max_deviation(self, view: View) -> float:
        """Largest |rel(u) - rel(u - 2 pi n)|: deviation from the first revolution [m]."""
        _check_view(view)
        return _float(self.metrics[view]["max_deviation"])

    def deviation(self, view: View, samples_per_rev: int) -> _F64:
        """rel(u) - rel(u - 2 pi n): each sample minus the same u of the first revolution [m].

        Parameters
        ----------
        view : {"equal_time", "equal_u"}
            Which comparison.
        samples_per_rev : int
            Samples per revolution of the run (:attr:`SimulationResult.samples_per_rev`).

        Returns
        -------
        numpy.ndarray
            Shape (n, 3); zero over the first revolution.
        """
        rel = self.rel(view)
        idx = np.arange(len(rel)) % samples_per_rev
        out: _F64 = rel - rel[idx]
        return out


@dataclass(frozen=True)
class SimulationResult:
    """Every strategy of one scenario, simulated on the same chief.

    Attributes
    ----------
    name : str
        The scenario's name.
    runs : Mapping[str, Run]
        Runs by strategy label, in the scenario's order.
    comparison : Mapping
        ``j2_raan_ratio``: integrated / averaged differential node drift without the sail
        (within O(J2) of 1); ``sail_raan_ratio``: for each sail run, (its node drift - the
        no-sail node drift) / the averaged sail drift; ``first_worse_than_no_sail``: for each
        sail run, the first time [s] it deviates more than no sail over a revolution.
    formation : Mapping
        The resolved formation (SI units, radians), as the core used it.
    samples_per_rev : int
        Samples per revolution of the chief's u.
    period : float
        Keplerian period of the chief's initial osculating orbit [s].
    """

    name: str
    runs: Mapping[str, Run]
    comparison: Mapping[str, Any] = field(repr=False)
    formation: Mapping[str, Any] = field(repr=False)
    samples_per_rev: int
    period: float

    @property
    def epoch_jd(self) -> float | None:
        """Julian date (TT) of t = 0 when the scenario's Sun is the analytic (dated) model,
        else None (the paper's fixed Sun has no date)."""
        sun = self.formation["env"]["sun"]
        return float(sun["epoch_jd"]) if sun.get("kind") == "analytic" else None

    @classmethod
    def from_native(cls, text: str, arrays: list[_F64]) -> SimulationResult:
        """From :func:`sailform._native.simulate`'s JSON text and arrays."""
        d = json.loads(text)
        runs_json = d["runs"]
        kept = len(arrays) == len(runs_json)
        runs = {
            r["strategy"]: Run.from_native(r, arrays[j] if kept else None)
            for j, r in enumerate(runs_json)
        }
        formation = d["formation"]
        chief = formation["chief"]
        a = chief["p"] / (1.0 - chief["q"] ** 2 - chief["k"] ** 2)
        period = 2.0 * math.pi * math.sqrt(a**3 / formation["env"]["body"]["mu"])
        comparison = {
            "j2_raan_ratio": d["comparison"]["j2_raan_ratio"],
            "sail_raan_ratio": dict(d["comparison"]["sail_raan_ratio"]),
            "first_worse_than_no_sail": dict(d["comparison"]["first_worse_than_no_sail"]),
        }
        return cls(
            name=str(d["name"]),
            runs=MappingProxyType(runs),
            comparison=MappingProxyType(comparison),
            formation=MappingProxyType(formation),
            samples_per_rev=int(formation["samples_per_rev"]),
            period=period,
        )
