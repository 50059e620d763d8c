"""Keeping a formation for months: the strategies compared, on the equal-time separation.

:func:`maintain` simulates every strategy of a scenario (typically ``no_sail``, ``kept``,
``retargeted`` and the closed loop ``maintain``, flown with a black and a reflective sail, see
the scenario's ``[maintain]`` table) and turns each run into a :class:`StrategyOutcome`: the
per-revolution envelopes of the equal-time separation's deviation from the first revolution
(along-track X1, cross-track X2, radial X3), the sail's duty and attitude history, the time in
eclipse, and a verdict that states the measured numbers and never claims more than they show.

SI units and radians in every array; ``*_days`` arrays are in days, as labelled.
"""

from __future__ import annotations

import copy
import math
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from ._native import ControlError, IntegrationError
from .results import Run
from .scenario import Scenario, ScenarioLike, as_scenario
from .simulation import design, simulate

__all__ = ["MaintainResult", "SailHistory", "StrategyOutcome", "maintain", "format_length"]

_F64 = npt.NDArray[np.float64]
_DAY = 86400.0


def format_length(x: float) -> str:
    """A length [m] for people: ``31.2 m``, ``2.1 km``; ``nan`` stays ``nan m``."""
    if not math.isfinite(x):
        return f"{x} m"
    if abs(x) >= 1000.0:
        return f"{x / 1000.0:.1f} km"
    return f"{x:.1f} m"


def _empty(n: int = 0, width: int = 0) -> _F64:
    shape: tuple[int, ...] = (n,) if width == 0 else (n, width)
    return np.full(shape, np.nan, dtype=np.float64)


