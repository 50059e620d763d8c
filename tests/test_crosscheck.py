"""Cross-checks against independent, well-kept libraries (skipped when they are missing).

- The analytic Sun (Montenbruck & Gill's series) against astropy's ``get_sun`` (IAU SOFA/ERFA
  through the VSOP87-based ``erfa.epv00``; no data download) over a year.
- The conical shadow against brahe's ``eclipse_conical`` on a run's deputy positions.

Install them with ``pip install 'sailform[crosscheck]'``. Each test prints its largest
difference (``pytest -s``).
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest
import sailform


def _dated(epoch: str, **changes: object) -> dict[str, object]:
    data = sailform.paper_scenario().to_dict()
    data["sun"] = {"model": "analytic", "epoch": epoch}
    data.update(changes)
    return data


def test_sun_direction_against_astropy_over_a_year() -> None:
    pytest.importorskip("astropy")
    from astropy.coordinates import get_sun
    from astropy.time import Time
    from astropy.utils import iers

    iers.conf.auto_download = False
    worst = 0.0
    start = dt.datetime(2026, 1, 1)
    for day in range(0, 366, 5):
        when = start + dt.timedelta(days=day, minutes=day * 37 % 1440)
        report = sailform.design(_dated(f"{when:%Y-%m-%dT%H:%M:%S}"))
        got = sailform.sun_direction(report.sun_longitude, sailform.OBLIQUITY_J2000)
        t = Time(f"{when:%Y-%m-%dT%H:%M:%S}", format="isot", scale="tt")
        sun = get_sun(t).cartesian.xyz.value
        ref = sun / np.linalg.norm(sun)
        angle = math.degrees(math.acos(min(1.0, float(np.dot(got, ref)))))
        worst = max(worst, angle)
    print(f"\nSun direction vs astropy get_sun, 2026: max {worst * 3600:.1f} arcsec")
    # The series' documented accuracy: 0.01-0.02 deg near 2000, growing by about 0.3 deg a
    # century as its perihelion is held fixed (0.08 deg by 2026), plus astropy's apparent
    # place (aberration, 20.5") and GCRS vs EME2000 (0.02"). Measured: 309" (0.086 deg).
    assert worst < 0.1


def _mg_sun(jd_tt: np.ndarray) -> np.ndarray:
    """Montenbruck & Gill's solar series (Satellite Orbits, sec. 3.3.2) in EME2000 [m]: the
    core's ephemeris, re-evaluated here so that the two shadow functions get the same Sun."""
    cy = (jd_tt - 2451545.0) / 36525.0
    m = np.radians((357.5256 + 35999.049 * cy) % 360.0)
    arcsec = math.pi / (180 * 3600)
    lam = np.radians(282.94) + m + (6892.0 * np.sin(m) + 72.0 * np.sin(2 * m)) * arcsec
    r = (149.619 - 2.499 * np.cos(m) - 0.021 * np.cos(2 * m)) * 1e9
    eps = sailform.OBLIQUITY_J2000
    return np.stack(
        [r * np.cos(lam), r * np.sin(lam) * math.cos(eps), r * np.sin(lam) * math.sin(eps)],
        axis=1,
    )


def test_conical_shadow_against_brahe() -> None:
    brahe = pytest.importorskip("brahe")
    # A 20 deg orbit at the March equinox: an eclipse every revolution, sampled every 0.25 deg
    # of u so that the penumbra (about 8 s, 0.5 deg) has samples in it.
    data = _dated("2026-03-20T12:00:00", shadow={"model": "conical"})
    for sat in ("chief", "deputy"):
        data[sat] = {**data[sat], "inc_deg": 20.0 if sat == "chief" else 20.1, "raan_deg": 0.0}  # type: ignore[dict-item]
    data["simulation"] = {
        "duration_periods": 2,
        "samples_per_rev": 1440,
        "strategies": ["no_sail"],
    }
    result = sailform.simulate(data)
    run = result.runs["no_sail"]
    sun = _mg_sun(run.jd_tt)
    ours = run.illumination
    theirs = np.array(
        [
            brahe.eclipse_conical(np.ascontiguousarray(r[:3]), np.ascontiguousarray(s))
            for r, s in zip(run.deputy_state, sun, strict=True)
        ]
    )
    shadow = theirs < 1.0
    penumbra = shadow & (theirs > 0.0)
    assert shadow.sum() > 100 and penumbra.sum() >= 4
    diff = float(np.max(np.abs(ours - theirs)))
    print(
        f"\nconical shadow vs brahe.eclipse_conical: {shadow.sum()} shadowed samples, "
        f"{penumbra.sum()} in the penumbra, max |nu difference| {diff:.2e}"
    )
    # brahe takes R_earth = 6378136.3 m, sailform the scenario's 6378137.0 m: the penumbra's
    # nu moves by ~1e-5 (measured 2.5e-5) and no sample changes sides.
    assert np.array_equal(ours < 1.0, shadow)
    assert diff < 1e-3
