"""The actuator's parts a parameter set chooses: valve, orifice, chamber, line, supply, friction,
damper.

Each is an optional table of the set, ``[valve]``, ``[orifice]``, ``[chamber]``, ``[line]``,
``[supply]``, ``[friction]``, ``[damper]``, naming a
registered kind (``kind = "spool_second_order"``, see docs/components.md) and giving its keys
as every other value is given, ``{ value = "80 Hz", source = "..." }``. A table left out is the
thesis's part (a critically lapped spool valve with its first-order lag, the incompressible
orifice law, the compliance at the mean pressure, no line, an ideal supply, Coulomb friction,
the damper at the set's opening inside the force loop).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import phact.chambers
import phact.dampers
import phact.friction
import phact.lines
import phact.orifices
import phact.supplies
import phact.valves
from phact.components import REQUIRED, Component, Key, component_class, kinds
from phact.errors import ParameterError
from phact.slot_table import PARTS
from phact.units import parse_quantity, si_unit

__all__ = ["DEFAULT_PARTS", "PARTS", "part_tables", "read_parts"]


DEFAULT_PARTS: dict[str, type[Component]] = {
    "valve": phact.valves.SpoolValve,
    "orifice": phact.orifices.IncompressibleOrifice,
    "chamber": phact.chambers.MeanPressureChamber,
    "line": phact.lines.NoLine,
    "supply": phact.supplies.IdealSupply,
    "friction": phact.friction.CoulombFriction,
    "damper": phact.dampers.ActuatorSideDamper,
}
"""The thesis's part of each kind, used where a set has no table for it."""


def _kind_class(part: str, table: Mapping[str, Any], label: str) -> type[Component]:
    kind = table.get("kind")
    known = ", ".join(f'"{k}"' for k in kinds(part))
    if not isinstance(kind, str):
        raise ParameterError(f"{part}.kind", kind,
                             f"must name the {part}'s kind ({known}), in [{part}] of {label}")
    try:
        return component_class(part, kind)
    except KeyError:
        raise ParameterError(f"{part}.kind", kind,
                             f"is not a {part} kind; known: {known} (in {label})") from None


def _sigma(text: str, dimension: str, value: float, field: str, label: str) -> float:
    """A 1-sigma uncertainty in SI: a quantity of the key's dimension, or "x %" of ``value``."""
    if text.strip().endswith("%"):
        try:
            sigma = abs(value) * float(text.strip()[:-1]) / 100.0
        except ValueError:
            sigma = math.nan
    else:
        sigma = parse_quantity(text, dimension, f"{field}.uncertainty")
    if not math.isfinite(sigma) or sigma < 0.0:
        raise ParameterError(f"{field}.uncertainty", text,
                             f"must be a finite, non-negative 1-sigma value, in {label}")
    return sigma


def _value(key: Key, text: object, dimension: str, field: str, label: str) -> Any:
    """A key's SI value: one of its ``choices`` as written, else a quantity of its unit."""
    if key.choices and key.quantity is None:
        if text not in key.choices:
            allowed = ", ".join(f"\"{choice}\"" for choice in key.choices)
            raise ParameterError(field, text, f"must be one of {allowed}, in {label}")
        return text
    return parse_quantity(text, dimension, field)


def _part(part: str, table: object,
          label: str) -> tuple[Component, dict[str, str], dict[str, float]]:
    """The component a ``[part]`` table describes, the sources of its values and the
    uncertainties of those that carry one."""
    if not isinstance(table, dict):
        raise ParameterError(part, table, f"must be a TOML table [{part}] in {label}")
    cls = _kind_class(part, table, label)
    keys = {key.name: key for key in cls.KEYS}
    values: dict[str, float] = {}
    sources: dict[str, str] = {}
    uncertainties: dict[str, float] = {}
    for name, entry in table.items():
        if name == "kind":
            continue
        field = f"{part}.{name}"
        if name not in keys:
            allowed = ", ".join(keys) or "none besides kind"
            raise ParameterError(field, entry, f"is not a key of {part} kind {cls.KIND!r} "
                                 f"(its keys: {allowed}), in {label}")
        example = keys[name].quantity.example if keys[name].quantity else "1.0"
        if (not isinstance(entry, dict) or not {"value", "source"} <= set(entry)
                or not set(entry) <= {"value", "source", "uncertainty"}):
            raise ParameterError(field, entry, f"must be {{ value = {example}, source = "
                                 f'"..." }} (and, if known, uncertainty = "..."), in '
                                 f"[{part}] of {label}")
        if not isinstance(entry["source"], str) or not entry["source"].strip():
            raise ParameterError(field, entry["source"], "source must be a non-empty string")
        dimension = keys[name].quantity.dimension if keys[name].quantity else ""
        values[keys[name].target] = _value(keys[name], entry["value"], dimension, field, label)
        sources[field] = entry["source"]
        if "uncertainty" in entry:
            sigma = entry["uncertainty"]
            if not isinstance(sigma, str):
                raise ParameterError(f"{field}.uncertainty", sigma,
                                     f'must be a string such as "5 %" (1 sigma), in {label}')
            uncertainties[field] = _sigma(sigma, dimension, values[keys[name].target], field,
                                          label)
    for key in cls.KEYS:
        if key.default is REQUIRED and key.target not in values:
            raise ParameterError(f"{part}.{key.name}", None,
                                 f"is required by {part} kind {cls.KIND!r}; give "
                                 f'{key.name} = {{ value = {key.quantity.example}, source = '
                                 f'"..." }} in [{part}] of {label}')
    return cls(**values), sources, uncertainties


def read_parts(document: Mapping[str, Any], label: str,
               uncertainties: dict[str, float] | None = None,
               ) -> tuple[dict[str, Component], dict[str, str]]:
    """Each part the set chooses (the thesis's where it has no table), and their sources;
    the uncertainties given (``part.key``: SI) go into ``uncertainties``."""
    parts: dict[str, Component] = {}
    sources: dict[str, str] = {}
    for part in PARTS:
        if part in document:
            parts[part], found, sigmas = _part(part, document[part], label)
            sources.update(found)
            if uncertainties is not None:
                uncertainties.update(sigmas)
        else:
            parts[part] = DEFAULT_PARTS[part]()
    return parts, sources


def part_tables(parts: Mapping[str, Component], sources: Mapping[str, str],
                uncertainties: Mapping[str, float] | None = None
                ) -> dict[str, dict[str, Any]]:
    """The tables of the parts that are not the thesis's defaults, as a set's file writes
    them: ``{part: {"kind": KIND, key: {"value": "<SI> <unit>", "source": ...,
    ["uncertainty": ...]}}}``, in the parts' and their keys' order."""
    tables: dict[str, dict[str, Any]] = {}
    for part in PARTS:
        component = parts[part]
        if component == DEFAULT_PARTS[part]():
            continue
        table: dict[str, Any] = {"kind": component.KIND}
        for key in component.KEYS:
            value = getattr(component, key.target)
            unit = si_unit(key.quantity.dimension) if key.quantity else ""
            text = (value if isinstance(value, str) and key.choices
                    else f"{float(value):.9g} {unit}".strip())
            entry = {"value": text, "source": sources.get(f"{part}.{key.name}", "default")}
            sigma = (uncertainties or {}).get(f"{part}.{key.name}")
            if sigma is not None:
                entry["uncertainty"] = f"{sigma:.9g} {unit}".strip()
            table[key.name] = entry
        tables[part] = table
    return tables