def _readonly(a: _F64) -> _F64:
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class SailHistory:
    """What the sail did, one row per (re)plan: per revolution of the deputy for the closed
    loop and the retargeted design, one row at t = 0 for the kept design, none without a sail.

    Attributes
    ----------
    t : numpy.ndarray
        Time of the plan, at the deputy's node passage [s], shape (n,).
    t_days : numpy.ndarray
        The same [days], shape (n,).
    duty : numpy.ndarray
        Fraction of the revolution with the sail on [-], shape (n,). For the paper's design:
        0.5 when feasible (the half-orbit), 0 when not.
    mean_effective_area_to_mass : numpy.ndarray
        Effective area-to-mass ratio A cos(beta) / m0 averaged over the revolution (zero while
        off) [m^2/kg], shape (n,).
    peak_effective_area_to_mass : numpy.ndarray
        Its largest value on any arc of the revolution [m^2/kg], shape (n,) (NaN: sail off).
    max_tilt : numpy.ndarray
        Largest angle beta between the sail normal and the Sun direction on the revolution's
        arcs [rad], from their attitudes, shape (n,) (NaN: sail off, or an attitude fixed in the
        orbital frame, whose beta depends on the orbit). For the paper's design,
        arccos(required / actual A/m0).
    sun_normal_angle : numpy.ndarray
        Angle between the Sun direction and the deputy's orbit normal [rad], shape (n,).
    shadow_fraction : numpy.ndarray
        Fraction of the revolution in shadow as the planner sees it [-], shape (n,) (NaN for
        the paper's design, which does not model shadow).
    residual_m : numpy.ndarray
        The planner's residual per element (Omega, i, a, q, k) in metres of relative position,
        shape (n, 5) (NaN for the paper's design).
    required_area_to_mass : numpy.ndarray
        The sail each row needed [m^2/kg], shape (n,): for the closed loop the smallest A/m0
        with which some profile on the revolution's own planner columns meets its target (the
        requirement LP; NaN when no sail of any size does with those normals), for the paper's
        design the A cos(beta)/m0 it requires (NaN when infeasible).
    limits : tuple of tuple of str
        The planner's explanations of its residual, per row (empty when it met its target).
    limit_codes : tuple of tuple of str
        Their machine-readable kinds, per row: the limit's ``code`` (for a missed target,
        ``missed:`` and the element), so that the same explanation counts once.
    along_track_in_revolution : numpy.ndarray
        For the closed loop, the along-track displacement [m] each plan gives the deputy within
        its own revolution beyond the averaged model's drift (where in the revolution its arcs
        change a and e; docs/method.md, sec. 8.2), shape (n,) (NaN for the paper's design).
    along_track_error : numpy.ndarray
        The loop's measured along-track error from its design at the plan [m], shape (n,)
        (NaN for the paper's design).
    a_error : numpy.ndarray
        The loop's measured differential mean a from its design at the plan [m], shape (n,)
        (NaN for the paper's design).
    """

    t: _F64 = field(repr=False)
    t_days: _F64 = field(repr=False)
    duty: _F64 = field(repr=False)
    mean_effective_area_to_mass: _F64 = field(repr=False)
    peak_effective_area_to_mass: _F64 = field(repr=False)
    max_tilt: _F64 = field(repr=False)
    sun_normal_angle: _F64 = field(repr=False)
    shadow_fraction: _F64 = field(repr=False)
    residual_m: _F64 = field(repr=False)
    required_area_to_mass: _F64 = field(repr=False)
    limits: tuple[tuple[str, ...], ...] = field(repr=False)
    limit_codes: tuple[tuple[str, ...], ...] = field(repr=False)
    along_track_in_revolution: _F64 = field(repr=False, default_factory=lambda: _empty())
    along_track_error: _F64 = field(repr=False, default_factory=lambda: _empty())
    a_error: _F64 = field(repr=False, default_factory=lambda: _empty())

    def __len__(self) -> int:
        return len(self.t)

    @classmethod
    def empty(cls) -> SailHistory:
        """No sail: no rows."""
        e = _empty()
        return cls._of(e, e, e, e, e, e, e, e, _empty(0, 5), e, (), ())

    @classmethod
    def _of(
        cls,
        t: Any,
        t_days: Any,
        duty: Any,
        mean: Any,
        peak: Any,
        tilt: Any,
        sun_normal_angle: Any,
        shadow_fraction: Any,
        residual_m: Any,
        required: Any,
        limits: tuple[tuple[str, ...], ...],
        limit_codes: tuple[tuple[str, ...], ...],
        in_revolution: Any = None,
        along_track: Any = None,
        a_error: Any = None,
    ) -> SailHistory:
        def arr(a: Any) -> _F64:
            return _readonly(np.array(a, dtype=np.float64))

        def opt(a: Any) -> _F64:
            return arr(_empty(len(t)) if a is None else a)

        return cls(
            t=arr(t),
            t_days=arr(t_days),
            duty=arr(duty),
            mean_effective_area_to_mass=arr(mean),
            peak_effective_area_to_mass=arr(peak),
            max_tilt=arr(tilt),
            sun_normal_angle=arr(sun_normal_angle),
            shadow_fraction=arr(shadow_fraction),
            residual_m=arr(residual_m),
            required_area_to_mass=arr(required),
            limits=limits,
            limit_codes=limit_codes,
            along_track_in_revolution=opt(in_revolution),
            along_track_error=opt(along_track),
            a_error=opt(a_error),
        )

    @classmethod
    def from_plan_events(cls, events: Sequence[Mapping[str, Any]]) -> SailHistory:
        """From the closed loop's plan events (:attr:`Run.plan_events`)."""
        n = len(events)
        peak = _empty(n)
        tilt = _empty(n)
        for j, e in enumerate(events):
            on = [a for a in e["arcs"] if float(a["area_to_mass"]) > 0.0]
            cos_b = [
                float(a["attitude"]["cos_beta"]) if "cos_beta" in a["attitude"] else math.nan
                for a in on
            ]
            if on:
                peak[j] = max(float(a["area_to_mass"]) * c for a, c in zip(on, cos_b, strict=True))
                tilt[j] = max(math.acos(min(1.0, max(-1.0, c))) for c in cos_b)
        t = np.array([float(e["t"]) for e in events], dtype=np.float64)
        return cls._of(
            t,
            t / _DAY,
            [float(e["duty"]) for e in events],
            [float(e["mean_effective_area_to_mass"]) for e in events],
            peak,
            tilt,
            [float(e["sun_normal_angle"]) for e in events],
            [float(e["shadow_fraction"]) for e in events],
            np.array([e["residual_m"] for e in events], dtype=np.float64).reshape(n, 5),
            [
                math.nan
                if e.get("required_area_to_mass") is None
                else float(e["required_area_to_mass"])
                for e in events
            ],
            tuple(tuple(str(x["message"]) for x in e["limits"]) for e in events),
            tuple(tuple(_limit_code(x) for x in e["limits"]) for e in events),
            in_revolution=[float(e.get("along_track_in_revolution", math.nan)) for e in events],
            along_track=[_error_of(e, None) for e in events],
            a_error=[_error_of(e, 2) for e in events],
        )

    @classmethod
    def from_design_events(
        cls, events: Sequence[Mapping[str, Any]], area_to_mass: float | None
    ) -> SailHistory:
        """From the paper's design runs (:attr:`Run.design_events`) and the actual A/m0
        [m^2/kg] (None: the design sizes the sail, so cos(beta) = 1)."""
        n = len(events)
        duty = _empty(n)
        mean = _empty(n)
        peak = _empty(n)
        tilt = _empty(n)
        for j, e in enumerate(events):
            req = float(e["required_area_to_mass"])
            ok = bool(e["feasible"]) and math.isfinite(req)
            duty[j] = 0.5 if ok else 0.0
            mean[j] = 0.5 * req if ok else 0.0
            if ok:
                peak[j] = req
                am = req if area_to_mass is None else area_to_mass
                tilt[j] = math.acos(min(1.0, req / am)) if am > 0 else math.nan
        t = np.array([float(e["t"]) for e in events], dtype=np.float64)
        return cls._of(
            t,
            t / _DAY,
            duty,
            mean,
            peak,
            tilt,
            [float(e["sun_normal_angle"]) for e in events],
            _empty(n),
            _empty(n, 5),
            peak,
            tuple(() for _ in events),
            tuple(() for _ in events),
        )


