"""The ``sailform`` command line: ``reproduce``, ``simulate``, ``design``, ``sweep``,
``maintain``, ``maps`` and ``hold-map``.

Exit codes: 0 success; 1 the design cannot work or the integration failed; 2 bad input (a bad
scenario file, a value out of range, a usage error); 130 interrupted (Ctrl-C). ``maintain``
exits with 0 when the run completed, whether or not the strategies held the limit: each
verdict says so.
"""

from __future__ import annotations

import argparse
import csv
import errno
import importlib
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ._native import (
    BodyError,
    ControlError,
    DesignError,
    ElementsError,
    InfeasibleError,
    IntegrationError,
    ScenarioError,
)
from ._native import version as _version
from ._progress import FIGURE_SECONDS, ProgressBar, weighted_runs
from .maintain import maintain
from .report import (
    format_design,
    format_rows,
    paper_rows,
    warning_lines,
    write_csv,
    write_json,
)
from .results import SimulationResult
from .scenario import Scenario
from .simulation import design, simulate
from .sweeps import STRATEGIES, load_grid, sweep

__all__ = ["main", "build_parser"]

_BAD_INPUT = (ScenarioError, ElementsError, DesignError, BodyError)


class _Progress:
    """One bar for a command: stages of expected cost [s] in turn, ending at 100 %."""

    def __init__(self, quiet: bool, label: str, costs: Sequence[float]) -> None:
        self.bar = None if quiet else ProgressBar(label=label)
        total = sum(costs) or 1.0
        self.starts = [sum(costs[:j]) / total for j in range(len(costs))]
        self.shares = [c / total for c in costs]

    def stage(self, j: int) -> Callable[[float], None]:
        """A callback ``f(fraction)`` for stage ``j``."""
        start, share = self.starts[j], self.shares[j]

        def report(fraction: float) -> None:
            if self.bar is not None:
                self.bar(start + share * min(max(fraction, 0.0), 1.0))

        return report

    def counted(self, j: int) -> Callable[[int, int], None]:
        """A callback ``f(done, total)`` for stage ``j``."""
        report = self.stage(j)

        def counted(done: int, total: int) -> None:
            report(done / max(total, 1))

        return counted

    def finish(self) -> None:
        if self.bar is not None:
            self.bar.finish()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _print_drifts(result: SimulationResult) -> None:
    width = max((len(label) for label in result.runs), default=8)
    for r in result.runs.values():
        parts = []
        for view in ("equal_u", "equal_time"):
            d = r.drift_per_period(view)
            parts.append(f"{view.replace('_', ' ')}: along-track {d[0]:+9.2f} m/period")
        print(f"  {r.strategy:<{width}}  " + "; ".join(parts) + f"  ({1000 * r.wall_time:8.1f} ms)")


def _reproduce(args: argparse.Namespace) -> int:
    from .plotting import save_figures

    started = time.perf_counter()
    scenario = Scenario.paper()
    figures = 0 if args.no_plots else 5
    progress = _Progress(args.quiet, "reproducing", [0.05, FIGURE_SECONDS * figures])
    try:
        result = simulate(scenario, progress=progress.stage(0))
        rows = paper_rows(scenario, result)
        table = format_rows(rows)
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "table.txt").write_text(table + "\n", encoding="utf-8")
        files = [out / "table.txt", write_json(out / "result.json", scenario, result)]
        if not args.no_plots:
            files += save_figures(
                result,
                out,
                paper_names=True,
                dpi=args.dpi,
                fmt=args.format,
                progress=progress.counted(1),
            )
        progress.finish()
    finally:
        progress.close()
    print(
        "sailform reproduce: Zaramenskikh & Ovchinnikov (2009), sec. 5: design and "
        f"{result.runs['no_sail'].t[-1] / result.period:.0f}-period simulations without "
        "and with the sail\n"
    )
    print(table)
    print(
        "\nViews: 'equal u' compares the satellites at equal argument of latitude (what the "
        "paper plots);\n'equal time' compares them at the same instant (the physical "
        "separation). Drift = change of the\nrelative position between the chief's node "
        "passages, per orbital period."
    )
    _print_written(files)
    print(f"in {time.perf_counter() - started:.1f} s")
    return 0


def _check_oem_epoch(scenario: Scenario, epoch: str | None) -> None:
    """Refuse, before any work, an OEM without an absolute epoch (exit 2)."""
    from .oem import parse_epoch

    if epoch is not None:
        try:
            parse_epoch(epoch)
        except ValueError as e:
            raise ScenarioError(f"--epoch: {e}") from None
    elif scenario.resolve()["formation"]["env"]["sun"].get("kind") != "analytic":
        raise ScenarioError(
            "--oem needs an absolute epoch: the scenario's Sun model has no date; give "
            "--epoch YYYY-MM-DDTHH:MM:SS (TT) for t = 0"
        )


def _print_written(files: Sequence[Path]) -> None:
    print("wrote:")
    for f in files:
        print(f"  {f}")


