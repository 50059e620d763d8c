"""Linear relative-motion models beside the integration: Clohessy-Wiltshire and
Schweighart-Sedwick, from the same initial RTN state.

Both predict the deputy's motion relative to a circular reference orbit, in the chief's RTN
frame (x radial, y transverse, z normal; rectilinear coordinates, rotating-frame velocity, as
:attr:`sailform.Run.rel_rtn` and :attr:`sailform.Run.rel_rtn_velocity`). The reference is the
chief's initial osculating orbit: radius r = |r_c(0)|, inclination from its angular momentum,
n = sqrt(mu / r^3). Neither model knows the sail, so the natural comparison is the ``no_sail``
run; for a sail run the difference is the linear model's error plus what the sail did.

- **Clohessy-Wiltshire** (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed.,
  sec. 6.8, eq. 6-66): two-body motion about a circular orbit, in closed form.
- **Schweighart-Sedwick** (S. A. Schweighart and R. J. Sedwick, "High-fidelity linearized J2
  model for satellite formation flight", *J. Guidance, Control, and Dynamics* 25(6), 2002):
  the time-averaged J2 field about the reference orbit. With
  s = 3 J2 R^2 / (8 r^2) (1 + 3 cos 2 i) and c = sqrt(1 + s), in plane
  x'' = 2 n c y' + (5 c^2 - 2) n^2 x, y'' = -2 n c x', solved here in closed form (in-plane
  frequency n sqrt(2 - c^2); c = 1 gives Clohessy-Wiltshire back); cross-track
  z'' + q^2 z = 2 l q cos(q t + phi), z = (l t + m) sin(q t + phi), whose frequency q and
  secular amplitude rate l come from the two orbit planes and their J2 node rates
  (Schweighart & Sedwick, sec. V). sailform takes the deputy's plane from its initial
  osculating state rather than from the paper's inversion of z(0), z'(0), so the chief need
  not start at the node; the limit of equal nodes (the paper's case) is taken analytically.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .results import Run, SimulationResult

__all__ = ["LinearPrediction", "clohessy_wiltshire", "schweighart_sedwick", "linear_baselines"]

_F64 = npt.NDArray[np.float64]


@dataclass(frozen=True)
class LinearPrediction:
    """A linear model's prediction and its difference from a run.

    Attributes
    ----------
    model : str
        ``clohessy_wiltshire`` or ``schweighart_sedwick``.
    strategy : str
        The run it is compared with.
    t : numpy.ndarray
        Time [s], shape (n,).
    rtn : numpy.ndarray
        Predicted RTN position [m], shape (n, 3).
    rtn_velocity : numpy.ndarray
        Predicted RTN rotating-frame velocity [m/s], shape (n, 3).
    max_error : float
        Largest |predicted - integrated| position over the run [m].
    max_error_rtn : tuple of float
        Largest |difference| per component (R, T, N) [m].
    """

    model: str
    strategy: str
    t: _F64 = field(repr=False)
    rtn: _F64 = field(repr=False)
    rtn_velocity: _F64 = field(repr=False)
    max_error: float
    max_error_rtn: tuple[float, float, float]

    def to_dict(self) -> dict[str, Any]:
        """The metrics as plain numbers (for JSON)."""
        return {
            "model": self.model,
            "strategy": self.strategy,
            "max_error_m": self.max_error,
            "max_error_rtn_m": list(self.max_error_rtn),
        }


def clohessy_wiltshire(state0: npt.ArrayLike, n: float, t: npt.ArrayLike) -> tuple[_F64, _F64]:
    """Clohessy-Wiltshire solution from the RTN state ``state0`` (x, y, z [m], x', y', z' [m/s]).

    Parameters
    ----------
    state0 : array_like
        Shape (6,), rotating-frame velocity.
    n : float
        Mean motion of the circular reference orbit [rad/s].
    t : array_like
        Times since the initial state [s], shape (k,).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Positions [m] and velocities [m/s], shape (k, 3) each.
    """
    x0, y0, z0, vx0, vy0, vz0 = np.asarray(state0, dtype=np.float64)
    nt = n * np.asarray(t, dtype=np.float64)
    s, c = np.sin(nt), np.cos(nt)
    x = (4 - 3 * c) * x0 + s / n * vx0 + 2 / n * (1 - c) * vy0
    y = 6 * (s - nt) * x0 + y0 - 2 / n * (1 - c) * vx0 + (4 * s - 3 * nt) / n * vy0
    z = c * z0 + s / n * vz0
    vx = 3 * n * s * x0 + c * vx0 + 2 * s * vy0
    vy = 6 * n * (c - 1) * x0 - 2 * s * vx0 + (4 * c - 3) * vy0
    vz = -n * s * z0 + c * vz0
    return np.stack([x, y, z], axis=1), np.stack([vx, vy, vz], axis=1)


def _plane(state: _F64) -> tuple[float, float]:
    h = np.cross(state[:3], state[3:])
    inc = math.atan2(math.hypot(h[0], h[1]), h[2])
    raan = math.atan2(h[0], -h[1])
    return inc, raan


def schweighart_sedwick(
    state0: npt.ArrayLike,
    chief0: npt.ArrayLike,
    deputy0: npt.ArrayLike,
    body: Mapping[str, float],
    t: npt.ArrayLike,
) -> tuple[_F64, _F64]:
    """Schweighart-Sedwick solution from the RTN state ``state0`` (see the module notes).

    Parameters
    ----------
    state0 : array_like
        Initial RTN state, shape (6,) [m, m/s].
    chief0, deputy0 : array_like
        The chief's and the deputy's initial ECI states, shape (6,) [m, m/s] (the reference
        orbit and the two planes).
    body : Mapping
        ``mu`` [m^3/s^2], ``radius`` [m], ``j2`` [-].
    t : array_like
        Times since the initial state [s], shape (k,).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Positions [m] and velocities [m/s], shape (k, 3) each.
    """
    x0, y0, z0, vx0, vy0, vz0 = np.asarray(state0, dtype=np.float64)
    c0 = np.asarray(chief0, dtype=np.float64)
    d0 = np.asarray(deputy0, dtype=np.float64)
    tt = np.asarray(t, dtype=np.float64)
    mu, re, j2 = float(body["mu"]), float(body["radius"]), float(body["j2"])
    r = float(np.linalg.norm(c0[:3]))
    n = math.sqrt(mu / r**3)
    i1, o1 = _plane(c0)
    i2, o2 = _plane(d0)
    s = 3 * j2 * re**2 / (8 * r**2) * (1 + 3 * math.cos(2 * i1))
    c = math.sqrt(1 + s)
    # In plane: x'' = 2 n c y' + (5 c^2 - 2) n^2 x, y'' = -2 n c x'.
    k1 = n * c
    w = n * math.sqrt(2 - c * c)
    xp = (2 * k1 * vy0 + 4 * k1 * k1 * x0) / (w * w)
    a, b = x0 - xp, vx0 / w
    sw, cw = np.sin(w * tt), np.cos(w * tt)
    x = a * cw + b * sw + xp
    vx = -a * w * sw + b * w * cw
    y = y0 + (vy0 + 2 * k1 * x0) * tt - 2 * k1 * (a * sw / w + b * (1 - cw) / w + xp * tt)
    vy = vy0 - 2 * k1 * (x - x0)
    # Cross-track: the planes' J2 node rates (first order, circular).
    rate = -1.5 * n * j2 * re**2 / r**2
    d_rate = rate * (math.cos(i2) - math.cos(i1))  # deputy minus chief [rad/s]
    dnode = math.remainder(o2 - o1, 2 * math.pi)
    phi0 = math.acos(
        max(
            -1.0,
            min(1.0, math.cos(i2) * math.cos(i1) + math.sin(i2) * math.sin(i1) * math.cos(dnode)),
        )
    )
    big_x = math.sin(i2) / math.tan(i1) - math.cos(i2) * math.cos(dnode)
    # gamma0 = pi/2 - atan(X / sin(dnode)) = atan2(sin(dnode), X); the product
    # cos(g) sin(g) cot(dnode) stays finite as dnode -> 0.
    gamma = math.atan2(math.sin(dnode), big_x)
    hyp = math.hypot(math.sin(dnode), big_x)
    cs_cot = math.cos(gamma) * math.cos(dnode) / hyp if hyp > 0 else 0.0
    q = n * c - (cs_cot - math.sin(gamma) ** 2 * math.cos(i2)) * d_rate - rate * math.cos(i2) ** 2
    lam = (
        -r * math.sin(i2) * math.sin(i1) * math.sin(dnode) / math.sin(phi0) * d_rate
        if phi0 > 0
        else 0.0
    )
    # z = (l t + m) sin(q t + phi): z0 = m sin(phi), z0' = l sin(phi) + q m cos(phi).
    m = math.hypot(z0, vz0 / q)
    for _ in range(100):
        m_next = math.hypot(z0, (vz0 - lam * z0 / m) / q) if m > 0 else 0.0
        if abs(m_next - m) <= 1e-15 * max(m, 1.0):
            m = m_next
            break
        m = m_next
    ph = math.atan2(z0, (vz0 - lam * z0 / m) / q) if m > 0 else 0.0
    th = q * tt + ph
    z = (lam * tt + m) * np.sin(th)
    vz = lam * np.sin(th) + q * (lam * tt + m) * np.cos(th)
    return np.stack([x, y, z], axis=1), np.stack([vx, vy, vz], axis=1)


def linear_baselines(
    result: SimulationResult, strategy: str = "no_sail"
) -> dict[str, LinearPrediction]:
    """Clohessy-Wiltshire and Schweighart-Sedwick against one run, from its first sample.

    Parameters
    ----------
    result : SimulationResult
        A simulation with trajectories kept.
    strategy : str
        The run to compare with (default ``no_sail``, the like-for-like case).

    Returns
    -------
    dict
        ``{"clohessy_wiltshire": LinearPrediction, "schweighart_sedwick": LinearPrediction}``.

    Raises
    ------
    ValueError
        For an unknown strategy or a run without a trajectory.
    """
    if strategy not in result.runs:
        raise ValueError(f"strategy = {strategy!r} is invalid: the runs are {list(result.runs)}")
    run: Run = result.runs[strategy]
    keep = np.isfinite(run.t) & np.all(np.isfinite(run.rel_rtn), axis=1)
    if not keep.any():
        raise ValueError(
            f"strategy = {strategy!r} has no trajectory: simulate with keep_trajectory=True"
        )
    t = run.t[keep]
    truth = run.rel_rtn[keep]
    j0 = int(np.flatnonzero(keep)[0])
    state0 = np.concatenate([run.rel_rtn[j0], run.rel_rtn_velocity[j0]])
    body = result.formation["env"]["body"]
    if not result.formation.get("j2", True):
        body = {**body, "j2": 0.0}
    chief0, deputy0 = run.chief_state[j0], run.deputy_state[j0]
    r = float(np.linalg.norm(chief0[:3]))
    n = math.sqrt(float(body["mu"]) / r**3)
    dt = t - t[0]
    out = {}
    for model, (pos, vel) in (
        ("clohessy_wiltshire", clohessy_wiltshire(state0, n, dt)),
        ("schweighart_sedwick", schweighart_sedwick(state0, chief0, deputy0, body, dt)),
    ):
        diff = pos - truth
        per = np.max(np.abs(diff), axis=0)
        out[model] = LinearPrediction(
            model=model,
            strategy=strategy,
            t=t,
            rtn=pos,
            rtn_velocity=vel,
            max_error=float(np.max(np.linalg.norm(diff, axis=1))),
            max_error_rtn=(float(per[0]), float(per[1]), float(per[2])),
        )
    return out
