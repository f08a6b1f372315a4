"""What a swept NAME is in a scenario: the key it sets, how its values are written, its column.

A NAME is a parameter of the set (``supply_pressure``, also ``actuator.supply_pressure``) or a
dotted scenario key (``load.mass``, ``control.gain``, ``control.kx``,
``control.command.amplitude``, ``initial.pressure_left``). The keys a table takes are its
component's own declaration (``phact.components``) for the kind the scenario gives, so a
component of your own is swept like a built-in one. Only numbers are swept: not a kind, a
choice or a boolean, and not ``duration``, ``step`` or ``record_interval``, which are one for
the whole sweep (it runs as one batch at one step).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from phact.components import Component, Dimensionless, component_class
from phact.components import public_kinds as kinds
from phact.errors import ParameterError
from phact.loads.base import RAM_POSITION, RAM_VELOCITY
from phact.parameters import FIELD_BY_NAME
from phact.parameters.schema import closest_name
from phact.result import column_name
from phact.scenario import INITIAL_KEYS, TOP_KEYS
from phact.scenario.values import suggest
from phact.signals.base import SIGNAL_VALUE
from phact.units import RATIO, QuantityKind, si_unit

__all__ = ["Target", "resolve_target"]

_SLOT_OF_TABLE = {"load": "load", "control": "control"}
"""Top-level tables that hold a component, and the slot of its kind."""

_SIMULATION_PART = {"load": "load", "control": "controller"}
"""Where each table's component sits in a ``Simulation``."""

_EXAMPLE_KEYS = {"actuator": "supply_pressure", "load": "mass", "control": "gain",
                 "initial": "pressure_left"}
"""A key of each table that holds swept values, for messages."""


@dataclass(frozen=True)
class Target:
    """One swept key: ``path`` in the scenario document, its values' ``kind`` and SI
    ``unit``, and where it lands in the built simulation (for building runs quickly).

    ``part`` is the attribute path from a ``Simulation`` to the object the value sets a field
    of (``("actuator",)``, ``("controller", "signal")``, ``("initial",)``), ``field`` that
    field; ``ratio`` the dimensionless alternative when the key is one (its SI value is the
    number times ``ratio.per_unit`` of the actuator's reference variables); ``replaces`` the
    other key of the same pair (``gain`` for ``kx``), dropped from the document.
    """

    name: str
    path: tuple[str, ...]
    kind: QuantityKind
    unit: str
    part: tuple[str, ...]
    field: str
    ratio: Dimensionless | None = None
    replaces: str | None = None

    @property
    def key(self) -> str:
        """The dotted scenario key it sets."""
        return ".".join(self.path)

    @property
    def column(self) -> str:
        """Its column in a sweep's table: ``supply_pressure_pa``, ``control_gain_a_per_m``."""
        return column_name(self.name.replace(".", "_"), self.unit)

    def written(self, value: float) -> str | float:
        """``value`` (SI) as the scenario document takes it: ``"689475.7 Pa"``, or a bare
        number where the key is dimensionless; it parses back to the same float."""
        value = float(value)
        return f"{value!r} {self.unit}" if self.unit else value


def _closest(name: str) -> str:
    """A guess at a misspelt parameter, else where the names are listed."""
    guess = closest_name(name, [*FIELD_BY_NAME, *TOP_KEYS])
    hint = f"did you mean {guess!r}? " if guess else ""
    return (f"{hint}give a parameter of the set (`phact parameters thesis1983` lists them) or "
            "a dotted scenario key such as load.mass, control.gain, initial.pressure_left")


def _error(name: str, allowed: str) -> ParameterError:
    return ParameterError(f"vary[{name}]", name, allowed)


def _parameter(name: str, field: str) -> Target:
    spec = FIELD_BY_NAME[field]
    if spec.dimension is None:
        raise _error(name, f"{field} is {spec.noun}, a boolean: only numbers are swept")
    kind = QuantityKind(spec.dimension, f'a {spec.noun} such as "{spec.example}"')
    return Target(name, ("actuator", field), kind, spec.si_unit, ("actuator",), field)


def _initial(name: str, key: str) -> Target:
    if key not in INITIAL_KEYS:
        raise _error(name, f"is not a key of [initial]; {suggest(key, list(INITIAL_KEYS))} "
                           "(the ram's position and velocity are load.position, load.velocity)")
    kind = INITIAL_KEYS[key]
    return Target(name, ("initial", key), kind, si_unit(kind.dimension), ("initial",), key)


def _component_of(name: str, table: Any, slot: str, where: str) -> type[Component]:
    kind = table.get("kind") if isinstance(table, Mapping) else None
    if kind not in kinds(slot):
        raise _error(name, f"[{where}] has no kind phact knows ({kind!r}); fix the scenario "
                           "file first (phact simulate says what is wrong)")
    return component_class(slot, kind)


