"""Building one run of a sweep: its values set in the scenario document, as the scenario reads it.

The meaning of a run is its document: the scenario file with each swept key set to the run's
value (written in SI with its unit, which reads back to the same float) and parsed by
``phact.scenario.parse_scenario``, so that units, validation and every message are the
scenario's own. Parsing a document takes milliseconds (the parameter set is read and every
unit string parsed), which for 100,000 runs would outlast their simulation; so a run is built
from the base scenario's objects instead, with ``dataclasses.replace`` on the field each key
fills, which validates them again. What the scenario derives from the actuator is derived
again when the actuator changes: gains written dimensionless (``kx``) and chamber pressures
left at their default, 0.8 P_s. A run whose values the objects refuse is parsed, so that its
problem is told in the scenario's words; and the first run is built both ways and compared
(every array the batch reads, bit for bit) before the quick way is trusted.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from phact.components import Component, component_class
from phact.elements.orifice import null_pressure
from phact.errors import PhactError
from phact.parameters import reference_variables
from phact.scenario import Scenario, parse_scenario
from phact.scenario.values import quantity
from phact.simulation import Simulation
from phact.units import RATIO

from .targets import Target, resolve_target

__all__ = ["RunBuilder", "same_runs"]

_PRESSURES = ("pressure_left", "pressure_right")


def same_runs(a: Simulation, b: Simulation) -> bool:
    """Whether two simulations are the same run to the last bit: the arrays the compiled
    batch reads, and the default step."""
    return (
        np.array_equal(a.parameter_vector(), b.parameter_vector())
        and np.array_equal(a.state_vector(), b.state_vector())
        and np.array_equal(a.mode_vector(), b.mode_vector())
        and a.default_step() == b.default_step()
    )


def _dimensionless_keys(document: Mapping[str, Any], swept: set[str]) -> list[tuple]:
    """(part, field, number, Dimensionless) of each gain the document writes dimensionless
    (``kx = 1.7``) and the sweep does not set: its SI value follows the actuator."""
    found = []
    tables = [(name, document.get(name)) for name in ("load", "control")]
    while tables:
        prefix, table = tables.pop()
        if not isinstance(table, Mapping):
            continue
        for name, value in table.items():
            if isinstance(value, Mapping):
                tables.append((f"{prefix}.{name}", value))
                continue
            key = f"{prefix}.{name}"
            if key in swept:
                continue
            try:
                target = resolve_target(key, document)
            except PhactError:
                continue
            if target.ratio is not None and f"{prefix}.{target.replaces}" not in swept:
                number = quantity(table, prefix, name, RATIO)
                found.append((target.part, target.field, number, target.ratio))
    return found


class RunBuilder:
    """Builds each run of a sweep of ``targets`` over the scenario ``document`` (read from
    ``base_dir``), whose own run is ``base``."""

    def __init__(
        self,
        document: Mapping[str, Any],
        base_dir: Path | None,
        targets: Sequence[Target],
        base: Scenario,
    ) -> None:
        self.document = dict(document)
        self.base_dir = base_dir
        self.targets = tuple(targets)
        self.base = base
        swept = {t.key for t in self.targets}
        self.derived = _dimensionless_keys(self.document, swept)
        initial = self.document.get("initial")
        written = initial if isinstance(initial, Mapping) else {}
        self.default_pressures = [
            name for name in _PRESSURES if name not in written and f"initial.{name}" not in swept
        ]
        # A controller designed from its keys on the scenario's actuator and load (the state
        # feedback's from_scenario) must be designed again for every run: parse each.
        self.quick = not _designed(self.document)
        self.checked = False

    def document_for(self, values: Sequence[float]) -> dict[str, Any]:
        """The scenario document of the run with ``values`` (one per target, SI)."""
        document = dict(self.document)
        for target, value in zip(self.targets, values, strict=True):
            table = document
            for name in target.path[:-1]:
                inner = table.get(name)
                table[name] = dict(inner) if isinstance(inner, Mapping) else {}
                table = table[name]
            table[target.path[-1]] = target.written(float(value))
            if target.replaces is not None:
                table.pop(target.replaces, None)
        return document

    def parsed(self, values: Sequence[float]) -> Simulation:
        """The run, its document parsed by the scenario (ScenarioError if it is invalid)."""
        return parse_scenario(self.document_for(values), self.base_dir).simulation

    def replaced(self, values: Sequence[float]) -> Simulation:
        """The run, the base objects' fields replaced (ParameterError if refused)."""
        base = self.base.simulation
        changes: dict[tuple[str, ...], dict[str, Any]] = {}
        ratios = []
        for target, value in zip(self.targets, values, strict=True):
            if target.ratio is not None:
                ratios.append((target.part, target.field, float(value), target.ratio))
            else:
                changes.setdefault(target.part, {})[target.field] = float(value)
        actuator = base.actuator
        if ("actuator",) in changes:
            actuator = actuator.with_overrides(**changes.pop(("actuator",)))
        follow = self.derived if actuator is not base.actuator else []
        if ratios or follow:
            reference = reference_variables(actuator)
            for part, field, number, ratio in (*follow, *ratios):
                changes.setdefault(part, {})[field] = number * ratio.per_unit(reference)
        if actuator is not base.actuator and self.default_pressures:
            null = null_pressure(actuator.supply_pressure)
            initial = changes.setdefault(("initial",), {})
            initial.update(dict.fromkeys(self.default_pressures, null))
        built = _rebuilt(base, changes)
        return Simulation(
            actuator, built.get("load", base.load), built.get("controller", base.controller),
            built.get("initial", base.initial), base.extensions,
        )

    def build(self, values: Sequence[float]) -> Simulation | str:
        """The run with ``values``, or what is wrong with it, in the scenario's words."""
        if self.quick:
            try:
                run = self.replaced(values)
                if self._in_range(run):
                    return self._checked(run, values)
            except (PhactError, ValueError, ArithmeticError):
                pass  # the scenario's parse below says what is wrong, in its own words
            except TypeError:
                self.quick = False  # a field the objects do not have: parse every run
        try:
            return self.parsed(values)
        except PhactError as exc:
            return str(exc)

    def _in_range(self, run: Simulation) -> bool:
        """The scenario's own check of a run without a step: not shorter than its step."""
        return self.base.solver.step is not None or run.default_step() <= self.base.duration

    def _checked(self, run: Simulation, values: Sequence[float]) -> Simulation:
        if self.checked:
            return run
        self.checked = True
        parsed = self.parsed(values)
        if not same_runs(run, parsed):
            self.quick = False
            return parsed
        return run


