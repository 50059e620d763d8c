"""The command line: exit codes, output files and figures."""

from __future__ import annotations

import json
import math
import os
import signal
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sailform
from conftest import long_scenario
from sailform.cli import main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURES = [
    "fig5_relative_motion_no_sail.png",
    "fig6_relative_motion_sail.png",
    "fig7_sail_acceleration.png",
    "fig8_trajectory_3d_no_sail.png",
    "fig9_trajectory_3d_sail.png",
]


def check_png(path: Path, size: tuple[int, int] | None = None) -> None:
    """A valid PNG of sensible size with drawn content (not blank); of ``size`` (width,
    height) [pixels] if given."""
    import matplotlib.image

    raw = path.read_bytes()
    assert raw[:8] == PNG_SIGNATURE, path
    # The first chunk is IHDR: length, type, then width and height (big-endian).
    assert raw[12:16] == b"IHDR"
    width, height = struct.unpack(">II", raw[16:24])
    assert 400 <= width <= 4000 and 300 <= height <= 4000, (path, width, height)
    if size is not None:
        assert (width, height) == size, (path, width, height)
    assert 10_000 < len(raw) < 3_000_000, (path, len(raw))
    img = matplotlib.image.imread(path)
    assert img.shape[:2] == (height, width)
    rgb = img[..., :3]
    assert rgb.std() > 0.05, f"{path} looks blank"
    # A fair share of the pixels is not background white.
    assert (rgb.min(axis=-1) < 0.9).mean() > 0.02, f"{path} has almost nothing drawn"


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("reproduce")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["reproduce", "--out", str(out), "--quiet"])
    assert code == 0
    return out, buf.getvalue()


def _paper_conditions() -> tuple[float, float]:
    """th from (13a) and i2 from (13b) [deg] for the paper's node, from the paper's formulas."""
    raan, eps = math.radians(-32.2), math.radians(23.45)
    th = math.atan2(1.0, -math.tan(raan) * math.cos(eps))  # cot th = -tan(Omega2) cos(eps)
    cot = 1.0 / math.tan(th)
    tan_i2 = -(cot**2 + math.cos(eps) ** 2) / (math.cos(eps) * math.sin(eps)) * math.cos(raan)
    return math.degrees(th), math.degrees(math.atan(tan_i2))


def test_reproduce_prints_the_paper_comparison(reproduced: tuple[Path, str]) -> None:
    out, text = reproduced
    th, i2 = _paper_conditions()
    for needle in (
        "Sun longitude th from (13a)",
        f"{th:.3f}",
        f"{i2:.3f}",
        "A cos(beta) / m0",
        "9.30",
        "~10",
        "[0, 180]",
        "drift without sail, equal u",
        "drift without sail, equal time",
        "drift with sail, equal u",
        "drift with sail, equal time",
        "practically none",
        "integrated / averaged",
    ):
        assert needle in text, needle
    assert (out / "table.txt").read_text().startswith("quantity")
    doc = json.loads((out / "result.json").read_text())
    assert [r["strategy"] for r in doc["runs"]] == ["no_sail", "kept"]


# Each figure's size [inches] at the default 150 dpi: the files are what the figures say.
FIGURE_INCHES = {
    "fig5_relative_motion_no_sail.png": (15.0, 9.4),
    "fig6_relative_motion_sail.png": (15.0, 9.4),
    "fig7_sail_acceleration.png": (12.0, 9.0),
    "fig8_trajectory_3d_no_sail.png": (13.0, 6.2),
    "fig9_trajectory_3d_sail.png": (13.0, 6.2),
}


@pytest.mark.parametrize("name", FIGURES)
def test_reproduce_writes_each_figure(reproduced: tuple[Path, str], name: str) -> None:
    w, h = FIGURE_INCHES[name]
    check_png(reproduced[0] / name, (round(150 * w), round(150 * h)))


