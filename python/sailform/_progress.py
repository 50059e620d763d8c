"""Progress bars for long runs: tqdm when it is installed and the output is a terminal or a
notebook, a dependency-free bar on stderr otherwise; and the weights that make a bar's
fraction follow the expected cost of the work rather than the simulated time."""

from __future__ import annotations

import importlib
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TextIO

__all__ = ["ProgressBar", "run_cost", "weighted_runs"]


def _in_notebook() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    ip = getattr(shell, "get_ipython", lambda: None)()
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


class ProgressBar:
    """A callable progress display: ``bar(fraction)`` with the fraction done in [0, 1].

    Nothing is drawn for runs shorter than ``delay`` seconds. With tqdm installed and a
    terminal or a notebook to draw on, tqdm draws the bar; otherwise, on a terminal the bar
    is redrawn in place (at most every ``interval`` seconds), and elsewhere (a log file, a
    pipe) one line is written per tenth. :meth:`close` ends the line, at 100 % when the work
    got there.

    Parameters
    ----------
    label : str
        Text before the bar.
    stream : TextIO, optional
        Where to draw (default: ``sys.stderr`` at call time).
    delay : float
        Seconds before anything is drawn [s].
    interval : float
        Smallest time between two redraws on a terminal [s].
    use_tqdm : bool or None
        Use tqdm: None (default) when it is installed and the stream is a terminal or a
        notebook's.
    """

    def __init__(
        self,
        label: str = "simulating",
        stream: TextIO | None = None,
        delay: float = 1.0,
        interval: float = 0.2,
        use_tqdm: bool | None = None,
    ) -> None:
        self.label = label
        self.stream = stream
        self.delay = delay
        self.interval = interval
        self.use_tqdm = use_tqdm
        self._start = time.monotonic()
        self._last_draw = -float("inf")
        self._last_tenth = -1
        self._drawn = False
        self._fraction = 0.0
        self._tqdm: Any = None

    def _out(self) -> TextIO:
        return self.stream if self.stream is not None else sys.stderr

    def _make_tqdm(self) -> Any:
        want = self.use_tqdm
        notebook = _in_notebook()
        if want is None:
            want = notebook or self._out().isatty()
        if not want:
            return None
        try:
            auto = importlib.import_module("tqdm.auto" if notebook else "tqdm")
        except ImportError:
            return None
        bar = auto.tqdm(
            total=100.0,
            desc=self.label,
            unit="%",
            file=None if notebook else self._out(),
            bar_format="{desc} {percentage:5.1f}%|{bar}| elapsed {elapsed}, eta {remaining}",
        )
        bar.update(100.0 * self._fraction)
        return bar

    def __call__(self, fraction: float) -> None:
        now = time.monotonic()
        fraction = min(max(float(fraction), 0.0), 1.0)
        if fraction < self._fraction:
            fraction = self._fraction  # never backwards
        elapsed = now - self._start
        if elapsed < self.delay:
            self._fraction = fraction
            return
        if self._tqdm is None and not self._drawn and self._last_tenth < 0:
            self._tqdm = self._make_tqdm()
        if self._tqdm is not None:
            self._tqdm.update(100.0 * (fraction - self._fraction))
            self._fraction = fraction
            return
        self._fraction = fraction
        out = self._out()
        eta = elapsed * (1.0 - fraction) / fraction if fraction > 0 else float("nan")
        text = f"{self.label} {100 * fraction:5.1f}%  elapsed {elapsed:6.1f} s  eta {eta:6.1f} s"
        if out.isatty():
            if now - self._last_draw < self.interval and fraction < 1.0:
                return
            width = 30
            full = int(round(width * fraction))
            out.write(
                f"\r{self.label} [{'#' * full}{'.' * (width - full)}]{text[len(self.label) :]}"
            )
            out.flush()
            self._last_draw = now
            self._drawn = True
        else:
            tenth = int(10 * fraction)
            if tenth > self._last_tenth:
                self._last_tenth = tenth
                out.write(text + "\n")
                out.flush()

    def close(self) -> None:
        """End the bar's line (if one was drawn in place)."""
        if self._tqdm is not None:
            self._tqdm.close()
            self._tqdm = None
        if self._drawn:
            self._out().write("\n")
            self._out().flush()
            self._drawn = False

    def finish(self) -> None:
        """Draw 100 % (if anything was drawn) and end the line."""
        if self._drawn or self._tqdm is not None or self._last_tenth >= 0:
            self._last_draw = -float("inf")
            self(1.0)
        self.close()


# Rough costs per simulated day of the paper's formation on one core [s/day], from the
# benchmarks (docs/benchmarks.md): the chief's propagation and a run without control cost
# about a millisecond a day; the closed loop's plans dominate its cost (about 14 plans a
# day at about 1 ms for a black sail and about 16 ms for a reflective one, plus the loop's
# propagation and mean-element map).
_CHIEF_PER_DAY = 0.7e-3
_RUN_PER_DAY = {"no_sail": 1.5e-3, "kept": 1.5e-3, "retargeted": 3.0e-3}
_LOOP_PER_DAY = {"black": 0.05, "reflective": 0.25}
FIGURE_SECONDS = 1.2
"""Rough time to draw and write one figure [s]."""


def run_cost(strategy: str, reflectivity: float, days: float) -> float:
    """Expected cost [s] of one run of ``days`` days of the paper-like formation."""
    if strategy.startswith("maintain"):
        per_day = _LOOP_PER_DAY["reflective" if reflectivity > 0 else "black"]
    else:
        per_day = _RUN_PER_DAY.get(strategy, 1.5e-3)
    return per_day * max(days, 1e-6)


def weighted_runs(
    resolved: Mapping[str, Any], sink: Callable[[float], object]
) -> tuple[Callable[[float], object], float]:
    """A progress callback for the core, and the expected cost [s] of the whole simulation.

    The core reports ``x`` in [0, 1] as the chief's propagation (the first 0.3 of the first
    run's share) and then each run's share of ``1 / n`` in turn, each proportional to the
    simulated time. The callback passes ``sink`` the fraction of the expected *cost* done, so
    that a cheap run and an expensive one do not count the same.

    Parameters
    ----------
    resolved : Mapping
        :meth:`Scenario.resolve`'s result (``formation.duration`` [s] and ``runs``).
    sink : callable
        Receives the weighted fraction in [0, 1].
    """
    days = float(resolved["formation"]["duration"]) / 86400.0
    runs: Sequence[Mapping[str, Any]] = resolved.get("runs", [])
    costs = []
    for r in runs:
        sail = r.get("sail") or {}
        refl = float(sail.get("reflectivity", 0.0) or 0.0) if isinstance(sail, Mapping) else 0.0
        strategy = r.get("strategy", "")
        name = strategy if isinstance(strategy, str) else next(iter(strategy), "")
        costs.append(run_cost(str(name), refl, days))
    chief = _CHIEF_PER_DAY * max(days, 1e-6)
    total = chief + sum(costs)
    n = max(1, len(costs))
    before = [chief]
    for c in costs:
        before.append(before[-1] + c)

    def callback(x: float) -> object:
        y = min(max(float(x), 0.0), 1.0) * n
        j = min(int(y), n - 1)
        local = y - j
        if not costs:
            return sink(x)
        if j == 0 and local < 0.3:
            done = chief * local / 0.3
        else:
            done = before[j] + costs[j] * max(0.0, (local - 0.3) / 0.7)
        return sink(min(1.0, done / total))

    return callback, total
