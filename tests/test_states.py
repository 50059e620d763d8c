"""Absolute ECI states, the absolute epoch and the RTN relative state in runs and CSVs.

Expected values are computed here, independently of the core: the RTN rotation and the
rotating-frame velocity from the two ECI states in numpy (Vallado, sec. 6.8), the paper's
geocentric-to-OSC matrix (sec. 3) from the chief's elements, and Julian dates by calendar
arithmetic from J2000.
"""

from __future__ import annotations

import csv
import datetime as dt
import math
from pathlib import Path

import numpy as np
import pytest
import sailform
from sailform.report import write_csv


@pytest.fixture(scope="module")
def paper() -> sailform.SimulationResult:
    return sailform.simulate(sailform.paper_scenario())


def _rtn_numpy(chief: np.ndarray, deputy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r, v = chief[:, :3], chief[:, 3:]
    h = np.cross(r, v)
    e_r = r / np.linalg.norm(r, axis=1)[:, None]
    e_n = h / np.linalg.norm(h, axis=1)[:, None]
    e_t = np.cross(e_n, e_r)
    dr = deputy[:, :3] - r
    dv = deputy[:, 3:] - v
    rho = np.stack([np.sum(e * dr, axis=1) for e in (e_r, e_t, e_n)], axis=1)
    w = np.linalg.norm(h, axis=1) / np.sum(r * r, axis=1)
    # omega x rho with omega = (0, 0, w): (-w rho_T, w rho_R, 0).
    wxr = np.stack([-w * rho[:, 1], w * rho[:, 0], np.zeros_like(w)], axis=1)
    c_dv = np.stack([np.sum(e * dv, axis=1) for e in (e_r, e_t, e_n)], axis=1)
    return rho, c_dv - wxr


def test_rtn_state_is_the_rotation_of_the_eci_difference(paper: sailform.SimulationResult) -> None:
    for run in paper.runs.values():
        rho, rho_dot = _rtn_numpy(run.chief_state, run.deputy_state)
        assert len(rho) > 300
        np.testing.assert_allclose(run.rel_rtn, rho, rtol=0, atol=1e-7)
        np.testing.assert_allclose(run.rel_rtn_velocity, rho_dot, rtol=0, atol=1e-10)
        # The deputy really moves: km apart, metres per second.
        assert np.max(np.linalg.norm(rho, axis=1)) > 1000.0
        assert np.max(np.linalg.norm(rho_dot, axis=1)) > 1.0


def test_rtn_velocity_is_the_derivative_of_the_rtn_position(
    paper: sailform.SimulationResult,
) -> None:
    # Central differences of the sampled RTN position (5 deg of u apart, about 100 s) agree
    # with the rotating-frame velocity to the differencing error (a few mm/s).
    run = paper.runs["kept"]
    t, rho, v = run.t, run.rel_rtn, run.rel_rtn_velocity
    fd = (rho[2:] - rho[:-2]) / (t[2:] - t[:-2])[:, None]
    scale = np.max(np.abs(v))
    assert np.max(np.abs(fd - v[1:-1])) < 2e-3 * scale


def test_rtn_is_the_papers_frame_with_x3_radial_x1_transverse_x2_normal(
    paper: sailform.SimulationResult,
) -> None:
    run = paper.runs["kept"]
    rel = run.rel_equal_time  # (X1, X2, X3)
    np.testing.assert_allclose(run.rel_rtn[:, 0], rel[:, 2], atol=1e-7)  # R = X3
    np.testing.assert_allclose(run.rel_rtn[:, 1], rel[:, 0], atol=1e-7)  # T = X1
    np.testing.assert_allclose(run.rel_rtn[:, 2], rel[:, 1], atol=1e-7)  # N = X2
    # The paper's closed-form matrix (sec. 3) at t = 0 from the chief's scenario elements
    # (Omega = -32.2 deg, i = -69.9 deg, u = 0), rows X1, X2, X3, against the RTN axes of the
    # chief's ECI state.
    o, i, u = math.radians(-32.2), math.radians(-69.9), 0.0
    so, co, si, ci, su, cu = (
        math.sin(o),
        math.cos(o),
        math.sin(i),
        math.cos(i),
        math.sin(u),
        math.cos(u),
    )
    x1 = np.array([-co * su - so * ci * cu, -so * su + co * ci * cu, si * cu])
    x2 = np.array([so * si, -co * si, ci])
    x3 = np.array([co * cu - so * ci * su, so * cu + co * ci * su, si * su])
    s = run.chief_state[0]
    e_r = s[:3] / np.linalg.norm(s[:3])
    h = np.cross(s[:3], s[3:])
    e_n = h / np.linalg.norm(h)
    np.testing.assert_allclose(e_r, x3, atol=1e-12)
    np.testing.assert_allclose(e_n, x2, atol=1e-12)
    np.testing.assert_allclose(np.cross(e_n, e_r), x1, atol=1e-12)


def test_chief_state_is_on_its_circular_orbit(paper: sailform.SimulationResult) -> None:
    # The chief starts at p = 7400 km on the node line with the circular speed sqrt(mu / p).
    s = paper.runs["no_sail"].chief_state
    mu = paper.formation["env"]["body"]["mu"]
    assert np.linalg.norm(s[0, :3]) == pytest.approx(7.4e6, rel=1e-12)
    assert np.linalg.norm(s[0, 3:]) == pytest.approx(math.sqrt(mu / 7.4e6), rel=1e-12)
    assert s[0, 2] == pytest.approx(0.0, abs=1e-6)  # u = 0: in the equatorial plane
    # Radius stays within J2's few-km oscillation over the run.
    r = np.linalg.norm(s[:, :3], axis=1)
    assert np.all(np.abs(r - 7.4e6) < 2e4)


def test_paper_scenario_has_no_absolute_epoch(paper: sailform.SimulationResult) -> None:
    assert paper.epoch_jd is None
    assert np.all(np.isnan(paper.runs["kept"].jd_tt))


def test_dated_scenario_carries_julian_dates() -> None:
    data = sailform.paper_scenario().to_dict()
    data["sun"] = {"model": "analytic", "epoch": "2026-03-20T12:00:00"}
    data["simulation"]["duration_periods"] = 1
    result = sailform.simulate(data)
    # Julian date of 2026-03-20 12:00 TT from J2000 (2000-01-01 12:00 TT = JD 2451545.0).
    days = (dt.datetime(2026, 3, 20, 12) - dt.datetime(2000, 1, 1, 12)).days
    assert result.epoch_jd == 2451545.0 + days
    run = result.runs["kept"]
    np.testing.assert_allclose(run.jd_tt, 2451545.0 + days + run.t / 86400.0, rtol=0, atol=1e-9)


def test_csv_has_the_state_columns_with_units(
    paper: sailform.SimulationResult, tmp_path: Path
) -> None:
    path = write_csv(tmp_path / "kept.csv", paper.runs["kept"])
    with path.open(encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    for name in ("chief_x [m]", "deputy_vz [m/s]", "rel_rtn_r [m]", "rel_rtn_vn [m/s]"):
        assert name in header
    assert "jd_tt [d]" in header
    j = header.index("rel_rtn_t [m]")
    k = header.index("rel_equal_time_x1 [m]")
    assert float(rows[10][j]) == pytest.approx(float(rows[10][k]), abs=1e-6)
