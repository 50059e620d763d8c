"""Hostile inputs fed to the ``sailform`` command line, each in a subprocess under a 4 GB
address-space cap and a timeout: every case must end with one line on stderr (no traceback,
no Rust panic) and the documented exit code (2 bad input, 1 cannot work or failed, 130
interrupted). The expected codes come from the README's exit-code table, not from running
the code."""

from __future__ import annotations

import copy
import json
import os
import resource
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import sailform

MEMORY_CAP = 4 * 1024**3
TIMEOUT = 120.0

PAPER: dict[str, Any] = tomllib.loads(sailform._native.paper_scenario_toml())


def _cap_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


def _cli(
    args: list[str], cwd: Path, marker: Path | None = None, **kw: Any
) -> subprocess.Popen[str]:
    # With a marker, the child creates that file once sailform is imported, just before the
    # command starts: the moment from which a signal reaches sailform rather than Python's
    # start-up.
    touch = f"open({str(marker)!r}, 'w').close(); " if marker is not None else ""
    code = f"import sys; from sailform.cli import main; {touch}sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen(
        [sys.executable, "-c", code, *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_cap_memory,
        **kw,
    )


def run_cli(args: list[str], cwd: Path) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``sailform ARGS`` (capped, with a timeout)."""
    p = _cli(args, cwd)
    try:
        out, err = p.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        pytest.fail(f"sailform {' '.join(args)} did not end within {TIMEOUT} s")
    return p.returncode, out, err


def assert_one_line(err: str, *needles: str) -> None:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, f"expected one line on stderr, got:\n{err}"
    assert "Traceback" not in err and "panicked" not in err and "PanicException" not in err
    for n in needles:
        assert n in err, f"{n!r} not in {err!r}"


def scenario(**edits: Any) -> dict[str, Any]:
    """The paper's scenario with ``section__field=value`` edits (None deletes a field)."""
    d = copy.deepcopy(PAPER)
    for key, value in edits.items():
        section, _, name = key.partition("__")
        if not name:
            d[section] = value
            continue
        table = d.setdefault(section, {})
        if value is None:
            table.pop(name, None)
        else:
            table[name] = value
    return d


def write_json(tmp: Path, name: str, doc: dict[str, Any]) -> str:
    path = tmp / name
    path.write_text(json.dumps(doc), encoding="utf-8")
    return str(path)


# (id, scenario edits, needles in the error line)
BAD_SCENARIOS: list[tuple[str, dict[str, Any], tuple[str, ...]]] = [
    (
        "duration_days_1e9",
        {"simulation__duration_periods": None, "simulation__duration_days": 1e9},
        ("simulation.duration_days", "max_revolutions"),
    ),
    (
        "duration_s_1e308",
        {"simulation__duration_periods": None, "simulation__duration_s": 1e308},
        ("simulation.duration_s",),
    ),
    (
        "samples_per_rev_1e5_for_30_days",
        {
            "simulation__duration_periods": None,
            "simulation__duration_days": 30,
            "simulation__samples_per_rev": 100000,
        },
        ("simulation.samples_per_rev", "max_samples"),
    ),
    (
        "h_max_1e-9_max_steps_1e15",
        {"integrator__h_max": 1e-9, "integrator__max_steps": 10**15},
        ("integrator.max_steps",),
    ),
    (
        "h_max_1e-9",
        {"integrator__h_max": 1e-9},
        ("integrator.h_max",),
    ),
    (
        "planner_720_90_360",
        {
            "maintain": {"bins": 720, "tilts": 90, "azimuths": 360},
            "sail__area_to_mass": 15.0,
        },
        ("maintain.bins", "max_planner_columns"),
    ),
    (
        "sun_rate_1e12",
        {
            "sun": {"model": "mean_motion", "from_13a": 0, "rate_deg_per_day": 1e12},
        },
        ("sun.rate_deg_per_day",),
    ),
    ("p_1000_km", {"chief__p_m": 1.0e6}, ("chief.p_m", "perigee")),
    ("p_6000_km", {"chief__p_m": 6.0e6, "deputy__p_m": 6.0e6}, ("chief.p_m",)),
    ("perigee_below_surface", {"deputy__q": 0.2}, ("deputy.p_m", "perigee")),
    ("p_in_km", {"chief__p_m": 7400.0, "deputy__p_m": 7400.0}, ("chief.p_m", "did you mean km")),
    ("p_1e308", {"chief__p_m": 1e308}, ("chief.p_m",)),
    ("p_1e-300", {"chief__p_m": 1e-300}, ("chief.p_m",)),
    ("mixed_sign_inclinations", {"deputy__inc_deg": 69.8}, ("deputy.inc_deg", "sign")),
    ("max_steps_0", {"integrator__max_steps": 0}, ("integrator.max_steps",)),
    ("rtol_1e-300", {"integrator__rtol": 1e-300}, ("integrator.rtol",)),
    (
        "epoch_feb_31",
        {"sun": {"model": "analytic", "epoch": "2026-02-31T00:00:00"}},
        ("sun.epoch",),
    ),
    (
        "epoch_year_99999999",
        {"sun": {"model": "analytic", "epoch": "99999999-01-01T00:00:00"}},
        ("sun.epoch",),
    ),
    (
        "epoch_jd_1e308",
        {"sun": {"model": "analytic", "epoch_jd": 1e308}},
        ("sun.epoch_jd",),
    ),
    ("type_error_names_the_field", {"chief__inc_deg": "high"}, ("chief.inc_deg",)),
    ("limits_zero", {"limits": {"max_samples": 0}}, ("limits.max_samples",)),
]