@dataclass(frozen=True)
class StrategyOutcome:
    """One strategy over the run, judged on the equal-time separation.

    Attributes
    ----------
    strategy : str
        The run's label (``no_sail``, ``kept``, ``retargeted``, ``maintain_black``, ...).
    ran : bool
        Whether it was simulated (the kept design is not when it is infeasible at t = 0; the
        verdict says why).
    t_rev : numpy.ndarray
        Start of each revolution of the chief from the second on [s], shape (m,).
    t_rev_days : numpy.ndarray
        The same [days], shape (m,).
    envelope : numpy.ndarray
        Per revolution, the largest |deviation| of the equal-time relative position from the
        same point of the first revolution, in (X1 along-track, X2 cross-track, X3 radial)
        [m], shape (m, 3).
    max_envelope : numpy.ndarray
        Its maximum over the run per component [m], shape (3,).
    max_deviation : float
        The largest component of the envelope over the run [m].
    limit_m : float
        The limit judged against [m].
    within_limit : bool
        Whether every component stayed within ``limit_m`` at every sample.
    first_exceeded : float or None
        First sampled time a component exceeded ``limit_m`` [s] (None: never).
    first_exceeded_days : float or None
        The same [days].
    duration : float
        The time simulated [s] (the last sample).
    history : SailHistory
        The sail's duty and attitude history.
    eclipse_fraction : float
        Fraction of the samples with the deputy in Earth's shadow (conical model, whatever
        the force model uses) [-].
    eclipse_per_rev : numpy.ndarray
        Per revolution (as ``t_rev``), the fraction of samples with illumination < 1 under the
        scenario's shadow model [-], shape (m,).
    mean_area_to_mass : float
        Mean over the history of the revolution-averaged effective A cos(beta) / m0
        [m^2/kg] (0 without a sail).
    max_area_to_mass : float
        The sail the run needed: the largest A/m0 any revolution needed [m^2/kg], up to the
        first exceedance when there was one (:attr:`SailHistory.required_area_to_mass`; 0
        without a sail). For the closed loop
        this is the requirement LP on each revolution's own planner columns, so a value above
        the sail's A/m0 says the sail was too small then, and NaN says that no revolution's
        target was within reach of a sail of any size with the planner's normals (a black sail
        off the orbit normal).
    reason : str
        Why it failed, when it did (the planner's explanation most often reported, or what the
        strategy leaves uncorrected); empty when it held.
    stopped : str
        Empty when the run reached the end; otherwise when and why it stopped early (e.g. the
        controller failed), and the arrays cover the run up to about one revolution before.
    verdict : str
        One line: ``held within 50 m for 30.0 days (max 31.2 m)`` or ``FAILED: exceeded 50 m
        at day 3.4; max 2.1 km; reason: ...``.
    wall_time : float
        Wall-clock time of the run [s].
    run : Run or None
        The simulated run (time series and metrics), if it ran.
    """

    strategy: str
    ran: bool
    t_rev: _F64 = field(repr=False)
    t_rev_days: _F64 = field(repr=False)
    envelope: _F64 = field(repr=False)
    max_envelope: _F64 = field(repr=False)
    max_deviation: float
    limit_m: float
    within_limit: bool
    first_exceeded: float | None
    first_exceeded_days: float | None
    duration: float
    history: SailHistory = field(repr=False)
    eclipse_fraction: float
    eclipse_per_rev: _F64 = field(repr=False)
    mean_area_to_mass: float
    max_area_to_mass: float
    reason: str
    stopped: str
    verdict: str
    wall_time: float
    run: Run | None = field(repr=False)

    def __repr__(self) -> str:
        return f"StrategyOutcome({self.strategy!r}: {self.verdict[:160]})"

    def summary(self) -> dict[str, Any]:
        """The scalars as a JSON-ready dictionary (lengths [m], times [s] and [days])."""
        return {
            "strategy": self.strategy,
            "ran": self.ran,
            "max_along_m": _json_float(self.max_envelope[0]),
            "max_cross_m": _json_float(self.max_envelope[1]),
            "max_radial_m": _json_float(self.max_envelope[2]),
            "max_deviation_m": _json_float(self.max_deviation),
            "limit_m": self.limit_m,
            "within_limit": self.within_limit,
            "first_exceeded_s": self.first_exceeded,
            "first_exceeded_days": self.first_exceeded_days,
            "duration_s": self.duration,
            "duration_days": self.duration / _DAY,
            "eclipse_fraction": _json_float(self.eclipse_fraction),
            "mean_area_to_mass": _json_float(self.mean_area_to_mass),
            "max_area_to_mass": _json_float(self.max_area_to_mass),
            "plans": len(self.history),
            "reason": self.reason,
            "stopped": self.stopped,
            "verdict": self.verdict,
            "wall_time_s": self.wall_time,
        }


