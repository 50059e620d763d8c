"""Design and simulation entry points."""

from __future__ import annotations

from collections.abc import Callable

from . import _native
from ._native import ScenarioError
from ._progress import ProgressBar, weighted_runs
from .results import DesignReport, SimulationResult
from .scenario import ScenarioLike, as_scenario

__all__ = ["design", "simulate"]


def design(scenario: ScenarioLike) -> DesignReport:
    """The paper's design (sec. 4) for a scenario at t = 0.

    Parameters
    ----------
    scenario : Scenario, Mapping or path
        The chief and deputy orbits [deg, m in the file format], the Sun, the sail.

    Returns
    -------
    DesignReport
        Feasibility, the orbit conditions (13a-b), the on-arc [rad], the required
        A cos(beta) / m0 [m^2/kg], the averaged drifts and warnings. An infeasible design is
        not an error: see :attr:`DesignReport.feasible` and :attr:`DesignReport.fatal`.

    Raises
    ------
    ScenarioError, ElementsError, DesignError
        ``ValueError`` subclasses for bad input, naming the field.
    """
    s = as_scenario(scenario)
    return DesignReport.from_dict(_native.design(s.to_json()))


def simulate(
    scenario: ScenarioLike,
    *,
    keep_trajectory: bool = True,
    progress: Callable[[float], object] | bool | None = None,
) -> SimulationResult:
    """Simulate every strategy of a scenario (Gauss equations in u, exact switching).

    The GIL is released while the core integrates, and Ctrl-C stops the run with
    ``KeyboardInterrupt`` within about one orbital revolution.

    Parameters
    ----------
    scenario : Scenario, Mapping or path
        What to simulate; ``simulation.strategies`` lists the runs.
    keep_trajectory : bool
        Return the time series (else the runs' arrays have zero rows; metrics are complete).
    progress : callable, bool or None
        ``progress(fraction)`` is called about once per revolution with the fraction of the
        expected cost done, in [0, 1] (the closed loop's re-planning makes its runs far dearer
        per day than the others); an exception it raises stops the run and propagates.
        ``True`` draws a progress bar on stderr (for runs longer than a second; tqdm's when it
        is installed and stderr is a terminal or a notebook).

    Returns
    -------
    SimulationResult
        Runs by strategy label.

    Raises
    ------
    ScenarioError, ElementsError, DesignError
        ``ValueError`` subclasses for bad input (``DesignError`` also when the design at t = 0
        is infeasible and a strategy would keep it).
    IntegrationError
        A ``RuntimeError`` when the integration fails (e.g. ``integrator.max_steps`` reached).
    """
    s = as_scenario(scenario)
    strategies = list(s.data["simulation"]["strategies"])
    repeated = sorted({x for x in strategies if strategies.count(x) > 1})
    if repeated:
        raise ScenarioError(
            f"scenario field `simulation.strategies` = {strategies} is invalid: "
            f"each strategy may appear once ({', '.join(repeated)} repeated)"
        )
    bar = ProgressBar() if progress is True else None
    callback: Callable[[float], object] | None
    if bar is not None:
        callback = bar
    elif progress is None or isinstance(progress, bool):
        callback = None
    else:
        callback = progress
    if callback is not None:
        # The core reports simulated time per run; weigh the runs by their expected cost.
        callback = weighted_runs(s.resolve(), callback)[0]
    try:
        out, arrays = _native.simulate(s.resolved(), keep_trajectory, callback)
        if bar is not None:
            bar.finish()
    finally:
        if bar is not None:
            bar.close()
    return SimulationResult.from_native(out, arrays)
