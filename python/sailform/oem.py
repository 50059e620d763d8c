"""CCSDS Orbit Ephemeris Messages (OEM 2.0, KVN) of the chief and the deputy.

An OEM (CCSDS 502.0-B-2, *Orbit Data Messages*, sec. 5) is the ephemeris format Orekit, GMAT,
STK and most flight-dynamics tools read. :func:`oem_text` writes one message per satellite, each
one segment: a header, a metadata block and one data line per sample,
``epoch x y z vx vy vz`` in km and km/s.

**Frame.** ``REF_FRAME = EME2000``: sailform's inertial frame is the one of its analytic Sun
(Montenbruck & Gill's series, mean equator and equinox of J2000), and J2 is taken symmetric
about that frame's z axis, i.e. the precession and nutation of Earth's pole (0.36 deg from
2000 to 2026) are neglected. Each message says so in a ``COMMENT``. With the paper's fixed or
mean-motion Sun there is no date at all; the epoch you give then only labels t = 0, and the
comment says that too.

**Time.** ``TIME_SYSTEM = TT``. sailform's times are seconds of TT since the scenario epoch, so
the epochs are exact calendar arithmetic (TT has no leap seconds), printed to the nanosecond.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .results import Run, SimulationResult

__all__ = ["oem_text", "write_oem", "epoch_of", "format_epoch", "parse_epoch"]

_J2000 = _dt.datetime(2000, 1, 1, 12, 0, 0)
_JD_J2000 = 2451545.0
_ISO = re.compile(r"^(\d{4})-(\d{2})-(\d{2})[T ](\d{2}):(\d{2})(?::(\d{2})(\.\d+)?)?$")

_FRAME_COMMENT = (
    "Frame: sailform's inertial frame, EME2000 (the analytic Sun's mean equator and equinox "
    "of J2000); J2 is taken symmetric about its z axis (Earth's precession and nutation "
    "neglected)."
)


def parse_epoch(text: str) -> tuple[_dt.datetime, float]:
    """An ISO date ``YYYY-MM-DDTHH:MM[:SS[.fff]]`` as (whole seconds, fraction [s]).

    The time scale is whatever the text means (sailform reads TT). A trailing ``Z`` (UTC) is
    refused rather than silently read as TT.

    Raises
    ------
    ValueError
        Naming the text, for any other shape or an impossible date.
    """
    m = _ISO.match(text.strip())
    if m is None:
        raise ValueError(
            f"epoch {text!r} is invalid: expected YYYY-MM-DDTHH:MM:SS[.fff] in TT (no zone)"
        )
    y, mo, d, h, mi = (int(m.group(j)) for j in range(1, 6))
    s = int(m.group(6) or 0)
    frac = float(m.group(7) or 0.0)
    try:
        whole = _dt.datetime(y, mo, d, h, mi, s)
    except ValueError as e:
        raise ValueError(f"epoch {text!r} is invalid: {e}") from None
    return whole, frac


def _from_jd(jd: float) -> tuple[_dt.datetime, float]:
    seconds = (jd - _JD_J2000) * 86400.0
    whole = math.floor(seconds)
    return _J2000 + _dt.timedelta(seconds=whole), seconds - whole


def epoch_of(result: SimulationResult) -> tuple[_dt.datetime, float] | None:
    """The scenario's absolute epoch (TT) as (whole seconds, fraction [s]), if it has one.

    It is the analytic Sun's epoch, the resolved Julian date ``epoch_jd`` (a float: about
    40 us resolution). The fixed and mean-motion Sun models have no date: None.
    """
    sun = result.formation["env"]["sun"]
    if sun.get("kind") != "analytic":
        return None
    return _from_jd(float(sun["epoch_jd"]))


def format_epoch(base: tuple[_dt.datetime, float], t: float) -> str:
    """``base`` + ``t`` seconds as ``YYYY-MM-DDTHH:MM:SS.fffffffff`` (uniform time scale)."""
    whole, frac = base
    total = frac + t
    k = math.floor(total)
    rest = total - k
    ns = round(rest * 1e9)
    if ns >= 1_000_000_000:
        k, ns = k + 1, ns - 1_000_000_000
    stamp = whole + _dt.timedelta(seconds=k)
    return f"{stamp:%Y-%m-%dT%H:%M:%S}.{ns:09d}"


def _base(result: SimulationResult, epoch: str | None) -> tuple[tuple[_dt.datetime, float], bool]:
    if epoch is not None:
        return parse_epoch(epoch), epoch_of(result) is not None
    own = epoch_of(result)
    if own is None:
        raise ValueError(
            "epoch = None is invalid: the scenario's Sun model "
            f"({result.formation['env']['sun'].get('kind')}) has no absolute date; give the "
            "epoch of t = 0 (TT), e.g. epoch='2026-03-20T12:00:00'"
        )
    return own, True


def _states(run: Run, which: str) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    states = run.chief_state if which == "chief" else run.deputy_state
    keep = np.isfinite(run.t) & np.all(np.isfinite(states), axis=1)
    return run.t[keep], states[keep]


def oem_text(
    result: SimulationResult,
    strategy: str | None = None,
    *,
    epoch: str | None = None,
    originator: str = "sailform",
    creation_date: str | None = None,
) -> dict[str, str]:
    """The OEMs of the chief and the deputy of one run, as KVN text.

    Parameters
    ----------
    result : SimulationResult
        A simulation with its trajectories kept (``keep_trajectory=True``, the default).
    strategy : str, optional
        Which run's deputy (default: the last run, e.g. ``kept``). The chief is the same in all.
    epoch : str, optional
        The epoch of t = 0 as ``YYYY-MM-DDTHH:MM:SS`` (TT). Required when the scenario's Sun
        has no date (the paper's fixed Sun); with an analytic Sun it overrides the scenario's
        epoch for the labels only (the Sun was computed for the scenario's).
    originator : str
        The ``ORIGINATOR`` field.
    creation_date : str, optional
        The ``CREATION_DATE`` (UTC); default now.

    Returns
    -------
    dict
        ``{"chief": text, "deputy": text}``.

    Raises
    ------
    ValueError
        Naming the field: an unknown strategy, a run without trajectory, no epoch.
    """
    if strategy is None:
        strategy = list(result.runs)[-1]
    if strategy not in result.runs:
        raise ValueError(f"strategy = {strategy!r} is invalid: the runs are {list(result.runs)}")
    run = result.runs[strategy]
    if len(run.t) == 0:
        raise ValueError(
            f"strategy = {strategy!r} has no trajectory: simulate with keep_trajectory=True"
        )
    base, dated = _base(result, epoch)
    created = creation_date or _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
    out: dict[str, str] = {}
    for which in ("chief", "deputy"):
        t, states = _states(run, which)
        lines = [
            "CCSDS_OEM_VERS = 2.0",
            f"COMMENT sailform scenario {result.name!r}, run {strategy!r}, {which}",
            f"CREATION_DATE = {created}",
            f"ORIGINATOR = {originator}",
            "",
            "META_START",
            f"OBJECT_NAME = {result.name or 'sailform'}-{which}",
            f"OBJECT_ID = {result.name or 'sailform'}-{which}",
            "CENTER_NAME = EARTH",
            "REF_FRAME = EME2000",
            "TIME_SYSTEM = TT",
            f"START_TIME = {format_epoch(base, float(t[0]))}",
            f"STOP_TIME = {format_epoch(base, float(t[-1]))}",
            "META_STOP",
            "",
            f"COMMENT {_FRAME_COMMENT}",
        ]
        if not dated:
            lines.append(
                "COMMENT The scenario's Sun has no date (fixed or mean-motion model): the epoch "
                "only labels t = 0."
            )
        lines.append("COMMENT Units: km and km/s.")
        for tk, s in zip(t, states, strict=True):
            km = s / 1000.0
            lines.append(
                f"{format_epoch(base, float(tk))} "
                f"{km[0]:.9f} {km[1]:.9f} {km[2]:.9f} {km[3]:.12f} {km[4]:.12f} {km[5]:.12f}"
            )
        out[which] = "\n".join(lines) + "\n"
    return out


def write_oem(
    result: SimulationResult,
    folder: str | os.PathLike[str],
    strategies: Sequence[str] | None = None,
    **kwargs: Any,
) -> list[Path]:
    """Write ``chief.oem`` and one ``<strategy>-deputy.oem`` per run into ``folder``.

    Parameters
    ----------
    result : SimulationResult
        A simulation with its trajectories kept.
    folder : str or os.PathLike
        Created if missing.
    strategies : sequence of str, optional
        Which runs' deputies (default: every run). The chief is the same in all runs.
    **kwargs
        ``epoch``, ``originator``, ``creation_date`` of :func:`oem_text`.

    Returns
    -------
    list of pathlib.Path
        The files, the chief's first.
    """
    labels = list(result.runs) if strategies is None else list(strategies)
    if not labels:
        raise ValueError("strategies = [] is invalid: give at least one run")
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for j, label in enumerate(labels):
        texts = oem_text(result, label, **kwargs)
        if j == 0:
            paths.append(out / "chief.oem")
            paths[-1].write_text(texts["chief"], encoding="utf-8")
        paths.append(out / f"{label}-deputy.oem")
        paths[-1].write_text(texts["deputy"], encoding="utf-8")
    return paths
