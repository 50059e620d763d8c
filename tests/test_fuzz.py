"""A fuzz harness with hypothesis: random scenario dictionaries (valid layouts with random
values and types, numpy scalars), random scenario and grid files (random bytes, encodings and
nesting), run with small limits. The only property asserted is a clean outcome: a result, or
a typed error (a ``ValueError`` for bad input, an ``IntegrationError`` for a failed run), and
never a Rust panic, another exception or a hang."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import sailform
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sailform import IntegrationError
from sailform.sweeps import load_grid

SMALL_LIMITS = {
    "max_revolutions": 3.0,
    "max_samples": 2000,
    "max_steps": 200_000,
    "max_grid_points": 50,
    "max_planner_columns": 400,
    "max_memory_mb": 16.0,
}

FIELDS = [
    ("chief", "p_m"),
    ("chief", "inc_deg"),
    ("chief", "q"),
    ("deputy", "p_m"),
    ("deputy", "inc_deg"),
    ("deputy", "raan_deg"),
    ("sail", "area_to_mass"),
    ("sail", "reflectivity"),
    ("simulation", "duration_periods"),
    ("simulation", "samples_per_rev"),
    ("integrator", "rtol"),
    ("integrator", "h_max"),
    ("integrator", "max_steps"),
    ("body", "radius"),
]

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=6.5e6, max_value=8.5e6),
    st.floats(min_value=-200, max_value=200),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0, 1e308, 1e-300, 7400.0]),
    st.floats(min_value=-1e6, max_value=1e6).map(np.float32),
    st.integers(min_value=-(2**40), max_value=2**40).map(np.int64),
)
values = st.one_of(
    numbers,
    st.text(max_size=10),
    st.booleans(),
    st.none(),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)


def _clean_run(data: dict[str, Any]) -> None:
    try:
        s = sailform.Scenario.from_dict(data)
        sailform.simulate(s, keep_trajectory=False)
    except (ValueError, IntegrationError):
        pass


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edits=st.lists(st.tuples(st.sampled_from(FIELDS), values), min_size=1, max_size=3))
def test_random_values_end_cleanly(edits: list[tuple[tuple[str, str], Any]]) -> None:
    data = copy.deepcopy(sailform.Scenario.paper().to_dict())
    data["limits"] = dict(SMALL_LIMITS)
    data["simulation"].update(duration_periods=1, strategies=["no_sail", "kept"])
    for (section, name), value in edits:
        data.setdefault(section, {})
        if isinstance(data[section], dict):
            data[section][name] = value
    _clean_run(data)


@settings(max_examples=40, deadline=None)
@given(
    raw=st.one_of(
        st.binary(max_size=300),
        st.text(max_size=300).map(lambda t: t.encode("utf-8")),
        st.text(max_size=100).map(lambda t: t.encode("utf-16")),
        st.integers(min_value=1, max_value=3000).map(lambda n: b"x = " + b"[" * n + b"]" * n),
    ),
    suffix=st.sampled_from([".toml", ".json"]),
)
def test_random_files_end_cleanly(tmp_path_factory: Any, raw: bytes, suffix: str) -> None:
    path = Path(tmp_path_factory.mktemp("fuzz")) / f"s{suffix}"
    path.write_bytes(raw)
    try:
        sailform.Scenario.load(path)
    except ValueError:
        pass
    try:
        load_grid(path)
    except ValueError:
        pass


@settings(max_examples=30, deadline=None)
@given(
    nums=st.lists(st.integers(min_value=-5, max_value=10**9), min_size=1, max_size=3),
    field=st.sampled_from(["dinc_deg", "radius_m", "simulation.samples_per_rev", "chief.q", "x"]),
)
def test_random_grids_end_cleanly(tmp_path_factory: Any, nums: list[int], field: str) -> None:
    body = "strategies = ['no_sail']\n[set]\nsimulation.duration_periods = 1\n[axes]\n"
    for k, n in enumerate(nums):
        body += f'"{field}{"" if k == 0 else k}" = {{start = 0.0, stop = 1.0, num = {n}}}\n'
    path = Path(tmp_path_factory.mktemp("grid")) / "g.toml"
    path.write_text(body, encoding="utf-8")
    try:
        spec = load_grid(path)
        if np.prod([a.size for a in spec.axes.values()]) <= 4:
            sailform.sweep(grid=spec.axes, base=spec.base, strategies=["no_sail"], progress=False)
    except ValueError:
        pass
