"""The closed loop in sweeps and the hold maps: the rows against :func:`sailform.maintain`
(an independent judgement of the same runs, written in Python from the time series), the
units the core declares, the ``sailform sweep`` and ``sailform hold-map`` commands."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sailform
from sailform.cli import main
from sailform.sweeps import column_unit

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "scenarios" / "maintain-paper.toml"


def short_paper(days: float = 1.0, **sail: Any) -> dict[str, Any]:
    """The shipped paper-orbit maintain scenario, ``days`` long."""
    d = sailform.load_scenario(PAPER).to_dict()
    d["simulation"].update(duration_days=days, duration_periods=None, duration_s=None)
    d["sail"].update(sail)
    return d


def test_the_loop_columns_and_their_units_come_from_the_core() -> None:
    assert column_unit("maintain_reflective.held_days") == "days"
    assert column_unit("maintain.max_deviation_m") == "m"
    assert column_unit("maintain_black.first_exceeded_days") == "days"
    assert column_unit("maintain.mean_area_to_mass") == "m^2/kg"
    assert column_unit("maintain.max_area_to_mass") == "m^2/kg"
    assert column_unit("maintain.duty") == "-"
    assert column_unit("maintain.reason_code") == "-"
    assert "maintain_reflective" in sailform.sweeps.STRATEGIES


@pytest.fixture(scope="module")
def loop_rows() -> tuple[sailform.SweepResult, list[dict[str, Any]]]:
    scenarios = [short_paper(1.0, area_to_mass=am) for am in (3.0, 15.0)]
    res = sailform.sweep(
        scenarios,
        strategies=["no_sail", "maintain_reflective"],
        threads=2,
        progress=False,
        limit_m=5.0,
    )
    return res, scenarios


def test_closed_loop_rows_agree_with_maintain(
    loop_rows: tuple[sailform.SweepResult, list[dict[str, Any]]],
) -> None:
    res, scenarios = loop_rows
    assert res.errors == [None, None]
    for k, d in enumerate(scenarios):
        one = dict(d)
        one["simulation"] = dict(d["simulation"], strategies=["maintain"])
        one["maintain"] = dict(d["maintain"], sails=["reflective"])
        out = sailform.maintain(one, limit_m=5.0).outcomes["maintain_reflective"]
        first = res["maintain_reflective.first_exceeded_days"][k]
        held = res["maintain_reflective.held_days"][k]
        code = res["maintain_reflective.reason_code"][k]
        if out.first_exceeded_days is None:
            assert math.isnan(first)
            assert held == pytest.approx(1.0, rel=1e-12)
            assert code == "held"
        else:
            assert first == out.first_exceeded_days
            assert held == first
            assert code != "held" and code
        assert res["maintain_reflective.max_deviation_m"][k] == out.max_deviation
        assert res["maintain_reflective.duty"][k] == pytest.approx(
            float(np.mean(out.history.duty)), rel=1e-12
        )
        assert res["maintain_reflective.plans"][k] == len(out.history)
        # The same run as the sweep's own strategy columns.
        assert res["maintain_reflective.et_max_deviation"][k] == pytest.approx(
            out.run.metrics["equal_time"]["max_deviation"] if out.run else math.nan, rel=0
        )


def test_loop_rows_write_csv_with_the_reason_code(
    loop_rows: tuple[sailform.SweepResult, list[dict[str, Any]]], tmp_path: Path
) -> None:
    res, _ = loop_rows
    path = res.write_csv(tmp_path / "rows.csv")
    with path.open() as f:
        rows = list(csv.reader(f))
    head = rows[0]
    assert "maintain_reflective.held_days [days]" in head
    j = head.index("maintain_reflective.reason_code [-]")
    assert all(r[j] for r in rows[1:])


def test_a_bad_limit_and_a_loop_without_sail_size() -> None:
    with pytest.raises(ValueError, match="limit_m"):
        sailform.sweep([short_paper()], strategies=["maintain"], limit_m=0.0, progress=False)
    d = short_paper()
    d["sail"]["area_to_mass"] = None
    res = sailform.sweep([d], strategies=["maintain"], progress=False)
    assert res.errors[0] is not None and "sail.area_to_mass" in res.errors[0]
    assert res["maintain.reason_code"][0] == ""


def test_cli_sweep_runs_the_closed_loop(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    grid = tmp_path / "grid.toml"
    grid.write_text(
        f'base = "{PAPER.as_posix()}"\n'
        'strategies = ["maintain_black"]\n'
        "[set.simulation]\nduration_days = 0.5\n"
        "[axes]\n'sail.area_to_mass' = [10.0, 15.0]\n",
        encoding="utf-8",
    )
    out = tmp_path / "rows.csv"
    assert main(["sweep", str(grid), "--out", str(out), "--quiet", "--limit-m", "20"]) == 0
    with out.open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2
    for r in rows:
        assert 0.0 < float(r["maintain_black.held_days [days]"]) <= 0.5
        assert r["maintain_black.reason_code [-]"]
    assert "strategies maintain_black" in capsys.readouterr().out


def test_hold_map_shapes_values_and_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            "hold-map",
            str(PAPER),
            "--days",
            "0.5",
            "--area-to-mass",
            "3,15",
            "--dinc",
            "0.1",
            "--limit-m",
            "5",
            "--out",
            str(tmp_path),
            "--quiet",
            "--dpi",
            "40",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "2 closed-loop runs" in text
    assert (tmp_path / "hold_map.png").stat().st_size > 0
    with (tmp_path / "hold_map.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["area_to_mass [m^2/kg]"]) for r in rows] == [3.0, 15.0]
    for r in rows:
        held = float(r["held_days [days]"])
        assert 0.0 < held <= 0.5
        assert (r["reason_code"] == "held") == (held == 0.5)
    # The function gives the same map as the command's file.
    m = sailform.hold_map(
        PAPER, area_to_mass=[3.0, 15.0], dinc_deg=[0.1], days=0.5, limit_m=5.0, progress=False
    )
    assert m.held_days.shape == (2, 1)
    assert [float(r["held_days [days]"]) for r in rows] == m.held_days[:, 0].tolist()


def test_hold_map_refuses_bad_input() -> None:
    with pytest.raises(ValueError, match="area_to_mass"):
        sailform.hold_map(PAPER, area_to_mass=[0.0], progress=False)
    with pytest.raises(ValueError, match="strategy"):
        sailform.hold_map(PAPER, strategy="kept", progress=False)
    with pytest.raises(ValueError, match="days"):
        sailform.hold_map(PAPER, days=-1.0, progress=False)
