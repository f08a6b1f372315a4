"""Reading one value of a scenario document: a table, a string, a quantity with units, a kind.

Every problem raises :class:`~phact.errors.ScenarioError` whose ``field`` is the dotted key
(``control.current.amplitude``) and whose message says what is allowed, suggesting the
closest allowed name for a misspelt key or kind.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from typing import Any

from phact.errors import ParameterError, ScenarioError
from phact.units import QuantityKind, describe_dimension, parse_quantity

__all__ = [
    "MISSING",
    "check_keys",
    "dotted",
    "kind_of",
    "optional_table",
    "positive_quantity",
    "quantity",
    "string",
    "table",
    "type_name",
    "written",
]

MISSING: Any = object()
"""Marks a key that is absent (or has no default)."""


def dotted(prefix: str, name: str) -> str:
    """The dotted key ``prefix.name`` (just ``name`` at the top level)."""
    return f"{prefix}.{name}" if prefix else name


def _where(prefix: str) -> str:
    return f"[{prefix}]" if prefix else "the top level of the scenario"


def suggest(name: str, allowed: Sequence[str], quote: bool = False) -> str:
    """'did you mean ...? (allowed: ...)' for a misspelt ``name``."""
    guess = difflib.get_close_matches(name, list(allowed), n=1, cutoff=0.6)
    listed = ", ".join(repr(a) if quote else a for a in allowed)
    if guess:
        return f"did you mean {guess[0]!r}? (allowed: {listed})"
    return f"allowed: {listed}"


def type_name(value: object) -> str:
    """'a string', 'a table' ...: what a TOML value is, for messages."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return type(value).__name__


def check_keys(
    table: Mapping[str, Any], prefix: str, allowed: Sequence[str], context: str = ""
) -> None:
    """Reject any key of ``table`` not in ``allowed``, suggesting the closest allowed key."""
    for name, value in table.items():
        if name not in allowed:
            raise ScenarioError(
                dotted(prefix, str(name)),
                value,
                f"is not a key of {_where(prefix)}{context}; {suggest(str(name), allowed)}",
            )


def optional_table(parent: Mapping[str, Any], prefix: str, name: str) -> dict[str, Any] | None:
    """``parent[name]`` as a table, or None if absent."""
    if name not in parent:
        return None
    key = dotted(prefix, name)
    value = parent[name]
    if not isinstance(value, Mapping):
        raise ScenarioError(key, value, f"must be a TOML table [{key}], not {type_name(value)}")
    return dict(value)


def table(parent: Mapping[str, Any], prefix: str, name: str) -> dict[str, Any]:
    """``parent[name]`` as a table; it must be there."""
    found = optional_table(parent, prefix, name)
    if found is None:
        key = dotted(prefix, name)
        raise ScenarioError(key, None, f"the table [{key}] is missing")
    return found


def _absent(source: Mapping[str, Any], name: str, key: str, default: Any, allowed: str) -> bool:
    """Whether ``name`` is absent from ``source`` and its ``default`` stands in; absent with no
    default (MISSING) is a ScenarioError at ``key`` saying what to write (``allowed``)."""
    if name in source:
        return False
    if default is MISSING:
        raise ScenarioError(key, None, f"is missing; {allowed}")
    return True


def string(
    source: Mapping[str, Any], prefix: str, name: str, allowed: str, default: Any = MISSING
) -> str:
    """``source[name]`` as a non-empty string (``default`` if absent and given)."""
    key = dotted(prefix, name)
    if _absent(source, name, key, default, allowed):
        return default
    value = source[name]
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError(
            key, value, f"must be a non-empty string, not {type_name(value)}; {allowed}"
        )
    return value


def kind_of(source: Mapping[str, Any], prefix: str, kinds: Sequence[str]) -> str:
    """The ``kind`` key of ``source``, one of ``kinds``."""
    listed = " | ".join(repr(k) for k in kinds)
    kind = string(source, prefix, "kind", f"give kind = one of {listed}")
    if kind not in kinds:
        raise ScenarioError(
            dotted(prefix, "kind"), kind,
            f"is not a known kind; {suggest(kind, kinds, quote=True)}",
        )
    return kind


def parse_written(value: Any, key: str, kind: QuantityKind) -> float:
    """A value as written (a unit string, or a bare number where dimensionless) in SI."""
    if isinstance(value, Mapping | list):
        raise ScenarioError(key, value, f"is {type_name(value)}; must be {kind.description}")
    try:
        return parse_quantity(value, kind.dimension, key)
    except ParameterError as exc:
        # units.py words uncommon dimensions ("1/[time]") generically; say what this key is.
        allowed = exc.allowed.replace(describe_dimension(kind.dimension), kind.description)
        raise ScenarioError(key, value, allowed) from exc


def quantity(
    source: Mapping[str, Any],
    prefix: str,
    name: str,
    kind: QuantityKind,
    default: Any = MISSING,
) -> float:
    """Parse ``source[name]`` (a unit string) into SI; ScenarioError names the dotted key."""
    key = dotted(prefix, name)
    if _absent(source, name, key, default, f"give {name} = {kind.description}"):
        return default
    return parse_written(source[name], key, kind)


def positive_quantity(
    source: Mapping[str, Any], prefix: str, name: str, kind: QuantityKind
) -> float:
    """Like :func:`quantity`, and it must be > 0."""
    value = quantity(source, prefix, name, kind)
    if not value > 0.0:
        raise ScenarioError(
            dotted(prefix, name), source[name], f"must be positive: {kind.description}"
        )
    return value


def written(data: Mapping[str, Any], key: str) -> Any:
    """The value at dotted ``key`` of the document as written, or MISSING."""
    value: Any = data
    for name in key.split("."):
        if not isinstance(value, Mapping) or name not in value:
            return MISSING
        value = value[name]
    return value
