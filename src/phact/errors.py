"""The errors phact raises for bad input or states that leave their physical range."""

from __future__ import annotations


class PhactError(Exception):
    """Base of every error phact raises on purpose; the CLI prints its message, exits 2."""


class ParameterError(PhactError, ValueError):
    """A parameter (of a parameter set, a scenario or a call) is missing, malformed or impossible.

    The message names the field, the value given and what is allowed.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")


class ScenarioError(ParameterError):
    """A scenario file is not what it claims: unknown key, wrong unit, missing section."""


class PhysicalRangeError(PhactError, ArithmeticError):
    """A simulated state left its physical range (a chamber pressure fell to zero, a NaN)."""


class MissingDependencyError(PhactError, ImportError):
    """An optional package that a feature needs is not installed (see ``phact.extras``)."""
