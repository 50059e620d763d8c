"""Element conversions and the averaged helpers through Python."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sailform
from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=100, deadline=None)
@given(
    raan=st.floats(0.0, 2 * math.pi),
    inc=st.floats(0.05, math.pi - 0.05),
    p=st.floats(6.6e6, 4.2e7),
    e=st.floats(0.0, 0.5),
    argp=st.floats(0.0, 2 * math.pi),
    u=st.floats(0.0, 2 * math.pi),
)
def test_state_round_trip(
    raan: float, inc: float, p: float, e: float, argp: float, u: float
) -> None:
    el = sailform.OrbitElements(raan, inc, p, e * math.cos(argp), e * math.sin(argp), u)
    state = el.to_state()
    assert state.shape == (6,) and state.dtype == np.float64
    back = sailform.OrbitElements.from_state(state)
    np.testing.assert_allclose(back.to_state(), state, rtol=1e-9, atol=1e-6)
    kep = el.to_kepler()
    np.testing.assert_allclose(kep.to_state(), state, rtol=1e-9, atol=1e-6)


def test_the_papers_deputy_is_an_ordinary_orbit() -> None:
    # The paper's negative inclinations (docs/method.md, sec. 6.4): (-32.2, -69.8) is (147.8, 69.8)
    # with u shifted by 180 deg.
    paper = sailform.orbit_elements_deg(-32.2, -69.8, 7.4e6, u_deg=10.0)
    c = paper.canonical()
    assert math.degrees(c.raan) == pytest.approx(147.8, abs=1e-12)
    assert math.degrees(c.inc) == pytest.approx(69.8, abs=1e-12)
    assert math.degrees(c.u) == pytest.approx(190.0, abs=1e-12)
    np.testing.assert_allclose(paper.flipped().to_state(), paper.to_state(), rtol=1e-12, atol=1e-6)


def test_degree_helpers() -> None:
    k = sailform.kepler_elements_deg(7e6, 0.1, 30.0, 40.0, 50.0, 60.0)
    assert k.inc == pytest.approx(math.radians(30.0))
    s = sailform.sun_direction_deg(90.0)
    np.testing.assert_allclose(
        s, [0.0, math.cos(math.radians(23.45)), math.sin(math.radians(23.45))], atol=1e-15
    )
    th0, th1 = sailform.longitudes_from_13a_deg(-32.2)
    assert th1 - th0 == pytest.approx(180.0)
    # (13a) back: the node from the longitude is one of the two branches.
    assert any(abs(((o + 32.2 + 180) % 360) - 180) < 1e-9 for o in sailform.raan_from_13a_deg(th0))


def test_differential_drift_is_eq_5() -> None:
    # Delta Omega = -(2 pi delta / mu) (cos i2 / p2^2 - cos i1 / p1^2) per revolution.
    body = sailform.EARTH
    chief = sailform.orbit_elements_deg(-32.2, -69.9, 7.4e6)
    deputy = sailform.orbit_elements_deg(-32.2, -69.8, 7.4e6)
    expected = (
        -(2 * math.pi * body.delta / body.mu)
        * (math.cos(deputy.inc) - math.cos(chief.inc))
        / 7.4e6**2
    )
    d = sailform.differential_j2_drift(chief, deputy)
    assert d.raan == pytest.approx(expected, rel=1e-12)
    assert (d.inc, d.p, d.q, d.k) == (0.0, 0.0, 0.0, 0.0)


def test_sun_synchronous_inclination_from_the_closed_form() -> None:
    # cos i = -(2 pi / 365.24219 d) / ((3/2) n J2 (R/a)^2), evaluated here independently; the
    # commonly tabulated 98.2 deg at 700 km altitude.
    import math

    import pytest
    import sailform

    body = sailform.EARTH
    for a in (7.0e6, 7.078137e6, 7.4e6):
        n = math.sqrt(body.mu / a**3)
        cos_i = -(2 * math.pi / (365.24219 * 86400.0)) / (
            1.5 * n * body.j2 * (body.radius / a) ** 2
        )
        expected = math.degrees(math.acos(cos_i))
        assert sailform.sun_synchronous_inclination_deg(a) == pytest.approx(expected, abs=1e-9)
    assert sailform.sun_synchronous_inclination_deg(body.radius + 700e3) == pytest.approx(
        98.19, abs=0.01
    )
    with pytest.raises(ValueError, match="`a` = 20000000"):
        sailform.sun_synchronous_inclination_deg(2.0e7)
    with pytest.raises(ValueError, match="`e` = 1.5"):
        sailform.sun_synchronous_inclination_deg(7.0e6, e=1.5)
