"""Averaged (per-revolution) drifts and the paper's orbit conditions (13a-b).

"Per revolution" means per 2 pi of the argument of latitude u (the paper's dA/dN). SI units and
radians; the ``*_deg`` helpers take and return degrees.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import astuple, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _native
from .elements import EARTH, Body, OrbitElements

__all__ = [
    "ElementDrift",
    "SOLAR_PRESSURE",
    "OBLIQUITY_PAPER",
    "OBLIQUITY_J2000",
    "j2_drift",
    "differential_j2_drift",
    "sail_drift_circular_black",
    "sun_direction",
    "sun_direction_deg",
    "raan_from_13a",
    "raan_from_13a_deg",
    "inc_from_13b",
    "inc_from_13b_deg",
    "longitudes_from_13a",
    "longitudes_from_13a_deg",
]

_CONSTANTS = _native.constants()
SOLAR_PRESSURE: float = _CONSTANTS["solar_pressure"]
"""The paper's solar radiation pressure P at 1 AU [N/m^2]."""
OBLIQUITY_PAPER: float = _CONSTANTS["obliquity_paper"]
"""The paper's obliquity of the ecliptic, 23 deg 27' [rad]."""
OBLIQUITY_J2000: float = _CONSTANTS["obliquity_j2000"]
"""The J2000 obliquity, 23.4392911 deg [rad]."""


@dataclass(frozen=True)
class ElementDrift:
    """Per-revolution change of (Omega, i, p, q, k).

    Attributes
    ----------
    raan : float
        Change of the node [rad/rev].
    inc : float
        Change of the inclination [rad/rev].
    p : float
        Change of the semi-latus rectum [m/rev].
    q, k : float
        Changes of e cos(omega), e sin(omega) [1/rev].
    """

    raan: float
    inc: float
    p: float
    q: float
    k: float

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ElementDrift:
        """From the core's JSON object (``null`` read as NaN)."""
        return cls(*(_float(d[key]) for key in ("raan", "inc", "p", "q", "k")))


def _float(x: Any) -> float:
    """A JSON number, with ``null`` (the core's serialisation of NaN) read as NaN."""
    return math.nan if x is None else float(x)


def j2_drift(elements: OrbitElements, body: Body = EARTH) -> ElementDrift:
    """J2 drift per revolution of one satellite, the paper's eq. (4) (gamma = 1).

    Parameters
    ----------
    elements : OrbitElements
        Osculating elements [rad, m].
    body : Body
        Central body (mu [m^3/s^2], radius [m], J2).
    """
    return ElementDrift(*_native.j2_drift(astuple(elements), body.mu, body.radius, body.j2))


def sun_synchronous_inclination_deg(a_m: float, e: float = 0.0, body: Body = EARTH) -> float:
    """Inclination [deg] of a Sun-synchronous orbit: the first-order secular J2 node rate
    -(3/2) n J2 (R/p)^2 cos(i) equal to the Sun's mean motion (360 deg per tropical year of
    365.24219 days).

    Parameters
    ----------
    a_m : float
        Mean semi-major axis [m] (the orbit radius of a circular orbit).
    e : float
        Mean eccentricity [-] (default 0).
    body : Body
        Central body (mu [m^3/s^2], radius [m], J2).

    Raises
    ------
    ValueError
        ``a`` not above the body's radius or too high for J2 to turn the node with the Sun
        (about 12,350 km for Earth), ``e`` outside [0, 1), naming the field and value.
    """
    inc = _native.sun_synchronous_inclination(float(a_m), float(e), body.mu, body.radius, body.j2)
    return math.degrees(inc)


def differential_j2_drift(
    chief: OrbitElements, deputy: OrbitElements, body: Body = EARTH
) -> ElementDrift:
    """Differential J2 drift per revolution, deputy minus chief (eqs. 4-5).

    For circular orbits only the node differs:
    Delta Omega = -(2 pi delta / mu) (cos i2 / p2^2 - cos i1 / p1^2) [rad/rev].

    Parameters
    ----------
    chief, deputy : OrbitElements
        Osculating elements [rad, m].
    body : Body
        Central body.
    """
    return ElementDrift(
        *_native.differential_j2_drift(
            astuple(chief), astuple(deputy), body.mu, body.radius, body.j2
        )
    )


