"""Typed results: the design report and the simulated runs, holding numpy arrays.

Everything is in SI units and radians. Relative positions are the deputy's position relative
to the chief, resolved in the chief's orbital frame (OSC): component 0 is X1 (transverse,
"along-track"), 1 is X2 (orbit normal, "cross-track"), 2 is X3 (radial), in metres. Two views
are kept side by side (docs/method.md, sec. 6.5):

- **equal time** (``rel_equal_time``): the deputy at the chief's time, the physical separation;
- **equal u** (``rel_equal_u``): the deputy when its own argument of latitude equals the
  chief's, which is what the paper plots.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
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
    "IntegratorStats",
    "ViewMetrics",
    "RunMetrics",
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

    def __repr__(self) -> str:
        u1, u2 = (math.degrees(x) % 360.0 for x in self.on_arc)
        u2 = u2 if u2 > u1 else u2 + 360.0
        head = "feasible" if self.feasible else "INFEASIBLE"
        text = (
            f"DesignReport({head}: A cos(beta)/m0 = {self.required_area_to_mass:.4g} m^2/kg, "
            f"sail on for u in [{u1:.0f}, {u2:.0f}] deg, Sun "
            f"{math.degrees(self.sun_off_normal):.3g} deg off the orbit normal"
        )
        if self.warnings:
            text += f", {len(self.warnings)} warning{'s' if len(self.warnings) > 1 else ''}"
            if self.fatal:
                text += f": {self.fatal[0].code}"
        return text + ")"

    @property
    def sun_off_normal(self) -> float:
        """Angle between the Sun and the orbit normal's line [rad]: 0 when S is along +-X2."""
        return min(self.sun_normal_angle, math.pi - self.sun_normal_angle)

    @property
    def fatal(self) -> tuple[DesignWarning, ...]:
        """The fatal warnings: why the design cannot work (empty when feasible)."""
        return tuple(w for w in self.warnings if w.severity == "fatal")


