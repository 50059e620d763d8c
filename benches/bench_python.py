#!/usr/bin/env python3
"""sailform end to end through Python, side by side with SciPy and brahe, in one run.

Usage (from a venv with sailform installed)::

    python benches/bench_python.py            # under 2 minutes on 2 cores
    python benches/bench_python.py --full     # finer tolerance scans and larger samples (~4 min)

The baselines, SciPy and brahe, are not dependencies of sailform: if they are missing the script
installs them into the current environment with pip (``pip install scipy brahe``, or
``pip install 'sailform[bench]'``), unless ``--no-install`` is given.

What it measures (every time is a median of 3 samples, each the mean over enough calls to last
about 0.2 s; rates and ratios are derived from those medians):

1. **Baseline.** SciPy ``solve_ivp(method="DOP853")`` with a numpy right-hand side of the same
   force model (Cartesian Cowell: point mass + J2 gradient; the deputy also feels the black
   sail's -P (A cos(beta)/m0) S on u in [0, pi], integrated to each switch and restarted there,
   the switches found with ``events``) for the paper's 5-period formation (both satellites),
   against ``sailform.simulate`` with the ``kept`` strategy, at matched accuracy: each code's
   tolerance is the loosest of a scan whose final position error (both satellites, against the
   same code at tolerance 1e-13) is at most 1 mm, and again 1 m.
2. **Peer and limit.** brahe (Rust with Python bindings, RKN12(10), Earth zonal J2 only) for
   one J2-only satellite over 5 periods (r = 7400 km, i = 69.8 deg) at <= 1 mm, against
   sailform's single-satellite propagator (``sailform._native.propagate``: Gauss in t, Cowell
   with DOP853 and Cowell with sailform's RKN12(10), ``cowell_rkn``) on the same orbit with
   brahe's constants; then 1,000 such orbits on 2 threads each way. The limit is the same
   RKN12(10) loop in plain C (``benches/c/rkn_j2.c``, built here with ``gcc -O3
   -march=native`` if gcc is installed), run in the same process's time window: its time per
   orbit and per force evaluation against sailform's.
3. **Sweep.** 1,000 paper-like formations (10 radii x 10 inclination differences x 10 Sun
   longitudes, ``kept``) with ``sailform.sweep`` on 1 and 2 threads, and on 1 thread with
   ``sampling="nodes"`` (only the node passages: the per-period columns, bit for bit); SciPy
   extrapolated from a measured subset.
4. **Cost growth.** The paper's formation over 1, 10 and 100 days, and sweeps of 100, 1,000 and
   10,000 scenarios (10,000 extrapolated from 1,000 if that would take over a minute).
5. **The command line.** ``sailform reproduce`` and ``sailform maps`` end to end, each in a
   fresh interpreter (start-up, native work, figures and files), with and without figures.

Then a table of every ratio against the project's performance targets. Every time is wall
time and so depends on the machine's load (printed at the start and the end); ratios of two
codes measured in the same run are much less affected. Load-independent instruction counts per
force evaluation come from ``cargo bench -p sailform-core --bench kernel`` (callgrind).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import sailform
from sailform import _native

TARGET_M = {"1 mm": 1e-3, "1 m": 1.0}
TOLS = [10.0 ** (-k / 2) for k in range(10, 27)]  # 1e-5 ... 1e-13 in half decades
REF_TOL = 1e-13


# --------------------------------------------------------------------------------------------
# Helpers


def ensure_baselines(install: bool) -> dict[str, Any]:
    """Import scipy and brahe, installing them with pip if missing (and allowed)."""
    mods: dict[str, Any] = {}
    missing = []
    for name in ("scipy", "brahe"):
        try:
            mods[name] = importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing and install:
        print(f"installing the benchmark baselines: pip install {' '.join(missing)}")
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", *missing], check=True)
        importlib.invalidate_caches()
        for name in missing:
            mods[name] = importlib.import_module(name)
    return mods


def timed(fn: Callable[[], object], min_time: float = 0.2, repeat: int = 3) -> float:
    """Median over ``repeat`` samples of the mean time of one call [s]."""
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-7)
    number = max(1, int(min_time / once))
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return float(np.median(samples))


def fmt_t(t: float) -> str:
    if t < 1e-3:
        return f"{t * 1e6:.1f} us"
    if t < 1.0:
        return f"{t * 1e3:.2f} ms"
    return f"{t:.2f} s"


def fmt_m(x: float) -> str:
    if x < 1e-3:
        return f"{x * 1e6:.1f} um"
    if x < 1.0:
        return f"{x * 1e3:.2f} mm"
    return f"{x:.2f} m"


def pick(errors: dict[float, float], target: float) -> float:
    """The loosest tolerance whose error is at most ``target``."""
    ok = [tol for tol, err in errors.items() if err <= target]
    if not ok:
        return min(errors)
    return max(ok)


def header(text: str) -> None:
    print()
    print(text)
    print("-" * len(text))


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({model}), {platform.system()} {platform.release()}"


def load() -> str:
    try:
        return "load average {:.2f} {:.2f} {:.2f}".format(*os.getloadavg())
    except OSError:
        return "load average unknown"


# --------------------------------------------------------------------------------------------
# The SciPy baseline: Cartesian Cowell with a numpy right-hand side


@dataclass(frozen=True)
class Physics:
    """The force model's constants (SI)."""

    mu: float
    radius: float
    j2: float
    sun: np.ndarray  # unit vector towards the Sun, ECI
    pressure: float  # [N/m^2]


