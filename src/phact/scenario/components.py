"""Building a registered component (a load, a controller, a signal) from its scenario table.

The component's own declaration says which keys its table takes, with their units, defaults
and dimensionless alternatives (:class:`phact.components.Key`); nothing here knows a kind by
name, so a new component module is usable from scenario files as soon as it is imported.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

from phact.components import Component, Key, component_class
from phact.components import public_kinds as kinds
from phact.errors import ParameterError, ScenarioError
from phact.parameters import ActuatorParameters, load_payload, reference_variables
from phact.parameters.reference import ReferenceVariables
from phact.signals import Signal, Step
from phact.signals.base import SIGNAL_VALUE
from phact.units import RATIO, QuantityKind

from .values import (
    MISSING,
    check_keys,
    dotted,
    kind_of,
    parse_written,
    quantity,
    type_name,
)

__all__ = ["THESIS_PAYLOAD", "BuildContext", "build_component", "build_signal", "key_value"]

THESIS_PAYLOAD = "thesis"
"""A payload key's value meaning: the parameter set's ``[payload]`` entry of that name."""


@dataclass
class BuildContext:
    """What a component's keys may refer to: the actuator and the parameter set it came from."""

    actuator: ActuatorParameters
    source: str | Path
    """The parameter set (a name or a file), for ``"thesis"`` payload values."""
    load: Any = None
    """The scenario's load once built (a controller designed for it reads its mass)."""

    @cached_property
    def reference(self) -> ReferenceVariables:
        """The actuator's reference variables, for dimensionless gains."""
        return reference_variables(self.actuator)

    def payload_value(self, key: str, name: str, kind: QuantityKind) -> float:
        """The parameter set's ``[payload]`` value of ``name``, or ScenarioError at ``key``."""
        try:
            payload = load_payload(self.source)
        except ParameterError as exc:
            raise ScenarioError(
                key, THESIS_PAYLOAD, f"the parameter set's [payload] is invalid: {exc}"
            ) from exc
        if payload is None:
            raise ScenarioError(
                key, THESIS_PAYLOAD,
                f"the parameter set {str(self.source)!r} has no [payload] table; "
                f"give {kind.description}",
            )
        return float(getattr(payload, name))


def _described(key: Key, kind: QuantityKind) -> QuantityKind:
    if key.payload:
        return QuantityKind(kind.dimension, f'{kind.description}, or "{THESIS_PAYLOAD}"')
    return kind


def _one_of(key: Key, source: Mapping[str, Any], prefix: str) -> str | None:
    """Which of ``key`` and its dimensionless alternative ``source`` gives (at most one)."""
    alternative = key.dimensionless
    assert alternative is not None and key.quantity is not None
    need = "exactly" if key.required else "at most"
    one = (
        f"give {need} one of {prefix}.{key.name} (dimensional, e.g. {key.quantity.example}) "
        f"and {prefix}.{alternative.name} ({alternative.meaning})"
    )
    if key.name in source and alternative.name in source:
        raise ScenarioError(
            f"{prefix}.{alternative.name}", source[alternative.name],
            f"is given together with {prefix}.{key.name}; {one}",
        )
    if key.name in source:
        return key.name
    if alternative.name in source:
        return alternative.name
    if key.required:
        raise ScenarioError(f"{prefix}.{key.name}", None, f"is missing; {one}")
    return None


