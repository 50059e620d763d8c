"""Text and file outputs: the design report, the comparison with the paper, JSON and CSV.

Degrees appear here (in printed text) and nowhere else in the package.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .results import COLUMN_UNITS, COLUMNS, DesignReport, Run, SimulationResult, View
from .scenario import Scenario
from .simulation import design

__all__ = [
    "PaperRow",
    "paper_rows",
    "format_rows",
    "format_design",
    "warning_lines",
    "write_json",
    "write_csv",
]

_VIEW_LABEL = {"equal_u": "equal u", "equal_time": "equal time"}


def _degs(xs: Sequence[float], digits: int = 4) -> str:
    return ", ".join(f"{math.degrees(x):.{digits}f}" for x in xs)


def _wrap180(x_deg: float) -> float:
    return (x_deg + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class PaperRow:
    """One line of the comparison with the paper.

    Attributes
    ----------
    quantity : str
        What is compared, with its unit.
    paper : str
        What the paper gives ("-" when it gives nothing).
    ours : str
        sailform's value.
    note : str
        How to read it.
    """

    quantity: str
    paper: str
    ours: str
    note: str = ""


def _branch_13b(report: DesignReport, raan: float) -> float:
    """(13b)'s inclination [rad] for the (13a) branch matching the node ``raan`` [rad]."""
    c = report.conditions
    gaps = [abs(_wrap180(math.degrees(b - raan))) for b in c["raan_13a"]]
    return float(c["inc_13b"][int(np.argmin(gaps))])


def _scaled_design(scenario: Scenario, factor: float) -> DesignReport:
    d = scenario.to_dict()
    for sat in ("chief", "deputy"):
        d[sat]["p_m"] *= factor
    return design(d)


def _signed(x: float) -> str:
    """A signed value to 0.1 without a negative zero."""
    return f"{round(float(x), 1) + 0.0:+.1f}"


def _drift_rows(
    run: Run | None, label: str, paper: dict[View, str], notes: dict[View, str]
) -> list[PaperRow]:
    rows: list[PaperRow] = []
    if run is None:
        return rows
    for view in ("equal_u", "equal_time"):
        per = run.drift_per_period(view)
        total = run.drift_total(view)
        revs = len(run.node_positions(view)) - 1
        a, c, r = (_signed(x) for x in total)
        note = (
            f"over {revs} periods: |change| {np.linalg.norm(total):.1f} m "
            f"(along-track {a}, cross-track {c}, radial {r}); "
            f"largest deviation from revolution 1: {run.max_deviation(view):.1f} m"
        )
        if view in notes:
            note += f"; {notes[view]}"
        rows.append(
            PaperRow(
                f"drift {label}, {_VIEW_LABEL[view]} [m/period]",
                paper[view],
                f"{np.linalg.norm(per):.1f} (along-track {_signed(per[0])})",
                note,
            )
        )
    return rows