def sail_drift_circular_black(
    elements: OrbitElements,
    sun_dir: Sequence[float] | npt.ArrayLike,
    arcs: Sequence[tuple[float, float, float]],
    pressure: float = SOLAR_PRESSURE,
    mu: float = EARTH.mu,
) -> ElementDrift:
    """Per-revolution drift of a circular orbit from a black sail facing the Sun (sec. 4).

    Parameters
    ----------
    elements : OrbitElements
        The satellite's elements [rad, m] (q = k = 0 assumed).
    sun_dir : array_like
        Sun direction in ECI, shape (3,) (normalised here) [-].
    arcs : sequence of (u1, u2, c_eff)
        Arcs of the argument of latitude [rad] on which the sail is on, with its effective
        area-to-mass ratio A cos(beta) / m0 [m^2/kg].
    pressure : float
        Solar radiation pressure [N/m^2].
    mu : float
        Gravitational parameter [m^3/s^2].
    """
    s = [float(x) for x in np.asarray(sun_dir, dtype=np.float64).ravel()]
    triples = [(float(a), float(b), float(c)) for a, b, c in arcs]
    return ElementDrift(
        *_native.sail_drift_circular_black(astuple(elements), s, triples, pressure, mu)
    )


def sun_direction(longitude: float, obliquity: float = OBLIQUITY_PAPER) -> npt.NDArray[np.float64]:
    """Unit Sun vector S = (cos th, sin th cos eps, sin th sin eps) in ECI (the paper, sec. 3).

    Parameters
    ----------
    longitude : float
        Ecliptic longitude th [rad].
    obliquity : float
        Obliquity eps [rad].
    """
    return _native.sun_direction(longitude, obliquity)


def sun_direction_deg(
    longitude_deg: float, obliquity_deg: float = math.degrees(OBLIQUITY_PAPER)
) -> npt.NDArray[np.float64]:
    """:func:`sun_direction` with the longitude and obliquity in degrees."""
    return sun_direction(math.radians(longitude_deg), math.radians(obliquity_deg))


def raan_from_13a(longitude: float, obliquity: float = OBLIQUITY_PAPER) -> tuple[float, float]:
    """Omega2 from (13a), tan Omega2 = -cot(th) / cos(eps): both branches in [0, 2 pi) [rad].

    Parameters
    ----------
    longitude : float
        Sun ecliptic longitude th [rad].
    obliquity : float
        Obliquity eps [rad].
    """
    return _native.raan_from_13a(longitude, obliquity)


def raan_from_13a_deg(
    longitude_deg: float, obliquity_deg: float = math.degrees(OBLIQUITY_PAPER)
) -> tuple[float, float]:
    """:func:`raan_from_13a` in degrees (both branches, in [0, 360))."""
    a, b = raan_from_13a(math.radians(longitude_deg), math.radians(obliquity_deg))
    return math.degrees(a), math.degrees(b)


def inc_from_13b(longitude: float, raan: float, obliquity: float = OBLIQUITY_PAPER) -> float:
    """i2 from (13b), tan i2 = -(cot^2 th + cos^2 eps) / (cos eps sin eps) cos Omega2 [rad].

    Principal branch in (-pi/2, pi/2); i2 + pi satisfies (13b) too.

    Parameters
    ----------
    longitude : float
        Sun ecliptic longitude th [rad].
    raan : float
        The deputy's node Omega2 [rad].
    obliquity : float
        Obliquity eps [rad].
    """
    return _native.inc_from_13b(longitude, obliquity, raan)


def inc_from_13b_deg(
    longitude_deg: float, raan_deg: float, obliquity_deg: float = math.degrees(OBLIQUITY_PAPER)
) -> float:
    """:func:`inc_from_13b` in degrees."""
    return math.degrees(
        inc_from_13b(
            math.radians(longitude_deg), math.radians(raan_deg), math.radians(obliquity_deg)
        )
    )


def longitudes_from_13a(raan: float, obliquity: float = OBLIQUITY_PAPER) -> tuple[float, float]:
    """The Sun longitudes th, th + pi [rad] at which (13a) holds for the node ``raan`` [rad].

    Parameters
    ----------
    raan : float
        The deputy's node Omega2 [rad].
    obliquity : float
        Obliquity eps [rad].
    """
    return _native.longitudes_from_13a(raan, obliquity)


def longitudes_from_13a_deg(
    raan_deg: float, obliquity_deg: float = math.degrees(OBLIQUITY_PAPER)
) -> tuple[float, float]:
    """:func:`longitudes_from_13a` in degrees."""
    a, b = longitudes_from_13a(math.radians(raan_deg), math.radians(obliquity_deg))
    return math.degrees(a), math.degrees(b)
