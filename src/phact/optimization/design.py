"""The design an optimization varies: an actuator, its payload and the impedance law's gains.

The SOURCE is a parameter set (a name or a file; its ``[payload]`` rides on the ram) or a
scenario file (its actuator with the overrides it writes, the mass its ``[load]`` carries,
and the gains of its ``[control]`` if that is the impedance law). A :class:`Design` is what
the figures are read on; a gain left None is the datasheet's default at evaluation
(``phact.analysis.datasheet``: a force gain below every limit, half the largest stable
stiffness, zeta = 0.7).

A NAME sets, in a copy of the design: a parameter field (``supply_pressure`` moves the mean
chamber pressure and density with it, as ``ActuatorParameters.with_supply_pressure`` does, so
the chambers stay at their share of supply), a part's key (``valve.underlap``), the payload
(``payload.mass``, ``payload.damping``) or a gain (``control.force_gain``,
``control.stiffness``, ``control.damping``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from phact.analysis.identify.free import free_parameters, known_names
from phact.errors import ParameterError
from phact.parameters import (
    FIELD_BY_NAME,
    ActuatorParameters,
    Payload,
    load_parameter_set,
    load_payload,
)
from phact.parameters.parts import PARTS
from phact.parameters.schema import PAYLOAD_FIELD_BY_NAME

__all__ = ["CONTROL_GAINS", "Design", "Source", "apply_values", "freeable", "read_source"]

CONTROL_GAINS = {
    "control.force_gain": ("force_gain", "[current]/[force]"),
    "control.stiffness": ("stiffness", "[force]/[length]"),
    "control.damping": ("damping", "[force]*[time]/[length]"),
}
"""The impedance law's gains a NAME frees: (its field on a design, its dimension)."""


@dataclass(frozen=True)
class Design:
    """An actuator carrying ``payload`` (None: the ram alone) under the impedance law at
    ``force_gain`` K_aK_F [A/N], ``stiffness`` K_x [N/m], ``damping`` K_v [N s/m]; a gain
    None is the datasheet's default for the actuator."""

    actuator: ActuatorParameters
    payload: Payload | None = None
    force_gain: float | None = None
    stiffness: float | None = None
    damping: float | None = None


@dataclass(frozen=True)
class Source:
    """Where the design came from: ``kind`` "set" or "scenario", as written (``text``), its
    design, and for a scenario its document and file."""

    text: str
    kind: str
    design: Design
    document: dict[str, Any] | None = None
    path: Path | None = None


def read_source(text: str | Path) -> Source:
    """A parameter set (name or file) or a scenario file (a TOML file with an ``[actuator]``
    table) as a :class:`Source`; ParameterError naming what cannot be read."""
    from phact.parameters.files import is_parameter_file

    text = str(text)
    path = Path(text).expanduser()
    if is_parameter_file(text) and path.is_file() and _is_scenario(path):
        return _scenario_source(text, path)
    actuator = load_parameter_set(text)
    return Source(text, "set", Design(actuator, load_payload(text)))


def _is_scenario(path: Path) -> bool:
    from phact.files import parse_toml, read_input

    try:  # under the input limits: a regular file, its size, its nesting
        document = parse_toml(read_input(path, "source"), "source", str(path))
    except ParameterError:
        return False  # the parameter loader says what is wrong with it
    return isinstance(document.get("actuator"), dict) and "parameters" not in document


def _scenario_source(text: str, path: Path) -> Source:
    from phact.control import ImpedanceController
    from phact.scenario import load_scenario, read_scenario_document

    scenario = load_scenario(path)
    simulation = scenario.simulation
    mass = getattr(simulation.load, "mass", None)
    payload = None if mass is None else Payload(
        mass=float(mass), damping=float(getattr(simulation.load, "damping", 0.0) or 0.0))
    controller = simulation.controller
    gains: dict[str, float] = {}
    if isinstance(controller, ImpedanceController):
        gains = {"force_gain": controller.force_gain, "stiffness": controller.stiffness,
                 "damping": controller.damping}
    document = read_scenario_document(path)
    return Source(text, "scenario", Design(simulation.actuator, payload, **gains),
                  dict(document), path)


def freeable(source: Source) -> dict[str, str]:
    """NAME -> its dimension, for every NAME ``source`` lets an optimization free."""
    actuator = source.design.actuator
    names: dict[str, str] = {}
    for name in known_names(actuator):
        if "." in name:
            if source.kind == "set":  # a scenario's [actuator] takes fields, not parts
                part, key = name.split(".", 1)
                component = getattr(actuator, part)
                quantity = next(k.quantity for k in type(component).KEYS if k.name == key)
                names[name] = quantity.dimension
        else:
            names[name] = FIELD_BY_NAME[name].dimension
            names[f"actuator.{name}"] = FIELD_BY_NAME[name].dimension
    if source.kind == "set" or source.design.payload is not None:
        for spec in PAYLOAD_FIELD_BY_NAME.values():
            names[f"payload.{spec.name}"] = spec.dimension
    if source.kind == "set" or source.design.force_gain is not None:
        names.update({name: dimension for name, (_, dimension) in CONTROL_GAINS.items()})
    return names


def _with_field(actuator: ActuatorParameters, name: str, value: float) -> ActuatorParameters:
    if name == "supply_pressure":
        return actuator.with_supply_pressure(value)
    return actuator.with_overrides(**{name: value})


def apply_values(design: Design, values: Mapping[str, float]) -> Design:
    """``design`` with each NAME set to its SI value; ParameterError (field the NAME) where the
    set, its parts or the payload refuse the value."""
    actuator, payload = design.actuator, design.payload
    gains: dict[str, float] = {}
    for name, value in values.items():
        bare = name.removeprefix("actuator.")
        try:
            if name in CONTROL_GAINS:
                gains[CONTROL_GAINS[name][0]] = float(value)
            elif name.startswith("payload."):
                field = name.split(".", 1)[1]
                payload = (Payload(mass=0.0, damping=0.0) if payload is None
                           else payload).with_overrides(**{field: float(value)})
            elif bare in FIELD_BY_NAME:
                actuator = _with_field(actuator, bare, float(value))
            elif name.split(".", 1)[0] in PARTS:
                actuator, _ = free_parameters(actuator, [name], {name: float(value)})
            else:
                raise ParameterError(name, value, "is not a NAME an optimization can free")
        except ParameterError as refused:
            raise ParameterError(name, value, refused.allowed) from refused
    return dataclasses.replace(design, actuator=actuator, payload=payload, **gains)