def accel_j2(r: np.ndarray, ph: Physics) -> np.ndarray:
    """Point mass + J2 gradient [m/s^2] (Montenbruck & Gill eq. 3.30 for n = 2, m = 0)."""
    rn = np.linalg.norm(r)
    z2 = (r[2] / rn) ** 2
    k = 1.5 * ph.j2 * ph.mu * ph.radius**2 / rn**5
    f = np.array([1.0 - 5.0 * z2, 1.0 - 5.0 * z2, 3.0 - 5.0 * z2])
    return -ph.mu * r / rn**3 - k * f * r


def arg_latitude(y: np.ndarray, flipped: bool) -> float:
    """Argument of latitude [rad] of a Cartesian state (as sailform computes it)."""
    r, v = y[:3], y[3:]
    h = np.cross(r, v)
    n = np.array([-h[1], h[0], 0.0])
    m = np.cross(h, n)
    u = math.atan2(float(r @ m) / float(np.linalg.norm(h)), float(r @ n))
    return u + math.pi if flipped else u


def scipy_orbit(
    scipy: Any,
    ph: Physics,
    y0: np.ndarray,
    t_end: float,
    tol: float,
    sail: tuple[float, float, bool] | None,
) -> tuple[np.ndarray, int]:
    """Final state and RHS evaluations of one satellite, integrated with DOP853.

    ``sail = (u_on, area_to_mass, flipped)``: the black sail is on for u in [u_on, u_on + pi)
    (u in the representation with the sign of the paper's inclination); the integration stops
    at each switch (a terminal event on sin(u - u_on)) and restarts there.
    """
    solve_ivp = scipy.integrate.solve_ivp

    def free(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate((y[3:], accel_j2(y[:3], ph)))

    if sail is None:
        res = solve_ivp(free, (0.0, t_end), y0, method="DOP853", rtol=tol, atol=tol)
        return res.y[:, -1], int(res.nfev)
    u_on, area_to_mass, flipped = sail
    push = -ph.pressure * area_to_mass * ph.sun

    def on(t: float, y: np.ndarray) -> np.ndarray:
        return np.concatenate((y[3:], accel_j2(y[:3], ph) + push))

    def switch(t: float, y: np.ndarray) -> float:
        return math.sin(arg_latitude(y, flipped) - u_on)

    switch.terminal = True  # type: ignore[attr-defined]
    t, y, nfev = 0.0, y0, 0
    sail_on = math.sin(arg_latitude(y0, flipped) - u_on) >= -1e-12
    while t < t_end:
        # From the on-arc's start sin(u - u_on) falls through 0 at its end, and rises after.
        switch.direction = -1.0 if sail_on else 1.0  # type: ignore[attr-defined]
        res = solve_ivp(
            on if sail_on else free,
            (t, t_end),
            y,
            method="DOP853",
            rtol=tol,
            atol=tol,
            events=switch,
        )
        nfev += int(res.nfev)
        if res.status == 1:
            t, y = float(res.t_events[0][0]), res.y_events[0][0]
            sail_on = not sail_on
        else:
            t, y = float(res.t[-1]), res.y[:, -1]
    return y, nfev


# --------------------------------------------------------------------------------------------
# The paper's formation


@dataclass(frozen=True)
class Formation:
    physics: Physics
    chief: list[float]  # paper's elements (raan, inc, p, q, k, u) [rad, m]
    deputy: list[float]
    area_to_mass: float  # the kept design's A cos(beta) / m0 [m^2/kg]
    u_on: float  # start of the on-arc [rad]
    sun_longitude: float
    obliquity: float

    @property
    def sail(self) -> tuple[float, float, float, float, float]:
        p = self.physics
        return (self.u_on, self.area_to_mass, self.sun_longitude, self.obliquity, p.pressure)


def formation_of(scenario: sailform.Scenario) -> Formation:
    r = scenario.resolve()["formation"]
    env = r["env"]
    sun = env["sun"]
    assert sun["kind"] == "fixed", "the benchmark's SciPy baseline models a fixed Sun"
    report = sailform.design(scenario)
    el = lambda e: [e["raan"], e["inc"], e["p"], e["q"], e["k"], e["u"]]  # noqa: E731
    return Formation(
        physics=Physics(
            mu=env["body"]["mu"],
            radius=env["body"]["radius"],
            j2=env["body"]["j2"],
            sun=sailform.sun_direction(sun["longitude"], sun["obliquity"]),
            pressure=env["solar_pressure"],
        ),
        chief=el(r["chief"]),
        deputy=el(r["deputy"]),
        area_to_mass=report.required_area_to_mass,
        u_on=report.on_arc[0],
        sun_longitude=sun["longitude"],
        obliquity=sun["obliquity"],
    )


def sailform_ends(
    f: Formation, tol: float, u_end: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Final states (chief, deputy), times and evaluations from sailform's propagator in u."""
    ph = f.physics
    c = _native.propagate([f.chief], u_end, "gauss_u", tol, tol, ph.mu, ph.radius, ph.j2)
    d = _native.propagate(
        [f.deputy], u_end, "gauss_u", tol, tol, ph.mu, ph.radius, ph.j2, sail=f.sail
    )
    states = np.vstack([c[0], d[0]])
    return states, np.concatenate([c[1], d[1]]), np.concatenate([c[2], d[2]])


def at_time(states: np.ndarray, t: np.ndarray, t_ref: np.ndarray) -> np.ndarray:
    """Positions moved from times t to t_ref along the velocity (|t - t_ref| is microseconds)."""
    return states[:, :3] + states[:, 3:] * (t_ref - t)[:, None]


def scipy_formation(
    scipy: Any, f: Formation, tol: float, t_end: tuple[float, float]
) -> tuple[np.ndarray, int]:
    ph = f.physics
    flipped = math.remainder(f.deputy[1], 2 * math.pi) < 0
    yc, nc = scipy_orbit(scipy, ph, _native.elements_to_state(f.chief, ph.mu), t_end[0], tol, None)
    yd, nd = scipy_orbit(
        scipy,
        ph,
        _native.elements_to_state(f.deputy, ph.mu),
        t_end[1],
        tol,
        (f.u_on, f.area_to_mass, flipped),
    )
    return np.vstack([yc, yd]), nc + nd


def scenario_at(tol: float, **sim: Any) -> sailform.Scenario:
    d = sailform.paper_scenario().to_dict()
    d["integrator"].update(rtol=tol, atol=tol)
    d["simulation"]["strategies"] = ["kept"]
    if sim:
        d["simulation"] = {"samples_per_rev": 72, "strategies": ["kept"], **sim}
    return sailform.Scenario.from_dict(d)


def bench_formation(scipy: Any, quick: bool) -> dict[str, Any]:
    header("1. The paper's 5-period formation at matched accuracy: SciPy DOP853 vs sailform")
    f = formation_of(sailform.paper_scenario())
    u_end = 10 * math.pi  # both start at u = 0: five revolutions of their own u
    ref, t_ref, _ = sailform_ends(f, REF_TOL, u_end)
    sp_ref, _ = scipy_formation(scipy, f, REF_TOL, (float(t_ref[0]), float(t_ref[1])))
    agree = np.linalg.norm(sp_ref[:, :3] - ref[:, :3], axis=1)
    print(
        f"work: chief + deputy (J2; the deputy's black sail, A cos(beta)/m0 = "
        f"{f.area_to_mass:.3f} m^2/kg, on for u in [0, 180] deg) over 5 revolutions "
        f"(t = {t_ref[0]:.1f} s / {t_ref[1]:.1f} s)"
    )
    print(
        f"references at tolerance {REF_TOL:g}: SciPy and sailform agree to "
        f"{fmt_m(agree[0])} (chief), {fmt_m(agree[1])} (deputy)"
    )
    tols = TOLS[::2] if quick else TOLS
    sf_err, sp_err, sf_evals, sp_evals = {}, {}, {}, {}
    for tol in tols:
        s, t, ev = sailform_ends(f, tol, u_end)
        sf_err[tol] = float(np.linalg.norm(at_time(s, t, t_ref) - ref[:, :3], axis=1).max())
        sf_evals[tol] = int(ev.sum())
    for tol in tols:
        if tol < 1e-12:
            continue
        s, ev = scipy_formation(scipy, f, tol, (float(t_ref[0]), float(t_ref[1])))
        sp_err[tol] = float(np.linalg.norm(s[:, :3] - sp_ref[:, :3], axis=1).max())
        sp_evals[tol] = ev
    out: dict[str, Any] = {}
    print(
        f"{'target':>6}  {'code':<38} {'tol':>7} {'error':>9} {'evals':>7} {'time':>10} "
        f"{'SciPy / this':>12}"
    )
    for label, target in TARGET_M.items():
        tol_sp = pick(sp_err, target)
        tol_sf = pick(sf_err, target)
        t_sp = timed(
            lambda tol=tol_sp: scipy_formation(scipy, f, tol, (t_ref[0], t_ref[1])),
            min_time=0.5,
        )
        sc = scenario_at(tol_sf)
        t_api = timed(lambda sc=sc: sailform.simulate(sc))
        # The core's own time per call: the median wall time of 200 sweep rows (1 thread),
        # the median of 3 such batches.
        batch = [sc.to_json()] * 200
        batches = [_native.sweep(batch, 1, ["kept"], None) for _ in range(3)]
        rows = batches[0]
        t_native = float(np.median([np.median(b[4]) for b in batches]))
        t_prop = timed(lambda tol=tol_sf: sailform_ends(f, tol, u_end))
        evals_sim = int(np.median(rows[1][:, rows[0].index("kept.n_evals")]))
        lines = [
            ("SciPy solve_ivp DOP853, numpy RHS", tol_sp, sp_err[tol_sp], sp_evals[tol_sp], t_sp),
            ("sailform.simulate (Python API)", tol_sf, sf_err[tol_sf], evals_sim, t_api),
            ("  native per call (sweep row)", tol_sf, sf_err[tol_sf], evals_sim, t_native),
            ("  native propagation only", tol_sf, sf_err[tol_sf], sf_evals[tol_sf], t_prop),
        ]
        for name, tol, err, ev, t in lines:
            print(
                f"{label:>6}  {name:<38} {tol:7.0e} {fmt_m(err):>9} {ev:7d} {fmt_t(t):>10} "
                f"{t_sp / t:11.0f}x"
            )
        out[label] = {
            "scipy": {
                "tol": tol_sp,
                "error_m": sp_err[tol_sp],
                "evals": sp_evals[tol_sp],
                "s": t_sp,
            },
            "sailform_api": {
                "tol": tol_sf,
                "error_m": sf_err[tol_sf],
                "evals": evals_sim,
                "s": t_api,
            },
            "sailform_native": t_native,
            "sailform_propagation": {"evals": sf_evals[tol_sf], "s": t_prop},
        }
    print(
        "errors: largest final position error of the two satellites against the same code at "
        f"{REF_TOL:g}; sailform's from its propagator in u (the form simulate integrates)"
    )
    print(
        "sailform.simulate also samples both views 72 times per revolution, designs the sail "
        "and computes the metrics; SciPy only integrates."
    )
    out["f"] = f
    return out


# --------------------------------------------------------------------------------------------
# The peer: brahe on one J2-only orbit


def bench_peer(bh: Any, quick: bool) -> dict[str, Any]:
    header("2. One J2-only orbit over 5 periods (r = 7400 km, i = 69.8 deg) at <= 1 mm: brahe")
    bh.set_global_eop_provider_from_static_provider(bh.StaticEOPProvider.from_zero())
    mu, radius, j2 = float(bh.GM_EARTH), float(bh.R_EARTH), float(bh.J2_EARTH)
    el = [math.radians(147.8), math.radians(69.8), 7.4e6, 0.0, 0.0, 0.0]
    y0 = _native.elements_to_state(el, mu)
    t_end = 5 * 2 * math.pi * math.sqrt(7.4e6**3 / mu)
    epoch = bh.Epoch.from_datetime(2024, 1, 1, 0, 0, 0.0, 0.0, bh.TimeSystem.UTC)
    force = bh.ForceModelConfig(
        gravity=bh.GravityConfiguration.earth_zonal(bh.ZonalHarmonicsDegree.J2),
        frame_transform=bh.FrameTransformationModel.EARTH_ROTATION_ONLY,
    )

    def config(tol: float, max_step: float | None) -> Any:
        cfg = bh.NumericalPropagationConfig.with_method(bh.IntegrationMethod.RKN1210)
        cfg = cfg.with_abs_tol(tol).with_rel_tol(tol)
        return cfg if max_step is None else cfg.with_max_step(max_step)

    def brahe_run(cfg: Any, state: np.ndarray = y0) -> Any:
        prop = bh.NumericalOrbitPropagator(epoch, state, cfg, force)
        prop.propagate_to(epoch + t_end)
        return prop

    def sf_run(form: str, tol: float, rows: Any = None, threads: int = 1) -> Any:
        return _native.propagate(
            [el] if rows is None else rows, t_end, form, tol, tol, mu, radius, j2, threads=threads
        )

    b_ref = np.asarray(brahe_run(config(REF_TOL, None)).current_state())
    s_ref = sf_run("cowell", REF_TOL)[0][0]
    print(
        f"brahe {bh.__version__}: RKN12(10), Earth zonal J2 (EARTH_ROTATION_ONLY frame, static "
        "zero EOP: runs offline); sailform with brahe's mu, R and J2"
    )
    print(
        f"references at tolerance {REF_TOL:g}: brahe and sailform agree to "
        f"{fmt_m(float(np.linalg.norm(b_ref[:3] - s_ref[:3])))}"
    )
    tols = TOLS[::2] if quick else TOLS
    # brahe: its default step cap (900 s) and none; the faster at <= 1 mm is compared.
    best_b: tuple[float, str, float, float, int] | None = None
    for cap_name, cap in (("max step 900 s (default)", None), ("no step cap", 1e9)):
        errs: dict[float, float] = {}
        for tol in tols:
            s = np.asarray(brahe_run(config(tol, cap)).current_state())
            errs[tol] = float(np.linalg.norm(s[:3] - b_ref[:3]))
        tol = pick(errs, 1e-3)
        cfg = config(tol, cap)
        t = timed(lambda cfg=cfg: brahe_run(cfg))
        steps = len(brahe_run(cfg).trajectory)
        print(
            f"  brahe, {cap_name:<26} tol {tol:7.0e}  error {fmt_m(errs[tol]):>9}  "
            f"{steps:4d} steps  {fmt_t(t):>9}"
        )
        if best_b is None or t < best_b[0]:
            best_b = (t, cap_name, tol, errs[tol], steps)
    assert best_b is not None
    t_b = best_b[0]
    best_s: tuple[float, str, float] | None = None
    per_eval: dict[str, float] = {}
    picked: dict[str, float] = {}
    for form in ("gauss_t", "cowell", "cowell_rkn"):
        ref = sf_run(form, REF_TOL)[0][0]
        errs = {}
        for tol in tols:
            errs[tol] = float(np.linalg.norm(sf_run(form, tol)[0][0][:3] - ref[:3]))
        tol = pick(errs, 1e-3)
        t = timed(lambda form=form, tol=tol: sf_run(form, tol))
        evals = int(sf_run(form, tol)[2][0])
        steps = int(sf_run(form, tol)[3][0])
        per_eval[form] = t / evals
        picked[form] = tol
        print(
            f"  sailform {form:<23}       tol {tol:7.0e}  error {fmt_m(errs[tol]):>9}  "
            f"{steps:4d} steps  {fmt_t(t):>9}  ({evals} evals, {t / evals * 1e9:.0f} ns each; "
            f"brahe / this {t_b / t:.1f}x)"
        )
        if best_s is None or t < best_s[0]:
            best_s = (t, form, tol)
    assert best_s is not None
    t_s, form, tol_s = best_s
    c_loop = run_c_loop(picked["cowell_rkn"], (mu, radius, j2))
    if c_loop is not None:
        t_rkn = timed(lambda: sf_run("cowell_rkn", picked["cowell_rkn"]))
        print(
            f"  C loop, the same RKN12(10) (benches/c/rkn_j2.c), tol {picked['cowell_rkn']:7.0e}: "
            f"{c_loop['steps']} steps, {fmt_t(c_loop['s'])} per orbit, "
            f"{c_loop['s'] / c_loop['evals'] * 1e9:.0f} ns per evaluation; sailform cowell_rkn / C "
            f"{t_rkn / c_loop['s']:.2f}x (one orbit through Python, so the call's overhead is in)"
        )

    header("   1,000 such orbits (inclinations 60-80 deg) on 2 threads")
    n = 1000
    incs = np.radians(np.linspace(60.0, 80.0, n))
    rows = np.array([[el[0], i, el[2], 0.0, 0.0, 0.0] for i in incs])
    states = [_native.elements_to_state(r, mu) for r in rows]
    bh.set_num_threads(2)
    cfg = config(best_b[2], None if best_b[1].startswith("max") else 1e9)

    def brahe_many() -> None:
        props = [bh.NumericalOrbitPropagator(epoch, s, cfg, force) for s in states]
        bh.par_propagate_to(props, epoch + t_end)

    t_bn = timed(brahe_many, repeat=3)
    t_sn = timed(lambda: sf_run(form, tol_s, rows, threads=2), repeat=3)
    t_sn1 = timed(lambda: sf_run(form, tol_s, rows, threads=1), repeat=3)
    evals_1000 = int(sf_run(form, tol_s, rows, threads=1)[2].sum())
    per_eval[f"{form}_1000"] = t_sn1 / evals_1000
    if c_loop is not None:
        # The C loop again, right after, so that both see the same load.
        c_loop = run_c_loop(picked["cowell_rkn"], (mu, radius, j2)) or c_loop
        print(
            f"  1,000 orbits on 1 thread: {t_sn1 / evals_1000 * 1e9:.0f} ns per evaluation "
            f"({evals_1000} evaluations); the C loop {c_loop['s'] / c_loop['evals'] * 1e9:.0f} ns"
        )
    print(f"  brahe par_propagate_to (building the propagators included): {fmt_t(t_bn)}")
    print(
        f"  sailform propagate ({form}), 2 threads: {fmt_t(t_sn)}  (1 thread: {fmt_t(t_sn1)}; "
        f"brahe / this {t_bn / t_sn:.1f}x)"
    )
    return {
        "per_eval": per_eval,
        "c_loop": c_loop,
        "brahe_one": t_b,
        "brahe_cfg": best_b[1:],
        "sailform_one": t_s,
        "sailform_form": form,
        "sailform_tol": tol_s,
        "brahe_1000": t_bn,
        "sailform_1000": t_sn,
        "sailform_1000_1thread": t_sn1,
    }


def run_c_loop(tol: float, constants: tuple[float, float, float]) -> dict[str, Any] | None:
    """Build and run the C loop (benches/c/rkn_j2.c) at ``tol``: evals, steps, seconds per orbit."""
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "c", "rkn_j2.c")
    exe = os.path.join(tempfile.mkdtemp(prefix="sailform_bench_"), "rkn_j2")
    try:
        subprocess.run(
            ["gcc", "-O3", "-march=native", "-o", exe, src, "-lm"], check=True, capture_output=True
        )
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"  (no C loop: gcc could not build {src}: {e})")
        return None
    mu, radius, j2 = constants
    args = [exe, f"{tol:e}", "2000", repr(mu), repr(radius), repr(j2)]
    samples = []
    for _ in range(3):
        out = subprocess.run(args, check=True, capture_output=True, text=True).stdout.split()
        samples.append(float(out[2]))
    return {"evals": int(out[0]), "steps": int(out[1]), "s": float(np.median(samples))}


