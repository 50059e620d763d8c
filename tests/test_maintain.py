"""Keeping a formation: the `maintain` scenarios, `sailform.maintain` and `sailform maintain`.

These check what the Python side adds (shapes, the envelopes against an independent
computation, the verdicts, the files); they do not assert that the controller meets any limit.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sailform
from sailform.cli import main
from sailform.maintain import SailHistory, _failure_reason, format_length
from test_cli import check_png

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
LABELS = ["no_sail", "kept", "retargeted", "maintain_black", "maintain_reflective"]
SPR = 12


def short(name: str = "maintain-paper.toml", days: float = 1.0) -> dict[str, Any]:
    """A shipped scenario, shortened to ``days`` days at ``SPR`` samples per revolution."""
    d = sailform.load_scenario(SCENARIOS / name).to_dict()
    d["simulation"].update(duration_days=days, samples_per_rev=SPR)
    return d


@pytest.fixture(scope="module")
def result() -> sailform.MaintainResult:
    return sailform.maintain(short())


def test_the_shipped_scenarios_parse_and_list_both_sails() -> None:
    for name in ("maintain-paper.toml", "maintain-sso.toml"):
        s = sailform.load_scenario(SCENARIOS / name)
        assert s.data["maintain"]["sails"] == ["black", "reflective"]
        runs = s.resolve()["runs"]
        assert [r["label"] for r in runs] == LABELS
        assert [r["sail"]["reflectivity"] for r in runs[-2:]] == [0.0, 1.0]


@pytest.mark.parametrize(
    ("maintain", "needle"),
    [
        ({"binz": 3}, "unknown field `maintain.binz`"),
        ({"max_tilt_deg": 95.0}, "`maintain.max_tilt_deg` = 95 is invalid"),
        ({"tau_revs": -1.0}, "`maintain.tau_revs` = -1 is invalid"),
        ({"sails": ["grey"]}, '`maintain.sails` = "grey" is invalid'),
        ({"along_track_weight": 1.5}, "`maintain.along_track_weight` = 1.5 is invalid"),
    ],
)
def test_bad_maintain_table_names_the_field(maintain: dict[str, Any], needle: str) -> None:
    d = short()
    d["maintain"] = maintain
    with pytest.raises(sailform.ScenarioError, match=needle.replace("(", r"\(")):
        sailform.Scenario.from_dict(d)


def test_outcomes_have_the_documented_shapes(result: sailform.MaintainResult) -> None:
    assert list(result.outcomes) == LABELS
    assert result.duration_days == pytest.approx(1.0)
    for label, o in result.outcomes.items():
        assert o.ran and o.run is not None and o.run.strategy == label
        m = len(o.t_rev)
        assert m >= 10
        for a, shape in [
            (o.t_rev, (m,)),
            (o.t_rev_days, (m,)),
            (o.envelope, (m, 3)),
            (o.max_envelope, (3,)),
            (o.eclipse_per_rev, (m,)),
        ]:
            assert a.shape == shape and a.dtype == np.float64, label
            assert not a.flags.writeable
        np.testing.assert_allclose(o.t_rev_days, o.t_rev / 86400.0)
        h = o.history
        n = len(h)
        for a in (h.t, h.t_days, h.duty, h.mean_effective_area_to_mass, h.max_tilt):
            assert a.shape == (n,) and a.dtype == np.float64
        assert h.residual_m.shape == (n, 5) and len(h.limits) == n
        assert np.all((h.duty >= 0.0) & (h.duty <= 1.0))
        assert 0.0 <= o.eclipse_fraction <= 1.0
        assert o.verdict.startswith(("held within 50 m", "FAILED: exceeded 50 m at day"))
    assert len(result.outcomes["no_sail"].history) == 0
    assert len(result.outcomes["kept"].history) == 1
    # The closed loop re-plans once per revolution of the deputy, from its plan events.
    black = result.outcomes["maintain_black"]
    assert len(black.history) == len(black.run.plan_events) >= 10  # type: ignore[union-attr]
    # A black sail only faces the Sun (eq. 7): no tilt on any arc that fires.
    tilt = black.history.max_tilt
    assert np.all(tilt[np.isfinite(tilt)] == 0.0)
    # The sail each revolution needed, from the requirement LP on its own columns: positive
    # where some sail meets the target, NaN where none does (a black sail's force is along
    # -S, so once the Sun leaves the normal no size cancels the node without moving p and e,
    # docs/method.md sec. 8.4); the run's largest (up to its first exceedance) is one of them.
    need = black.history.required_area_to_mass
    assert need.shape == (len(black.history),)
    assert np.all(need[np.isfinite(need)] > 0.0)
    x = black.max_area_to_mass
    assert math.isnan(x) if not np.isfinite(need).any() else x in set(need.tolist())
    refl = result.outcomes["maintain_reflective"]
    assert 0.0 < refl.max_area_to_mass < math.inf


def test_envelope_matches_the_trajectory(result: sailform.MaintainResult) -> None:
    # Independently of the core's metric: from rel_equal_time, the deviation of each sample
    # from the same sample of the first revolution, and its largest |component| over each
    # later revolution.
    for label, o in result.outcomes.items():
        run = o.run
        assert run is not None
        rel = run.rel_equal_time
        n = len(rel)
        m = len(o.t_rev)
        expected = np.zeros((m, 3))
        for k in range(m):
            rows = np.arange((k + 1) * SPR, min((k + 2) * SPR, n))
            first = rel[rows - (k + 1) * SPR]
            expected[k] = np.max(np.abs(rel[rows] - first), axis=0)
        np.testing.assert_allclose(o.envelope, expected, rtol=1e-12, atol=1e-9, err_msg=label)
        np.testing.assert_array_equal(o.t_rev, run.t[(np.arange(m) + 1) * SPR])
        np.testing.assert_allclose(o.max_envelope, expected.max(axis=0), rtol=1e-12)
        assert o.max_deviation == pytest.approx(expected.max())
        over = np.nonzero(np.any(np.abs(rel - rel[np.arange(n) % SPR]) > 50.0, axis=1))[0]
        assert o.first_exceeded == (run.t[over[0]] if len(over) else None)


def test_verdicts_state_the_numbers() -> None:
    tiny = sailform.maintain(short(days=0.5), limit_m=1e-6)
    for o in tiny.outcomes.values():
        assert not o.within_limit and o.first_exceeded is not None
        assert o.verdict.startswith(
            f"FAILED: exceeded 1e-06 m at day {o.first_exceeded / 86400.0:.1f}; "
            f"max {format_length(o.max_deviation)}; reason: "
        ), o.verdict
        assert o.reason and o.reason in o.verdict
    huge = sailform.maintain(short(days=0.5), limit_m=1e9)
    for o in huge.outcomes.values():
        assert o.within_limit and o.first_exceeded is None and o.reason == ""
        assert o.verdict == (
            f"held within 1e+09 m for {o.duration / 86400.0:.1f} days "
            f"(max {format_length(o.max_deviation)})"
        )
    assert "held within" in huge.table() and "FAILED" in tiny.table()


def test_the_reason_is_the_explanation_most_often_reported() -> None:
    def missed(message: str) -> dict[str, Any]:
        return {"code": "missed", "channel": "a", "message": message}

    def shadow(message: str) -> dict[str, Any]:
        return {"code": "shadow", "message": message}

    def event(t: float, limits: list[dict[str, Any]]) -> dict[str, Any]:
        return {
            "t": t,
            "duty": 0.5,
            "mean_effective_area_to_mass": 1.0,
            "shadow_fraction": 0.0,
            "sun_normal_angle": 0.1,
            "residual_m": [0.0] * 5,
            "limits": limits,
            "arcs": [
                {
                    "u_start": 0.0,
                    "u_end": 1.0,
                    "area_to_mass": 10.0,
                    "attitude": {"kind": "sun_cone", "cos_beta": 0.5, "azimuth": 0.0},
                }
            ],
        }

    h = SailHistory.from_plan_events(
        [
            event(
                0.0,
                [missed("a misses its target by 1.0 (2.0 m)"), shadow("3% of the orbit in shadow")],
            ),
            event(1.0, [missed("a misses its target by 4.0 (5.0 m)")]),
            event(2.0, [shadow("5% of the orbit in shadow")]),
            event(3.0, [missed("a misses its target by 6.5e-3 (7.0 m)")]),
        ]
    )
    # Counted by kind (the limit's code and element); the latest wording is quoted.
    assert _failure_reason("maintain_black", h) == (
        "a misses its target by 6.5e-3 (7.0 m) (the planner's explanation in 3 of 4 revolutions)"
    )
    assert h.max_tilt == pytest.approx(np.full(4, math.acos(0.5)))
    assert h.peak_effective_area_to_mass == pytest.approx(np.full(4, 5.0))
    assert "no sail" in _failure_reason("no_sail", SailHistory.empty())


def test_an_infeasible_kept_design_is_reported_not_run() -> None:
    # The SSO scenario's 8 m^2/kg is less than the design at t = 0 needs.
    r = sailform.maintain(short("maintain-sso.toml", days=0.25))
    kept = r.outcomes["kept"]
    assert list(r.outcomes) == LABELS
    assert not kept.ran and not kept.within_limit and kept.run is None
    assert kept.verdict.startswith("NOT RUN: the paper's design at t = 0 is infeasible: ")
    assert "8.0000 m^2/kg" in kept.verdict
    assert "not run" in r.table()
    assert r.summary()["strategies"]["kept"]["ran"] is False


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"limit_m": 0.0}, "limit_m = 0.0 is invalid"),
        ({"limit_m": float("nan")}, "limit_m = nan is invalid"),
        ({"days": -2.0}, "days = -2.0 is invalid"),
        ({"days": "long"}, "days = 'long' is invalid"),
    ],
)
def test_bad_arguments_name_the_argument_and_value(kwargs: dict[str, Any], needle: str) -> None:
    with pytest.raises(ValueError, match=needle):
        sailform.maintain(short(), **kwargs)


def test_progress_reaches_one() -> None:
    seen: list[float] = []
    sailform.maintain(short(days=0.25), progress=seen.append)
    assert seen and seen[-1] == pytest.approx(1.0)
    assert all(0.0 <= x <= 1.0 for x in seen)


def _run_cli(argv: list[str]) -> tuple[int, str]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(argv)
    return code, buf.getvalue()


def test_cli_writes_the_table_figures_csv_and_json(tmp_path: Path) -> None:
    f = tmp_path / "short.toml"
    text = (
        (SCENARIOS / "maintain-paper.toml")
        .read_text()
        .replace("samples_per_rev = 24", f"samples_per_rev = {SPR}")
    )
    f.write_text(text)
    out = tmp_path / "out"
    code, printed = _run_cli(["maintain", str(f), "--days", "1", "--out", str(out), "--quiet"])
    assert code == 0
    assert "strategy" in printed and "maintain_reflective" in printed
    for label in LABELS:
        assert f"{label}: " in printed
        check_png(out / f"{label}.png")
    check_png(out / "comparison.png")
    lines = (out / "envelopes.csv").read_text().splitlines()
    assert lines[0].startswith("# sailform maintain")
    assert lines[1] == "strategy,t_s,t_days,along_m,cross_m,radial_m,eclipse"
    rows = [line.split(",") for line in lines[2:]]
    assert {r[0] for r in rows} == set(LABELS)
    summary = json.loads((out / "maintain.json").read_text())
    assert summary["limit_m"] == 50.0 and summary["duration_days"] == pytest.approx(1.0)
    assert list(summary["strategies"]) == LABELS
    for s in summary["strategies"].values():
        assert s["verdict"].startswith(("held", "FAILED"))
        assert len([r for r in rows if r[0] == s["strategy"]]) > 0
    # --json prints the summary instead of the table; --limit-m reaches the verdicts.
    code, printed = _run_cli(
        [
            "maintain",
            str(f),
            "--days",
            "0.2",
            "--out",
            str(out),
            "--quiet",
            "--json",
            "--limit-m",
            "1e9",
        ]
    )
    assert code == 0
    data = json.loads(printed)
    assert all(s["within_limit"] for s in data["strategies"].values())


def test_cli_bad_input_exits_2_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text((SCENARIOS / "maintain-paper.toml").read_text() + "\n[maintain.extra]\n")
    assert main(["maintain", str(bad), "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "maintain" in err
    bad.write_text(
        (SCENARIOS / "maintain-paper.toml").read_text().replace("tau_revs = 15", "tau_revs = 0")
    )
    assert main(["maintain", str(bad), "--out", str(tmp_path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "`maintain.tau_revs` = 0 is invalid" in err
    ok = str(SCENARIOS / "maintain-paper.toml")
    assert main(["maintain", ok, "--limit-m", "-1", "--out", str(tmp_path), "--quiet"]) == 2
    assert "limit_m = -1.0 is invalid" in capsys.readouterr().err
    assert main(["maintain", str(tmp_path / "nope.toml"), "--quiet"]) == 2
    assert "nope.toml" in capsys.readouterr().err


def test_a_run_that_stops_early_fails_alone_with_its_error() -> None:
    # A step budget that the reflective closed loop exhausts before the end of the day: the
    # other run is still judged, and the stopped one's verdict gives the error.
    d = short(days=1.0)
    d["simulation"]["strategies"] = ["no_sail", "maintain"]
    d["maintain"]["sails"] = ["reflective"]
    d["integrator"]["max_steps"] = 300
    r = sailform.maintain(d, limit_m=1e9)
    assert list(r.outcomes) == ["no_sail", "maintain_reflective"]
    assert r.outcomes["no_sail"].verdict.startswith("held within 1e+09 m for 1.0 days")
    o = r.outcomes["maintain_reflective"]
    assert not o.ran and not o.within_limit and o.stopped.startswith("the run stopped (")
    assert "max_steps = 300" in o.stopped
    assert o.verdict == f"FAILED: {o.stopped}"
    assert r.summary()["strategies"]["maintain_reflective"]["stopped"] == o.stopped


def test_a_retargeted_design_never_feasible_says_the_sail_stayed_off() -> None:
    r = sailform.maintain(short("maintain-sso.toml", days=0.25))
    o = r.outcomes["retargeted"]
    assert np.all(o.history.duty == 0.0) and len(o.history) > 0
    assert f"infeasible in all {len(o.history)} revolutions" in o.verdict


def test_an_exception_from_progress_stops_the_run() -> None:
    def stop(fraction: float) -> None:
        if fraction > 0.1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sailform.maintain(short(), progress=stop)


def test_cli_ctrl_c_exits_130(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    import sailform.cli

    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(sailform.cli, "maintain", interrupted)
    ok = str(SCENARIOS / "maintain-paper.toml")
    assert main(["maintain", ok, "--out", str(tmp_path), "--quiet"]) == 130
    assert "interrupted" in capsys.readouterr().err


def _loop_only(name: str, days: float, area_to_mass: float) -> dict[str, Any]:
    """A shipped scenario with the reflective closed loop alone, ``days`` days long, with a
    sail of ``area_to_mass`` [m^2/kg]."""
    d = short(name, days)
    d["simulation"]["strategies"] = ["maintain"]
    d["maintain"]["sails"] = ["reflective"]
    d["sail"]["area_to_mass"] = area_to_mass
    return d


def test_the_paper_orbit_holds_within_50_m_for_10_days_at_30_m2_per_kg() -> None:
    # The requirement: the paper's orbit with the Sun moving, a 30 m^2/kg sail, within 50 m
    # (the bound is 25 days; 10 days is its CI-length part). Without a sail the same
    # formation leaves 50 m within hours (the differential J2 drift).
    d = _loop_only("maintain-paper.toml", 10.0, 30.0)
    d["maintain"]["max_slew_rate_deg_s"] = 0.0  # instantaneous turns, as the bound assumes
    r = sailform.maintain(d)
    o = r.outcomes["maintain_reflective"]
    assert o.within_limit, o.verdict
    assert o.max_deviation < 50.0


def test_the_paper_orbit_at_30_m2_per_kg_fails_and_its_verdict_names_the_sail() -> None:
    # Past day 20 the Sun is some 57 deg from the paper orbit's normal with 29 % of it in
    # shadow, and no profile on the loop's columns holds the 50 m box much longer (the
    # horizon LP, docs/method.md sec. 8.6): the run fails, and its verdict names the cause,
    # the sail, with the requirement LP's number, which exceeds the sail it flew.
    d = _loop_only("maintain-paper.toml", 22.0, 30.0)
    d["maintain"]["max_slew_rate_deg_s"] = 0.0
    o = sailform.maintain(d).outcomes["maintain_reflective"]
    assert not o.within_limit
    assert o.first_exceeded_days is not None and o.first_exceeded_days > 10.0
    assert "the sail is too small" in o.reason, o.reason
    needed = float(o.reason.split("the target needs A/m0 >= ")[1].split(" ")[0])
    assert needed > 30.0, o.reason


def test_a_sail_too_small_fails_and_its_verdict_names_the_shortfall() -> None:
    # 1 m^2/kg on the SSO cannot cancel the differential node drift (the requirement LP needs
    # several m^2/kg there): every plan misses by far more than the 0.2 m reporting threshold,
    # and the verdict names that limit and its cause.
    r = sailform.maintain(_loop_only("maintain-sso.toml", 0.5, 1.0))
    o = r.outcomes["maintain_reflective"]
    assert not o.within_limit
    assert "the plan misses by" in o.reason and "the sail is too small" in o.reason
    codes = [c for row in o.history.limit_codes for c in row]
    assert "shortfall:sail_too_small" in codes
    # The requirement LP on the loop's own columns says so with its number: the smallest
    # A/m0 that meets the target is larger than the sail.
    needs = [
        float(x["required_area_to_mass"])
        for e in o.run.plan_events
        for x in e["limits"]
        if x["code"] == "shortfall" and x["cause"] == "sail_too_small"
    ]
    assert needs and min(needs) > 1.0
    assert "the target needs A/m0 >= " in o.reason


def test_the_sso_holds_within_20_m_at_7_m2_per_kg_through_its_worst_season() -> None:
    # The requirement: the dawn-dusk SSO within 20 m on every axis with a 7 m^2/kg sail. Its
    # hardest weeks follow the June solstice (the Sun some 32 deg from the orbit normal, 12 %
    # of the orbit in shadow), where the loop used to fail first; this is 20 of those days:
    # the shipped scenario started on 2027-06-01, with the chief's node where the year-long
    # run's is then (a Sun-synchronous node advances at the mean solar rate, 0.98565 deg/day,
    # 73 days after the shipped epoch). Without a sail the formation leaves 20 m within hours.
    d = short("maintain-sso.toml", 20.0)
    d["simulation"]["samples_per_rev"] = 24
    d["simulation"]["strategies"] = ["maintain"]
    d["maintain"]["sails"] = ["reflective"]
    d["sail"]["area_to_mass"] = 7.0
    d["maintain"]["max_slew_rate_deg_s"] = 0.0  # the requirement is for instantaneous turns
    d["sun"]["epoch"] = "2027-06-01T12:00:00"
    node = d["chief"]["raan_deg"] + 0.98565 * 73.0
    d["chief"]["raan_deg"] = d["deputy"]["raan_deg"] = node
    r = sailform.maintain(d, limit_m=20.0)
    o = r.outcomes["maintain_reflective"]
    assert o.within_limit, o.verdict
    assert np.all(o.max_envelope <= 20.0), o.max_envelope


def test_a_failure_with_its_targets_met_names_the_in_revolution_along_track_displacement() -> None:
    # A closed loop whose plans met their targets, while the along-track error grew by what
    # the plans' in-revolution displacement D says, beyond the averaged model's -3 pi m per
    # revolution per metre of mean a: the verdict names that cause with its numbers. The
    # history is built from that model (ds = D - 3 pi a per revolution), not from a run.
    n = 60
    t = np.arange(n) * 6300.0
    d_in = np.where(np.arange(n) < 40, -1.0, -12.0)
    a_err = np.full(n, -0.2)
    s = np.concatenate([[0.0], np.cumsum(d_in - 3.0 * math.pi * a_err)[:-1]])

    def event(j: int) -> dict[str, Any]:
        return {
            "t": float(t[j]),
            "duty": 0.2,
            "mean_effective_area_to_mass": 1.0,
            "shadow_fraction": 0.28,
            "sun_normal_angle": 0.93,
            "residual_m": [0.0] * 5,
            "limits": [],
            "arcs": [],
            "along_track_in_revolution": float(d_in[j]),
            "error": {
                "elements": [0.0, 0.0, float(a_err[j]), 0.0, 0.0],
                "along_track": float(s[j]),
            },
        }

    h = SailHistory.from_plan_events([event(j) for j in range(n)])
    assert h.along_track_in_revolution == pytest.approx(d_in)
    reason = _failure_reason("maintain_reflective", h, float(t[-1]))
    assert "the planner met its targets" in reason
    assert "along-track displacement within each revolution (up to -12.0 m" in reason, reason
    assert "accounts for 100%" in reason, reason
    # Without the in-revolution column (a design's history, or an older run) it says what
    # it knows, no more.
    plain = [dict(event(j)) for j in range(n)]
    for e in plain:
        del e["along_track_in_revolution"]
    h0 = SailHistory.from_plan_events(plain)
    assert "averaged model of the sail misses" in _failure_reason(
        "maintain_reflective", h0, float(t[-1])
    )
