"""Design-space maps: shapes, the paper's value, the seasons, bad input and the CLI."""

from __future__ import annotations

import contextlib
import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest
import sailform
from sailform import plotting
from sailform.cli import main
from test_cli import check_png

# The paper's A cos(beta)/m0 from design.rs's closed form (after 13c), Sun from (13a).
PAPER_AREA_TO_MASS = 9.303


@pytest.fixture(scope="module")
def small_map() -> sailform.RequirementMap:
    return sailform.required_area_map(
        radii=[7.0e6, 7.4e6, 8.0e6],
        dincs=np.radians([0.01, 0.02, 0.05, 0.1]),
        days=[sailform.SEASONS_2026["March equinox"], sailform.SEASONS_2026["June solstice"]],
    )


def test_map_columns_have_the_grid_shape(small_map: sailform.RequirementMap) -> None:
    assert small_map["area_to_mass"].shape == (2, 3, 4, 2)
    assert small_map["area_to_mass"].dtype == np.float64
    assert not small_map["area_to_mass"].flags.writeable
    assert np.array_equal(small_map["radius"][0, :, 0, 0], [7.0e6, 7.4e6, 8.0e6])
    assert np.array_equal(small_map["reflectivity"][0, 0, 0], [0.0, 0.9])
    assert small_map.units["area_to_mass"] == "m^2/kg"
    assert small_map.units["dinc"] == "rad"


def test_a_map_with_progress_is_the_same_map(small_map: sailform.RequirementMap) -> None:
    # Each point is its own LP: computing the map slice by slice, to report progress between
    # slices, must give the very same bits as one call.
    calls: list[tuple[int, int]] = []
    m = sailform.required_area_map(
        radii=small_map.radii,
        dincs=small_map.dincs,
        days=small_map.days,
        progress=lambda done, total: calls.append((done, total)),
    )
    for name in small_map.columns:
        assert np.array_equal(m[name], small_map[name], equal_nan=True), name
    n = small_map["area_to_mass"].size
    assert calls[-1] == (n, n)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert len(calls) == small_map.days.size * small_map.radii.size


def test_black_cannot_hold_and_reflective_grows_with_the_inclination_difference(
    small_map: sailform.RequirementMap,
) -> None:
    am = small_map["area_to_mass"]
    # A dawn-dusk orbit's normal is at least i - 90 deg (about 8-13 deg) from the Sun.
    assert (small_map["reason"][..., 0] == 1).all()
    assert np.isnan(am[..., 0]).all()
    assert (small_map["node_only_area_to_mass"][..., 0] > 0).all()
    refl = am[..., 1]
    assert (np.diff(refl, axis=2) > 0).all()
    # Eq. (5): linear in the inclination difference (0.1 deg needs twice 0.05 deg's sail).
    np.testing.assert_allclose(refl[:, :, 3] / refl[:, :, 2], 2.0, rtol=0.02)


def test_the_seasons_put_the_node_where_the_sun_is(small_map: sailform.RequirementMap) -> None:
    # LTAN 18:00: the node 90 deg east of the Sun's right ascension. At the 2026 March
    # equinox and June solstice (the published dates of SEASONS_2026) the Sun's longitude of
    # date is 0 and 90 deg; the analytic Sun is referred to the equinox of J2000, which
    # general precession (5028.8"/century, IAU 1976) has moved 0.366 deg by then. RA and
    # declination follow from the longitude by the ecliptic-to-equator rotation; the
    # series itself is good to about 0.3 deg per century from 2000 (Montenbruck & Gill).
    eps = sailform.OBLIQUITY_J2000
    years = (small_map.days - 1.0) / 365.25 + 26.0 - 0.5 / 365.25
    lam = np.radians(np.array([0.0, 90.0]) - 5028.8 / 3600.0 * years / 100.0)
    ra = np.degrees(np.arctan2(np.cos(eps) * np.sin(lam), np.cos(lam)))
    dec = np.degrees(np.arcsin(np.sin(eps) * np.sin(lam)))
    raan = np.degrees(small_map["raan"][:, 0, 0, 0])
    np.testing.assert_allclose(raan, ra + 90.0, atol=0.12)
    # The Sun-normal angle of a dawn-dusk orbit is (i - 90 deg) + the Sun's declination.
    inc = np.degrees(small_map["chief_inc"][:, 0, 0, 0])
    ang = np.degrees(small_map["sun_normal_angle"][:, 0, 0, 0])
    np.testing.assert_allclose(ang, inc - 90.0 + dec, atol=0.05)


def test_the_papers_case_needs_the_papers_sail(paper: sailform.Scenario) -> None:
    closed = sailform.design(paper).required_area_to_mass
    assert closed == pytest.approx(PAPER_AREA_TO_MASS, abs=1e-3)
    black = sailform.required_area_to_mass(paper)
    assert black.feasible and black.reason == ""
    assert black.node_only_area_to_mass == pytest.approx(closed, rel=1e-3)
    assert closed <= black.area_to_mass < 1.06 * closed
    mirror = sailform.required_area_to_mass(paper, reflectivity=0.9)
    assert mirror.area_to_mass < black.area_to_mass