def c_loop_scaling() -> float | None:
    """Time per run of the C loop in two processes at once over one alone (1.0: two
    independent cores), or None without gcc."""
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "c", "rkn_j2.c")
    exe = os.path.join(tempfile.mkdtemp(prefix="sailform_bench_"), "rkn_j2")
    try:
        subprocess.run(
            ["gcc", "-O3", "-march=native", "-o", exe, src, "-lm"], check=True, capture_output=True
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    c = _native.constants()
    tol = 3.1622776601683794e-10
    args = [exe, f"{tol:e}", "4000", repr(c["earth_mu"]), repr(c["earth_radius"])]
    args.append(repr(c["earth_j2"]))

    def per_run(n: int) -> float:
        procs = [subprocess.Popen(args, stdout=subprocess.PIPE, text=True) for _ in range(n)]
        outs = [p.communicate()[0].split() for p in procs]
        return float(np.mean([float(o[2]) for o in outs]))

    one = float(np.median([per_run(1) for _ in range(3)]))
    two = float(np.median([per_run(2) for _ in range(3)]))
    return two / one


# --------------------------------------------------------------------------------------------
# Sweeps and cost growth


def sweep_grid(tol: float, n: int = 1000) -> tuple[dict[str, np.ndarray], sailform.Scenario]:
    """``n`` (a multiple of 100) paper-like formations: 10 radii x 10 inclination differences x
    n / 100 Sun longitudes, kept design, 5 periods at tolerance ``tol``."""
    base = scenario_at(tol)
    grid = {
        "radius_m": np.linspace(7.0e6, 8.0e6, 10),
        "dinc_deg": np.linspace(0.01, 0.2, 10),
        "sun.longitude_deg": np.linspace(55.0, 65.0, n // 100),
    }
    return grid, base


def sweep_scenarios(grid: dict[str, np.ndarray], base: sailform.Scenario) -> list[str]:
    """The scenarios of a grid (JSON texts), as sailform.sweep expands them."""
    axes = [{"field": k, "values": [float(x) for x in v]} for k, v in grid.items()]
    return _native.expand_grid(json.dumps({"base": json.loads(base.to_json()), "axes": axes}))


def bench_sweep(scipy: Any, tol_sf: float, tol_sp: float, quick: bool) -> dict[str, Any]:
    header(
        "3. A sweep of 1,000 formations (10 radii x 10 inclination differences x 10 Sun longitudes)"
    )
    grid, base = sweep_grid(tol_sf)
    times = {}
    cpu = {}
    for threads in (1, 2):

        def run(th: int = threads) -> None:
            sailform.sweep(grid=grid, base=base, threads=th, strategies=["kept"], progress=False)

        c0 = time.process_time()
        w0 = time.perf_counter()
        run()
        cpu[threads] = (time.process_time() - c0, time.perf_counter() - w0)
        times[threads] = timed(run, min_time=0.1)
    r = sailform.sweep(grid=grid, base=base, threads=2, strategies=["kept"], progress=False)
    failed = int(r.failed.sum())
    print(
        f"sailform.sweep, kept, tol {tol_sf:g}: 1 thread {fmt_t(times[1])}, 2 threads "
        f"{fmt_t(times[2])} (speed-up {times[1] / times[2]:.2f}); {failed} of 1000 rows failed"
    )
    # Why two threads are not twice as fast: either a thread waits (busy cores below 2), or
    # each thread computes slower beside the other (CPU time per run above 1: the cores
    # share something, SMT, cache or a power budget); the C loop in one and then two
    # processes at once, sharing no memory, measures the machine alone.
    busy = cpu[2][0] / cpu[2][1]
    cpu_growth = cpu[2][0] / cpu[1][0]
    hw = c_loop_scaling()
    hw_text = f"{hw:.2f}" if hw is not None else "n/a (no gcc)"
    print(
        f"  2 threads: {busy:.2f} cores busy on average; CPU time of the sweep 2 threads / "
        f"1 thread {cpu_growth:.2f}; the machine alone: 2 C processes / 1, time per run "
        f"{hw_text} (1.00: independent cores)"
    )
    # SciPy on a measured subset (every 100th scenario), extrapolated to 1,000.
    ok = np.flatnonzero(~r.failed)
    subset = ok[:: max(1, len(ok) // (5 if quick else 10))][: 5 if quick else 10]
    t0 = time.perf_counter()
    for i in subset:
        rad, dinc, lon = r["radius_m"][i], r["dinc_deg"][i], r["sun.longitude_deg"][i]
        d = base.to_dict()
        d["sun"].update(longitude_deg=float(lon), from_13a=None)
        for sat in ("chief", "deputy"):
            d[sat]["p_m"] = float(rad)
        d["deputy"]["inc_deg"] = d["chief"]["inc_deg"] + float(dinc)
        f = formation_of(sailform.Scenario.from_dict(d))
        period = 2 * math.pi * math.sqrt(rad**3 / f.physics.mu)
        scipy_formation(scipy, f, tol_sp, (5 * period, 5 * period))
    t_sub = (time.perf_counter() - t0) / len(subset)
    t_sp = t_sub * 1000
    print(
        f"SciPy DOP853 (tol {tol_sp:g}) in a loop: {fmt_t(t_sub)} per formation measured on "
        f"{len(subset)} of them, so about {fmt_t(t_sp)} for 1,000 (extrapolated); "
        f"SciPy / sailform on 2 threads {t_sp / times[2]:.0f}x"
    )
    per_core = 1000 / times[1]
    t_nodes = timed(
        lambda: sailform.sweep(
            grid=grid, base=base, threads=1, strategies=["kept"], progress=False, sampling="nodes"
        ),
        min_time=0.1,
    )
    scen = sweep_scenarios(grid, base)
    t_grid_native = timed(lambda: _native.sweep(scen, 1, ["kept"]), min_time=0.1)
    print(
        f"the same on 1 thread with sampling='nodes' (the per-period columns only, bit for "
        f"bit): {fmt_t(t_nodes)}; with every sample through _native.sweep (no Python around "
        f"it): {fmt_t(t_grid_native)}"
    )
    g9, b9 = sweep_grid(1e-9)
    t9 = timed(
        lambda: sailform.sweep(grid=g9, base=b9, threads=1, strategies=["kept"], progress=False),
        min_time=0.1,
    )
    print(
        f"five-period formation simulations per second per core: {per_core:,.0f} at tol "
        f"{tol_sf:g} (the 1 mm match), {1000 / t9:,.0f} at tol 1e-9 (the criterion bench's)"
    )
    return {
        "busy_cores": busy,
        "cpu_growth": cpu_growth,
        "hw_scaling": hw,
        "per_core_nodes": 1000 / t_nodes,
        "t1": times[1],
        "t2": times[2],
        "scipy_1000": t_sp,
        "per_core": per_core,
        "per_core_1e-9": 1000 / t9,
    }


def bench_growth(tol: float, quick: bool) -> dict[str, Any]:
    header("4. Cost growth: duration and number of scenarios")
    out: dict[str, Any] = {"days": {}, "sweeps": {}}
    for days in (1.0, 10.0, 100.0):
        sc = scenario_at(tol, duration_days=days)
        t = timed(lambda sc=sc: sailform.simulate(sc, keep_trajectory=False), min_time=0.1)
        out["days"][days] = t
        print(
            f"  {days:5.0f}-day paper formation (kept): {fmt_t(t):>10}  {fmt_t(t / days)} per day"
        )
    for n in (100, 1000, 10_000):
        grid, base = sweep_grid(tol, n)

        def run(grid: dict[str, np.ndarray] = grid, base: sailform.Scenario = base) -> None:
            sailform.sweep(grid=grid, base=base, strategies=["kept"], progress=False)

        note = ""
        if n == 10_000 and (quick or out["sweeps"][1000] * 10 > 60.0):
            t = out["sweeps"][1000] * 10
            note = "  (extrapolated from 1,000; --full runs it)"
        elif n == 10_000 or quick:
            t0 = time.perf_counter()
            run()
            t = time.perf_counter() - t0
        else:
            t = timed(run, min_time=0.1)
        out["sweeps"][n] = t
        print(
            f"  sailform.sweep of {n:6,d} (kept, all cores): {fmt_t(t):>10}  {fmt_t(t / n)} per "
            f"scenario{note}"
        )
    return out


# --------------------------------------------------------------------------------------------
# The command line end to end: `sailform reproduce` and `sailform maps`, each in its own
# interpreter as a user runs it (start-up, native work, figures and files).


def bench_commands(quick: bool) -> dict[str, Any]:
    """Wall time [s] of ``sailform --help``, ``sailform reproduce``, ``sailform maps`` and
    ``sailform maps --no-plots`` (median of 3 runs, 1 for the maps in the quick mode), each a
    fresh ``python -m sailform`` in a temporary folder, progress bar off."""
    header("The command line end to end (fresh interpreter each run)")
    runs = {
        "help": (["--help"], 3),
        "reproduce": (["reproduce", "--quiet"], 3),
        "reproduce_no_plots": (["reproduce", "--quiet", "--no-plots"], 3),
        "maps": (["maps", "--quiet"], 1 if quick else 3),
        "maps_no_plots": (["maps", "--quiet", "--no-plots"], 1 if quick else 3),
    }
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, (argv, n) in runs.items():
            times = []
            for _ in range(n):
                started = time.perf_counter()
                subprocess.run(
                    [sys.executable, "-m", "sailform", *argv],
                    cwd=tmp,
                    check=True,
                    stdout=subprocess.DEVNULL,
                )
                times.append(time.perf_counter() - started)
            out[name] = float(np.median(times))
            print(f"sailform {' '.join(argv):<28} {fmt_t(out[name])}  (median of {n})")
    return out


def command_rows(c: dict[str, Any] | None) -> list[tuple[str, float | None, str, float]]:
    """The targets of :func:`bench_commands` for the table: <= 3 s each, end to end."""
    if not c:
        return []
    return [
        ("sailform reproduce end to end [s]", c["reproduce"], "<=", 3),
        ("sailform maps end to end [s]", c["maps"], "<=", 3),
        ("  maps without figures [s]", c["maps_no_plots"], "(info)", 0),
        ("  start-up, sailform --help [s]", c["help"], "(info)", 0),
    ]


# --------------------------------------------------------------------------------------------


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--full", action="store_true", help="finer scans and larger samples")
    ap.add_argument("--no-install", action="store_true", help="do not pip install baselines")
    ap.add_argument("--json", default=None, help="also write the numbers to this JSON file")
    args = ap.parse_args()
    args.quick = not args.full
    mods = ensure_baselines(not args.no_install)
    print(
        f"sailform {sailform.__version__}; numpy {np.__version__}; Python {sys.version.split()[0]}"
    )
    print(f"machine: {machine()}; {load()} at the start")
    scipy = mods.get("scipy")
    bh = mods.get("brahe")
    if scipy is not None:
        importlib.import_module("scipy.integrate")
        print(f"SciPy {scipy.__version__}")

    results: dict[str, Any] = {}
    if scipy is None:
        print("\nSciPy is not installed (pip install scipy): skipping the baseline")
    else:
        results["formation"] = bench_formation(scipy, args.quick)
    if bh is None:
        print("\nbrahe is not installed (pip install brahe): skipping the peer")
    else:
        try:
            results["peer"] = bench_peer(bh, args.quick)
        except Exception as e:  # brahe could not run here (e.g. it wants data it cannot fetch)
            print(f"\nbrahe could not run here, so no peer numbers: {type(e).__name__}: {e}")
    mm = results.get("formation", {}).get("1 mm")
    tol_sf = mm["sailform_api"]["tol"] if mm else 1e-9
    tol_sp = mm["scipy"]["tol"] if mm else 1e-9
    if scipy is not None:
        results["sweep"] = bench_sweep(scipy, tol_sf, tol_sp, args.quick)
    results["growth"] = bench_growth(tol_sf, args.quick)
    results["commands"] = bench_commands(args.quick)

    header("Targets")
    rows: list[tuple[str, float | None, str, float]] = []
    if mm:
        rows.append(
            (
                "SciPy / sailform.simulate, formation at 1 mm",
                mm["scipy"]["s"] / mm["sailform_api"]["s"],
                ">=",
                300,
            )
        )
        rows.append(
            (
                "  the same against sailform's native per-call time",
                mm["scipy"]["s"] / mm["sailform_native"],
                ">=",
                300,
            )
        )
    m1 = results.get("formation", {}).get("1 m")
    if m1:
        rows.append(
            (
                "SciPy / sailform.simulate, formation at 1 m",
                m1["scipy"]["s"] / m1["sailform_api"]["s"],
                "(info)",
                0,
            )
        )
    peer = results.get("peer")
    if peer:
        rows.append(
            (
                "brahe / sailform, one J2-only orbit at <= 1 mm",
                peer["brahe_one"] / peer["sailform_one"],
                ">=",
                5,
            )
        )
        rows.append(
            (
                "brahe / sailform, 1,000 orbits on 2 threads",
                peer["brahe_1000"] / peer["sailform_1000"],
                ">=",
                5,
            )
        )
        pe = peer["per_eval"]
        best = peer["sailform_form"]
        rows.append(
            (
                f"ns per evaluation, {best}, 1,000 orbits, 1 thread",
                pe[f"{best}_1000"] * 1e9,
                "<=",
                40,
            )
        )
        rows.append(
            ("ns per evaluation, Cowell RKN12(10), one orbit", pe["cowell_rkn"] * 1e9, "<=", 40)
        )
        rows.append(("ns per evaluation, Cowell DOP853, one orbit", pe["cowell"] * 1e9, "<=", 40))
        rows.append(("ns per evaluation, Gauss in t, one orbit", pe["gauss_t"] * 1e9, "<=", 80))
        c = peer["c_loop"]
        if c is not None:
            c_eval = c["s"] / c["evals"]
            if best == "cowell_rkn":
                rows.append(
                    (
                        "  per evaluation / the C loop's (same method)",
                        pe["cowell_rkn_1000"] / c_eval,
                        "<=",
                        1.3,
                    )
                )
            if peer["sailform_form"] == "cowell_rkn":
                rows.append(
                    (
                        "1,000 orbits on 1 thread / 1,000 x the C loop",
                        peer["sailform_1000_1thread"] / (1000 * c["s"]),
                        "<=",
                        1.5,
                    )
                )
    sw = results.get("sweep")
    if sw:
        rows.append(("five-period formation sims per second per core", sw["per_core"], ">=", 5000))
        rows.append(
            (
                "  the same with sampling='nodes' (per-period columns)",
                sw["per_core_nodes"],
                ">=",
                5000,
            )
        )
        rows.append(("  the same at tolerance 1e-9", sw["per_core_1e-9"], ">=", 5000))
        rows.append(
            ("thread speed-up 1 -> 2 (1,000-formation sweep)", sw["t1"] / sw["t2"], ">=", 1.8)
        )
        rows.append(("  cores busy on 2 threads", sw["busy_cores"], "(info)", 0))
        rows.append(("  CPU time, 2 threads / 1 thread", sw["cpu_growth"], "(info)", 0))
        if sw["hw_scaling"] is not None:
            rows.append(
                (
                    "  the C loop alone, 2 processes / 1 (time per run)",
                    sw["hw_scaling"],
                    "(info)",
                    0,
                )
            )
        rows.append(
            (
                "SciPy / sailform, 1,000-formation sweep on 2 threads",
                sw["scipy_1000"] / sw["t2"],
                "(info)",
                0,
            )
        )
    g = results["growth"]
    d = g["days"]
    rows.append(
        ("cost per day, 100-day / 1-day run (linear: ~1)", (d[100.0] / 100) / d[1.0], "~", 1)
    )
    s = g["sweeps"]
    rows.append(
        (
            "cost per scenario, 10,000 / 100 sweep (linear: ~1)",
            (s[10_000] / 1e4) / (s[100] / 100),
            "~",
            1,
        )
    )
    rows += command_rows(results.get("commands"))
    for name, value, op, target in rows:
        if value is None:
            continue
        if op == ">=":
            verdict = "met" if value >= target else f"MISSED by {target / value:.2f}x"
            tgt = f">= {target:g}"
        elif op == "<=":
            verdict = "met" if value <= target else f"MISSED by {value / target:.2f}x"
            tgt = f"<= {target:g}"
        elif op == "~":
            verdict = "linear" if 0.5 <= value <= 2.0 else "NOT linear"
            tgt = "~1"
        else:
            verdict, tgt = "", ""
        print(f"{name:<56} {value:>10.2f}  {tgt:>8}  {verdict}")
    print(f"\n{load()} at the end (a loaded machine makes every time longer)")
    if args.json:

        def plain(x: Any) -> Any:
            if isinstance(x, dict):
                return {str(k): plain(v) for k, v in x.items()}
            if isinstance(x, (list, tuple)):
                return [plain(v) for v in x]
            if isinstance(x, (float, int, str)) or x is None:
                return x
            return str(x)

        with open(args.json, "w", encoding="utf-8") as fjson:
            json.dump(plain(results), fjson, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