def _designed(document: Mapping[str, Any]) -> bool:
    """Whether the document's [load] or [control] kind designs its fields from its keys."""
    for slot, section in (("load", "load"), ("control", "control")):
        table = document.get(section)
        kind = table.get("kind") if isinstance(table, Mapping) else None
        try:
            cls = component_class(slot, kind)
        except (KeyError, TypeError):
            continue
        if cls.from_scenario.__func__ is not Component.from_scenario.__func__:
            return True
    return False


def _attribute(simulation: Simulation, part: tuple[str, ...]) -> Any:
    found: Any = simulation
    for name in part:
        found = getattr(found, name)
    return found


def _rebuilt(base: Simulation, changes: dict[tuple[str, ...], dict[str, Any]]) -> dict[str, Any]:
    """The simulation's parts with ``changes`` (part -> field -> value) replaced, the
    deepest first (a signal, then the controller that holds it), by top-level name."""
    built: dict[str, Any] = {}
    for level in range(max((len(part) for part in changes), default=0), 0, -1):
        for part in [p for p in changes if len(p) == level]:
            new = dataclasses.replace(_attribute(base, part), **changes[part])
            if level > 1:
                changes.setdefault(part[:-1], {})[part[-1]] = new
            else:
                built[part[0]] = new
    return built