@pytest.mark.parametrize(
    ("edits", "needles"), [c[1:] for c in BAD_SCENARIOS], ids=[c[0] for c in BAD_SCENARIOS]
)
def test_bad_scenario_is_one_line_and_exit_2(
    tmp_path: Path, edits: dict[str, Any], needles: tuple[str, ...]
) -> None:
    path = write_json(tmp_path, "s.json", scenario(**edits))
    code, _, err = run_cli(["simulate", path, "--out", str(tmp_path / "out")], tmp_path)
    assert code == 2, err
    assert_one_line(err, *needles)


def _grid(tmp: Path, body: str, name: str = "grid.toml") -> str:
    path = tmp / name
    path.write_text(body, encoding="utf-8")
    return str(path)


def _write_bytes(tmp: Path, name: str, data: bytes) -> str:
    path = tmp / name
    path.write_bytes(data)
    return str(path)


def _nested_grid(depth: int) -> str:
    return "[axes]\ndinc_deg = [0.1]\n[set]\nname = " + "[" * depth + "]" * depth + "\n"


# (id, argv builder, exit code, needles)
CLI_CASES: list[tuple[str, Callable[[Path], list[str]], int, tuple[str, ...]]] = [
    (
        "maintain_days_1e9",
        lambda t: [
            "maintain",
            write_json(t, "m.json", scenario(sail__area_to_mass=15.0)),
            "--days",
            "1e9",
            "--out",
            str(t / "o"),
        ],
        2,
        ("simulation.duration_days",),
    ),
    (
        "maintain_days_1e300",
        lambda t: [
            "maintain",
            write_json(t, "m.json", scenario(sail__area_to_mass=15.0)),
            "--days",
            "1e300",
            "--out",
            str(t / "o"),
        ],
        2,
        ("simulation.duration_days",),
    ),
    (
        "grid_1e7_points",
        lambda t: [
            "sweep",
            _grid(t, "[axes]\ndinc_deg = {start = 0.01, stop = 0.2, num = 10000000}\n"),
            "--out",
            str(t / "o.csv"),
        ],
        2,
        ("max_grid_points",),
    ),
    (
        "grid_1e12_points",
        lambda t: [
            "sweep",
            _grid(
                t,
                "[axes]\ndinc_deg = {start = 0.01, stop = 0.2, num = 1000000}\n"
                "radius_m = {start = 7e6, stop = 8e6, num = 1000000}\n",
            ),
            "--out",
            str(t / "o.csv"),
        ],
        2,
        ("max_grid_points",),
    ),
    (
        "grid_product_over_limit",
        lambda t: [
            "sweep",
            _grid(
                t,
                "[axes]\ndinc_deg = {start = 0.01, stop = 0.2, num = 1000}\n"
                "radius_m = {start = 7e6, stop = 8e6, num = 1000}\n",
            ),
            "--out",
            str(t / "o.csv"),
        ],
        2,
        ("max_grid_points",),
    ),
    (
        "design_radius_1_km",
        lambda t: [
            "design",
            "--radius-km",
            "1",
            "--inc-deg",
            "-69.9",
            "--dinc-deg",
            "0.1",
            "--sun-longitude-deg",
            "60",
        ],
        2,
        ("p_m", "perigee"),
    ),
    (
        "scenario_not_utf8",
        lambda t: ["simulate", _write_bytes(t, "s.toml", b"name = '\xff\xfe'\n"), "--out", str(t)],
        2,
        ("UTF-8",),
    ),
    (
        "scenario_binary",
        lambda t: ["simulate", _write_bytes(t, "s.toml", bytes(range(256)) * 4), "--out", str(t)],
        2,
        ("s.toml",),
    ),
    (
        "grid_not_utf8",
        lambda t: [
            "sweep",
            _write_bytes(t, "g.toml", b"\x80\x81[axes]"),
            "--out",
            str(t / "o.csv"),
        ],
        2,
        ("UTF-8",),
    ),
    (
        "grid_nested_deeply",
        lambda t: ["sweep", _grid(t, _nested_grid(100000)), "--out", str(t / "o.csv")],
        2,
        ("grid file",),
    ),
    (
        "scenario_50_mb",
        lambda t: [
            "simulate",
            _write_bytes(t, "big.toml", b"x = [" + b"1," * 25_000_000 + b"]\n"),
            "--out",
            str(t),
        ],
        2,
        ("bytes",),
    ),
    (
        "threads_negative",
        lambda t: [
            "sweep",
            _grid(t, "[axes]\ndinc_deg = [0.1]\n"),
            "--out",
            str(t / "o.csv"),
            "--threads",
            "-1",
        ],
        2,
        ("--threads",),
    ),
    (
        "threads_100000",
        lambda t: [
            "sweep",
            _grid(t, "[axes]\ndinc_deg = [0.1]\n"),
            "--out",
            str(t / "o.csv"),
            "--threads",
            "100000",
        ],
        2,
        ("--threads",),
    ),
    (
        "out_in_missing_folder",
        lambda t: [
            "sweep",
            _grid(t, "[axes]\ndinc_deg = [0.1]\n"),
            "--out",
            str(t / "no" / "o.csv"),
        ],
        2,
        ("does not exist",),
    ),
    (
        "out_is_a_file",
        lambda t: [
            "simulate",
            write_json(t, "s.json", scenario()),
            "--out",
            write_json(t, "file.json", {}),
        ],
        2,
        ("not a folder",),
    ),
    (
        "sail_too_small_simulate",
        lambda t: [
            "simulate",
            write_json(
                t, "s.json", scenario(sail__area_to_mass=1e-6, simulation__strategies=["kept"])
            ),
            "--out",
            str(t / "o"),
        ],
        1,
        ("infeasible",),
    ),
    (
        "sail_too_small_design",
        lambda t: [
            "design",
            "--radius-km",
            "7400",
            "--inc-deg",
            "-69.9",
            "--dinc-deg",
            "0.1",
            "--sun-longitude-deg",
            "60",
            "--area-to-mass",
            "1e-6",
        ],
        1,
        ("cannot work",),
    ),
]