def _with_overrides(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    """The scenario with ``--strategies`` and ``--days`` applied."""
    if args.strategies is None and args.days is None:
        return scenario
    changes: dict[str, Any] = {}
    if args.strategies is not None:
        changes["strategies"] = list(dict.fromkeys(args.strategies))
    if args.days is not None:
        if not (math.isfinite(args.days) and args.days > 0):
            raise ScenarioError(f"--days = {args.days} is invalid: must be finite and > 0 [days]")
        changes.update(duration_days=args.days, duration_periods=None, duration_s=None)
    data = scenario.to_dict()
    data["simulation"].update(changes)
    return Scenario.from_dict(data)


def _simulate(args: argparse.Namespace) -> int:
    from .plotting import save_figures

    scenario = _with_overrides(Scenario.load(args.scenario), args)
    if args.oem:
        _check_oem_epoch(scenario, args.epoch)
    data = scenario.to_dict()
    listed = list(data["simulation"]["strategies"])
    not_run = ""
    warnings: list[str] = []
    if "kept" in listed:
        report = design(scenario)
        if not report.feasible:
            # As `maintain` does: the kept design cannot fly, so it is not run; the rest are.
            not_run = "; ".join(w.message for w in report.fatal) or "see the design report"
            warnings = warning_lines(report)
            listed.remove("kept")
            if not listed:
                # The warnings on stdout, the one error line on stderr.
                print("\n".join(warnings))
                print(
                    f"sailform: error: the design at t = 0 is infeasible: {not_run}",
                    file=sys.stderr,
                )
                return 1
            data["simulation"]["strategies"] = listed
            scenario = Scenario.from_dict(data)
    resolved = scenario.resolve()
    sim_cost = weighted_runs(resolved, lambda _: None)[1]
    n_figures = (
        0
        if args.no_plots
        else sum(2 if str(r["label"]) == "no_sail" else 3 for r in resolved["runs"])
    )
    progress = _Progress(args.quiet, "simulating", [sim_cost, FIGURE_SECONDS * n_figures])
    try:
        result = simulate(scenario, progress=progress.stage(0))
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        files = [write_json(out / "result.json", scenario, result)]
        files += [write_csv(out / f"{label}.csv", run) for label, run in result.runs.items()]
        if args.oem:
            from .oem import write_oem

            files += write_oem(result, out, epoch=args.epoch)
        if not args.no_plots:
            files += save_figures(
                result, out, dpi=args.dpi, fmt=args.format, progress=progress.counted(1)
            )
        progress.finish()
    finally:
        progress.close()
    days = result.formation["duration"] / 86400.0
    print(f"sailform simulate: {result.name or args.scenario}, {days:.3f} days")
    if not_run:
        print(f"  kept: NOT RUN: the paper's design at t = 0 is infeasible: {not_run}")
        for line in warnings:
            print(f"  {line}")
    print("mean drift per period at the chief's node passages:")
    _print_drifts(result)
    worse = result.comparison.get("first_worse_than_no_sail", {})
    width = max((len(label) for label in worse), default=8)
    for label, t in worse.items():
        when = "never" if t is None else f"from t = {t / 3600:.2f} h"
        print(f"  {label:<{width}}  deviates more than no sail (equal time): {when}")
    if "no_sail" in result.runs:
        from .linear import linear_baselines

        base = linear_baselines(result)
        path = out / "linear_baselines.json"
        path.write_text(
            json.dumps({k: p.to_dict() for k, p in base.items()}, indent=2) + "\n",
            encoding="utf-8",
        )
        files.append(path)
        print("linear models from the same initial RTN state, max |error| vs no_sail (R, T, N):")
        for p in base.values():
            r, t, n = p.max_error_rtn
            print(f"  {p.model}: {p.max_error:.1f} m ({r:.1f}, {t:.1f}, {n:.1f} m)")
    _print_written(files)
    return 0


def _design_scenario(args: argparse.Namespace, raan_deg: float) -> dict[str, Any]:
    if args.sun_longitude_deg is not None:
        sun: dict[str, Any] = {"model": "fixed", "longitude_deg": args.sun_longitude_deg}
    else:
        sun = {"model": "analytic", "epoch": args.date}
    sat = {"raan_deg": raan_deg, "p_m": args.radius_km * 1000.0}
    return {
        "name": "design",
        "sun": sun,
        "chief": {**sat, "inc_deg": args.inc_deg},
        "deputy": {**sat, "inc_deg": args.inc_deg + args.dinc_deg},
        "sail": {"area_to_mass": args.area_to_mass},
        "simulation": {"duration_periods": 1},
    }


# The scenario fields `sailform design` sets from its options, in the options' units: an error
# the core reports on one of these fields is reported as the option's.
_DESIGN_OPTIONS = {
    "sun.epoch": ("--date", "date"),
    "sun.longitude_deg": ("--sun-longitude-deg", "sun_longitude_deg"),
    "chief.inc_deg": ("--inc-deg", "inc_deg"),
    "chief.raan_deg": ("--raan-deg", "raan_deg"),
    "deputy.raan_deg": ("--raan-deg", "raan_deg"),
    "sail.area_to_mass": ("--area-to-mass", "area_to_mass"),
}


def _design(args: argparse.Namespace) -> int:
    try:
        return _design_checked(args)
    except ScenarioError as e:
        option = _DESIGN_OPTIONS.get(e.field or "")
        if option is None or e.requirement is None:
            raise
        flag, attr = option
        raise ScenarioError(f"{flag} {getattr(args, attr)!r} is invalid: {e.requirement}") from None


def _design_checked(args: argparse.Namespace) -> int:
    if args.raan_deg is not None:
        raan = args.raan_deg
        how = "given"
        report = design(_design_scenario(args, raan))
    else:
        # (13a) makes the orbit normal as close to the Sun as the inclination allows: it is
        # where d(S . X2)/dOmega = 0. Of its two branches take the one nearer the Sun line.
        probe = design(_design_scenario(args, 0.0))
        candidates = [
            (math.degrees(x), design(_design_scenario(args, math.degrees(x))))
            for x in probe.conditions["raan_13a"]
        ]
        raan, report = min(candidates, key=lambda c: c[1].sun_off_normal)
        how = "chosen from (13a) for this Sun longitude (the node nearest the Sun line)"
    sun = (
        f"{args.sun_longitude_deg} deg (given)"
        if args.sun_longitude_deg is not None
        else f"at {args.date} (analytic ephemeris)"
    )
    print("sailform design")
    print(
        f"chief:  circular, r = {args.radius_km} km, i = {args.inc_deg:g} deg, "
        f"Omega = {raan:.4f} deg ({how})"
    )
    print(
        f"deputy: circular, r = {args.radius_km} km, "
        f"i = {args.inc_deg + args.dinc_deg:g} deg, same node"
    )
    print(f"Sun:    {sun}")
    if args.raan_deg is None:
        exact = report.sun_off_normal < 1e-6
        print(
            "        the design is exact (Sun along the normal)"
            if exact
            else f"        with this inclination the Sun stays "
            f"{math.degrees(report.sun_off_normal):.4f} deg off the normal: (13b) needs the "
            "inclination listed below for an exact design"
        )
    print(format_design(report))
    if not report.feasible:
        reasons = "; ".join(w.message for w in report.fatal) or "see the warnings"
        print(f"sailform: error: the design cannot work: {reasons}", file=sys.stderr)
        return 1
    return 0


def _sweep(args: argparse.Namespace) -> int:
    spec = load_grid(args.grid)
    strategies = args.strategies or spec.strategies or ("no_sail", "kept")
    n = 1
    for values in spec.axes.values():
        n *= values.size
    out = Path(args.out)
    if out.suffix.lower() == ".csv":
        csv_path, json_path = out, (Path(args.json) if args.json else None)
    else:
        csv_path, json_path = (
            out / "sweep.csv",
            Path(args.json) if args.json else out / "sweep.json",
        )
    client: Any = None
    if args.scheduler is not None:
        try:
            distributed = importlib.import_module("distributed")
        except ImportError:
            raise ScenarioError(
                "--scheduler needs Dask's distributed: pip install 'sailform[dask]'"
            ) from None
        try:
            client = distributed.Client(args.scheduler, timeout=args.scheduler_timeout)
        except OSError as e:
            raise ScenarioError(
                f"--scheduler {args.scheduler!r}: cannot reach the Dask scheduler ({e})"
            ) from None
    started = time.perf_counter()
    try:
        result = sweep(
            grid=spec.axes,
            base=spec.base,
            threads=args.threads,
            strategies=strategies,
            progress=not args.quiet,
            executor=client,
            limit_m=args.limit_m,
            sampling=args.sampling,
        )
    except RuntimeError as e:
        if client is None:
            raise
        print(f"sailform: error: {e}", file=sys.stderr)
        return 1
    finally:
        if client is not None:
            client.close()
    elapsed = time.perf_counter() - started
    for path in (csv_path, json_path):
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
    files = [result.write_csv(csv_path)]
    if json_path is not None:
        files.append(result.write_json(json_path))
    failed = int(result.failed.sum())
    axes = " x ".join(f"{name} ({values.size})" for name, values in spec.axes.items())
    print(
        f"sailform sweep: {args.grid}: {axes} = {n} scenarios, strategies {', '.join(strategies)}"
    )
    print(
        f"{len(result)} rows ({failed} failed) in {elapsed:.2f} s"
        + (", interrupted" if result.cancelled else "")
    )
    if failed:
        first = next(e for e in result.errors if e is not None)
        print(f"  first error: {first}")
    _print_written(files)
    if result.cancelled:
        print("sailform: interrupted", file=sys.stderr)
        return 130
    return 0


def _values(text: str, name: str) -> list[float]:
    """``a,b,c`` or ``start:stop:num`` as numbers (an axis option of ``hold-map``)."""
    import numpy as np

    try:
        if ":" in text:
            start, stop, num = text.split(":")
            n = int(num)
            if n < 1:
                raise ValueError
            return [float(x) for x in np.linspace(float(start), float(stop), n)]
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ScenarioError(
            f"--{name} {text!r} is invalid: give comma-separated numbers or START:STOP:NUM"
        ) from None


def _hold_map(args: argparse.Namespace) -> int:
    from .holdmaps import figure_hold_map, hold_map
    from .plotting import save_figure

    scenario = Scenario.load(args.scenario)
    am = _values(args.area_to_mass, "area-to-mass")
    dinc = _values(args.dinc, "dinc")
    if args.days is not None and not (math.isfinite(args.days) and args.days > 0):
        raise ScenarioError(f"--days = {args.days} is invalid: must be finite and > 0 [days]")
    m = hold_map(
        scenario,
        area_to_mass=am,
        dinc_deg=dinc,
        days=args.days,
        strategy=args.strategy,
        limit_m=args.limit_m,
        threads=args.threads,
        progress=not args.quiet,
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    files = [m.write_csv(out / "hold_map.csv")]
    if not args.no_plots:
        files.append(save_figure(figure_hold_map(m), out / f"hold_map.{args.format}", dpi=args.dpi))
    n = m.reason_code.size
    held = int((m.reason_code == "held").sum())
    print(
        f"sailform hold-map: {m.name}: {len(am)} A/m0 x {len(dinc)} inclination differences = "
        f"{n} closed-loop runs ({m.strategy}) of {m.duration_days:g} days in "
        f"{m.wall_time:.1f} s; held within {m.limit_m:g} m at {held} of {n}"
    )
    for i, a in enumerate(m.area_to_mass):
        cells = []
        for j, d in enumerate(m.dinc_deg):
            hd = m.held_days[i, j]
            cells.append(
                f"di {d:g} deg: "
                + ("failed" if not math.isfinite(hd) else f"{hd:.1f} d")
                + f" (max {m.max_deviation_m[i, j]:.3g} m, {m.reason_code[i, j] or 'error'})"
            )
        print(f"  A/m0 {a:g} m^2/kg: " + "; ".join(cells))
    _print_written(files)
    failed = [e for e in m.errors if e is not None]
    if failed:
        print(f"  first error: {failed[0]}")
    return 0


def _maintain(args: argparse.Namespace) -> int:
    from .plotting import save_maintain_figures

    started = time.perf_counter()
    scenario = Scenario.load(args.scenario)
    if args.strategies is not None:
        scenario = _with_overrides(scenario, args)
    days = args.days
    data = scenario.to_dict()
    if days is not None:
        data["simulation"].update(duration_days=days, duration_periods=None, duration_s=None)
    try:
        resolved = Scenario.from_dict(data).resolve()
    except ScenarioError:
        resolved = scenario.resolve()  # maintain() names a bad --days itself
    sim_cost = weighted_runs(resolved, lambda _: None)[1]
    n_figures = 0 if args.no_plots else len(resolved["runs"]) + 1
    progress = _Progress(args.quiet, "maintain", [sim_cost, FIGURE_SECONDS * n_figures])
    try:
        try:
            result = maintain(
                scenario, days=args.days, limit_m=args.limit_m, progress=progress.stage(0)
            )
        except ScenarioError:
            raise
        except ValueError as e:  # --days / --limit-m out of range
            print(f"sailform: error: {e}", file=sys.stderr)
            return 2
        elapsed = time.perf_counter() - started
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        summary = result.summary()
        summary["wall_time_s"] = elapsed
        summary["scenario"] = str(args.scenario)
        json_path = out / "maintain.json"
        json_path.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        csv_path = out / "envelopes.csv"
        header, rows = result.envelope_rows()
        with csv_path.open("w", newline="", encoding="utf-8") as stream:
            stream.write(
                f"# sailform maintain {args.scenario}: equal-time deviation from revolution 1, "
                "per revolution of the chief; t at the revolution's start [s, days]; along, "
                "cross, radial [m]; eclipse: fraction of the revolution's samples in shadow "
                "[-]\n"
            )
            w = csv.writer(stream)
            w.writerow(header)
            w.writerows(rows)
        files = [json_path, csv_path]
        if not args.no_plots:
            files += save_maintain_figures(
                result, out, dpi=args.dpi, fmt=args.format, progress=progress.counted(1)
            )
            from .plotting_attitude import save_attitude_figures

            files += save_attitude_figures(result, out, dpi=args.dpi, fmt=args.format)
        progress.finish()
    finally:
        progress.close()
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(
        f"sailform maintain: {result.name or args.scenario}, {result.duration_days:.1f} days, "
        f"limit {result.limit_m:g} m on each component of the equal-time deviation from "
        "revolution 1"
    )
    print()
    print(result.table())
    print()
    _print_written(files)
    print(f"in {time.perf_counter() - started:.1f} s")
    return 0


def _dinc_at(am: Any, dincs: Any, level: float) -> float:
    """The inclination difference [rad] at which the A/m0 ``am`` (along ``dincs``) reaches
    ``level``, interpolated in log-log (A/m0 is nearly proportional to it); NaN if out of
    range."""
    import numpy as np

    ok = np.isfinite(am) & (am > 0)
    if ok.sum() < 2 or not (am[ok].min() <= level <= am[ok].max()):
        return math.nan
    return float(np.exp(np.interp(math.log(level), np.log(am[ok]), np.log(dincs[ok]))))


def _am_at(am: Any, dincs: Any, dinc: float) -> float:
    """The A/m0 [m^2/kg] along ``dincs`` [rad] at ``dinc``, interpolated in log-log."""
    import numpy as np

    ok = np.isfinite(am) & (am > 0)
    if ok.sum() < 2:
        return math.nan
    return float(np.exp(np.interp(math.log(dinc), np.log(dincs[ok]), np.log(am[ok]))))


def _am_text(am: float) -> str:
    """An A/m0 [m^2/kg] for the table, or "cannot hold" where no sail holds (NaN)."""
    return f"{am:.2f}" if math.isfinite(am) else "cannot hold"


# Rough costs of the default map (4 days x 21 radii x 25 inclination differences x 2 sails,
# about a millisecond per point on one core, columns and LP) and of the Sun-angle curve [s],
# for the progress bar.
_MAP_SECONDS = 2.5
_CURVE_SECONDS = 0.15


def _maps(args: argparse.Namespace) -> int:
    import numpy as np

    from . import maps, plotting

    out = Path(args.out)
    # Stages [s, rough]: the map's linear programmes, the Sun-angle curve, the paper's case
    # and the two figures.
    figures = 0.0 if args.no_plots else 2 * FIGURE_SECONDS
    progress = _Progress(args.quiet, "mapping", [_MAP_SECONDS, _CURVE_SECONDS, 0.05, figures])
    try:
        try:
            started = time.perf_counter()
            progress.stage(0)(0.0)
            m = maps.required_area_map(
                year=args.year,
                shadow=args.shadow,
                threads=args.threads,
                progress=progress.counted(0),
            )
            progress.stage(1)(0.0)
            c = maps.required_area_vs_sun_angle(
                reflectivities=(0.0, 0.9, 1.0), threads=args.threads
            )
            progress.stage(2)(0.0)
            paper = [maps.required_area_to_mass(reflectivity=x) for x in (0.0, 0.9, 1.0)]
            progress.stage(3)(0.0)
            elapsed = time.perf_counter() - started
        except ValueError as e:
            print(f"sailform: error: {e}", file=sys.stderr)
            return 2
        out.mkdir(parents=True, exist_ok=True)
        files = [
            m.write_csv(out / "requirement_map.csv"),
            c.write_csv(out / "requirement_vs_sun_angle.csv"),
        ]
        if not args.no_plots:
            files += plotting.write_figures(
                [
                    (
                        out / f"requirement_map.{args.format}",
                        lambda: plotting.figure_requirement_map(m),
                    ),
                    (
                        out / f"requirement_vs_sun_angle.{args.format}",
                        lambda: plotting.figure_requirement_vs_sun_angle(c),
                    ),
                ],
                dpi=args.dpi,
                progress=progress.counted(3),
            )
        progress.finish()
    finally:
        progress.close()
    n = m["area_to_mass"].size
    print(
        f"sailform maps: {m.days.size} days x {m.radii.size} radii x {m.dincs.size} inclination "
        f"differences x {m.reflectivities.size} sails = {n} points, plus the paper orbit's "
        f"curve, in {elapsed:.2f} s ({1e3 * m.wall_time / n:.2f} ms per map point)"
    )
    print("(eps': the sail's specular reflectivity; 0 is a black sail, which absorbs all light)")
    b, r9, r1 = paper
    print(
        f"paper's case (7400 km, di = 0.1 deg, Sun from 13a): black {b.area_to_mass:.3f} m^2/kg "
        f"(node only {b.node_only_area_to_mass:.3f}, the paper's A cos(beta)/m0), "
        f"reflective eps' 0.9 {r9.area_to_mass:.3f}, eps' 1 {r1.area_to_mass:.3f} m^2/kg"
    )
    k = int(np.argmin(np.abs(m.radii - 7.4e6)))
    di = math.radians(0.1)
    j = int(np.argmin(np.abs(m.dincs - di)))
    print(
        f"dawn-dusk SSO at {m.radii[k] / 1e3:.0f} km, di = 0.1 deg (interpolated; A/m0 in "
        "m^2/kg; the di at which A/m0 = 1 m^2/kg):"
    )
    for i, day in enumerate(m.days):
        parts = []
        for sail, refl in enumerate(m.reflectivities):
            if m["feasible"][i, k, j, sail] > 0.5:
                am = m["area_to_mass"][i, k, :, sail]
                parts.append(
                    f"eps' {refl:g}: {_am_at(am, m.dincs, di):.2f} (1 m^2/kg at "
                    f"{math.degrees(_dinc_at(am, m.dincs, 1.0)):.4f} deg)"
                )
            else:
                node = m["node_only_area_to_mass"][i, k, :, sail]
                parts.append(
                    f"eps' {refl:g}: cannot hold (node only {_am_at(node, m.dincs, di):.2f}, "
                    "1 m^2/kg at "
                    f"{math.degrees(_dinc_at(node, m.dincs, 1.0)):.4f} deg)"
                )
        ang = math.degrees(m["sun_normal_angle"][i, k, j, 0])
        print(
            f"  {plotting._season_name(float(day))} (day {day:g}, Sun {ang:.1f} deg off normal): "
            + "; ".join(parts)
        )
    print("paper orbit, A/m0 [m^2/kg] against the Sun-normal angle (azimuth 0 / 90 deg):")
    for q, a in enumerate(c.angles):
        deg = math.degrees(a)
        if min(abs(deg - x) for x in (0, 10, 20, 30, 45, 60)) > 1e-6:
            continue
        node = c["node_only_area_to_mass"][0, q, 0]
        refl = " ".join(
            f"eps' {e:g} {_am_text(c['area_to_mass'][0, q, s])}/"
            f"{_am_text(c['area_to_mass'][1, q, s])}"
            for s, e in enumerate(c.reflectivities)
            if e > 0
        )
        black = _am_text(c["area_to_mass"][0, q, 0])
        print(f"  {deg:4.0f} deg: black {black} (node only {node:.2f}), {refl}")
    print("wrote: " + ", ".join(str(f) for f in files))
    return 0


_RUN_STRATEGIES = ("no_sail", "kept", "retargeted", "maintain")


def _add_out(p: argparse.ArgumentParser, command: str) -> None:
    p.add_argument(
        "--out",
        default=f"{command}-out",
        metavar="DIR",
        help="output folder, created if missing (default: %(default)s)",
    )


def _add_figures(p: argparse.ArgumentParser) -> None:
    from .plotting import DEFAULT_DPI, FORMATS

    g = p.add_argument_group("figures")
    g.add_argument("--no-plots", action="store_true", help="write no figures")
    g.add_argument(
        "--format",
        choices=FORMATS,
        default="png",
        help="figure file format (default: %(default)s)",
    )
    g.add_argument(
        "--dpi",
        type=_positive_int,
        default=DEFAULT_DPI,
        help="resolution of PNG figures [dots per inch] (default: %(default)s)",
    )


def _add_run_options(p: argparse.ArgumentParser, days_help: str) -> None:
    p.add_argument(
        "--strategies",
        nargs="+",
        choices=_RUN_STRATEGIES,
        default=None,
        metavar="NAME",
        help="strategies to run, from " + ", ".join(_RUN_STRATEGIES) + " (default: the "
        "scenario's simulation.strategies)",
    )
    p.add_argument("--days", type=float, default=None, help=days_help)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{value} is invalid: must be > 0")
    return value


def _quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``sailform`` command."""
    parser = argparse.ArgumentParser(
        prog="sailform",
        allow_abbrev=False,
        description=(
            "Design and verify solar-sail control that cancels the J2 drift of a two-satellite "
            "formation (Zaramenskikh & Ovchinnikov, Keldysh preprint 2009, No. 5)."
        ),
        epilog=(
            "Every command writes into its own folder, <command>-out by default (--out). "
            "Exit codes: 0 ok, 1 the design cannot work or the integration failed, "
            "2 bad input, 130 interrupted."
        ),
    )
    parser.add_argument("--version", action="version", version=f"sailform {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, **kw: Any) -> argparse.ArgumentParser:
        return sub.add_parser(name, allow_abbrev=False, **kw)

    p = command(
        "reproduce",
        help="the paper's case: design, 5-period simulations, comparison table, Figures 5-9",
        description=(
            "Run the paper's case (the embedded scenarios/paper-2009.toml): the design and "
            "5-period simulations without and with the sail. Prints every number the paper "
            "gives next to sailform's, in both views (equal argument of latitude, as the paper "
            "plots, and equal time, the physical separation), and writes table.txt, "
            "result.json and counterparts of Figures 5-9."
        ),
    )
    _add_out(p, "reproduce")
    _add_figures(p)
    _quiet(p)
    p.set_defaults(func=_reproduce)

    p = command(
        "simulate",
        help="simulate a scenario file; write JSON, CSV and figures",
        description=(
            "Simulate every strategy of a scenario file (TOML, or JSON if the name ends in "
            ".json). Writes result.json (metrics and design), one CSV per strategy (header: "
            "column names with units) and the relative-motion, 3-D and sail-acceleration "
            "figures. A kept design that is infeasible at t = 0 is reported NOT RUN, with "
            "the design's warnings, and the other strategies run. Long runs show a progress "
            "bar on stderr; Ctrl-C stops cleanly."
        ),
    )
    p.add_argument("scenario", help="scenario file (see scenarios/paper-2009.toml)")
    _add_out(p, "simulate")
    _add_run_options(p, "duration [days] (default: the scenario's)")
    _add_figures(p)
    p.add_argument(
        "--oem",
        action="store_true",
        help=(
            "also write CCSDS OEM 2.0 ephemerides (KVN, EME2000, TT, km and km/s): chief.oem "
            "and one <strategy>-deputy.oem per run"
        ),
    )
    p.add_argument(
        "--epoch",
        default=None,
        help=(
            "epoch of t = 0 for the OEM, YYYY-MM-DDTHH:MM:SS (TT); needed when the scenario's "
            "Sun has no date (the paper's fixed Sun)"
        ),
    )
    _quiet(p)
    p.set_defaults(func=_simulate)

    p = command(
        "design",
        help="the design report for a chief orbit, an inclination difference and the Sun",
        description=(
            "Print the paper's design for two circular orbits of the same radius and node, "
            "inclinations I and I + DI, and the Sun given by its ecliptic longitude or a "
            "date. Without --raan-deg the node is taken from (13a) for the Sun longitude: of "
            "its two branches, the one that puts the orbit normal nearest the Sun line, "
            "which makes the design exact when the inclination also satisfies (13b) (the "
            "report lists the (13b) inclinations). Exits with 1 and the reason when the "
            "design cannot work."
        ),
        epilog=(
            "Example (the paper's case): sailform design --radius-km 7400 --inc-deg -69.9 "
            "--dinc-deg 0.1 --sun-longitude-deg 59.984"
        ),
    )
    p.add_argument(
        "--radius-km", type=float, required=True, help="orbit radius of both satellites [km]"
    )
    p.add_argument(
        "--inc-deg",
        type=float,
        required=True,
        help="chief inclination [deg] (negative allowed, as in the paper)",
    )
    p.add_argument(
        "--dinc-deg", type=float, required=True, help="deputy minus chief inclination [deg]"
    )
    p.add_argument(
        "--raan-deg",
        type=float,
        default=None,
        help="node of both orbits [deg] (default: from (13a))",
    )
    sun = p.add_mutually_exclusive_group(required=True)
    sun.add_argument(
        "--sun-longitude-deg", type=float, default=None, help="Sun ecliptic longitude [deg]"
    )
    sun.add_argument(
        "--date",
        default=None,
        help="date YYYY-MM-DD[THH:MM:SS] (TT) for the analytic Sun ephemeris",
    )
    p.add_argument(
        "--area-to-mass",
        type=float,
        default=None,
        help="the sail's A/m0 [m^2/kg] (default: sized by the design)",
    )
    p.set_defaults(func=_design)

    p = command(
        "sweep",
        help="run a grid file's scenarios in parallel; write one CSV row per scenario",
        description=(
            "Run every scenario of a grid file (a base scenario and axes over its fields, "
            "see docs/scenarios.md) natively and in parallel, and write one row of design "
            "and drift metrics per scenario to sweep.csv (header: column names with units, "
            "then 'error') and sweep.json in the output folder. A failing scenario is a row "
            "with its error. Ctrl-C stops promptly and writes the rows finished so far."
        ),
    )
    p.add_argument("grid", help="grid file (TOML): base, [set], [axes], strategies")
    p.add_argument(
        "--out",
        default="sweep-out",
        metavar="DIR",
        help="output folder, created if missing (default: %(default)s); a name ending in "
        ".csv is the CSV file itself",
    )
    p.add_argument("--json", default=None, help="write the JSON to this file instead")
    p.add_argument("--threads", type=int, default=0, help="threads (default: 0, one per core)")
    p.add_argument(
        "--strategies",
        nargs="+",
        choices=STRATEGIES,
        default=None,
        metavar="NAME",
        help="strategies to run, from " + ", ".join(STRATEGIES) + " (default: the grid "
        "file's, else no_sail kept); the maintain ones are the closed loop, with each "
        "scenario's [maintain] settings",
    )
    p.add_argument(
        "--limit-m",
        type=float,
        default=50.0,
        metavar="M",
        help="the limit [m] a closed loop's held_days is judged against: each component of "
        "the equal-time deviation from the first revolution (default: %(default)s)",
    )
    p.add_argument(
        "--sampling",
        choices=("grid", "nodes"),
        default="grid",
        help="grid: both views at every sample (every column); nodes: at the chief's node "
        "passages only, the same per-period columns and NaN in the *_max_deviation, "
        "first_eclipse and first_worse_than_no_sail columns, in about half the time "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the scenarios in chunks on this Dask scheduler's workers, e.g. "
        "tcp://10.0.0.5:8786 (needs sailform[dask]; every worker must run the same sailform "
        "version, which is checked first); --threads is then the threads per chunk",
    )
    p.add_argument(
        "--scheduler-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds to wait for the scheduler (default: %(default)s)",
    )
    _quiet(p)
    p.set_defaults(func=_sweep)

    p = command(
        "maintain",
        help="compare the strategies over a long run on the equal-time separation",
        description=(
            "Simulate every strategy of a scenario file (e.g. scenarios/maintain-paper.toml: "
            "no sail, the paper's design kept and retargeted, the closed loop with a black and "
            "a reflective sail) and judge each on the equal-time separation's deviation from "
            "the first revolution, per revolution (along-track, cross-track, radial). Prints "
            "a table and one verdict per strategy (held within the limit, or FAILED with when, "
            "how much and why), and writes maintain.json, envelopes.csv, one figure per "
            "strategy that ran and comparison.png. Exits with 0 when the run completed, even "
            "if a strategy failed."
        ),
    )
    p.add_argument("scenario", help="scenario file (see scenarios/maintain-paper.toml)")
    _add_out(p, "maintain")
    _add_run_options(p, "duration [days] (default: the scenario's)")
    p.add_argument(
        "--limit-m",
        type=float,
        default=50.0,
        help="limit on each deviation component [m] (default: %(default)s)",
    )
    p.add_argument("--json", action="store_true", help="print the JSON summary, not the table")
    _add_figures(p)
    _quiet(p)
    p.set_defaults(func=_maintain)

    p = command(
        "maps",
        help="maps of the sail A/m0 a formation needs; write figures and CSVs",
        description=(
            "Map the smallest sail area-to-mass ratio that cancels the differential J2 drift "
            "of dawn-dusk Sun-synchronous formations over orbit radius (7000-8000 km), "
            "inclination difference (0.005-0.2 deg) and season (the 2026 equinoxes and "
            "solstices), for a black and a reflective (specular reflectivity eps' = 0.9) "
            "sail, and the paper orbit's requirement against the angle between the Sun and "
            "its orbit normal (0-60 deg). Writes requirement_map and requirement_vs_sun_angle "
            "(figure and CSV each) and prints the headline numbers. One linear programme per "
            "point, no propagation."
        ),
    )
    _add_out(p, "maps")
    p.add_argument("--year", type=int, default=2026, help="year of the seasons (default: 2026)")
    p.add_argument(
        "--shadow",
        choices=("none", "cylindrical", "conical"),
        default="cylindrical",
        help="shadow model for the map (default: %(default)s)",
    )
    p.add_argument("--threads", type=int, default=0, help="threads (default: 0, one per core)")
    _add_figures(p)
    _quiet(p)
    p.set_defaults(func=_maps)

    p = command(
        "hold-map",
        help="map the days the closed loop holds over sail A/m0 x inclination difference",
        description=(
            "Fly the closed loop (maintain strategy, the scenario's [maintain] settings) on a "
            "grid of sail A/m0 x inclination difference of a base scenario, e.g. "
            "scenarios/maintain-sso.toml (a year) or scenarios/maintain-paper.toml (30 days), "
            "in parallel, and map the days it held within --limit-m (the first time a component "
            "of the equal-time deviation from the first revolution exceeds it, or the "
            "duration) and the largest deviation. Writes hold_map.csv and hold_map.png. Each "
            "point is a full closed-loop run: a year of the SSO case costs minutes per point."
        ),
    )
    p.add_argument("scenario", help="base scenario file (TOML)")
    _add_out(p, "hold-map")
    p.add_argument(
        "--area-to-mass",
        default="4,8,12",
        metavar="LIST",
        help="sail A/m0 values [m^2/kg]: a,b,c or START:STOP:NUM (default: %(default)s)",
    )
    p.add_argument(
        "--dinc",
        default="0.05,0.1,0.2",
        metavar="LIST",
        help="inclination differences, deputy - chief [deg]: a,b,c or START:STOP:NUM "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--days", type=float, default=None, help="duration [days] (default: the scenario's)"
    )
    p.add_argument(
        "--strategy",
        choices=("maintain_reflective", "maintain_black", "maintain"),
        default="maintain_reflective",
        help="the closed loop's sail (default: %(default)s; maintain: the scenario's sail)",
    )
    p.add_argument(
        "--limit-m",
        type=float,
        default=50.0,
        metavar="M",
        help="the limit on each deviation component [m] (default: %(default)s)",
    )
    p.add_argument("--threads", type=int, default=0, help="threads (default: 0, one per core)")
    _add_figures(p)
    _quiet(p)
    p.set_defaults(func=_hold_map)
    parser.set_defaults(_subparsers=sub.choices)
    return parser


def _parse(argv: Sequence[str] | None) -> argparse.Namespace:
    """Parse; an unknown argument is reported with the subcommand's usage, not the top
    level's."""
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        sub = args._subparsers.get(args.command, parser)
        sub.error(f"unrecognized arguments: {' '.join(extra)}")
    return args


MAX_THREADS = 256
"""Largest ``--threads`` accepted (the core's bound on worker threads)."""


def _check_args(args: argparse.Namespace) -> None:
    """Refuse bad ``--threads`` and unusable ``--out`` paths before any work starts."""
    threads = getattr(args, "threads", None)
    if isinstance(threads, int) and not 0 <= threads <= MAX_THREADS:
        raise ValueError(
            f"--threads: `threads` = {threads} is invalid: must be in [0, {MAX_THREADS}] "
            "(0: one per core)"
        )
    command = getattr(args, "command", None)
    for option in ("out", "json"):
        value = getattr(args, option, None)
        if not isinstance(value, (str, os.PathLike)):
            continue
        path = Path(value)
        is_file = option == "json" or path.suffix.lower() == ".csv"
        if command == "sweep" and is_file:  # a file to write
            if path.is_dir():
                raise ValueError(f"--{option} {path} is a folder: give a file name")
            parent = path.parent
            if not parent.is_dir():
                raise ValueError(f"--{option} {path}: the folder {parent} does not exist")
            if not os.access(parent, os.W_OK):
                raise ValueError(f"--{option} {path}: the folder {parent} is not writable")
        elif option == "out":  # a folder to fill, created by the command once it has work
            if path.exists() and not path.is_dir():
                raise ValueError(f"--out {path} exists and is not a folder")
            existing = path
            while not existing.exists() and existing != existing.parent:
                existing = existing.parent
            if not existing.is_dir() or not os.access(existing, os.W_OK):
                raise ValueError(f"--out {path} cannot be created: {existing} is not writable")


def _os_error(e: OSError) -> tuple[str, int]:
    """One line and the exit code for an OSError: 1 for a full disk or an I/O failure, 2 for a
    path the user gave that cannot be used."""
    what = e.strerror or str(e) or type(e).__name__
    where = f": {e.filename}" if e.filename else ""
    code = 1 if e.errno in (errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.ENOMEM) else 2
    return f"{what}{where}", code


def _on_sigterm(signum: int, frame: Any) -> None:
    """SIGTERM stops like Ctrl-C: a sweep keeps its finished rows."""
    raise KeyboardInterrupt


def _error(message: str) -> None:
    """One line on stderr (newlines in the message folded)."""
    line = " ".join(str(message).split())
    print(f"sailform: error: {line}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code.

    Every failure is one line on stderr and an exit code: 2 bad input (a bad file, value,
    option or path), 1 the work cannot be done or failed (an infeasible design, a failed
    integration, a full disk, an internal error), 130 interrupted (Ctrl-C or SIGTERM).
    """
    args = _parse(argv)
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        _check_args(args)
        code: int = args.func(args)
        sys.stdout.flush()
        return code
    except KeyboardInterrupt:
        print("\nsailform: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`sailform ... | head`): stop quietly.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 1
    except InfeasibleError as e:
        _error(f"the design cannot work: {e}")
        return 1
    except (*_BAD_INPUT, ValueError, RecursionError) as e:
        _error(str(e) if not isinstance(e, RecursionError) else "input nested too deeply")
        return 2
    except OSError as e:
        line, code = _os_error(e)
        _error(line)
        return code
    except IntegrationError as e:
        _error(f"integration failed: {e}")
        return 1
    except ControlError as e:
        _error(f"the sail controller failed: {e}")
        return 1
    except MemoryError:
        _error("out of memory: lower the sizes, or raise the [limits] a scenario sets")
        return 1
    except Exception as e:  # the last line of defence: one line, never a traceback
        _error(f"{type(e).__name__}: {e}")
        return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
