"""sailform: solar-sail control that cancels the J2 drift of a two-satellite formation.

After Zaramenskikh & Ovchinnikov, "Using solar radiation pressure to compensate the effect of
Earth's polar oblateness on the relative motion of a satellite formation", Keldysh Institute
preprint 2009, No. 5. The numerics are in the Rust core (``sailform._native``); this package
wraps them in typed Python objects.

SI units (m, s, kg) and radians everywhere; functions whose names end in ``_deg`` take
degrees, and scenario files use degrees (``*_deg`` fields).

Entry points (``help(sailform.simulate)`` and so on for each):

- scenarios: :class:`Scenario` (``Scenario.replace`` changes fields), :func:`load_scenario`,
  :func:`paper_scenario`;
- the paper's design and its simulation: :func:`design` (a :class:`DesignReport`),
  :func:`simulate` (a :class:`SimulationResult` of :class:`Run` objects with
  :class:`RunMetrics`);
- long runs: :func:`maintain` (a :class:`MaintainResult` of :class:`StrategyOutcome`);
- many runs: :func:`sweep` (a :class:`SweepResult`);
- the sail a formation needs: :func:`required_area_to_mass` (a :class:`Requirement`),
  :func:`required_area_map`, :func:`required_area_vs_sun_angle`, :func:`required_area_sweep`;
- figures: :mod:`sailform.plotting`; the command line: :mod:`sailform.cli`.

The parts of the results are importable from ``sailform`` too: :class:`RunMetrics`,
:class:`ViewMetrics` and :class:`IntegratorStats` (:mod:`sailform.results`),
:class:`DesignWarning`, :class:`SailHistory`, :class:`PaperRow`, :class:`GridFile` and
:func:`load_grid`, :class:`ProgressBar`, ``COLUMNS`` and ``COLUMN_UNITS`` (the trajectory
columns and their units), ``REASONS`` and ``SEASONS_2026`` (:mod:`sailform.maps`).

Also importable from ``sailform`` and documented in their modules: the averaged theory and the
orbit conditions (:mod:`sailform.averaged`: ``j2_drift``, ``differential_j2_drift``,
``raan_from_13a``, ``inc_from_13b``, ...) and the elements and the body
(:mod:`sailform.elements`: ``OrbitElements``, ``elements_to_state``, ``EARTH``, ...).

>>> import sailform
>>> report = sailform.design(sailform.paper_scenario())
>>> round(report.required_area_to_mass, 1)
9.3
"""

from ._native import (
    BodyError,
    ControlError,
    DesignError,
    ElementsError,
    InfeasibleError,
    IntegrationError,
    InternalError,
    ScenarioError,
)
from ._native import version as _version
from ._progress import ProgressBar
from .averaged import (
    OBLIQUITY_J2000,
    OBLIQUITY_PAPER,
    SOLAR_PRESSURE,
    ElementDrift,
    differential_j2_drift,
    inc_from_13b,
    inc_from_13b_deg,
    j2_drift,
    longitudes_from_13a,
    longitudes_from_13a_deg,
    raan_from_13a,
    raan_from_13a_deg,
    sail_drift_circular_black,
    sun_direction,
    sun_direction_deg,
    sun_synchronous_inclination_deg,
)
from .elements import (
    EARTH,
    Body,
    KeplerElements,
    OrbitElements,
    elements_to_kepler,
    elements_to_state,
    kepler_elements_deg,
    kepler_to_elements,
    orbit_elements_deg,
    state_to_elements,
    state_to_kepler,
)
from .holdmaps import HoldMap, figure_hold_map, hold_map
from .initial import scenario_from_states, scenario_from_tle, teme_to_eme2000
from .maintain import MaintainResult, SailHistory, StrategyOutcome, maintain
from .maps import (
    REASONS,
    SEASONS_2026,
    Requirement,
    RequirementCurve,
    RequirementGrid,
    RequirementMap,
    required_area_map,
    required_area_sweep,
    required_area_to_mass,
    required_area_vs_sun_angle,
)
from .oem import oem_text, write_oem
from .report import PaperRow
from .results import (
    COLUMN_UNITS,
    COLUMNS,
    DesignReport,
    DesignWarning,
    IntegratorStats,
    Run,
    RunMetrics,
    SimulationResult,
    ViewMetrics,
)
from .scenario import Scenario, load_scenario, paper_scenario
from .simulation import design, simulate
from .sweeps import GridFile, SweepResult, load_grid, sweep

__version__ = _version()

__all__ = [
    # scenarios
    "Scenario",
    "load_scenario",
    "paper_scenario",
    # design and simulation
    "design",
    "simulate",
    "DesignReport",
    "SimulationResult",
    "Run",
    # exchange: CCSDS OEM, starts from Cartesian states and TLEs
    "oem_text",
    "write_oem",
    "scenario_from_states",
    "scenario_from_tle",
    "teme_to_eme2000",
    # keeping a formation for months
    "maintain",
    "MaintainResult",
    "StrategyOutcome",
    "hold_map",
    "HoldMap",
    # sweeps
    "sweep",
    "SweepResult",
    # the sail a formation needs: design-space maps
    "required_area_to_mass",
    "required_area_map",
    "required_area_vs_sun_angle",
    "required_area_sweep",
    "Requirement",
    "RequirementMap",
    "RequirementGrid",
    "RequirementCurve",
    # errors
    "ScenarioError",
    "ElementsError",
    "DesignError",
    "BodyError",
    "IntegrationError",
    "ControlError",
    "InfeasibleError",
    "InternalError",
    "__version__",
]

# Importable from sailform, documented in their modules (not listed above, which keeps
# help(sailform) to the entry points and the main results): the parts of the results, the
# averaged theory and the orbit conditions, the elements and the body.
_ALSO = (
    RunMetrics,
    ViewMetrics,
    IntegratorStats,
    DesignWarning,
    SailHistory,
    figure_hold_map,
    PaperRow,
    GridFile,
    load_grid,
    ProgressBar,
    COLUMNS,
    COLUMN_UNITS,
    REASONS,
    SEASONS_2026,
    ElementDrift,
    j2_drift,
    differential_j2_drift,
    sun_synchronous_inclination_deg,
    sail_drift_circular_black,
    sun_direction,
    sun_direction_deg,
    raan_from_13a,
    raan_from_13a_deg,
    inc_from_13b,
    inc_from_13b_deg,
    longitudes_from_13a,
    longitudes_from_13a_deg,
    SOLAR_PRESSURE,
    OBLIQUITY_PAPER,
    OBLIQUITY_J2000,
    Body,
    EARTH,
    OrbitElements,
    KeplerElements,
    elements_to_state,
    state_to_elements,
    elements_to_kepler,
    kepler_to_elements,
    state_to_kepler,
    orbit_elements_deg,
    kepler_elements_deg,
)
