"""The sail normal's history (``Run.attitude``) and its figure, flown at a finite slew rate."""

from __future__ import annotations

import contextlib
import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import sailform
from sailform.cli import main
from sailform.plotting_attitude import figure_attitude
from test_cli import check_png

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"
RATE_DEG_S = 0.05


def _short(rate_deg_s: float) -> dict[str, Any]:
    d = sailform.load_scenario(SCENARIOS / "maintain-paper.toml").to_dict()
    d["simulation"].update(
        duration_days=0.3, samples_per_rev=12, strategies=["no_sail", "maintain"]
    )
    d["maintain"]["max_slew_rate_deg_s"] = rate_deg_s
    return d


@pytest.fixture(scope="module")
def slewed() -> sailform.SimulationResult:
    return sailform.simulate(_short(RATE_DEG_S))


def test_the_history_keeps_the_rate_and_its_units(slewed: sailform.SimulationResult) -> None:
    # The limit is the scenario's (0.05 deg/s): the flown normal, measured on the integrated
    # run, never turns faster, and does turn (quarter turns at the rate, not jumps).
    for label in ("maintain_black", "maintain_reflective"):
        h = slewed.runs[label].attitude
        assert h is not None
        rate = np.degrees(h["slew_rate"])
        assert rate.max() <= RATE_DEG_S and rate.max() > 0.9 * RATE_DEG_S
        angle = np.degrees(h["sun_angle"])
        ok = np.isfinite(angle)
        assert np.all((angle[ok] >= 0.0) & (angle[ok] <= 90.0 + 1e-9))
        assert np.all(np.diff(h["t"]) >= 0.0)
    assert slewed.runs["no_sail"].attitude is None


def test_the_figure_labels_its_units(slewed: sailform.SimulationResult) -> None:
    fig = figure_attitude(slewed.runs["maintain_reflective"])
    top, bottom = fig.axes
    assert top.get_ylabel() == "sail normal to Sun [deg]"
    assert bottom.get_ylabel() == "slew rate [deg/s]" and bottom.get_xlabel() == "time [days]"
    with pytest.raises(ValueError, match="'no_sail' has no attitude history"):
        figure_attitude(slewed.runs["no_sail"])


def test_the_maintain_command_writes_one_attitude_figure_per_closed_loop(
    tmp_path: Path,
) -> None:
    f = tmp_path / "short.toml"
    text = (SCENARIOS / "maintain-paper.toml").read_text()
    f.write_text(text.replace("samples_per_rev = 24", "samples_per_rev = 12"))
    out = tmp_path / "out"
    with contextlib.redirect_stdout(io.StringIO()):
        code = main(
            ["maintain", str(f), "--days", "0.2", "--strategies", "no_sail", "maintain"]
            + ["--out", str(out), "--quiet"]
        )
    assert code == 0
    for label in ("maintain_black", "maintain_reflective"):
        check_png(out / f"attitude_{label}.png")
    assert not (out / "attitude_no_sail.png").exists()