def paper_rows(scenario: Scenario, result: SimulationResult) -> list[PaperRow]:
    """Every number the paper gives for its case (sec. 5), next to sailform's.

    Parameters
    ----------
    scenario : Scenario
        The paper's scenario (or a variant of it).
    result : SimulationResult
        Its simulation, with the ``no_sail`` and ``kept`` strategies.
    """
    kept = result.runs.get("kept")
    rep = kept.design if kept is not None and kept.design is not None else design(scenario)
    formation = result.formation
    deputy = formation["deputy"]
    chief = formation["chief"]
    c = rep.conditions
    plain = result.runs.get("no_sail")
    rows = [
        PaperRow(
            "Sun longitude th from (13a) [deg]",
            "- (not printed)",
            f"{math.degrees(rep.sun_longitude):.3f}",
            f"branch 0 of (13a) for Omega2 = {math.degrees(deputy['raan']):.1f} deg; "
            f"th + 180 = {math.degrees(c['longitudes_13a'][1]):.2f} deg also satisfies (13a-b)",
        ),
        PaperRow(
            "deputy node Omega2 from (13a) [deg]",
            f"{math.degrees(deputy['raan']):.1f} (given)",
            ", ".join(f"{_wrap180(math.degrees(x)):.2f}" for x in c["raan_13a"]),
            "both branches; the paper's node is one of them",
        ),
        PaperRow(
            "deputy inclination i2 from (13b) [deg]",
            f"{math.degrees(deputy['inc']):.1f}",
            f"{math.degrees(_branch_13b(rep, deputy['raan'])):.3f}",
            f"the paper's rounded i2 leaves the Sun {math.degrees(rep.sun_off_normal):.3f} deg "
            "off the orbit normal",
        ),
        PaperRow(
            "sign test after (13) [m^3/s^2]",
            "< 0 -> sail on u in [0, 180]",
            f"{rep.sign_test:.3e}",
            "evaluated, not assumed",
        ),
        PaperRow(
            "on-arc of the sail, deputy u [deg]",
            "[0, 180] or [180, 360] by the sign test",
            f"[{math.degrees(rep.on_arc[0]):.0f}, {math.degrees(rep.on_arc[1]):.0f}]",
            "in the paper's representation (negative inclinations)",
        ),
        PaperRow(
            "A cos(beta) / m0 [m^2/kg]",
            "~10",
            f"{rep.required_area_to_mass:.2f}",
            f"sail acceleration when on, P A cos(beta)/m0 = {rep.sail_acceleration:.3e} m/s^2 "
            "(Fig. 7)",
        ),
    ]
    larger = _scaled_design(scenario, 1.1)
    slope = math.log(larger.required_area_to_mass / rep.required_area_to_mass) / math.log(1.1)
    rows.append(
        PaperRow(
            "A cos(beta) scaling with p (exponent)",
            "-4 (A cos(beta) ~ p^-4)",
            f"{slope:.3f}",
            "from the design at p and 1.1 p (both satellites)",
        )
    )
    rows.append(
        PaperRow(
            "shadow on the deputy's orbit",
            "none (Sun along the normal)",
            "none" if rep.shadow_free else "yes",
            f"eclipse fraction of the samples, conical model: "
            f"{kept.metrics['eclipse_fraction'] if kept else float('nan'):.3f}",
        )
    )
    if plain is not None:
        sep = plain.metrics["equal_time"]["max_separation"]
        rows.append(
            PaperRow(
                "largest separation [km]",
                "<= 10 (the paper's estimate for 0.1 deg)",
                f"{sep / 1000:.1f}",
                f"r * Delta i = {chief['p'] * abs(deputy['inc'] - chief['inc']) / 1000:.1f} km",
            )
        )
    not_plotted = "- (not plotted)"
    rows += _drift_rows(
        plain,
        "without sail",
        {"equal_u": "~100 over 5 periods (Fig. 5)", "equal_time": not_plotted},
        {
            "equal_u": "the paper's ~100 m is of the order of one period's change; "
            "read off its figure, it cannot be pinned closer",
            "equal_time": "the physical separation drifts faster than the paper's view shows",
        },
    )
    rows += _drift_rows(
        kept,
        "with sail",
        {"equal_u": "practically none (Fig. 6)", "equal_time": not_plotted},
        {
            "equal_u": "what remains is mostly radial: the node regresses under J2, the fixed "
            "Sun leaves the orbit normal and the rectified in-plane force lowers p",
            "equal_time": "the sail does not remove the equal-time (along-track) drift: "
            "conditions (8)-(13) do not target the differential rate of u",
        },
    )
    ratio = result.comparison.get("j2_raan_ratio")
    rows.append(
        PaperRow(
            "node drift, integrated / averaged (no sail)",
            "- (eq. 5)",
            "n/a" if ratio is None else f"{ratio:.5f}",
            "differs from 1 by O(J2) ~ 1e-3",
        )
    )
    sail_ratio = result.comparison.get("sail_raan_ratio", {}).get("kept")
    rows.append(
        PaperRow(
            "sail node drift, integrated / averaged",
            "- (sec. 4)",
            "n/a" if sail_ratio is None else f"{sail_ratio:.5f}",
            "(kept - no sail) / averaged sail drift",
        )
    )
    if plain is not None and kept is not None:
        rows.append(
            PaperRow(
                "wall time, both runs [ms]",
                "-",
                f"{1000 * (plain.wall_time + kept.wall_time):.1f}",
                "",
            )
        )
    return rows