def test_the_sun_angle_curve() -> None:
    c = sailform.required_area_vs_sun_angle(
        angles=np.radians([0.0, 10.0, 30.0]), reflectivities=(0.0, 1.0)
    )
    assert c["area_to_mass"].shape == (2, 3, 2)
    # A black sail sized for the node alone: the normal force is cos(angle) of the paper's.
    node = c["node_only_area_to_mass"][0, :, 0]
    np.testing.assert_allclose(node * np.cos(c.angles), PAPER_AREA_TO_MASS, rtol=3e-3)
    assert np.isnan(c["area_to_mass"][:, 1:, 0]).all()
    # A perfect mirror facing the Sun pushes 2 P A/m0 (eq. 6): half the black sail's size
    # (within the node regression's few % at the design instant).
    assert c["area_to_mass"][0, 0, 1] == pytest.approx(0.5 * c["area_to_mass"][0, 0, 0], rel=0.06)
    assert np.isfinite(c["area_to_mass"][..., 1]).all()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"radii": [7.0e6, 2.0e7]}, "radii.*20000000"),
        ({"dincs": [math.nan]}, "`dincs` value nan"),
        ({"reflectivities": (0.0, 1.5)}, "`reflectivities` value 1.5"),
        ({"shadow": "bogus"}, "`shadow` = 'bogus'"),
        ({"tolerance": 0.0}, "`tolerance` = 0 is invalid"),
        ({"days": []}, "`days` must be a non-empty"),
    ],
)
def test_bad_map_input_is_a_value_error_naming_it(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        sailform.required_area_map(**kwargs)  # type: ignore[arg-type]


def test_bad_requirement_input() -> None:
    with pytest.raises(ValueError, match="`reflectivity` = 2"):
        sailform.required_area_to_mass(reflectivity=2.0)
    with pytest.raises(ValueError, match="`bins` = 2"):
        sailform.required_area_to_mass(bins=2)


def test_the_map_figure_labels_the_black_sails_failure(
    small_map: sailform.RequirementMap,
) -> None:
    from matplotlib.figure import Figure

    fig = plotting.figure_requirement_map(small_map)
    assert isinstance(fig, Figure)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("cannot hold: the Sun is off the orbit normal" in t for t in titles)


def test_the_map_panels_keep_their_minor_ticks(small_map: sailform.RequirementMap) -> None:
    # The log inclination axis is drawn with its minor ticks as tick markers: on a decade
    # axis they sit at k 10^n, k = 2..9 (the log scale's own subdivision), within the range
    # of the map's inclination differences, on every panel.
    from matplotlib.lines import Line2D

    fig = plotting.figure_requirement_map(small_map)
    lo, hi = np.degrees(small_map.dincs.min()), np.degrees(small_map.dincs.max())
    expected = [
        k * 10.0**n
        for n in range(-4, 1)
        for k in range(2, 10)
        if lo * (1 - 1e-9) <= k * 10.0**n <= hi * (1 + 1e-9)
    ]
    panels = [ax for ax in fig.axes if ax.get_yscale() == "log" and ax.get_title()]
    assert len(panels) == small_map.days.size * small_map.reflectivities.size
    for ax in panels:
        marks = [a for a in ax.lines if isinstance(a, Line2D) and a.get_marker() == 0]
        assert len(marks) == 1
        assert np.allclose(np.sort(np.asarray(marks[0].get_ydata(), float)), expected)
        assert len(ax.yaxis.get_minorticklocs()) == 0  # no Tick objects besides


def test_the_maps_command_writes_pngs_and_csvs(tmp_path: Path) -> None:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["maps", "--out", str(tmp_path)])
    assert code == 0
    out = buf.getvalue()
    assert "paper's case" in out and "1 m^2/kg at" in out
    for name in ("requirement_map.png", "requirement_vs_sun_angle.png"):
        check_png(tmp_path / name)
    with (tmp_path / "requirement_map.csv").open(encoding="utf-8") as f:
        assert f.readline().startswith("# sailform")
        rows = list(csv.reader(f))
    assert rows[0][:3] == ["day [day]", "radius [m]", "dinc [rad]"]
    assert len(rows) == 1 + 4 * 21 * 25 * 2


def test_the_maps_command_refuses_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["maps", "--out", "unused", "--threads", "-1"]) == 2
    assert "`threads` = -1" in capsys.readouterr().err


def test_a_sweep_grid_of_scenarios() -> None:
    g = sailform.required_area_sweep({"dinc_deg": [0.05, 0.1]}, reflectivities=(0.0, 0.9))
    assert g["area_to_mass"].shape == (2, 2)
    one = sailform.required_area_to_mass(reflectivity=0.9)
    assert g["area_to_mass"][1, 1] == pytest.approx(one.area_to_mass, rel=1e-12)
    assert g["area_to_mass"][0, 1] == pytest.approx(0.5 * one.area_to_mass, rel=0.01)
    with pytest.raises(ValueError, match="bogus"):
        sailform.required_area_sweep({"chief.bogus": [1.0]})


def test_finer_normals_need_no_larger_sail() -> None:
    # The LP picks the best of a finite set of normals: a superset (tilts 10, 20, ... 60 deg
    # contain 20, 40, 60 deg; 16 azimuths contain the 8) can only do as well or better.
    kw = {"angles": np.radians([30.0, 45.0]), "sun_azimuths": [0.0], "reflectivities": (0.9,)}
    coarse = sailform.required_area_vs_sun_angle(**kw)  # type: ignore[arg-type]
    fine = sailform.required_area_vs_sun_angle(**kw, tilts=6, normal_azimuths=16)  # type: ignore[arg-type]
    assert (fine["area_to_mass"] <= coarse["area_to_mass"] * (1 + 1e-6)).all()
    # The planner's rule, one for the LP and the closed loop: at least one azimuth.
    with pytest.raises(ValueError, match="`azimuths` = 0 is invalid: must be in"):
        sailform.required_area_to_mass(normal_azimuths=0)