def test_reproduce_formats_dpi_and_no_plots(tmp_path: Path) -> None:
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["reproduce", "--out", str(tmp_path / "a"), "--quiet", "--no-plots"]) == 0
        assert main(["reproduce", "--out", str(tmp_path / "b"), "--quiet", "--format", "svg"]) == 0
        assert main(["reproduce", "--out", str(tmp_path / "c"), "--quiet", "--dpi", "60"]) == 0
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["result.json", "table.txt"]
    svg = (tmp_path / "b" / "fig6_relative_motion_sail.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    check_png(tmp_path / "c" / "fig7_sail_acceleration.png", (12 * 60, 9 * 60))


def test_simulate_writes_json_csv_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = tmp_path / "two_days.toml"
    text = (
        sailform._native.paper_scenario_toml()
        .replace("duration_periods = 5", "duration_days = 0.5")
        .replace(
            'strategies = ["no_sail", "kept"]', 'strategies = ["no_sail", "kept", "retargeted"]'
        )
    )
    scenario.write_text(text)
    out = tmp_path / "out"
    assert main(["simulate", str(scenario), "--out", str(out), "--quiet"]) == 0
    assert "retargeted" in capsys.readouterr().out
    doc = json.loads((out / "result.json").read_text())
    assert {r["strategy"] for r in doc["runs"]} == {"no_sail", "kept", "retargeted"}
    assert doc["runs"][1]["design"]["feasible"] is True
    for label in ("no_sail", "kept", "retargeted"):
        csv = out / f"{label}.csv"
        header = csv.read_text().splitlines()[0].split(",")
        assert header[0] == "t [s]" and header[2] == "rel_equal_time_x1 [m]"
        assert len(header) == len(sailform.COLUMNS) == 40
        data = np.loadtxt(csv, delimiter=",", skiprows=1)
        assert data.shape[1] == 40 and data.shape[0] > 100
        check_png(out / f"relative_motion_{label}.png")
        check_png(out / f"trajectory_3d_{label}.png")
    check_png(out / "sail_acceleration_kept.png")
    assert not (out / "sail_acceleration_no_sail.png").exists()


def test_a_bad_scenario_file_gives_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(sailform._native.paper_scenario_toml().replace("inc_deg = -69.9", "inc_deg = 0"))
    assert main(["simulate", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("sailform: error: scenario field `chief.inc_deg` = 0 is invalid: ")


def test_unknown_field_and_missing_file_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(sailform._native.paper_scenario_toml() + "\nspeed = 3\n")
    assert main(["simulate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown field `speed`" in err
    assert main(["simulate", str(tmp_path / "nope.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nope.toml" in err


def test_integration_failure_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "few_steps.toml"
    f.write_text(sailform._native.paper_scenario_toml() + "max_steps = 10\n")
    assert main(["simulate", str(f), "--out", str(tmp_path / "o"), "--quiet"]) == 1
    assert "integration failed" in capsys.readouterr().err


def test_design_feasible_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["design", "--radius-km", "7400", "--inc-deg", "-69.9", "--dinc-deg", "0.1"]
    assert main([*args, "--sun-longitude-deg", "59.984"]) == 0
    out = capsys.readouterr().out
    assert "chosen from (13a)" in out and "9.30" in out and "feasible:                 yes" in out

    # The March equinox of 2026 is on 20 March at 14:46 UTC; at 0 h the Sun is 14.8 h, about
    # 0.61 deg, short of it, and the ephemeris refers longitudes to the J2000 equinox, which
    # precession (50.3"/yr over 26.2 years, 0.37 deg) puts behind the equinox of date.
    assert main([*args, "--date", "2026-03-20"]) == 0
    out = capsys.readouterr().out
    assert "(analytic ephemeris)" in out and "chosen from (13a)" in out
    line = next(x for x in out.splitlines() if x.startswith("Sun longitude th:"))
    th = float(line.split()[3])
    expected = 360.0 - 14.77 / 24.0 * 360.0 / 365.2422 - 26.2 * 50.3 / 3600.0
    assert th == pytest.approx(expected, abs=0.2)


def test_design_that_cannot_work_exits_1_with_the_reason(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["design", "--radius-km", "7400", "--inc-deg", "-69.9", "--dinc-deg", "0.1"]
    assert main([*args, "--sun-longitude-deg", "59.984", "--area-to-mass", "2"]) == 1
    err = capsys.readouterr().err
    assert err.startswith(
        "sailform: error: the design cannot work: the design needs A cos(beta)/m0"
    )


def test_design_bad_date_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["design", "--radius-km", "7400", "--inc-deg", "-69.9", "--dinc-deg", "0.1"]
    assert main([*args, "--date", "2026-13-01"]) == 2
    err = capsys.readouterr().err
    # The option the user typed, not the scenario field the command filled from it.
    assert "--date '2026-13-01' is invalid: not a calendar date" in err, err
    assert "sun.epoch" not in err


def test_simulate_reports_an_infeasible_kept_design_not_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The SSO scenario's 8 m^2/kg sail is smaller than the design at t = 0 needs (10.3).
    scenario = Path(__file__).parent.parent / "scenarios" / "maintain-sso.toml"
    out = tmp_path / "deep" / "out"
    argv = ["simulate", str(scenario), "--out", str(out), "--quiet", "--no-plots"]
    argv += ["--days", "0.1", "--strategies", "no_sail", "kept"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "kept: NOT RUN: the paper's design at t = 0 is infeasible" in text
    assert "[fatal] sail_too_small" in text
    assert sorted(p.name for p in out.iterdir()) == [
        "linear_baselines.json",
        "no_sail.csv",
        "result.json",
    ]
    doc = json.loads((out / "result.json").read_text())
    assert doc["formation"]["duration"] == pytest.approx(0.1 * 86400.0)
    # Only the kept design asked for: nothing can run.
    assert main([*argv[:-2], "kept"]) == 1
    assert "infeasible" in capsys.readouterr().err


def test_version_and_python_dash_m(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"sailform {sailform.__version__}"
    done = subprocess.run(
        [sys.executable, "-m", "sailform", "--version"], capture_output=True, text=True
    )
    assert done.returncode == 0 and done.stdout.strip() == f"sailform {sailform.__version__}"


def test_abbreviations_and_unknown_flags_are_refused_with_the_commands_usage(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ["design", "--inc-deg", "-69.9", "--dinc-deg", "0.1", "--sun-longitude-deg", "60"]
    with pytest.raises(SystemExit) as info:
        main([*args, "--radius", "7400"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: sailform design") and "--radius" in err
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "--bogus"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: sailform reproduce") and "unrecognized arguments: --bogus" in err


@pytest.mark.parametrize("command", [[], ["reproduce"], ["simulate"], ["design"]])
def test_help(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main([*command, "--help"])
    assert info.value.code == 0
    assert "usage: sailform" in capsys.readouterr().out


def test_usage_error_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["design", "--radius-km", "7400"])
    assert info.value.code == 2
    capsys.readouterr()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_the_command_cleanly(tmp_path: Path) -> None:
    # A real SIGINT to `sailform simulate` of a run of many seconds: exit code 130, no traceback.
    f = tmp_path / "long.json"
    f.write_text(json.dumps(long_scenario(20 * 365.0, samples_per_rev=4)))
    proc = subprocess.Popen(
        [sys.executable, "-m", "sailform.cli", "simulate", str(f), "--out", str(tmp_path / "o")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    assert proc.stderr is not None
    first = proc.stderr.readline()  # the progress bar's first line: the run is under way
    assert first.startswith("simulating"), first
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 130, err
    assert "sailform: interrupted" in err
    assert "Traceback" not in err