def key_value(
    key: Key,
    source: Mapping[str, Any],
    prefix: str,
    context: BuildContext,
    command: QuantityKind | None = None,
) -> tuple[str, Any]:
    """(the name it was written under, its SI value or MISSING) of one key of a table.

    ``command`` is the quantity of a signal's amplitudes (that of the key the signal drives).
    """
    if key.numbers:
        return key.name, _numbers(key, source, prefix)
    kind = command if key.quantity is SIGNAL_VALUE else key.quantity
    if key.signal:
        assert kind is not None
        if key.name not in source:
            raise ScenarioError(
                dotted(prefix, key.name), None,
                f"is missing; give {key.name} = {kind.example} (a step at t = 0) or a "
                f"[{dotted(prefix, key.name)}] table with kind = "
                + " | ".join(repr(k) for k in kinds("signal")),
            )
        return key.name, build_signal(source[key.name], dotted(prefix, key.name), kind, context)
    if key.dimensionless is not None:
        name = _one_of(key, source, prefix)
        if name is None:
            return key.name, key.default
        if name == key.dimensionless.name:
            ratio = quantity(source, prefix, name, RATIO)
            return name, ratio * key.dimensionless.per_unit(context.reference)
    if key.choices:
        value = source.get(key.name, key.default)
        if isinstance(value, bool) or value not in key.choices:
            allowed = " or ".join(repr(c) for c in key.choices)
            raise ScenarioError(dotted(prefix, key.name), value, f"must be {allowed}: {key.doc}")
        return key.name, value
    assert kind is not None
    if key.payload and source.get(key.name) == THESIS_PAYLOAD:
        return key.name, context.payload_value(dotted(prefix, key.name), key.target, kind)
    default = MISSING if key.required else key.default
    return key.name, quantity(source, prefix, key.name, _described(key, kind), default)


def build_component(
    slot: str,
    source: Mapping[str, Any],
    prefix: str,
    context: BuildContext,
    command: QuantityKind | None = None,
) -> Component:
    """The registered component of ``slot`` that the table ``source`` (at ``prefix``) asks for.

    Every key of ``scenario_keys()`` is allowed; those its slot adds (the ram's initial state
    in [load]) are left to the caller to read.
    """
    kind = kind_of(source, prefix, kinds(slot))
    cls = component_class(slot, kind)
    keys = cls.KEYS
    allowed = ["kind"]
    for key in cls.scenario_keys():
        allowed.append(key.name)
        if key.dimensionless is not None:
            allowed.append(key.dimensionless.name)
    check_keys(source, prefix, allowed, f" with kind = {kind!r}")
    values: dict[str, Any] = {}
    written_as: dict[str, str] = {}
    for key in keys:
        name, value = key_value(key, source, prefix, context, command)
        written_as[key.target] = name
        if value is not MISSING:
            values[key.target] = value
    try:
        return cls.from_scenario(values, context)
    except ScenarioError:
        raise
    except ParameterError as exc:
        target = exc.field.rsplit(".", 1)[-1]
        name = written_as.get(target, target)
        given = source.get(name, exc.value)
        raise ScenarioError(dotted(prefix, name), given, exc.allowed) from exc


def _numbers(key: Key, source: Mapping[str, Any], prefix: str) -> Any:
    """A key's list of ``key.numbers`` numbers (SI), MISSING where absent and optional."""
    where = dotted(prefix, key.name)
    if key.name not in source:
        if key.required:
            raise ScenarioError(where, None, f"is missing; give {key.doc}")
        return MISSING if key.default is None else key.default
    value = source[key.name]
    example = '["-25+25j", "-25-25j", -60, -900]' if key.complex_numbers else "[1e4, 50, 0, 0]"
    if not isinstance(value, list) or len(value) != key.numbers:
        raise ScenarioError(
            where, value, f"must be a list of {key.numbers} numbers ({key.doc}), e.g. {example}"
        )
    numbers: list[complex | float] = []
    for item in value:
        try:
            if isinstance(item, bool):
                raise ValueError(item)
            number = (complex(item.replace(" ", "")) if isinstance(item, str)
                      and key.complex_numbers else complex(item) if key.complex_numbers
                      else float(item))
        except (TypeError, ValueError):
            raise ScenarioError(
                where, value,
                f"must be a list of {key.numbers} numbers ({key.doc}), e.g. {example}; "
                f"{item!r} is not one",
            ) from None
        numbers.append(number)
    return tuple(numbers)


def build_signal(
    value: Any, prefix: str, kind: QuantityKind, context: BuildContext
) -> Signal:
    """A signal from a unit string (a step at t = 0) or a table with a ``kind``."""
    if isinstance(value, str):
        return Step(amplitude=parse_written(value, prefix, kind), start=0.0)
    if not isinstance(value, Mapping):
        raise ScenarioError(
            prefix, value,
            f"must be {kind.description} (a step at t = 0) or a table [{prefix}] with kind = "
            + " | ".join(repr(k) for k in kinds("signal"))
            + f", not {type_name(value)}",
        )
    signal = build_component("signal", dict(value), prefix, context, command=kind)
    assert isinstance(signal, Signal)
    return signal
