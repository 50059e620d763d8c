"""Hand-written stub of the compiled module ``sailform._native`` (checked by mypy.stubtest).

SI units and radians throughout; scenarios travel in as JSON text in the file format (degrees),
results come back as dicts, lists and float64 arrays built in Rust.
"""

from collections.abc import Callable, Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "BodyError",
    "ControlError",
    "DesignError",
    "ElementsError",
    "InfeasibleError",
    "IntegrationError",
    "InternalError",
    "ResolvedScenario",
    "ScenarioError",
    "canonical_elements",
    "column_units",
    "columns",
    "default_limits",
    "constants",
    "default_limits",
    "design",
    "differential_j2_drift",
    "elements_to_kepler",
    "elements_to_state",
    "expand_grid",
    "flipped_elements",
    "inc_from_13b",
    "j2_drift",
    "sun_synchronous_inclination",
    "kepler_to_elements",
    "longitudes_from_13a",
    "paper_scenario_toml",
    "parse_scenario",
    "propagate",
    "raan_from_13a",
    "requirement",
    "requirement_curve",
    "requirement_defaults",
    "requirement_grid",
    "requirement_map",
    "requirement_units",
    "resolve",
    "resolve_scenario",
    "sail_drift_circular_black",
    "simulate",
    "state_to_elements",
    "state_to_kepler",
    "sun_direction",
    "sweep",
    "sweep_column_unit",
    "version",
]

_Tuple5 = tuple[float, float, float, float, float]
_Tuple6 = tuple[float, float, float, float, float, float]
_F64Array = npt.NDArray[np.float64]
_I64Array = npt.NDArray[np.int64]

class ScenarioError(ValueError):
    field: str | None
    value: str | None
    requirement: str | None

class ElementsError(ValueError): ...
class DesignError(ValueError): ...
class BodyError(ValueError): ...
class IntegrationError(RuntimeError): ...
class ControlError(RuntimeError): ...
class InfeasibleError(DesignError): ...
class InternalError(RuntimeError): ...

def version() -> str: ...
def sweep_column_unit(name: str) -> str: ...
def paper_scenario_toml() -> str: ...
def parse_scenario(text: str, fmt: str) -> str: ...
def resolve_scenario(scenario_json: str) -> dict[str, Any]: ...
def design(scenario_json: str) -> dict[str, Any]: ...

@final
class ResolvedScenario:
    @property
    def name(self) -> str: ...
    @property
    def period(self) -> float: ...

def resolve(scenario_json: str) -> ResolvedScenario: ...
def simulate(
    scenario: str | ResolvedScenario,
    keep_trajectory: bool = True,
    progress: Callable[[float], object] | None = None,
) -> tuple[dict[str, Any], list[_F64Array]]: ...
def columns() -> list[str]: ...
def column_units() -> list[str]: ...
def constants() -> dict[str, float]: ...
def elements_to_state(elements: Sequence[float], mu: float) -> _F64Array: ...
def state_to_elements(state: Sequence[float], mu: float) -> _Tuple6: ...
def elements_to_kepler(elements: Sequence[float]) -> _Tuple6: ...
def kepler_to_elements(kepler: Sequence[float]) -> _Tuple6: ...
def state_to_kepler(state: Sequence[float], mu: float) -> _Tuple6: ...
def flipped_elements(elements: Sequence[float]) -> _Tuple6: ...
def canonical_elements(elements: Sequence[float]) -> _Tuple6: ...
def j2_drift(elements: Sequence[float], mu: float, radius: float, j2: float) -> _Tuple5: ...
def sun_synchronous_inclination(
    a: float, e: float, mu: float, radius: float, j2: float
) -> float: ...
def differential_j2_drift(
    chief: Sequence[float], deputy: Sequence[float], mu: float, radius: float, j2: float
) -> _Tuple5: ...
def sail_drift_circular_black(
    elements: Sequence[float],
    sun_dir: Sequence[float],
    arcs: Sequence[tuple[float, float, float]],
    pressure: float,
    mu: float,
) -> _Tuple5: ...
def sun_direction(longitude: float, obliquity: float) -> _F64Array: ...
def raan_from_13a(longitude: float, obliquity: float) -> tuple[float, float]: ...
def inc_from_13b(longitude: float, obliquity: float, raan: float) -> float: ...
def longitudes_from_13a(raan: float, obliquity: float) -> tuple[float, float]: ...
def sweep(
    scenarios_json: list[str],
    threads: int,
    strategies: list[str],
    progress: Callable[[int, int], object] | None = None,
    time_limit: float | None = None,
    limit_m: float | None = None,
    sampling: str = "grid",
) -> tuple[
    list[str],
    _F64Array,
    _I64Array,
    list[str | None],
    _F64Array,
    bool,
    list[str],
    list[list[str]],
]: ...
def default_limits() -> dict[str, Any]: ...
def expand_grid(grid_json: str) -> list[str]: ...
def propagate(
    elements: Sequence[Sequence[float]] | _F64Array,
    end: float,
    form: str,
    rtol: float,
    atol: float,
    mu: float,
    radius: float,
    j2: float,
    sail: _Tuple5 | None = None,
    threads: int = 1,
) -> tuple[_F64Array, _F64Array, _I64Array, _I64Array]: ...
def requirement_units() -> list[str]: ...
def requirement_defaults() -> dict[str, float | int]: ...
def requirement(
    scenario_json: str,
    reflectivity: float,
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    azimuths: int | None = None,
    max_tilt: float | None = None,
) -> dict[str, Any]: ...
def requirement_map(
    days: Sequence[float],
    radii: Sequence[float],
    dincs: Sequence[float],
    reflectivities: Sequence[float],
    year: int = 2026,
    shadow: str = "cylindrical",
    pressure: float = ...,
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    azimuths: int | None = None,
    max_tilt: float | None = None,
    threads: int = 0,
) -> tuple[list[str], _F64Array]: ...
def requirement_curve(
    scenario_json: str,
    angles: Sequence[float],
    azimuth: float,
    reflectivities: Sequence[float],
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    azimuths: int | None = None,
    max_tilt: float | None = None,
    threads: int = 0,
) -> tuple[list[str], _F64Array]: ...
def requirement_grid(
    grid_json: str,
    reflectivities: Sequence[float],
    tolerance: float | None = None,
    bins: int | None = None,
    tilts: int | None = None,
    azimuths: int | None = None,
    max_tilt: float | None = None,
    threads: int = 0,
) -> tuple[list[str], _F64Array]: ...