@pytest.mark.parametrize(
    ("build", "expected", "needles"), [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES]
)
def test_hostile_command_is_one_line_with_its_exit_code(
    tmp_path: Path,
    build: Callable[[Path], list[str]],
    expected: int,
    needles: tuple[str, ...],
) -> None:
    code, _, err = run_cli(build(tmp_path), tmp_path)
    assert code == expected, err
    assert_one_line(err, *needles)


def test_full_disk_is_one_line_without_none(tmp_path: Path) -> None:
    if not os.path.exists("/dev/full") or not os.access("/dev", os.W_OK):
        pytest.skip("needs a writable /dev/full")
    grid = _grid(tmp_path, "strategies = ['no_sail']\n[axes]\ndinc_deg = [0.1]\n")
    full = tmp_path / "rows.csv"
    full.symlink_to("/dev/full")
    code, _, err = run_cli(["sweep", grid, "--out", str(full), "--quiet"], tmp_path)
    assert code == 1, err
    assert_one_line(err, "No space left on device")
    assert "None" not in err


def test_mathtext_name_is_plotted_as_typed(tmp_path: Path) -> None:
    doc = scenario(name="cost $x^{2$ and $\\frac{", simulation__duration_periods=1)
    path = write_json(tmp_path, "s.json", doc)
    code, _, err = run_cli(["simulate", path, "--out", str(tmp_path / "o"), "--quiet"], tmp_path)
    assert code == 0, err
    assert list((tmp_path / "o").glob("*.png"))


def test_broken_pipe_is_quiet(tmp_path: Path) -> None:
    p = _cli(
        [
            "design",
            "--radius-km",
            "7400",
            "--inc-deg",
            "-69.9",
            "--dinc-deg",
            "0.1",
            "--sun-longitude-deg",
            "60",
        ],
        tmp_path,
    )
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()  # the reader goes away before the first line
    err = p.stderr.read()
    p.stderr.close()
    p.wait(timeout=TIMEOUT)
    assert "Traceback" not in err and "Broken pipe: None" not in err
    assert not err.strip(), err


