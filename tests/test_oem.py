"""CCSDS OEM 2.0 (KVN) output, read back with a parser written here from the standard.

The parser follows CCSDS 502.0-B-2 (Orbit Data Messages), sec. 5 and 7: a header of
``KEY = value`` lines, then segments of ``META_START`` ... ``META_STOP`` and data lines
``epoch x y z x_dot y_dot z_dot`` (km, km/s), with ``COMMENT`` lines allowed. It shares no code
with :mod:`sailform.oem`; the expected states are the run's own ECI columns.
"""

from __future__ import annotations

import datetime as dt
import re
from pathlib import Path

import numpy as np
import pytest
import sailform
from sailform.cli import main
from sailform.oem import oem_text, write_oem

_MANDATORY_META = (
    "OBJECT_NAME",
    "OBJECT_ID",
    "CENTER_NAME",
    "REF_FRAME",
    "TIME_SYSTEM",
    "START_TIME",
    "STOP_TIME",
)
_EPOCH = re.compile(r"^(\d{4})-(\d{2})-(\d{2})T(\d{2}):(\d{2}):(\d{2})(\.\d+)?$")


def _epoch_seconds(text: str, since: dt.datetime) -> float:
    m = _EPOCH.match(text)
    assert m, text
    whole = dt.datetime(*(int(m.group(j)) for j in range(1, 7)))
    return (whole - since).total_seconds() + float(m.group(7) or 0.0)


def parse_oem(text: str, since: dt.datetime) -> dict[str, object]:
    """Header, one segment's metadata, data as (seconds since ``since``, km/km/s states)."""
    header: dict[str, str] = {}
    meta: dict[str, str] = {}
    times: list[float] = []
    states: list[list[float]] = []
    section = "header"
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("COMMENT"):
            continue
        if line == "META_START":
            assert section in ("header", "data"), "META_START out of place"
            assert not meta, "this parser reads one segment"
            section = "meta"
            continue
        if line == "META_STOP":
            section = "data"
            continue
        if section in ("header", "meta"):
            key, sep, value = line.partition("=")
            assert sep, f"not a KVN line: {line!r}"
            (header if section == "header" else meta)[key.strip()] = value.strip()
        else:
            fields = line.split()
            assert len(fields) == 7, f"data line with {len(fields)} fields: {line!r}"
            times.append(_epoch_seconds(fields[0], since))
            states.append([float(x) for x in fields[1:]])
    return {
        "header": header,
        "meta": meta,
        "t": np.array(times),
        "states": np.array(states),
    }


@pytest.fixture(scope="module")
def dated() -> sailform.SimulationResult:
    data = sailform.paper_scenario().to_dict()
    data["sun"] = {"model": "analytic", "epoch": "2026-03-20T12:00:00.5"}
    data["simulation"]["duration_periods"] = 2
    return sailform.simulate(data)


def test_oem_reads_back_as_the_run(dated: sailform.SimulationResult) -> None:
    texts = oem_text(dated, "kept", creation_date="2026-12-17T10:00:00")
    run = dated.runs["kept"]
    t0 = dt.datetime(2026, 3, 20, 12, 0, 0)
    for which, expected in (("chief", run.chief_state), ("deputy", run.deputy_state)):
        oem = parse_oem(texts[which], t0)
        header, meta = oem["header"], oem["meta"]
        assert isinstance(header, dict) and isinstance(meta, dict)
        assert header["CCSDS_OEM_VERS"] == "2.0"
        assert header["CREATION_DATE"] == "2026-12-17T10:00:00"
        assert "ORIGINATOR" in header
        for key in _MANDATORY_META:
            assert key in meta, key
        assert meta["CENTER_NAME"] == "EARTH"
        assert meta["REF_FRAME"] == "EME2000"
        assert meta["TIME_SYSTEM"] == "TT"
        assert meta["OBJECT_NAME"].endswith(which)
        t = oem["t"]
        states = oem["states"]
        assert isinstance(t, np.ndarray) and isinstance(states, np.ndarray)
        keep = np.isfinite(run.t) & np.all(np.isfinite(expected), axis=1)
        assert len(t) == int(keep.sum()) > 100
        # Epochs: the scenario epoch has half a second (JD resolution about 40 us).
        np.testing.assert_allclose(t, run.t[keep] + 0.5, rtol=0, atol=1e-4)
        assert np.all(np.diff(t) > 0)
        assert _epoch_seconds(meta["START_TIME"], t0) == pytest.approx(t[0], abs=1e-9)
        assert _epoch_seconds(meta["STOP_TIME"], t0) == pytest.approx(t[-1], abs=1e-9)
        # States in km and km/s, printed to the micrometre and the nanometre per second.
        np.testing.assert_allclose(states[:, :3] * 1e3, expected[keep, :3], rtol=0, atol=1e-6)
        np.testing.assert_allclose(states[:, 3:] * 1e3, expected[keep, 3:], rtol=0, atol=1e-9)
        # A sanity check of the units: a LEO radius in km.
        assert 7000.0 < np.linalg.norm(states[0, :3]) < 7800.0


def test_oem_of_an_undated_scenario_needs_an_epoch(tmp_path: Path) -> None:
    result = sailform.simulate(sailform.paper_scenario())
    with pytest.raises(ValueError, match="epoch"):
        oem_text(result)
    with pytest.raises(ValueError, match="epoch"):
        oem_text(result, epoch="2026-03-20 noon")
    with pytest.raises(ValueError, match="strategy"):
        oem_text(result, "maintain", epoch="2026-03-20T12:00:00")
    paths = write_oem(result, tmp_path, epoch="2026-03-20T12:00:00")
    assert [p.name for p in paths] == ["chief.oem", "no_sail-deputy.oem", "kept-deputy.oem"]
    text = paths[1].read_text(encoding="utf-8")
    assert "has no date" in text
    oem = parse_oem(text, dt.datetime(2026, 3, 20, 12))
    t = oem["t"]
    assert isinstance(t, np.ndarray) and t[0] == 0.0


def test_simulate_cli_writes_oem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    root = Path(__file__).resolve().parents[1]
    scenario = root / "scenarios" / "paper-2009.toml"
    out = tmp_path / "out"
    # Without a date the OEM is refused before the work starts.
    assert main(["simulate", str(scenario), "--out", str(out), "--oem", "--quiet"]) == 2
    assert "--epoch" in capsys.readouterr().err
    assert not (out / "result.json").exists()  # refused before the simulation
    code = main(
        [
            "simulate",
            str(scenario),
            "--out",
            str(out),
            "--oem",
            "--epoch",
            "2026-03-20T12:00:00",
            "--no-plots",
            "--quiet",
        ]
    )
    assert code == 0
    for name in ("chief.oem", "kept-deputy.oem", "no_sail-deputy.oem"):
        oem = parse_oem((out / name).read_text(encoding="utf-8"), dt.datetime(2026, 3, 20, 12))
        states = oem["states"]
        assert isinstance(states, np.ndarray) and states.shape[1] == 6
