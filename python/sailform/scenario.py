"""Scenarios: the file format (TOML or JSON, degrees and named units) as a small Python object.

A scenario is parsed and checked by the Rust core, which refuses unknown fields and values out
of range with a :class:`ScenarioError` naming the field. The fields and their units are listed
in the README ("Scenario files") and in the commented example ``scenarios/paper-2009.toml``.
"""

from __future__ import annotations

import copy
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import _native
from ._native import ScenarioError

__all__ = ["Scenario", "ScenarioLike", "load_scenario", "paper_scenario", "as_scenario"]


MAX_FILE_BYTES = 1 << 20
"""Largest scenario or grid file read [bytes] (1 MiB; scenario files are a few kB)."""


def read_text(path: str | os.PathLike[str], what: str = "scenario file") -> str:
    """The UTF-8 text of a scenario or grid file, refusing a file over :data:`MAX_FILE_BYTES`
    or one that is not UTF-8 text with a :class:`ScenarioError` naming it."""
    p = Path(path)
    size = p.stat().st_size
    if size > MAX_FILE_BYTES:
        raise ScenarioError(
            f"{what} {p} is {size} bytes, more than the {MAX_FILE_BYTES} bytes allowed"
        )
    data = p.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ScenarioError(
            f"{what} {p} is not UTF-8 text (byte {data[e.start]:#04x} at offset {e.start})"
        ) from None
    if "\x00" in text:
        raise ScenarioError(f"{what} {p} is binary, not text (it holds NUL bytes)")
    return text


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays (float32, int64, ...) as Python numbers and
    lists, so that a dictionary built with numpy serialises."""
    if isinstance(value, Mapping):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(item) for item in value]
    item = getattr(value, "item", None)
    if callable(item) and type(value).__module__ == "numpy":
        if getattr(value, "ndim", 0) == 0:
            return item()
        return _plain(value.tolist())
    return value


def _check_finite(value: Any, path: str) -> None:
    """Refuse NaN and infinities, which JSON cannot carry, naming the field."""
    if isinstance(value, Mapping):
        for key, item in value.items():
            _check_finite(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, (list, tuple)):
        for j, item in enumerate(value):
            _check_finite(item, f"{path}[{j}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(f"scenario field `{path}` = {value} is invalid: must be finite")


@dataclass(frozen=True)
class Scenario:
    """A checked scenario, held in the file format (degrees, metres; see the README).

    Build one with :meth:`from_dict`, :meth:`from_toml`, :meth:`from_json`, :meth:`load` or
    :meth:`paper`; every constructor raises :class:`ScenarioError` (a ``ValueError``) naming
    the offending field. To change a scenario, :meth:`replace` some fields (a new, checked
    scenario), or edit the dictionary of :meth:`to_dict` and build a new one; omitted fields
    take their defaults.

    >>> s = Scenario.paper().replace(duration_days=2.0, **{"deputy.inc_deg": -69.85})
    >>> s.data["simulation"]["duration_days"], s.data["deputy"]["inc_deg"]
    (2.0, -69.85)

    Attributes
    ----------
    data : Mapping
        The normalised scenario, every field present (``None`` where unset), in file units;
        read only (edit a copy from :meth:`to_dict` and build a new scenario).
    """

    data: Mapping[str, Any] = field(repr=False)

    @classmethod
    def _from_text(cls, text: str, fmt: str) -> Scenario:
        return cls(json.loads(_native.parse_scenario(text, fmt)))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        """Build a scenario from a dictionary laid out like the TOML file.

        Parameters
        ----------
        data : Mapping
            Sections ``sun``, ``chief``, ``deputy`` (required) and ``body``, ``shadow``,
            ``sail``, ``simulation``, ``integrator``, ``name``, ``description``; angles in
            degrees (``*_deg``), lengths in metres (``p_m``), as in the file format.
        """
        try:
            _check_finite(data, "")
            text = json.dumps(data)
        except TypeError:  # numpy scalars (float32, int64, ...): as Python numbers
            data = _plain(data)
            _check_finite(data, "")
            try:
                text = json.dumps(data)
            except (TypeError, ValueError) as e:
                raise ScenarioError(f"scenario cannot be serialised: {e}") from None
        except ScenarioError:
            raise
        except ValueError as e:  # e.g. a circular reference
            raise ScenarioError(f"scenario cannot be serialised: {e}") from None
        return cls._from_text(text, "json")

    @classmethod
    def from_toml(cls, text: str) -> Scenario:
        """Parse TOML text in the scenario file format (parsed by the Rust core)."""
        return cls._from_text(text, "toml")

    @classmethod
    def from_json(cls, text: str) -> Scenario:
        """Parse JSON text in the scenario file format."""
        return cls._from_text(text, "json")

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Scenario:
        """Read a scenario file: JSON if its name ends in ``.json``, TOML otherwise.

        Parameters
        ----------
        path : str or os.PathLike
            The file.
        """
        p = Path(path)
        text = read_text(p)
        return cls.from_json(text) if p.suffix.lower() == ".json" else cls.from_toml(text)

    @classmethod
    def paper(cls) -> Scenario:
        """The paper's case (``scenarios/paper-2009.toml``, embedded in the core)."""
        return cls.from_toml(_native.paper_scenario_toml())

    def __getstate__(self) -> dict[str, Any]:
        # Pickled (e.g. for an executor) without the cached native form, which is rebuilt.
        return {"data": self.data}

    def resolved(self) -> _native.ResolvedScenario:
        """The core's resolved form of this scenario, made on first use and kept, so that
        repeated :func:`sailform.simulate` calls do not read and resolve it again.

        ``data`` is read only: a scenario is changed through :meth:`replace` or
        :meth:`from_dict`, which build a new one.
        """
        cached: _native.ResolvedScenario | None = self.__dict__.get("_resolved")
        if cached is None:
            cached = _native.resolve(self.to_json())
            object.__setattr__(self, "_resolved", cached)
        return cached

    @property
    def name(self) -> str:
        """The scenario's name."""
        return str(self.data.get("name", ""))

    def replace(self, changes: Mapping[str, Any] | None = None, **fields: Any) -> Scenario:
        """A new scenario with some fields changed (in file units: degrees, metres, ...).

        Parameters
        ----------
        changes : Mapping, optional
            Fields by dotted name (``{"deputy.inc_deg": -69.85, "sun.epoch": "2026-06-21"}``).
        **fields
            Fields by dotted name or by their name alone where it is unique across the
            sections (``duration_days=30``, ``strategies=["no_sail", "kept"]``,
            ``area_to_mass=8.0``); a top-level field (``name``, ``description``) by its name.
            Setting one of ``duration_periods``, ``duration_days`` and ``duration_s`` clears
            the other two.

        Raises
        ------
        ScenarioError
            A name that is unknown or in several sections (naming them), or a value the core
            refuses (naming the field).
        """
        data = self.to_dict()
        every = {**(changes or {}), **fields}
        owners: dict[str, list[str]] = {}
        for section, table in data.items():
            if isinstance(table, dict):
                for key in table:
                    owners.setdefault(key, []).append(section)
        for name, value in every.items():
            section, _, key = name.rpartition(".")
            if not section:
                if name in data and not isinstance(data[name], dict):
                    data[name] = value
                    continue
                found = owners.get(name, [])
                if len(found) != 1:
                    where = (
                        f"it is in {', '.join(found)}: use a dotted name, e.g. '{found[0]}.{name}'"
                        if found
                        else "no section has it: use a dotted name, e.g. 'sun.epoch'"
                    )
                    raise ScenarioError(f"scenario field `{name}` is ambiguous or unknown: {where}")
                section, key = found[0], name
            table = data.setdefault(section, {})
            if not isinstance(table, dict):
                raise ScenarioError(f"scenario field `{section}` is not a section")
            if key.startswith("duration_") and section == "simulation":
                for other in ("duration_periods", "duration_days", "duration_s"):
                    table[other] = None
            table[key] = value
        return Scenario.from_dict(data)

    def __repr__(self) -> str:
        d = self.data
        c, dep, sim = d.get("chief", {}), d.get("deputy", {}), d.get("simulation", {})
        sail = d.get("sail", {})
        am = sail.get("area_to_mass")
        if sim.get("duration_periods") is not None:
            duration = f"{sim['duration_periods']:g} periods"
        elif sim.get("duration_days") is not None:
            duration = f"{sim['duration_days']:g} days"
        else:
            duration = f"{sim.get('duration_s')} s"
        p_km = c.get("p_m", math.nan) / 1e3
        return (
            f"Scenario({self.name!r}: chief p = {p_km:g} km, i = {c.get('inc_deg')} deg, "
            f"node {c.get('raan_deg')} deg; deputy i = {dep.get('inc_deg')} deg; "
            f"Sun {d.get('sun', {}).get('model')}; sail "
            + ("sized by the design" if am is None else f"A/m0 = {am:g} m^2/kg")
            + f"; {duration}; strategies {', '.join(sim.get('strategies', []))})"
        )

    def to_dict(self) -> dict[str, Any]:
        """A deep copy of the normalised scenario, to edit and pass to :meth:`from_dict`."""
        return copy.deepcopy(dict(self.data))

    def to_json(self) -> str:
        """The normalised scenario as JSON text."""
        return json.dumps(self.data)

    def resolve(self) -> dict[str, Any]:
        """The scenario resolved by the core: SI units and radians.

        Returns
        -------
        dict
            ``{"name", "formation", "strategies", "runs"}``; ``formation`` holds the body, Sun
            model, both satellites' elements [rad, m], the duration [s] and the integrator
            settings; ``runs`` lists each run's label, strategy and sail (the closed loop once
            per sail of ``maintain.sails``).
        """
        result: dict[str, Any] = _native.resolve_scenario(self.to_json())
        return result


ScenarioLike = Scenario | Mapping[str, Any] | str | os.PathLike[str]
"""A :class:`Scenario`, a dictionary in the file layout, or the path of a scenario file."""


def as_scenario(source: ScenarioLike) -> Scenario:
    """Turn a scenario, a dictionary or a file path into a :class:`Scenario`."""
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Mapping):
        return Scenario.from_dict(source)
    return Scenario.load(source)


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read a scenario file (TOML, or JSON if the name ends in ``.json``).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    """
    return Scenario.load(path)


def paper_scenario() -> Scenario:
    """The paper's case: Zaramenskikh & Ovchinnikov (2009), sec. 5, 5 orbital periods."""
    return Scenario.paper()