def _interrupt_after(
    args: list[str],
    cwd: Path,
    delay: float,
    sig: int,
    ready: Callable[[str], bool] | None = None,
) -> tuple[int, str, float]:
    """Exit code, stderr and seconds from the signal to the exit.

    The signal goes once the command's work has begun: the child has made its marker (a
    signal during the interpreter's start-up would test Python, not sailform), `delay` [s] has
    passed since, and `ready` (if given) says so of the stderr written so far. Each wait is
    polled against the same generous deadline (``TIMEOUT``), so a loaded machine makes the
    test slower, never sends the signal before the work it is meant to interrupt.
    """
    marker = cwd / "started.marker"
    p = _cli(args, cwd, marker=marker)
    assert p.stderr is not None
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(iter(p.stderr.readline, "")))
    reader.start()

    def wait_for(cond: Callable[[], bool]) -> None:
        deadline = time.monotonic() + TIMEOUT
        while not cond() and p.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)

    def finish() -> str:
        reader.join(timeout=TIMEOUT)
        p.communicate()  # read and close the pipes, so no unclosed file outlives the test
        return "".join(lines)

    wait_for(marker.exists)
    since = time.monotonic()
    wait_for(lambda: time.monotonic() - since >= delay)
    if ready is not None:
        wait_for(lambda: ready("".join(lines)))
    if p.poll() is not None:
        finish()
        pytest.fail("the command ended before the signal")
    sent = time.monotonic()
    p.send_signal(sig)
    try:
        p.wait(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        p.kill()
        finish()
        pytest.fail(f"sailform {' '.join(args)} ignored the signal")
    elapsed = time.monotonic() - sent
    return p.returncode, finish(), elapsed


def _long_scenario(tmp: Path) -> str:
    return write_json(
        tmp,
        "long.json",
        scenario(
            simulation__duration_periods=None,
            simulation__duration_days=3000,
            simulation__samples_per_rev=8,
            integrator__h_max=1e-2,
            integrator__max_steps=100_000_000,
        ),
    )


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["sigint", "sigterm"])
def test_interrupted_simulation_exits_130(tmp_path: Path, sig: int) -> None:
    args = ["simulate", _long_scenario(tmp_path), "--out", str(tmp_path / "o"), "--quiet"]
    code, err, _ = _interrupt_after(args, tmp_path, 3.0, sig)
    assert code == 130, err
    assert "Traceback" not in err and "interrupted" in err


def test_interrupted_maps_exits_130_without_a_panic(tmp_path: Path) -> None:
    def mapping_under_way(err: str) -> bool:
        # The progress bar (a line per tenth on a pipe) past 0 %: the map's linear programmes
        # are being solved. On one thread they take seconds, so the signal lands among them
        # and not after the work has ended (which a fixed delay could not promise).
        return any(
            line.startswith("mapping") and float(line.split("%")[0].split()[-1]) > 0.0
            for line in err.splitlines()
            if "%" in line
        )

    code, err, _ = _interrupt_after(
        ["maps", "--out", str(tmp_path / "o"), "--threads", "1"],
        tmp_path,
        0.0,
        signal.SIGINT,
        ready=mapping_under_way,
    )
    assert code == 130, err
    assert "PanicException" not in err and "Traceback" not in err


def test_terminated_sweep_keeps_its_finished_rows(tmp_path: Path) -> None:
    grid = _grid(
        tmp_path,
        "strategies = ['no_sail']\n[set]\nsimulation.duration_periods = 400\n"
        "[axes]\ndinc_deg = {start = 0.01, stop = 0.2, num = 400}\n",
    )
    out = tmp_path / "o.csv"

    def rows_are_done(err: str) -> bool:
        # The progress bar (a line per tenth on a pipe) past 0 %: finished rows to keep,
        # however slow the machine, and far from the last.
        return any(
            line.startswith("sweeping") and float(line.split("%")[0].split()[-1]) > 0.0
            for line in err.splitlines()
            if "%" in line
        )

    code, err, _ = _interrupt_after(
        ["sweep", grid, "--out", str(out), "--threads", "1"],
        tmp_path,
        0.0,
        signal.SIGTERM,
        ready=rows_are_done,
    )
    assert code == 130, err
    assert "Traceback" not in err
    rows = out.read_text(encoding="utf-8").splitlines()
    assert 1 < len(rows) < 401
