"""The page's tuned settings written out: the run shown as a scenario, the set as a parameter set.

"Export as scenario" writes the very :class:`~phact.simulation.Simulation` the page ran (its
actuator at the chosen supply and damper, its load, its impedance controller, its initial
state) as a scenario file that ``phact simulate`` runs: every value in SI to 17 significant
figures, so the file's run is the page's. The actuator is the page's set by name (a shipped
set) or by the uploaded file's name (which the file then expects beside it), with the fields
the page changed as overrides. "Export as parameter set" writes the set with those fields
changed as a parameter file (``phact parameters`` reads it), named after its file, each
changed field's source saying it was tuned on the page. Both are built with tomlkit.
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Any

import tomlkit

from phact.app.model import SCENARIOS, Settings, actuator_for, scenario_simulation
from phact.app.sets import PageSet
from phact.components import REQUIRED, Component
from phact.errors import ParameterError
from phact.parameters import ACTUATOR_FIELDS, ActuatorParameters
from phact.parameters.export import parameter_set_toml
from phact.signals.base import SIGNAL_VALUE
from phact.units import QuantityKind, si_unit

__all__ = ["TUNED_SOURCE", "parameter_set_export", "parameter_set_filename", "scenario_export",
           "scenario_filename"]

TUNED_SOURCE = "tuned on phact app's page from {label}"
"""The source of each field the page changed (supply pressure, damper), in an export."""


def _number(value: float, quantity: QuantityKind) -> str:
    return f"{float(value)!r} {si_unit(quantity.dimension)}".strip()


def _same(value: Any, default: Any) -> bool:
    if default is REQUIRED:
        return False
    try:
        return bool(value == default) or (math.isnan(value) and math.isnan(default))
    except TypeError:
        return False


def component_table(component: Component, command: QuantityKind | None = None
                    ) -> dict[str, Any]:
    """A registered component as its scenario table: ``kind`` and each key that differs
    from its default, dimensional ones in SI; a signal key as a table of its own, its
    amplitudes in the quantity of the key it drives (``command``)."""
    kind = getattr(component, "KIND", None)
    if not kind or getattr(component, "VARIANT", False):
        raise ParameterError("component", type(component).__name__,
                             "has no kind a scenario file names: it cannot be exported")
    table: dict[str, Any] = {"kind": kind}
    for key in component.KEYS:
        value = getattr(component, key.target)
        if _same(value, key.default):
            continue
        quantity = command if key.quantity is SIGNAL_VALUE else key.quantity
        if key.signal:
            table[key.name] = component_table(value, key.quantity)
        elif key.numbers or quantity is None:
            table[key.name] = [float(v) for v in value] if key.numbers else value
        else:
            table[key.name] = _number(value, quantity)
    return table


def _changed(actuator: ActuatorParameters, page_set: PageSet) -> dict[str, float | bool]:
    """The fields the page changed from the set as loaded (supply, P_av, rho_av, damper)."""
    return {spec.name: getattr(actuator, spec.name) for spec in ACTUATOR_FIELDS
            if getattr(actuator, spec.name) != getattr(page_set.actuator, spec.name)}


def _stem(label: str) -> str:
    stem = label[:-len(".toml")] if label.endswith(".toml") else label
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", stem) or "uploaded"


def scenario_filename(settings: Settings) -> str:
    """The file name the run shown is exported under: its scenario's (``hold_a_mass.toml``)."""
    return f"{_stem(settings.scenario)}.toml"


def parameter_set_filename(page_set: PageSet) -> str:
    """The file name the tuned set is exported under, and its name: ``<set>_tuned.toml``."""
    return f"{_stem(page_set.label)}_tuned.toml"


def scenario_export(page_set: PageSet, settings: Settings, shipped: bool) -> tuple[str, str]:
    """(file name, TOML text) of the run shown as a scenario file; ``shipped`` says whether
    the set is one of phact's (named) or an upload (its file expected beside the scenario)."""
    scenario = SCENARIOS[settings.scenario]
    actuator = actuator_for(page_set, settings)
    simulation = scenario_simulation(page_set, settings)
    document = tomlkit.document()
    document.add(tomlkit.comment(f"{scenario.name}: {scenario.description}"))
    document.add(tomlkit.comment(f"Exported from phact app's page, parameter set "
                                 f"{page_set.label}; values in SI."))
    document.add(tomlkit.comment(f"  phact simulate {_stem(settings.scenario)}.toml"))
    document["duration"] = f"{scenario.duration!r} s"
    if scenario.record_interval is not None:
        document["record_interval"] = f"{scenario.record_interval!r} s"
    section = tomlkit.table()
    if not shipped:
        section.comment("the parameter file uploaded to the page, kept beside this one")
    section["parameters"] = page_set.label if shipped else f"{_stem(page_set.label)}.toml"
    for name, value in _changed(actuator, page_set).items():
        spec = next(s for s in ACTUATOR_FIELDS if s.name == name)
        section[name] = value if spec.dimension is None else f"{float(value)!r} {spec.si_unit}"
    document["actuator"] = section
    load = component_table(simulation.load)
    initial = simulation.initial
    for name, value, unit in (("position", initial.position, "m"),
                              ("velocity", initial.velocity, "m/s")):
        if value != 0.0:
            load[name] = f"{float(value)!r} {unit}"
    document["load"] = load
    document["control"] = component_table(simulation.controller)
    document["initial"] = {
        "pressure_left": f"{float(initial.pressure_left)!r} Pa",
        "pressure_right": f"{float(initial.pressure_right)!r} Pa",
        "spool_position": f"{float(initial.spool_position)!r} m",
    }
    return scenario_filename(settings), tomlkit.dumps(document)


def parameter_set_export(page_set: PageSet, settings: Settings) -> tuple[str, str]:
    """(file name, TOML text) of the set at the page's supply pressure and damper, named
    after its file (``<set>_tuned``), each changed field's source saying so."""
    actuator = actuator_for(page_set, settings)
    name = parameter_set_filename(page_set)[:-len(".toml")]
    source = TUNED_SOURCE.format(label=page_set.label)
    sources = dict(actuator.sources)
    sources.update(dict.fromkeys(_changed(actuator, page_set), source))
    tuned = dataclasses.replace(actuator, sources=sources)
    description = (f"{page_set.label} as tuned on phact app's page: supply pressure "
                   f"{actuator.supply_pressure:.6g} Pa, damper "
                   f"{'fitted' if actuator.damper_installed else 'removed'} at opening "
                   f"{actuator.damper_opening:g}.")
    text = parameter_set_toml(tuned, page_set.payload, description, name=name)
    return parameter_set_filename(page_set), text