def _json_float(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class MaintainResult:
    """Every strategy of a scenario compared on the equal-time separation.

    Attributes
    ----------
    name : str
        The scenario's name.
    limit_m : float
        The limit the verdicts judge against [m].
    duration : float
        The requested duration [s].
    samples_per_rev : int
        Samples per revolution of the chief's u.
    period : float
        Keplerian period of the chief's initial osculating orbit [s].
    outcomes : Mapping[str, StrategyOutcome]
        By run label, in the scenario's order (each holds its :class:`Run`).
    """

    name: str
    limit_m: float
    duration: float
    samples_per_rev: int
    period: float
    outcomes: Mapping[str, StrategyOutcome]

    @property
    def duration_days(self) -> float:
        """The requested duration [days]."""
        return self.duration / _DAY

    def __repr__(self) -> str:
        held = [k for k, o in self.outcomes.items() if o.within_limit]
        return (
            f"MaintainResult({self.name!r}, {self.duration_days:.3g} days, limit "
            f"{self.limit_m:g} m: {len(self.outcomes)} strategies, held by "
            f"{', '.join(held) or 'none'})"
        )

    def _repr_html_(self) -> str:
        import html

        return f"<pre>{html.escape(self.table())}</pre>"

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary: the scenario, the limit and each outcome's scalars."""
        return {
            "name": self.name,
            "limit_m": self.limit_m,
            "duration_s": self.duration,
            "duration_days": self.duration_days,
            "samples_per_rev": self.samples_per_rev,
            "period_s": self.period,
            "strategies": {k: o.summary() for k, o in self.outcomes.items()},
        }

    def table(self) -> str:
        """A plain-text table: strategy, max along/cross/radial [m], within the limit,
        eclipse fraction, the mean A cos(beta)/m0 flown and the largest A/m0 needed
        [m^2/kg], then each verdict."""
        head = (
            f"{'strategy':<20} {'along':>10} {'cross':>10} {'radial':>10} "
            f"{'within':>7} {'eclipse':>8} {'mean A/m':>9} {'max A/m':>8}"
        )
        lines = [head, "-" * len(head)]
        for label, o in self.outcomes.items():
            e = o.max_envelope
            if not o.ran:
                lines.append(f"{label:<20} {'not run':>10}")
                continue
            lines.append(
                f"{label:<20} {format_length(e[0]):>10} {format_length(e[1]):>10} "
                f"{format_length(e[2]):>10} {'yes' if o.within_limit else 'no':>7} "
                f"{o.eclipse_fraction:>8.3f} {o.mean_area_to_mass:>9.2f} "
                f"{o.max_area_to_mass:>8.2f}"
            )
        lines.append("")
        lines += [f"{label}: {o.verdict}" for label, o in self.outcomes.items()]
        return "\n".join(lines)

    def envelope_rows(self) -> tuple[list[str], list[list[float]]]:
        """The envelopes as CSV rows: header and one row per (strategy, revolution).

        Columns: strategy, t_s, t_days, along_m, cross_m, radial_m, eclipse_fraction.
        """
        header = ["strategy", "t_s", "t_days", "along_m", "cross_m", "radial_m", "eclipse"]
        rows: list[list[Any]] = []
        for label, o in self.outcomes.items():
            for j in range(len(o.t_rev)):
                rows.append(
                    [label, o.t_rev[j], o.t_rev_days[j], *o.envelope[j], o.eclipse_per_rev[j]]
                )
        return header, rows


def _error_of(event: Mapping[str, Any], element: int | None) -> float:
    """A plan event's measured error: the along-track one [m] (``element`` None) or that of
    the differential mean element of that index (2: a [m]); NaN when absent."""
    err = event.get("error")
    if not isinstance(err, Mapping):
        return math.nan
    if element is None:
        return float(err.get("along_track", math.nan))
    return float(err["elements"][element]) if "elements" in err else math.nan


def _limit_code(limit: Mapping[str, Any]) -> str:
    """A planner limit's kind: its ``code``, with the element for a missed target."""
    code = str(limit["code"])
    if "cause" in limit:
        return f"{code}:{limit['cause']}"
    return f"{code}:{limit['channel']}" if "channel" in limit else code


def _most_reported(
    history: SailHistory, until: float | None = None, prefix: str = "", since: float | None = None
) -> tuple[str, int, int]:
    """The planner's explanation reported in the most revolutions up to time ``until`` [s]
    (all when None; at least the first) and from ``since`` [s] (None: from the start), in its
    latest wording then, how many revolutions reported it and how many were counted; ("", 0,
    n) when there was none."""
    counts: Counter[str] = Counter()
    latest: dict[str, str] = {}
    n = len(history)
    if until is not None:
        n = max(1, int(np.searchsorted(history.t, until, side="right")))
    start = 0
    if since is not None:
        start = min(n - 1, int(np.searchsorted(history.t, since, side="left"))) if n else 0
    codes_in = history.limit_codes[start:n]
    texts_in = history.limits[start:n]
    n -= start
    for codes, texts in zip(codes_in, texts_in, strict=True):
        # Each kind once per revolution, in the order reported (ties go to the first seen).
        for key in dict.fromkeys(codes):
            if key.startswith(prefix):
                counts[key] += 1
        for key, t in zip(codes, texts, strict=True):
            latest[key] = t
    if not counts:
        return "", 0, n
    key, k = counts.most_common(1)[0]
    return latest[key], k, n


def _failure_reason(
    label: str,
    history: SailHistory,
    first: float | None = None,
    run: Run | None = None,
    max_tilt: float | None = None,
) -> str:
    """Why a run failed: the planner's explanation most often reported in the revolutions
    up to the first exceedance at ``first`` [s] (what went wrong then, not what the
    formation met later, after it had gone), with its numbers of the last of them; the
    revolutions whose sail normal sat at the tilt limit ``max_tilt`` [rad]; and the Sun
    geometry then."""
    return (
        _failure_cause(label, history, first)
        + _at_tilt_limit(history, first, max_tilt)
        + _geometry_then(history, first, run)
    )


def _at_tilt_limit(history: SailHistory, first: float | None, max_tilt: float | None) -> str:
    """How many revolutions up to ``first`` [s] tilted the sail normal to ``max_tilt`` [rad]."""
    if max_tilt is None or not math.isfinite(max_tilt) or len(history) == 0:
        return ""
    n = len(history)
    if first is not None:
        n = max(1, int(np.searchsorted(history.t, first, side="right")))
    tilt = history.max_tilt[:n]
    pinned = int(np.sum(np.isfinite(tilt) & (tilt >= max_tilt - math.radians(0.5))))
    if pinned == 0:
        return ""
    return (
        f"; the sail normal was tilted to its {math.degrees(max_tilt):g} deg limit "
        f"(maintain.max_tilt_deg) in {pinned} of {n} revolutions"
        + (" up to the first exceedance" if first is not None else "")
    )


def _geometry_then(history: SailHistory, first: float | None, run: Run | None = None) -> str:
    """The Sun-normal angle and the shadow at the first exceedance: from the plan of that
    revolution when the history has one per revolution, else (a kept design's history has
    one row, at t = 0; no sail has none) from the run's sample then."""
    if first is None:
        return ""
    angle = math.nan
    shadow = math.nan
    if len(history) > 1:
        j = max(0, int(np.searchsorted(history.t, first, side="right")) - 1)
        angle = float(history.sun_normal_angle[j])
        shadow = float(history.shadow_fraction[j])
    elif run is not None and len(run.t):
        k = min(len(run.t) - 1, int(np.searchsorted(run.t, first)))
        angle = float(run.sun_normal_angle[k])
    if not math.isfinite(angle):
        return ""
    out = f"; then the Sun was {math.degrees(angle):.1f} deg from the deputy's orbit normal"
    if math.isfinite(shadow):
        out += f" and {100.0 * shadow:.0f}% of the revolution in shadow"
    return out


#: How long before the first exceedance a plan's shortfall counts as its cause [s]: a miss of
#: 0.2 m of a per revolution drifts the deputy some 3 m along-track a day, so the shortfalls
#: that carry a formation past its limit happen within days of it; one a week earlier, made
#: up since, did not.
_CAUSE_WINDOW_S = 2.0 * _DAY
#: The share of the revolutions in that window whose shortfall makes it the cause.
_CAUSE_SHARE = 0.1


#: The in-revolution along-track displacement [m] that a verdict names: recurring every
#: revolution, 5 m carries the formation past a 50 m limit in ten revolutions.
_IN_REVOLUTION_M = 5.0
#: The share of the averaged model's along-track miss it must account for to be the cause.
_IN_REVOLUTION_SHARE = 0.5


@dataclass(frozen=True)
class _InRevolution:
    """The closed loop's in-revolution along-track displacement in the days before a failure:
    the largest (signed) [m], the share of the averaged model's along-track miss it accounts
    for [-], and the differential mean a then [m]."""

    largest: float
    explained: float
    a_error: float


def _in_revolution(history: SailHistory, first: float | None) -> _InRevolution | None:
    """The plans' along-track displacement within their own revolution over the cause window
    before ``first`` [s] (the whole run when None), against what the averaged model misses:
    per revolution, the measured change of the along-track error plus 3 pi times the
    differential mean a at its start (the averaged model's drift, docs/method.md sec. 8.2).
    None without those columns."""
    t = history.t
    n = len(t) if first is None else int(np.searchsorted(t, first, side="right"))
    start = 0 if first is None else int(np.searchsorted(t, first - _CAUSE_WINDOW_S, side="left"))
    d = history.along_track_in_revolution
    s = history.along_track_error
    a = history.a_error
    if len(d) != len(t) or n - start < 2:
        return None
    idx = np.arange(start, n - 1)
    d_w, s_w, a_w = d[idx], s[idx + 1] - s[idx], a[idx]
    ok = np.isfinite(d_w) & np.isfinite(s_w) & np.isfinite(a_w)
    if not ok.any():
        return None
    d_w, miss = d_w[ok], s_w[ok] + 3.0 * math.pi * a_w[ok]
    total = float(np.sum(miss * miss))
    rest = float(np.sum((miss - d_w) ** 2))
    explained = max(0.0, 1.0 - rest / total) if total > 0.0 else 0.0
    j = int(np.argmax(np.abs(d_w)))
    return _InRevolution(largest=float(d_w[j]), explained=explained, a_error=float(a[idx][ok][-1]))


def _failure_cause(label: str, history: SailHistory, first: float | None) -> str:
    # A plan that missed its target (a shortfall) in the days before the first exceedance
    # names the limit that set the failure; a closed loop whose plans met their targets then
    # says so; otherwise the explanation most often reported.
    days = _CAUSE_WINDOW_S / _DAY
    since = None if first is None else first - _CAUSE_WINDOW_S
    text, k, n = _most_reported(history, first, prefix="shortfall", since=since)
    # A shortfall sets the failure when it recurs: one revolution's miss of a metre drifts the
    # deputy a few metres before the loop makes it up, not the limit's tens.
    in_rev = _in_revolution(history, first) if label.startswith("maintain") else None
    if text and (first is None or k >= _CAUSE_SHARE * n):
        when = "" if first is None else f" in the {days:.0f} days before the first exceedance"
        out = f"{text} (the planner's explanation in {k} of {n} revolutions{when})"
        if in_rev is not None and abs(in_rev.largest) >= _IN_REVOLUTION_M:
            out += (
                f"; the plans' along-track displacement within their own revolution reached "
                f"{in_rev.largest:.1f} m, offset by the differential mean a "
                f"{in_rev.a_error:.2f} m off its design, which costs the sail every revolution"
            )
        return out
    if first is not None and label.startswith("maintain") and len(history) > 1:
        missed = (
            "no plan missed by more than 0.2 m per revolution"
            if not text
            else f"{k} of {n} plans missed by more than 0.2 m per revolution, too few to set it"
        )
        head = (
            f"the planner met its targets in the {days:.0f} days before the first exceedance "
            f"({missed})"
        )
        if (
            in_rev is not None
            and abs(in_rev.largest) >= _IN_REVOLUTION_M
            and in_rev.explained >= _IN_REVOLUTION_SHARE
        ):
            return (
                f"{head}: the along-track error grew from the sail's along-track displacement "
                f"within each revolution (up to {in_rev.largest:.1f} m per revolution then; it "
                f"accounts for {100.0 * in_rev.explained:.0f}% of the along-track change that "
                "the averaged model, -3 pi m per revolution per metre of mean a, does not "
                "explain): where in the revolution the arcs change a and e, not their net "
                "change, and not a limit of the sail"
            )
        return (
            f"{head}: the deviation grew from what the loop's first-order averaged model of "
            "the sail misses, not from a limit of the sail"
        )
    text, k, n = _most_reported(history, first)
    if text:
        when = "" if first is None else " up to the first exceedance"
        return f"{text} (the planner's explanation in {k} of {n} revolutions{when})"
    if label == "no_sail":
        return "no sail: the differential J2 drift is not corrected"
    if label == "kept":
        return (
            "the paper's design made at t = 0 is kept: nothing follows the Sun's and the node's "
            "motion, and it never targets the along-track drift"
        )
    if label == "retargeted":
        bad = int(np.sum(history.duty == 0.0))
        if bad == len(history) > 0:
            return (
                f"the paper's design was infeasible in all {bad} revolutions, so the sail "
                "stayed off (see the design report for the A/m0 it needs)"
            )
        return "the paper's design cancels the node drift only, not the along-track drift" + (
            f"; infeasible (sail off) in {bad} of {len(history)} revolutions" if bad else ""
        )
    return (
        "the planner reported no limit: what remains comes from the loop's tuning or from "
        "effects outside its averaged model"
    )


def _verdict(
    within: bool,
    limit_m: float,
    duration: float,
    max_dev: float,
    first: float | None,
    reason: str,
    stopped: str = "",
) -> str:
    if within and math.isfinite(max_dev) and not stopped:
        return (
            f"held within {limit_m:g} m for {duration / _DAY:.1f} days "
            f"(max {format_length(max_dev)})"
        )
    head = f"FAILED: {stopped}; until day {duration / _DAY:.1f}: " if stopped else "FAILED: "
    if within:
        return f"{head}held within {limit_m:g} m (max {format_length(max_dev)})"
    when = "" if first is None else f"exceeded {limit_m:g} m at day {first / _DAY:.1f}; "
    return f"{head}{when}max {format_length(max_dev)}; reason: {reason}"


def _outcome(
    run: Run,
    spr: int,
    limit_m: float,
    area_to_mass: float | None,
    stopped: str = "",
    max_tilt: float | None = None,
) -> StrategyOutcome:
    env = np.array(run.metrics["equal_time"]["deviation_envelope"], dtype=np.float64)
    env = env.reshape(-1, 3)
    m = len(env)
    rows = (np.arange(m) + 1) * spr
    t_rev = run.t[rows] if len(run.t) else _empty(m)
    finite = np.isfinite(run.t)
    duration = float(run.t[finite][-1]) if finite.any() else math.nan
    # Per revolution eclipse fraction from the illumination column.
    eclipse = _empty(m)
    lit = run.illumination
    for j in range(m):
        seg = lit[rows[j] : rows[j] + spr]
        seg = seg[np.isfinite(seg)]
        if len(seg):
            eclipse[j] = float(np.mean(seg < 1.0 - 1e-12))
    # First sample whose deviation from the first revolution exceeds the limit.
    dev = np.abs(run.deviation("equal_time", spr)) if len(run.t) else _empty(0, 3)
    over = np.nonzero(np.any(dev > limit_m, axis=1))[0]
    first = float(run.t[over[0]]) if len(over) else None
    max_env = np.max(env, axis=0) if m else _empty(3)
    max_dev = float(np.max(max_env)) if m else math.nan
    if run.plan_events:
        history = SailHistory.from_plan_events(run.plan_events)
    elif run.strategy == "no_sail":
        history = SailHistory.empty()
    else:
        history = SailHistory.from_design_events(run.design_events, area_to_mass)
    held = first is None and math.isfinite(max_dev)
    loop_tilt = max_tilt if run.plan_events else None
    reason = "" if held else _failure_reason(run.strategy, history, first, run, loop_tilt)
    within = held and not stopped
    mean_am = float(np.mean(history.mean_effective_area_to_mass)) if len(history) else 0.0
    # The largest sail any revolution needed: for the closed loop the requirement LP on its
    # own columns, for the paper's design its required A cos(beta)/m0.
    # Up to the first exceedance: what a loop far from its design asks afterwards is not a
    # sail anyone would fly.
    needed = history.required_area_to_mass
    if first is not None and len(needed):
        needed = needed[: max(1, int(np.searchsorted(history.t, first, side="right")))]
    if np.isfinite(needed).any():
        max_am = float(np.nanmax(needed))
    elif run.plan_events:
        # No revolution's target was within reach of any sail with these normals.
        max_am = math.nan
    else:
        max_am = 0.0
    return StrategyOutcome(
        strategy=run.strategy,
        ran=True,
        t_rev=_readonly(np.array(t_rev, dtype=np.float64)),
        t_rev_days=_readonly(np.array(t_rev, dtype=np.float64) / _DAY),
        envelope=_readonly(env),
        max_envelope=_readonly(np.array(max_env, dtype=np.float64)),
        max_deviation=max_dev,
        limit_m=limit_m,
        within_limit=within,
        first_exceeded=first,
        first_exceeded_days=None if first is None else first / _DAY,
        duration=duration,
        history=history,
        eclipse_fraction=float(run.metrics["eclipse_fraction"]),
        eclipse_per_rev=_readonly(eclipse),
        mean_area_to_mass=mean_am,
        max_area_to_mass=max_am,
        reason=reason,
        stopped=stopped,
        verdict=_verdict(held, limit_m, duration, max_dev, first, reason, stopped),
        wall_time=run.wall_time,
        run=run,
    )


def _not_run(
    label: str, limit_m: float, reason: str, *, stopped: str = "", verdict: str = ""
) -> StrategyOutcome:
    return StrategyOutcome(
        strategy=label,
        ran=False,
        t_rev=_readonly(_empty()),
        t_rev_days=_readonly(_empty()),
        envelope=_readonly(_empty(0, 3)),
        max_envelope=_readonly(_empty(3)),
        max_deviation=math.nan,
        limit_m=limit_m,
        within_limit=False,
        first_exceeded=None,
        first_exceeded_days=None,
        duration=0.0,
        history=SailHistory.empty(),
        eclipse_fraction=math.nan,
        eclipse_per_rev=_readonly(_empty()),
        mean_area_to_mass=math.nan,
        max_area_to_mass=math.nan,
        reason=reason,
        stopped=stopped,
        verdict=verdict or f"NOT RUN: {reason}",
        wall_time=0.0,
        run=None,
    )


def _positive(name: str, value: float, unit: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is invalid: must be a number [{unit}]") from None
    if not (math.isfinite(x) and x > 0.0):
        raise ValueError(f"{name} = {value!r} is invalid: must be finite and > 0 {unit}")
    return x


def maintain(
    scenario: ScenarioLike,
    *,
    days: float | None = None,
    progress: Callable[[float], object] | bool | None = None,
    limit_m: float = 50.0,
) -> MaintainResult:
    """Compare the strategies of a scenario on the equal-time separation over a long run.

    Every strategy of ``simulation.strategies`` is simulated (the closed loop once per sail of
    ``maintain.sails``), and each is judged on the deviation of the equal-time relative
    position from the same point of the first revolution: per revolution, the largest
    |component| along-track (X1), cross-track (X2) and radial (X3). A strategy holds when no
    component ever exceeds ``limit_m``; otherwise its verdict says when it first did, the
    largest deviation, and why (the planner's explanation most often reported, or what the
    strategy leaves uncorrected). A kept design that is infeasible at t = 0 is not run; its
    verdict gives the design's reason with the numbers.

    The runs share one propagation of the chief. If a run's integration fails, the runs are
    simulated apart so that the failure costs only that run, whose verdict starts with
    ``FAILED: the run stopped`` and the error.

    Parameters
    ----------
    scenario : Scenario, Mapping or path
        The scenario (e.g. ``scenarios/maintain-paper.toml``).
    days : float, optional
        Duration [days], overriding the scenario's.
    progress : callable, bool or None
        ``progress(fraction)`` with the fraction done in [0, 1], about once per revolution;
        an exception it raises stops the run (``KeyboardInterrupt`` included). ``True``
        draws a progress bar on stderr (for runs longer than a second).
    limit_m : float
        The limit on each component of the deviation [m] (default 50).

    Returns
    -------
    MaintainResult
        The outcomes by run label, and the simulation.

    Raises
    ------
    ValueError
        ``days`` or ``limit_m`` not finite and > 0 (naming the argument and value); a
        :class:`ScenarioError` (a ``ValueError``) for a bad scenario, naming the field.
    IntegrationError
        A ``RuntimeError`` when the integration fails.
    ControlError
        A ``RuntimeError`` when a controller cannot decide (its estimate or plan failed); like
        an integration failure, it stops only that run.
    """
    limit = _positive("limit_m", limit_m, "m")
    s = as_scenario(scenario)
    data = s.to_dict()
    if days is not None:
        d = _positive("days", days, "days")
        data["simulation"].update(duration_days=d, duration_periods=None, duration_s=None)
    listed = list(data["simulation"]["strategies"])
    if "kept" in listed:
        report = design(Scenario.from_dict(data))
        not_run = (
            ""
            if report.feasible
            else (
                "the paper's design at t = 0 is infeasible: "
                + ("; ".join(w.message for w in report.fatal) or "see the design report")
            )
        )
    else:
        not_run = ""
    if progress is True:
        from ._progress import ProgressBar

        bar: ProgressBar | None = ProgressBar(label="maintain")
    else:
        bar = None
    report_progress = bar if bar is not None else progress
    outcomes: dict[str, StrategyOutcome] = {}
    spr = int(data["simulation"]["samples_per_rev"])
    am = data["sail"]["area_to_mass"]
    area_to_mass = None if am is None else float(am)
    everything = Scenario.from_dict(data).resolve()
    resolved = everything["formation"]
    # The closed loop's tilt limit [rad], as the core resolved it.
    max_tilt = next(
        (
            float(r["strategy"]["maintain"]["planner"]["max_tilt"])
            for r in everything["runs"]
            if isinstance(r["strategy"], Mapping) and "maintain" in r["strategy"]
        ),
        None,
    )
    duration = float(resolved["duration"])
    period = float(everything["period"])
    runnable = [n for n in listed if not (n == "kept" and not_run)]
    if not_run:
        outcomes["kept"] = _not_run("kept", limit, not_run)
    together = copy.deepcopy(data)
    together["simulation"]["strategies"] = runnable
    try:
        try:
            # All runs in one simulation, sharing the chief's propagation. (The planner's
            # QP cannot stop a run: a revolution it cannot solve flies with the sail off.)
            result = simulate(together, progress=report_progress) if runnable else None
            runs = {} if result is None else dict(result.runs)
        except (IntegrationError, ControlError):
            # One run's integration failed: run them apart, so that it costs only itself.
            runs = {}
            for name in runnable:
                one = copy.deepcopy(data)
                one["simulation"]["strategies"] = [name]
                try:
                    runs.update(simulate(one).runs)
                except (IntegrationError, ControlError) as e:
                    labels = _labels(name, data)
                    for label in labels:
                        stopped = f"the run stopped ({e})"
                        outcomes[label] = _not_run(
                            label, limit, str(e), stopped=stopped, verdict=f"FAILED: {stopped}"
                        )
        for label, run in runs.items():
            outcomes[label] = _outcome(run, spr, limit, area_to_mass, max_tilt=max_tilt)
        if callable(report_progress):
            report_progress(1.0)
    finally:
        if bar is not None:
            bar.close()
    order = [label for name in listed for label in _labels(name, data)]
    return MaintainResult(
        name=str(data.get("name", "")),
        limit_m=limit,
        duration=duration,
        samples_per_rev=spr,
        period=period,
        outcomes=MappingProxyType({k: outcomes[k] for k in order if k in outcomes}),
    )


def _labels(name: str, data: Mapping[str, Any]) -> list[str]:
    """The run labels a strategy name gives: ``maintain_<sail>`` per sail of
    ``maintain.sails``, else the name."""
    sails = data.get("maintain", {}).get("sails") if name == "maintain" else None
    return [f"maintain_{sail}" for sail in sails] if sails else [name]
