"""The ``sailform`` command line: ``reproduce``, ``simulate``, ``design``, ``sweep``,
``maintain`` and ``maps``.

Exit codes: 0 success; 1 the design cannot work or the integration failed; 2 bad input (a bad
scenario file, a value out of range, a usage error); 130 interrupted (Ctrl-C). ``maintain``
exits with 0 when the run completed, whether or not the strategies held the limit: each
verdict says so.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ._native import BodyError, DesignError, ElementsError, IntegrationError, ScenarioError
from .maintain import maintain
from .report import format_design, format_rows, paper_rows, write_csv, write_json
from .results import SimulationResult
from .scenario import Scenario
from .simulation import design, simulate
from .sweeps import STRATEGIES, load_grid, sweep

__all__ = ["main", "build_parser"]

_BAD_INPUT = (ScenarioError, ElementsError, DesignError, BodyError)


def _print_drifts(result: SimulationResult) -> None:
    for r in result.runs.values():
        parts = []
        for view in ("equal_u", "equal_time"):
            d = r.drift_per_period(view)
            parts.append(f"{view.replace('_', ' ')}: along-track {d[0]:+.2f} m/period")
        print(f"  {r.strategy:<11} " + "; ".join(parts) + f"  ({1000 * r.wall_time:.1f} ms)")


def _reproduce(args: argparse.Namespace) -> int:
    from .plotting import save_figures

    started = time.perf_counter()
    scenario = Scenario.paper()
    result = simulate(scenario, progress=not args.quiet)
    rows = paper_rows(scenario, result)
    table = format_rows(rows)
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
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table.txt").write_text(table + "\n", encoding="utf-8")
    write_json(out / "result.json", scenario, result)
    files = save_figures(result, out, paper_names=True)
    print(f"\nwrote {out / 'table.txt'}, {out / 'result.json'} and")
    for f in files:
        print(f"  {f}")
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


def _simulate(args: argparse.Namespace) -> int:
    from .plotting import save_figures

    scenario = Scenario.load(args.scenario)
    if args.oem:
        _check_oem_epoch(scenario, args.epoch)
    result = simulate(scenario, progress=not args.quiet)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    files = [write_json(out / "result.json", scenario, result)]
    files += [write_csv(out / f"{label}.csv", run) for label, run in result.runs.items()]
    if args.oem:
        from .oem import write_oem

        files += write_oem(result, out, epoch=args.epoch)
    if not args.no_plots:
        files += save_figures(result, out)
    days = result.formation["duration"] / 86400.0
    print(f"sailform simulate: {result.name or args.scenario}, {days:.3f} days")
    print("mean drift per period at the chief's node passages:")
    _print_drifts(result)
    worse = result.comparison.get("first_worse_than_no_sail", {})
    for label, t in worse.items():
        when = "never" if t is None else f"from t = {t / 3600:.2f} h"
        print(f"  {label} deviates more than no sail (equal time): {when}")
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
    print("wrote:")
    for f in files:
        print(f"  {f}")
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


def _design(args: argparse.Namespace) -> int:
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
    started = time.perf_counter()
    result = sweep(
        grid=spec.axes,
        base=spec.base,
        threads=args.threads,
        strategies=strategies,
        progress=not args.quiet,
    )
    elapsed = time.perf_counter() - started
    files = [result.write_csv(args.out)]
    if args.json:
        files.append(result.write_json(args.json))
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
    print("wrote: " + ", ".join(str(f) for f in files))
    if result.cancelled:
        print("sailform: interrupted", file=sys.stderr)
        return 130
    return 0


def _maintain(args: argparse.Namespace) -> int:
    from .plotting import save_maintain_figures

    started = time.perf_counter()
    try:
        result = maintain(
            args.scenario, days=args.days, limit_m=args.limit_m, progress=not args.quiet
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
            f"# sailform maintain {args.scenario}: equal-time deviation from revolution 1, per "
            "revolution of the chief; t at the revolution's start [s, days]; along, cross, "
            "radial [m]; eclipse: fraction of the revolution's samples in shadow [-]\n"
        )
        w = csv.writer(stream)
        w.writerow(header)
        w.writerows(rows)
    files = [json_path, csv_path] + save_maintain_figures(result, out)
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
    print("wrote:")
    for f in files:
        print(f"  {f}")
    print(f"in {elapsed:.1f} s")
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


def _maps(args: argparse.Namespace) -> int:
    import numpy as np

    from . import maps, plotting

    out = Path(args.out)
    try:
        started = time.perf_counter()
        m = maps.required_area_map(year=args.year, shadow=args.shadow, threads=args.threads)
        c = maps.required_area_vs_sun_angle(reflectivities=(0.0, 0.9, 1.0), threads=args.threads)
        paper = [maps.required_area_to_mass(reflectivity=x) for x in (0.0, 0.9, 1.0)]
        elapsed = time.perf_counter() - started
    except ValueError as e:
        print(f"sailform: error: {e}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    files = [
        m.write_csv(out / "requirement_map.csv"),
        c.write_csv(out / "requirement_vs_sun_angle.csv"),
    ]
    for fig, name in [
        (plotting.figure_requirement_map(m), "requirement_map.png"),
        (plotting.figure_requirement_vs_sun_angle(c), "requirement_vs_sun_angle.png"),
    ]:
        fig.savefig(out / name, dpi=80)
        files.append(out / name)
    n = m["area_to_mass"].size
    print(
        f"sailform maps: {m.days.size} days x {m.radii.size} radii x {m.dincs.size} inclination "
        f"differences x {m.reflectivities.size} sails = {n} points, plus the paper orbit's "
        f"curve, in {elapsed:.2f} s ({1e3 * m.wall_time / n:.2f} ms per map point)"
    )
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``sailform`` command."""
    parser = argparse.ArgumentParser(
        prog="sailform",
        description=(
            "Design and verify solar-sail control that cancels the J2 drift of a two-satellite "
            "formation (Zaramenskikh & Ovchinnikov, Keldysh preprint 2009, No. 5)."
        ),
        epilog=(
            "Exit codes: 0 ok, 1 the design cannot work or the integration failed, "
            "2 bad input, 130 interrupted."
        ),
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "reproduce",
        help="the paper's case: design, 5-period simulations, comparison table, Figures 5-9",
        description=(
            "Run the paper's case (the embedded scenarios/paper-2009.toml): the design and "
            "5-period simulations without and with the sail. Prints every number the paper "
            "gives next to sailform's, in both views (equal argument of latitude, as the paper "
            "plots, and equal time, the physical separation), and writes table.txt, "
            "result.json and PNG counterparts of Figures 5-9."
        ),
    )
    p.add_argument("--out", default="reproduce-out", help="output folder (default: %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_reproduce)

    p = sub.add_parser(
        "simulate",
        help="simulate a scenario file; write JSON, CSV and plots",
        description=(
            "Simulate every strategy of a scenario file (TOML, or JSON if the name ends in "
            ".json). Writes result.json (metrics and design), one CSV per strategy (header: "
            "column names with units) and the relative-motion, 3-D and sail-acceleration "
            "plots. Long runs show a progress bar on stderr; Ctrl-C stops cleanly."
        ),
    )
    p.add_argument("scenario", help="scenario file (see scenarios/paper-2009.toml)")
    p.add_argument("--out", default="out", help="output folder (default: %(default)s)")
    p.add_argument("--no-plots", action="store_true", help="write JSON and CSV only")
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
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_simulate)

    p = sub.add_parser(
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

    p = sub.add_parser(
        "sweep",
        help="run a grid file's scenarios in parallel; write one CSV row per scenario",
        description=(
            "Run every scenario of a grid file (a base scenario and axes over its fields, "
            "see the README's 'Sweeps') natively and in parallel, and write one row of design "
            "and drift metrics per scenario to CSV (header: column names, then 'error'), and "
            "optionally JSON. A failing scenario is a row with its error. Ctrl-C stops "
            "promptly and writes the rows finished so far."
        ),
    )
    p.add_argument("grid", help="grid file (TOML): base, [set], [axes], strategies")
    p.add_argument("--out", required=True, help="CSV file to write")
    p.add_argument("--json", default=None, help="also write this JSON file")
    p.add_argument("--threads", type=int, default=0, help="threads (default: 0, one per core)")
    p.add_argument(
        "--strategies",
        nargs="+",
        choices=STRATEGIES,
        default=None,
        help="strategies to run (default: the grid file's, else no_sail kept)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_sweep)

    p = sub.add_parser(
        "maintain",
        help="compare the strategies over a long run on the equal-time separation",
        description=(
            "Simulate every strategy of a scenario file (e.g. scenarios/maintain-paper.toml: "
            "no sail, the paper's design kept and retargeted, the closed loop with a black and "
            "a reflective sail) and judge each on the equal-time separation's deviation from "
            "the first revolution, per revolution (along-track, cross-track, radial). Prints "
            "a table and one verdict per strategy (held within the limit, or FAILED with when, "
            "how much and why), and writes maintain.json, envelopes.csv, one PNG per strategy "
            "and comparison.png. Exits with 0 when the run completed, even if a "
            "strategy failed."
        ),
    )
    p.add_argument("scenario", help="scenario file (see scenarios/maintain-paper.toml)")
    p.add_argument(
        "--days", type=float, default=None, help="duration [days] (default: the scenario's)"
    )
    p.add_argument("--out", default="maintain-out", help="output folder (default: %(default)s)")
    p.add_argument(
        "--limit-m",
        type=float,
        default=50.0,
        help="limit on each deviation component [m] (default: %(default)s)",
    )
    p.add_argument("--json", action="store_true", help="print the JSON summary, not the table")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_maintain)

    p = sub.add_parser(
        "maps",
        help="maps of the sail A/m0 a formation needs; write PNGs and CSVs",
        description=(
            "Map the smallest sail area-to-mass ratio that cancels the differential J2 drift "
            "of dawn-dusk Sun-synchronous formations over orbit radius (7000-8000 km), "
            "inclination difference (0.005-0.2 deg) and season (the 2026 equinoxes and "
            "solstices), for a black and a reflective (eps' = 0.9) sail, and the paper orbit's "
            "requirement against the angle between the Sun and its orbit normal (0-60 deg). "
            "Writes requirement_map.png/.csv and requirement_vs_sun_angle.png/.csv and prints "
            "the headline numbers. One linear programme per point, no propagation."
        ),
    )
    p.add_argument("--out", default="maps-out", help="output folder (default: %(default)s)")
    p.add_argument("--year", type=int, default=2026, help="year of the seasons (default: 2026)")
    p.add_argument(
        "--shadow",
        choices=("none", "cylindrical", "conical"),
        default="cylindrical",
        help="shadow model for the map (default: %(default)s)",
    )
    p.add_argument("--threads", type=int, default=0, help="threads (default: 0, one per core)")
    p.set_defaults(func=_maps)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        code: int = args.func(args)
        return code
    except _BAD_INPUT as e:
        print(f"sailform: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"sailform: error: {e.strerror or e}: {e.filename}", file=sys.stderr)
        return 2
    except IntegrationError as e:
        print(f"sailform: error: integration failed: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\nsailform: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