def _keys_of(cls: type[Component]) -> dict[str, Any]:
    """Each key and dimensionless alternative the component's table takes, by name."""
    found: dict[str, Any] = {}
    for key in cls.scenario_keys():
        found[key.name] = key
        if key.dimensionless is not None:
            found[key.dimensionless.name] = key
    return found


def _key_of(name: str, cls: type[Component], segment: str, where: str) -> Any:
    keys = _keys_of(cls)
    if segment not in keys:
        raise _error(name, f"is not a key of [{where}] with kind = {cls.KIND!r}; "
                           f"{suggest(segment, list(keys))}")
    return keys[segment]


def _component(name: str, document: Mapping[str, Any], path: tuple[str, ...]) -> Target:
    """A key of [load] or [control], or of a signal table inside [control]."""
    table = document.get(path[0])
    cls = _component_of(name, table, _SLOT_OF_TABLE[path[0]], path[0])
    part: tuple[str, ...] = (_SIMULATION_PART[path[0]],)
    command: QuantityKind | None = None
    for depth, segment in enumerate(path[1:-1], start=1):
        where = ".".join(path[:depth])
        key = _key_of(name, cls, segment, where)
        if not key.signal:
            raise _error(name, f"{where}.{segment} is a value, not a table")
        signal = table.get(segment)
        if not isinstance(signal, Mapping):
            raise _error(name, f"{where}.{segment} is written as a step value, not a "
                               f"table: sweep {where}.{segment} itself")
        command, table = key.quantity, signal
        cls = _component_of(name, table, "signal", f"{where}.{segment}")
        part = (*part, key.target)
    key = _key_of(name, cls, path[-1], ".".join(path[:-1]))
    return _component_key(name, path, key, path[-1], part, command, table)


def _component_key(name, path, key, segment, part, command, table) -> Target:
    where = ".".join(path[:-1])
    if key.signal:
        if isinstance(table.get(segment), Mapping):
            raise _error(name, f"[{where}.{segment}] is a signal table: sweep one of its keys, "
                               f"e.g. {where}.{segment}.amplitude")
        # Written as a unit string, the signal is a step at t = 0 of that amplitude.
        kind = key.quantity
        return Target(name, path, kind, si_unit(kind.dimension), (*part, key.target),
                      "amplitude")
    if key.choices:
        allowed = " or ".join(repr(c) for c in key.choices)
        raise _error(name, f"{where}.{segment} is a choice ({allowed}): only numbers are swept")
    if key.dimensionless is not None and segment == key.dimensionless.name:
        return Target(name, path, RATIO, "", part, key.target, ratio=key.dimensionless,
                      replaces=key.name)
    kind = command if key.quantity is SIGNAL_VALUE else key.quantity
    if key in (RAM_POSITION, RAM_VELOCITY) and path[0] == "load":
        # The ram's initial state, written in [load], is the simulation's initial state.
        return Target(name, path, kind, si_unit(kind.dimension), ("initial",), key.name)
    replaces = key.dimensionless.name if key.dimensionless is not None else None
    return Target(name, path, kind, si_unit(kind.dimension), part, key.target,
                  replaces=replaces)


def resolve_target(name: str, document: Mapping[str, Any]) -> Target:
    """The key ``name`` sets in the scenario ``document`` (a parsed scenario file).

    ParameterError (field ``vary[name]``) if it is no key of the scenario, or not a number
    that can vary from run to run; the message says what is allowed.
    """
    if not isinstance(name, str) or not name.strip():
        raise _error(str(name), "must be a parameter of the set or a dotted scenario key, "
                                "e.g. supply_pressure or load.mass")
    path = tuple(name.strip().split("."))
    if len(path) == 1 and path[0] in FIELD_BY_NAME:
        return _parameter(name, path[0])
    head = path[0]
    if head in ("duration", "step", "record_interval"):
        raise _error(name, f"{head} is one for the whole sweep (it runs as one batch); give "
                           "it in the scenario file")
    if head == "actuator" and len(path) == 2:
        if path[1] not in FIELD_BY_NAME:
            raise _error(name, f"is not a parameter of the set; {_closest(path[1])}")
        return _parameter(name, path[1])
    if head == "initial" and len(path) == 2:
        return _initial(name, path[1])
    if head in _SLOT_OF_TABLE and len(path) >= 2:
        return _component(name, document, path)
    if len(path) == 1 and head in _EXAMPLE_KEYS:
        raise _error(name, f"names the table [{head}]: sweep one of its keys, e.g. "
                           f"{head}.{_EXAMPLE_KEYS[head]}")
    if len(path) == 1:
        raise _error(name, f"is neither a parameter of the set nor a scenario key; "
                           f"{_closest(head)}")
    raise _error(name, f"{head!r} is not a table of a scenario that holds swept values; "
                       f"{suggest(head, ['actuator', 'load', 'control', 'initial'])}")