def format_rows(rows: Sequence[PaperRow]) -> str:
    """The comparison as an aligned text table, notes on indented lines."""
    head = PaperRow("quantity", "paper", "sailform", "")
    w0 = max(len(r.quantity) for r in [head, *rows])
    w1 = max(len(r.paper) for r in [head, *rows])
    w2 = max(len(r.ours) for r in [head, *rows])
    lines = [f"{head.quantity:<{w0}}  {head.paper:<{w1}}  {head.ours:<{w2}}".rstrip()]
    lines.append("-" * len(lines[0]))
    for r in rows:
        lines.append(f"{r.quantity:<{w0}}  {r.paper:<{w1}}  {r.ours:<{w2}}".rstrip())
        if r.note:
            lines.append(f"{'':<{w0}}    {r.note}")
    return "\n".join(lines)


def format_design(report: DesignReport) -> str:
    """A design report as text (angles in degrees)."""
    c = report.conditions
    d0, ds, dw = report.drift_no_sail, report.drift_sail, report.drift_with_sail
    off = report.sun_off_normal
    lines = [
        f"feasible:                 {'yes' if report.feasible else 'NO'}",
        f"Sun longitude th:         {math.degrees(report.sun_longitude):.4f} deg",
        f"(13a) node Omega2:        {_degs(c['raan_13a'])} deg (two branches)",
        f"(13b) inclination i2:     {_degs(c['inc_13b'])} deg (for each node)",
        f"Sun off the orbit normal: {math.degrees(off):.4f} deg (S . X2 = {c['s_dot_x2']:.6f})",
        f"sign test:                {report.sign_test:.4e} m^3/s^2",
        f"sail on for u in:         [{_degs(report.on_arc, 0)}] deg",
        f"required A cos(beta)/m0:  {report.required_area_to_mass:.4f} m^2/kg",
        f"sail acceleration:        {report.sail_acceleration:.4e} m/s^2 when on",
    ]
    if report.sail_suffices is not None:
        lines.append(
            f"the sail suffices:        {'yes' if report.sail_suffices else 'no'}"
            + (f" (cos(beta) = {report.cos_beta:.4f})" if report.cos_beta is not None else "")
        )
    lines += [
        f"shadow-free orbit:        {'yes' if report.shadow_free else 'no'}",
        "averaged drift per revolution (deputy minus chief):",
        f"  without sail: dOmega = {d0.raan:+.4e} rad",
        f"  sail alone:   dOmega = {ds.raan:+.4e} rad, di = {ds.inc:+.3e} rad, dp = {ds.p:+.3e} m, "
        f"dq = {ds.q:+.3e}, dk = {ds.k:+.3e}",
        f"  with sail:    dOmega = {dw.raan:+.4e} rad",
    ]
    if report.warnings:
        lines.append("warnings:")
        lines += warning_lines(report)
    return "\n".join(lines)


def warning_lines(report: DesignReport) -> list[str]:
    """The report's warnings, one line each (``[severity] code: message``). For a design
    that cannot work, the notes that describe what it would do if flown say so."""
    out = []
    for w in report.warnings:
        message = w.message
        if not report.feasible and w.severity != "fatal":
            message = message.replace(
                "the design cancels", "if it could fly, the design would cancel"
            )
        out.append(f"  [{w.severity}] {w.code}: {message}")
    return out


def _jsonable(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def write_json(path: str | os.PathLike[str], scenario: Scenario, result: SimulationResult) -> Path:
    """Write the scenario, the formation (SI), the comparison and each run's metrics and design.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    scenario : Scenario
        The scenario simulated.
    result : SimulationResult
        Its result.
    """
    doc = {
        "name": result.name,
        "scenario": dict(scenario.data),
        "formation": dict(result.formation),
        "comparison": {k: v for k, v in result.comparison.items()},
        "period_s": result.period,
        "runs": [
            {
                "strategy": r.strategy,
                "wall_time_s": r.wall_time,
                "metrics": dict(r.metrics),
                "design": None if r.design is None else dict(r.design.raw),
                "design_events": [dict(e) for e in r.design_events],
            }
            for r in result.runs.values()
        ],
    }
    p = Path(path)
    p.write_text(json.dumps(_jsonable(doc), indent=1), encoding="utf-8")
    return p


def write_csv(path: str | os.PathLike[str], run: Run) -> Path:
    """Write a run's time series, one row per sample, header ``name [unit]`` per column."""
    header = ",".join(f"{name} [{unit}]" for name, unit in zip(COLUMNS, COLUMN_UNITS, strict=True))
    p = Path(path)
    np.savetxt(p, run.data, delimiter=",", header=header, comments="", fmt="%.12g")
    return p
