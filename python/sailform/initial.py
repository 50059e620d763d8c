"""Starting a scenario from Cartesian states or from two-line element sets (TLEs).

A scenario file gives both satellites as the paper's osculating elements. These helpers turn
other starts into that form and return a :class:`~sailform.Scenario` with everything else (the
body, the sail, the duration, the integrator) taken from a base scenario:

- :func:`scenario_from_states`: ECI position [m] and velocity [m/s] of the chief and the deputy
  at t = 0, in sailform's inertial frame (EME2000 when the Sun is dated; see
  :mod:`sailform.oem`), converted with the same Cartesian-to-elements map the core uses.
- :func:`scenario_from_tle`: two TLEs, propagated with SGP4 (the ``sgp4`` package, the
  reference implementation of Vallado et al. 2006, "Revisiting Spacetrack Report #3") to a
  common epoch, converted from TEME to EME2000 (:func:`teme_to_eme2000`), then as above. The
  state SGP4 gives is its own osculating state in TEME; using it as the initial osculating
  state of sailform's J2 model starts both satellites where SGP4 puts them at the epoch (the two
  models then diverge: SGP4's mean elements carry drag and higher zonal terms, sailform's
  dynamics J2 and the sail only). The scenario's Sun becomes the analytic model at that epoch.

**TEME to EME2000** (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed.,
sec. 3.7, algorithm ``teme2eci``): r_EME2000 = P^T N^T R3(-Eq) r_TEME, with the IAU-1976
precession P (zeta, theta, z), the IAU-1980 nutation N from its four largest terms
(Meeus, *Astronomical Algorithms*, ch. 22: within 0.5" in longitude and 0.1" in obliquity) and
the equation of the equinoxes Eq = dpsi cos(eps_mean) (the geometric part, as TEME is defined).
The truncated nutation costs at most about 0.5" (17 m at 7000 km), far below the kilometre
errors of a TLE; the frame rates (about 1e-11 rad/s) are neglected for the velocity.

**Time.** TLE epochs are UTC; sailform works in TT = UTC + 32.184 s + the leap seconds
(TAI - UTC) of the table below (current since 2017-01-01; no new leap second has been
announced since).
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .elements import state_to_elements
from .scenario import Scenario, ScenarioLike, as_scenario

__all__ = [
    "scenario_from_states",
    "scenario_from_tle",
    "teme_to_eme2000",
    "tle_state",
    "utc_to_tt",
]

_F64 = npt.NDArray[np.float64]
_AS = math.pi / (180.0 * 3600.0)

# TAI - UTC [s] from each date on (IERS Bulletin C); 10 s from 1972-01-01.
_LEAP_SECONDS = (
    ((1972, 7, 1), 11), ((1973, 1, 1), 12), ((1974, 1, 1), 13), ((1975, 1, 1), 14),
    ((1976, 1, 1), 15), ((1977, 1, 1), 16), ((1978, 1, 1), 17), ((1979, 1, 1), 18),
    ((1980, 1, 1), 19), ((1981, 7, 1), 20), ((1982, 7, 1), 21), ((1983, 7, 1), 22),
    ((1985, 7, 1), 23), ((1988, 1, 1), 24), ((1990, 1, 1), 25), ((1991, 1, 1), 26),
    ((1992, 7, 1), 27), ((1993, 7, 1), 28), ((1994, 7, 1), 29), ((1996, 1, 1), 30),
    ((1997, 7, 1), 31), ((1999, 1, 1), 32), ((2006, 1, 1), 33), ((2009, 1, 1), 34),
    ((2012, 7, 1), 35), ((2015, 7, 1), 36), ((2017, 1, 1), 37),
)  # fmt: skip


def utc_to_tt(utc: _dt.datetime) -> _dt.datetime:
    """TT of a UTC instant (naive datetime): UTC + 32.184 s + (TAI - UTC).

    Raises
    ------
    ValueError
        Before 1972-01-01, where UTC had no whole-second offsets.
    """
    if utc < _dt.datetime(1972, 1, 1):
        raise ValueError(f"epoch {utc.isoformat()} is invalid: UTC before 1972 is not supported")
    tai_utc = 10
    for day, value in _LEAP_SECONDS:
        if utc >= _dt.datetime(*day):
            tai_utc = value
    return utc + _dt.timedelta(seconds=32.184 + tai_utc)


def _jd(when: _dt.datetime) -> float:
    return 2451545.0 + (when - _dt.datetime(2000, 1, 1, 12)).total_seconds() / 86400.0


def _rot1(a: float) -> _F64:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def _rot2(a: float) -> _F64:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def _rot3(a: float) -> _F64:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def teme_to_eme2000(
    r: Sequence[float] | npt.ArrayLike, v: Sequence[float] | npt.ArrayLike, jd_tt: float
) -> tuple[_F64, _F64]:
    """Rotate a TEME position and velocity (any length unit) to EME2000 at ``jd_tt``.

    Parameters
    ----------
    r, v : array_like
        Shape (3,) each, in TEME of the epoch.
    jd_tt : float
        The epoch as a Julian date in TT.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Position and velocity in EME2000, same units. See the module documentation.
    """
    t = (jd_tt - 2451545.0) / 36525.0
    zeta = (2306.2181 * t + 0.30188 * t**2 + 0.017998 * t**3) * _AS
    theta = (2004.3109 * t - 0.42665 * t**2 - 0.041833 * t**3) * _AS
    z = (2306.2181 * t + 1.09468 * t**2 + 0.018203 * t**3) * _AS
    prec = _rot3(-z) @ _rot2(theta) @ _rot3(-zeta)  # J2000 -> mean of date
    eps = (84381.448 - 46.8150 * t - 0.00059 * t**2 + 0.001813 * t**3) * _AS
    node = math.radians(125.04452 - 1934.136261 * t)
    sun = math.radians(280.4665 + 36000.7698 * t)
    moon = math.radians(218.3165 + 481267.8813 * t)
    dpsi = (
        -17.20 * math.sin(node)
        - 1.32 * math.sin(2 * sun)
        - 0.23 * math.sin(2 * moon)
        + 0.21 * math.sin(2 * node)
    ) * _AS
    deps = (
        9.20 * math.cos(node)
        + 0.57 * math.cos(2 * sun)
        + 0.10 * math.cos(2 * moon)
        - 0.09 * math.cos(2 * node)
    ) * _AS
    nut = _rot1(-(eps + deps)) @ _rot3(-dpsi) @ _rot1(eps)  # mean of date -> true of date
    eqe = _rot3(-dpsi * math.cos(eps))  # TEME -> true of date (frame rotation by -Eq)
    m = prec.T @ nut.T @ eqe
    return m @ np.asarray(r, dtype=np.float64), m @ np.asarray(v, dtype=np.float64)


def _parse_tle_epoch(line1: str) -> _dt.datetime:
    try:
        yy = int(line1[18:20])
        day = float(line1[20:32])
    except ValueError:
        raise ValueError(f"TLE line 1 {line1!r} is invalid: no epoch in columns 19-32") from None
    year = 2000 + yy if yy < 57 else 1900 + yy
    return _dt.datetime(year, 1, 1) + _dt.timedelta(days=day - 1.0)


def tle_state(
    tle: Sequence[str], epoch_utc: _dt.datetime | None = None
) -> tuple[_F64, _dt.datetime]:
    """SGP4 state of a TLE at ``epoch_utc`` (default: its own epoch), in EME2000 [m, m/s].

    Parameters
    ----------
    tle : sequence of str
        The two lines (a leading name line is skipped).
    epoch_utc : datetime.datetime, optional
        Naive UTC instant to propagate to.

    Returns
    -------
    (numpy.ndarray, datetime.datetime)
        The state, shape (6,), and the UTC epoch it is at.

    Raises
    ------
    ImportError
        Without the ``sgp4`` package (``pip install sgp4``).
    ValueError
        For malformed lines or an SGP4 error, with its code and message.
    """
    try:
        from sgp4.api import SGP4_ERRORS, Satrec, jday
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError("starting from a TLE needs the sgp4 package: pip install sgp4") from None
    lines = [x for x in tle if x.strip()]
    if len(lines) == 3:
        lines = lines[1:]
    if len(lines) != 2 or not (lines[0].startswith("1 ") and lines[1].startswith("2 ")):
        raise ValueError(f"tle = {list(tle)!r} is invalid: expected the two lines '1 ...', '2 ...'")
    sat = Satrec.twoline2rv(lines[0], lines[1])
    when = epoch_utc if epoch_utc is not None else _parse_tle_epoch(lines[0])
    jd, fr = jday(
        when.year,
        when.month,
        when.day,
        when.hour,
        when.minute,
        when.second + when.microsecond / 1e6,
    )
    err, r_km, v_kms = sat.sgp4(jd, fr)
    if err != 0:
        raise ValueError(f"tle = {lines[0]!r} is invalid: SGP4 error {err}: {SGP4_ERRORS[err]}")
    jd_tt = _jd(utc_to_tt(when))
    r, v = teme_to_eme2000(r_km, v_kms, jd_tt)
    return np.concatenate([r, v]) * 1000.0, when


def _with_states(
    base: ScenarioLike, chief: _F64, deputy: _F64, epoch_tt: str | None
) -> dict[str, Any]:
    sc = as_scenario(base)
    data = sc.to_dict()
    mu = float(sc.resolve()["formation"]["env"]["body"]["mu"])
    for name, state in (("chief", chief), ("deputy", deputy)):
        s = np.asarray(state, dtype=np.float64)
        if s.shape != (6,) or not np.all(np.isfinite(s)):
            raise ValueError(f"{name} = {s!r} is invalid: expected 6 finite numbers [m, m/s]")
        el = state_to_elements(s, mu)
        data[name] = {
            "raan_deg": math.degrees(el.raan),
            "inc_deg": math.degrees(el.inc),
            "p_m": el.p,
            "q": el.q,
            "k": el.k,
            "u_deg": math.degrees(el.u),
        }
    if epoch_tt is not None:
        data["sun"] = {"model": "analytic", "epoch": epoch_tt}
    return data


def scenario_from_states(
    base: ScenarioLike,
    chief: Sequence[float] | npt.ArrayLike,
    deputy: Sequence[float] | npt.ArrayLike,
    *,
    epoch: str | None = None,
) -> Scenario:
    """A scenario starting from the chief's and the deputy's ECI states at t = 0.

    Parameters
    ----------
    base : Scenario, Mapping or path
        Everything but the two satellites (and the Sun, if ``epoch`` is given) comes from it.
    chief, deputy : array_like
        Shape (6,): x, y, z [m], vx, vy, vz [m/s] in sailform's ECI frame.
    epoch : str, optional
        ``YYYY-MM-DDTHH:MM:SS`` (TT) of the states: the Sun becomes the analytic model at
        that epoch. Omitted, the base scenario's Sun is kept.

    Raises
    ------
    ValueError
        Naming the satellite for a malformed or non-elliptic state (``ElementsError``), or
        the field the core refuses (``ScenarioError``).
    """
    return Scenario.from_dict(
        _with_states(base, np.asarray(chief, np.float64), np.asarray(deputy, np.float64), epoch)
    )


def scenario_from_tle(
    base: ScenarioLike,
    chief: Sequence[str],
    deputy: Sequence[str],
    *,
    epoch_utc: _dt.datetime | None = None,
) -> Scenario:
    """A scenario starting where SGP4 puts two TLEs at a common epoch.

    Parameters
    ----------
    base : Scenario, Mapping or path
        Everything but the satellites and the Sun comes from it.
    chief, deputy : sequence of str
        Each satellite's TLE lines.
    epoch_utc : datetime.datetime, optional
        Naive UTC start; default the chief's TLE epoch (the deputy is propagated to it).

    Returns
    -------
    Scenario
        With the analytic Sun at the start epoch (converted to TT).
    """
    c, when = tle_state(chief, epoch_utc)
    d, _ = tle_state(deputy, when)
    tt = utc_to_tt(when)
    stamp = tt.strftime("%Y-%m-%dT%H:%M:%S")
    frac = tt.microsecond / 1e6
    if frac:
        stamp += f"{frac:.6f}"[1:]
    return Scenario.from_dict(_with_states(base, c, d, stamp))
