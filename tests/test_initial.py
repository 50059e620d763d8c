"""Scenarios started from Cartesian states and from TLEs; the linear baselines.

Expected values: the states given (a start must put the satellites exactly there), leap-second
arithmetic for the TLE epoch, astropy's TEME frame for the TEME-to-EME2000 rotation (when
astropy is installed), and the closed forms of the linear models (Schweighart-Sedwick without
J2 is Clohessy-Wiltshire; Clohessy-Wiltshire solves its own differential equations).
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest
import sailform
from sailform.initial import scenario_from_states, teme_to_eme2000, utc_to_tt
from sailform.linear import clohessy_wiltshire, linear_baselines, schweighart_sedwick

# The ISS element set of 2008-09-20 (the example of the TLE format on Celestrak and Wikipedia);
# the deputy is the same set with the inclination 0.1 deg higher.
ISS = (
    "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927",
    "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537",
)
DEPUTY = (ISS[0], ISS[1].replace(" 51.6416 ", " 51.7416 "))


def _short(data: dict[str, object]) -> dict[str, object]:
    sim = dict(data["simulation"])  # type: ignore[call-overload]
    sim["duration_periods"] = 1
    return {**data, "simulation": sim}


def test_start_from_cartesian_states_puts_both_satellites_there() -> None:
    mu = sailform.EARTH.mu
    chief = sailform.orbit_elements_deg(10.0, 97.5, 7.0e6, 0.001, 0.0, 30.0).to_state(mu)
    deputy = sailform.orbit_elements_deg(10.02, 97.52, 7.0e6 + 100.0, 0.001, 0.0, 30.01).to_state(
        mu
    )
    base = _short(sailform.paper_scenario().to_dict())
    sc = scenario_from_states(base, chief, deputy, epoch="2026-06-21T00:00:00")
    assert sc.data["sun"]["model"] == "analytic"
    result = sailform.simulate(sc)
    run = result.runs["no_sail"]
    np.testing.assert_allclose(run.chief_state[0, :3], chief[:3], rtol=0, atol=1e-6)
    np.testing.assert_allclose(run.chief_state[0, 3:], chief[3:], rtol=0, atol=1e-9)
    # The deputy at the chief's first sample time, t = 0.
    assert run.t[0] == 0.0
    np.testing.assert_allclose(run.deputy_state[0, :3], deputy[:3], rtol=0, atol=1e-6)
    with pytest.raises(ValueError, match="chief"):
        scenario_from_states(base, chief[:5], deputy)


def test_utc_to_tt_uses_the_leap_seconds() -> None:
    # TT - UTC = 32.184 s + TAI - UTC: 33 s in 2008, 37 s since 2017 (IERS Bulletin C).
    assert utc_to_tt(dt.datetime(2008, 9, 20)) == dt.datetime(2008, 9, 20, 0, 1, 5, 184000)
    assert utc_to_tt(dt.datetime(2026, 1, 1)) == dt.datetime(2026, 1, 1, 0, 1, 9, 184000)
    assert utc_to_tt(dt.datetime(2016, 12, 31, 23, 59)) == dt.datetime(2017, 1, 1, 0, 0, 8, 184000)
    with pytest.raises(ValueError, match="1972"):
        utc_to_tt(dt.datetime(1970, 1, 1))


def test_start_from_tles() -> None:
    pytest.importorskip("sgp4")
    from sailform.initial import scenario_from_tle, tle_state
    from sgp4.api import Satrec, jday

    base = _short(sailform.paper_scenario().to_dict())
    sc = scenario_from_tle(base, ISS, DEPUTY)
    # The TLE epoch, day 264.51782528 of 2008, in TT.
    when = dt.datetime(2008, 1, 1) + dt.timedelta(days=263.51782528)
    jd_tt = 2451545.0 + (utc_to_tt(when) - dt.datetime(2000, 1, 1, 12)).total_seconds() / 86400
    resolved = sc.resolve()["formation"]
    assert resolved["env"]["sun"]["epoch_jd"] == pytest.approx(jd_tt, abs=2e-8)
    state, at = tle_state(ISS)
    assert at == when
    # SGP4's own TEME state at the epoch, rotated here by the module's rotation, is the start.
    sat = Satrec.twoline2rv(*ISS)
    jd, fr = jday(2008, 9, 20, 12, 25, 40.104192)
    err, r, v = sat.sgp4(jd, fr)
    assert err == 0
    r2, v2 = teme_to_eme2000(r, v, jd_tt)
    np.testing.assert_allclose(state[:3], np.asarray(r2) * 1e3, rtol=0, atol=1.0)
    # The resolved chief's elements give the state back (the first sample of a run is at the
    # first grid point of u, not at t = 0).
    c = resolved["chief"]
    el = sailform.OrbitElements(c["raan"], c["inc"], c["p"], c["q"], c["k"], c["u"])
    np.testing.assert_allclose(el.to_state(), state, rtol=0, atol=1e-5)
    result = sailform.simulate(sc)
    assert np.all(np.isfinite(result.runs["no_sail"].rel_rtn))
    # The ISS: about 350 km up (2008), 51.64 deg inclination to the true equator (TEME); the
    # rotation to EME2000 keeps lengths and moves the pole by the 2000-2008 precession.
    alt = np.linalg.norm(state[:3]) - sailform.EARTH.radius
    assert 330e3 < alt < 380e3
    assert np.linalg.norm(state[:3]) == pytest.approx(np.linalg.norm(r) * 1e3, rel=1e-14)
    h = np.cross(r, v)
    assert math.degrees(math.acos(h[2] / np.linalg.norm(h))) == pytest.approx(51.64, abs=0.05)
    with pytest.raises(ValueError, match="tle"):
        tle_state(ISS[:1])


def test_teme_to_eme2000_against_astropy() -> None:
    pytest.importorskip("astropy")
    import astropy.units as u
    from astropy.coordinates import GCRS, TEME, CartesianDifferential, CartesianRepresentation
    from astropy.time import Time
    from astropy.utils import iers

    iers.conf.auto_download = False
    r = np.array([-2000.0, 5500.0, 3500.0])  # km
    v = np.array([-6.0, -1.5, 3.0])  # km/s
    worst = 0.0
    for iso in ("2000-01-01T12:00:00", "2008-09-20T12:26:45", "2026-03-20T00:00:00"):
        t = Time(iso, scale="tt")
        teme = TEME(
            CartesianRepresentation(r * u.km, differentials=CartesianDifferential(v * u.km / u.s)),
            obstime=t,
        )
        gcrs = teme.transform_to(GCRS(obstime=t))
        expected = gcrs.cartesian.xyz.to_value(u.km)
        got, _ = teme_to_eme2000(r, v, t.jd)
        worst = max(worst, float(np.linalg.norm(got - expected)) * 1e3)
    # The GCRS-EME2000 frame bias (0.02", 0.75 m at 6800 km) and the truncated nutation: 1.3 m
    # at most here, far below a TLE's own error (kilometres).
    assert worst < 5.0, worst


def test_schweighart_sedwick_without_j2_is_clohessy_wiltshire() -> None:
    mu = sailform.EARTH.mu
    chief = sailform.orbit_elements_deg(-32.2, 69.9, 7.4e6, 0.0, 0.0, 0.0).to_state(mu)
    deputy = sailform.orbit_elements_deg(-32.19, 69.8, 7.4e6, 0.0, 0.0, 0.01).to_state(mu)
    state0 = np.array([30.0, -200.0, 15.0, 0.02, -0.06, 12.8])
    n = math.sqrt(mu / 7.4e6**3)
    t = np.linspace(0.0, 5 * 2 * math.pi / n, 200)
    cw = clohessy_wiltshire(state0, n, t)
    ss = schweighart_sedwick(state0, chief, deputy, {"mu": mu, "radius": 6378137.0, "j2": 0.0}, t)
    np.testing.assert_allclose(ss[0], cw[0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(ss[1], cw[1], rtol=0, atol=1e-9)


def test_clohessy_wiltshire_solves_its_equations() -> None:
    # x'' = 3 n^2 x + 2 n y', y'' = -2 n x', z'' = -n^2 z, by central differences.
    n = 1.1e-3
    state0 = np.array([50.0, -300.0, 20.0, 0.01, -0.11, 0.5])
    h = 0.5
    t = np.arange(0.0, 6000.0, h)
    pos, vel = clohessy_wiltshire(state0, n, t)
    np.testing.assert_allclose(pos[0], state0[:3])
    np.testing.assert_allclose(vel[0], state0[3:])
    acc = (pos[2:] - 2 * pos[1:-1] + pos[:-2]) / h**2
    x, vy = pos[1:-1, 0], vel[1:-1, 1]
    np.testing.assert_allclose(acc[:, 0], 3 * n * n * x + 2 * n * vy, atol=1e-8)
    np.testing.assert_allclose(acc[:, 1], -2 * n * vel[1:-1, 0], atol=1e-8)
    np.testing.assert_allclose(acc[:, 2], -n * n * pos[1:-1, 2], atol=1e-8)
    np.testing.assert_allclose(np.gradient(pos[:, 0], h)[1:-1], vel[1:-1, 0], atol=1e-6)


def test_linear_baselines_of_the_paper_case() -> None:
    result = sailform.simulate(sailform.paper_scenario())
    base = linear_baselines(result)
    cw, ss = base["clohessy_wiltshire"], base["schweighart_sedwick"]
    truth = result.runs["no_sail"].rel_rtn
    # Both start on the truth and stay within a few per cent of the 13 km separation.
    np.testing.assert_allclose(cw.rtn[0], truth[0], atol=1e-9)
    np.testing.assert_allclose(ss.rtn[0], truth[0], atol=1e-9)
    size = float(np.max(np.linalg.norm(truth, axis=1)))
    assert size > 1e4
    for p in (cw, ss):
        assert 0.0 < p.max_error < 0.1 * size
        assert p.max_error == pytest.approx(
            float(np.max(np.linalg.norm(p.rtn - truth, axis=1))), rel=1e-12
        )
        assert p.to_dict()["max_error_m"] == p.max_error
    with pytest.raises(ValueError, match="strategy"):
        linear_baselines(result, "maintain")