def _arr(x: Any, width: int) -> _F64:
    a = np.array(x if x is not None else (), dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != width:
        a = a.reshape(-1, width)
    a.flags.writeable = False
    return a


class _Raw:
    """Read access by key to the core's JSON object (``raw``), for code written against the
    dictionary form (``metrics["equal_time"]["max_deviation"]``; ``dict(metrics)``)."""

    raw: Mapping[str, Any]

    def __getitem__(self, key: str) -> Any:
        return self.raw[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.raw)

    def __len__(self) -> int:
        return len(self.raw)

    def keys(self) -> Any:
        return self.raw.keys()


@dataclass(frozen=True, eq=False)
class IntegratorStats(_Raw):
    """Counters of one satellite's integration.

    Attributes
    ----------
    n_evals : int
        Right-hand-side evaluations.
    n_accepted, n_rejected : int
        Accepted and rejected steps.
    """

    n_evals: int
    n_accepted: int
    n_rejected: int
    raw: Mapping[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> IntegratorStats:
        """From the core's JSON object."""
        return cls(
            n_evals=int(d.get("n_evals", 0)),
            n_accepted=int(d.get("n_accepted", 0)),
            n_rejected=int(d.get("n_rejected", 0)),
            raw=MappingProxyType(dict(d)),
        )


@dataclass(frozen=True, eq=False)
class ViewMetrics(_Raw):
    """Drift metrics of one view (equal time or equal u) of a run; positions are
    (X1 along-track, X2 cross-track, X3 radial) in the chief's orbital frame [m].

    Attributes
    ----------
    node_positions : numpy.ndarray
        Relative position at each of the chief's node passages [m], shape (revs + 1, 3).
    change_per_period : numpy.ndarray
        Its change over each period [m], shape (revs, 3).
    mean_change_per_period : numpy.ndarray
        (last - first node position) / revs [m/period], shape (3,).
    range : numpy.ndarray
        Max minus min of each component over the run [m], shape (3,).
    max_separation : float
        Largest separation |rel| [m].
    max_deviation : float
        Largest |rel(u) - rel(u - 2 pi n)|, the deviation from the first revolution [m].
    deviation_envelope : numpy.ndarray
        Per revolution from the second, the largest |component| of that deviation [m],
        shape (revs, 3).
    """

    node_positions: _F64 = field(repr=False)
    change_per_period: _F64 = field(repr=False)
    mean_change_per_period: _F64
    range: _F64
    max_separation: float
    max_deviation: float
    deviation_envelope: _F64 = field(repr=False)
    raw: Mapping[str, Any] = field(repr=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ViewMetrics:
        """From the core's JSON object."""
        return cls(
            node_positions=_arr(d.get("node_positions"), 3),
            change_per_period=_arr(d.get("change_per_period"), 3),
            mean_change_per_period=_arr(d.get("mean_change_per_period"), 3)[0]
            if d.get("mean_change_per_period")
            else _arr([np.nan] * 3, 3)[0],
            range=_arr(d.get("range") or [np.nan] * 3, 3)[0],
            max_separation=_float(d.get("max_separation")),
            max_deviation=_float(d.get("max_deviation")),
            deviation_envelope=_arr(d.get("deviation_envelope"), 3),
            raw=MappingProxyType(dict(d)),
        )


@dataclass(frozen=True, eq=False)
class RunMetrics(_Raw):
    """The metrics of one run, typed (SI units and radians). Indexing by key
    (``metrics["equal_time"]["max_deviation"]``) reads the core's JSON object, as before.

    Attributes
    ----------
    equal_time, equal_u : ViewMetrics
        Drift metrics of each view.
    revolutions : int
        Complete revolutions of the chief sampled.
    element_diffs_at_nodes : numpy.ndarray
        Deputy minus chief osculating (Omega [rad], i [rad], p [m], q, k) at each of the
        chief's node passages, equal u, shape (revs + 1, 5).
    element_diff_change_per_rev : numpy.ndarray
        Their mean change per revolution, shape (5,).
    raan_drift_per_rev : float
        Integrated differential node drift [rad/rev].
    raan_drift_predicted_per_rev : float
        The averaged theory's prediction of it for the design in force at t = 0 [rad/rev].
    first_eclipse : float or None
        First sampled time the deputy is in Earth's shadow (conical model) [s].
    eclipse_fraction : float
        Fraction of the samples in shadow (conical model) [-].
    chief_stats, deputy_stats : IntegratorStats
        Integrator counters.
    """

    equal_time: ViewMetrics
    equal_u: ViewMetrics
    revolutions: int
    element_diffs_at_nodes: _F64 = field(repr=False)
    element_diff_change_per_rev: _F64 = field(repr=False)
    raan_drift_per_rev: float = math.nan
    raan_drift_predicted_per_rev: float = math.nan
    first_eclipse: float | None = None
    eclipse_fraction: float = math.nan
    chief_stats: IntegratorStats | None = field(default=None, repr=False)
    deputy_stats: IntegratorStats | None = field(default=None, repr=False)
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> RunMetrics:
        """From the core's JSON object."""
        first = d.get("first_eclipse")
        return cls(
            equal_time=ViewMetrics.from_dict(d.get("equal_time", {})),
            equal_u=ViewMetrics.from_dict(d.get("equal_u", {})),
            revolutions=int(d.get("revolutions", 0)),
            element_diffs_at_nodes=_arr(d.get("element_diffs_at_nodes"), 5),
            element_diff_change_per_rev=_arr(d.get("element_diff_change_per_rev") or [], 1)[:, 0],
            raan_drift_per_rev=_float(d.get("raan_drift_per_rev")),
            raan_drift_predicted_per_rev=_float(d.get("raan_drift_predicted_per_rev")),
            first_eclipse=None if first is None else float(first),
            eclipse_fraction=_float(d.get("eclipse_fraction")),
            chief_stats=IntegratorStats.from_dict(d.get("chief_stats", {})),
            deputy_stats=IntegratorStats.from_dict(d.get("deputy_stats", {})),
            raw=MappingProxyType(dict(d)),
        )

    def view(self, view: View) -> ViewMetrics:
        """The metrics of one view."""
        return self.equal_time if _check_view(view) == "equal_time" else self.equal_u


def _check_view(view: str) -> str:
    if view not in ("equal_time", "equal_u"):
        raise ValueError(f"view must be 'equal_time' or 'equal_u', got {view!r}")
    return view


_COLUMN_INDEX: dict[str, int] = {name: j for j, name in enumerate(COLUMNS)}


def _col(data: _F64, name: str, width: int = 1) -> _F64:
    j = _COLUMN_INDEX[name]
    return data[:, j] if width == 1 else data[:, j : j + width]


def _attitude(history: Mapping[str, Any] | None) -> Mapping[str, _F64] | None:
    """The core's attitude history as read-only arrays (None when not recorded)."""
    if history is None:
        return None
    out: dict[str, _F64] = {}
    for key in ("t", "sun_angle", "slew_rate"):
        a = np.asarray([np.nan if v is None else v for v in history[key]], dtype=np.float64)
        a.flags.writeable = False
        out[key] = a
    return MappingProxyType(out)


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
    metrics : RunMetrics
        Drift metrics per view (``metrics.equal_time``, ``metrics.equal_u``: node-passage
        positions [m], mean change per period [m/period], range [m], largest separation and
        deviation [m]), node drift integrated and predicted [rad/rev], eclipse statistics,
        integrator counters; ``metrics["equal_time"]["max_deviation"]`` reads the same from
        the core's JSON object.
    samples_per_rev : int
        Samples per revolution of the chief's u (the scenario's ``simulation.samples_per_rev``).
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
        sun_normal_angle [rad], limits (each a ``code``, its numbers and its ``message``)
        and arcs (the flown profile: u_start, u_end [rad] in the deputy's u, area_to_mass
        [m^2/kg], attitude). See :func:`sailform.maintain`
        for these as arrays.
    attitude : Mapping of str to ndarray or None
        The sail normal's history when the run kept its trajectory and flew a sail, one row
        per edge of each piece of the flown profile (and halfway through each turn): ``t``
        [s], ``sun_angle`` (between the lit face's normal and the Sun [rad], pi/2 edge-on,
        NaN while the sail is off) and ``slew_rate`` (the normal's mean angular rate over the
        piece [rad/s]). Two rows share a time where the normal jumps (instantaneous slews).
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
    metrics: RunMetrics = field(repr=False)
    design: DesignReport | None = field(repr=False)
    design_events: tuple[Mapping[str, Any], ...] = field(repr=False)
    wall_time: float
    plan_events: tuple[Mapping[str, Any], ...] = field(default=(), repr=False)
    samples_per_rev: int = field(default=0, repr=False)
    attitude: Mapping[str, _F64] | None = field(default=None, repr=False)

    @classmethod
    def from_native(
        cls, run: Mapping[str, Any], data: _F64 | None, samples_per_rev: int = 0
    ) -> Run:
        """From the core's JSON object of a run and its (n, len(COLUMNS)) array (None: not
        kept), with the scenario's samples per revolution of the chief's u."""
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
            metrics=RunMetrics.from_dict(run["metrics"]),
            design=None if design is None else DesignReport.from_dict(design),
            design_events=tuple(MappingProxyType(dict(e)) for e in run["design_events"]),
            wall_time=float(run["wall_time"]),
            plan_events=tuple(MappingProxyType(dict(e)) for e in run.get("plan_events", [])),
            samples_per_rev=int(samples_per_rev),
            attitude=_attitude(run.get("attitude")),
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

    def _spr(self, samples_per_rev: int | None) -> int:
        spr = int(samples_per_rev or self.samples_per_rev)
        if spr <= 0:
            raise ValueError(
                f"samples_per_rev = {samples_per_rev!r} is invalid: give the scenario's "
                "samples per revolution (this run does not carry it)"
            )
        return spr

    def rel(self, view: View) -> _F64:
        """Relative position (X1, X2, X3) [m] in the given view, shape (n, 3)."""
        return self.rel_equal_time if _check_view(view) == "equal_time" else self.rel_equal_u

    def node_positions(self, view: View) -> _F64:
        """Relative position [m] at each of the chief's node passages, shape (revs + 1, 3)."""
        return np.array(self.metrics.view(view).node_positions)

    def drift_per_period(self, view: View) -> _F64:
        """Mean change of the relative position per period, (last - first node) / revs [m/rev].

        Shape (3,): along-track X1, cross-track X2, radial X3.
        """
        return np.array(self.metrics.view(view).mean_change_per_period)

    def drift_total(self, view: View) -> _F64:
        """Change of the relative position from the first to the last node passage [m], (3,)."""
        nodes = self.node_positions(view)
        if len(nodes) < 2:
            return np.full(3, np.nan)
        out: _F64 = nodes[-1] - nodes[0]
        return out

    def max_deviation(self, view: View) -> float:
        """Largest |rel(u) - rel(u - 2 pi n)|: deviation from the first revolution [m]."""
        return self.metrics.view(view).max_deviation

    def __repr__(self) -> str:
        et = self.drift_per_period("equal_time")[0]
        eu = self.drift_per_period("equal_u")[0]
        days = float(self.t[-1]) / 86400.0 if len(self.t) else math.nan
        return (
            f"Run({self.strategy!r}: {len(self.t)} samples over {days:.3g} days, "
            f"{self.metrics.revolutions} revolutions; along-track drift {eu:+.3g} m/period "
            f"at equal u, {et:+.3g} at equal time)"
        )

    def _repr_html_(self) -> str:
        import html

        rows = "".join(
            f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
            for k, v in self._summary().items()
        )
        return f"<b>Run {html.escape(self.strategy)}</b><table>{rows}</table>"

    def _summary(self) -> dict[str, str]:
        out = {"samples": f"{len(self.t)}", "revolutions": f"{self.metrics.revolutions}"}
        for view in ("equal_u", "equal_time"):
            d = self.drift_per_period(view)
            out[f"drift per period, {view.replace('_', ' ')} [m]"] = (
                f"along {d[0]:+.3g}, cross {d[1]:+.3g}, radial {d[2]:+.3g}"
            )
            out[f"max deviation, {view.replace('_', ' ')} [m]"] = f"{self.max_deviation(view):.4g}"
        if self.design is not None:
            out["design A cos(beta)/m0 [m^2/kg]"] = f"{self.design.required_area_to_mass:.4g}"
        out["wall time [ms]"] = f"{1e3 * self.wall_time:.3g}"
        return out

    def to_pandas(self) -> Any:
        """The time series as a ``pandas.DataFrame``, one row per sample, one column per
        trajectory column named with its unit (``t [s]``, ``rel_equal_time_x1 [m]``, ...; the
        names of :data:`COLUMNS` and units of :data:`COLUMN_UNITS`).

        pandas is optional (not a dependency of sailform): it is imported here, and an
        ``ImportError`` says how to install it.
        """
        import importlib

        try:
            pd = importlib.import_module("pandas")
        except ImportError as e:
            raise ImportError(
                "Run.to_pandas() needs pandas, which sailform does not install: pip install pandas"
            ) from e
        names = [f"{n} [{u}]" for n, u in zip(COLUMNS, COLUMN_UNITS, strict=True)]
        return pd.DataFrame(np.array(self.data), columns=names)

    def deviation(self, view: View, samples_per_rev: int | None = None) -> _F64:
        """rel(u) - rel(u - 2 pi n): each sample minus the same u of the first revolution [m].

        Parameters
        ----------
        view : {"equal_time", "equal_u"}
            Which comparison.
        samples_per_rev : int, optional
            Samples per revolution of the chief's u (default: the run's own,
            :attr:`samples_per_rev`).

        Returns
        -------
        numpy.ndarray
            Shape (n, 3); zero over the first revolution.
        """
        rel = self.rel(view)
        idx = np.arange(len(rel)) % self._spr(samples_per_rev)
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

    def __repr__(self) -> str:
        days = float(self.formation.get("duration", math.nan)) / 86400.0
        return (
            f"SimulationResult({self.name!r}: {', '.join(self.runs)} over {days:.3g} days, "
            f"{self.samples_per_rev} samples per revolution)"
        )

    def _repr_html_(self) -> str:
        import html

        parts = [f"<b>SimulationResult {html.escape(self.name)}</b>"]
        parts += [r._repr_html_() for r in self.runs.values()]
        return "".join(parts)

    @classmethod
    def from_native(cls, d: Mapping[str, Any], arrays: list[_F64]) -> SimulationResult:
        """From :func:`sailform._native.simulate`'s dict and arrays."""
        runs_json = d["runs"]
        kept = len(arrays) == len(runs_json)
        runs = {
            r["strategy"]: Run.from_native(
                r, arrays[j] if kept else None, int(d["formation"]["samples_per_rev"])
            )
            for j, r in enumerate(runs_json)
        }
        formation = d["formation"]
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
            period=float(d["period"]),
        )
