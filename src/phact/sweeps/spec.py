"""How one swept value varies: ``uniform(a, b)``, ``normal(mean, sd)``, ``grid(a, b, n)``,
``loggrid(a, b, n)`` or ``values(a, b, ...)``, each argument with its unit, read into SI.

Every argument is written as a scenario value is (``90 psi``, ``0.3 slug``, ``28 mA/ft``; a
bare number only where the key is dimensionless), except the number of points of a grid. A
grid or a list of values is an axis of the sweep's product; uniform and normal are drawn at
random (``phact.sweeps.plan`` says how they combine). Any problem raises ParameterError
naming the field, saying what is allowed, with an example.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from phact.engine.limits import check_memory
from phact.errors import ParameterError
from phact.scenario.values import suggest
from phact.units import QuantityKind, parse_quantity

__all__ = ["LAWS", "RANDOM_LAWS", "Variation", "parse_spec"]

LAWS: dict[str, str] = {
    "uniform": "uniform(low, high): drawn uniformly between low and high",
    "normal": "normal(mean, sd): drawn from a normal distribution",
    "grid": "grid(first, last, n): n evenly spaced points, first and last included",
    "loggrid": "loggrid(first, last, n): n points evenly spaced in log, both ends > 0",
    "values": "values(a, b, ...): each value given",
}
"""Every law of variation, as written and in words."""

RANDOM_LAWS = ("uniform", "normal")
"""The laws drawn at random (the others are axes of the sweep's grid)."""

_CALL = re.compile(r"^\s*(?P<law>[A-Za-z_]\w*)\s*\((?P<arguments>.*)\)\s*$", re.DOTALL)
_WHOLE = re.compile(r"^\s*\d{1,100}\s*$")  # a count past 100 digits is no count


@dataclass(frozen=True)
class Variation:
    """One law of variation with its arguments in SI (``law`` is a key of :data:`LAWS`)."""

    law: str
    arguments: tuple[float, ...]
    text: str
    """As written, for messages."""

    @property
    def random(self) -> bool:
        """Whether its values are drawn at random (uniform, normal)."""
        return self.law in RANDOM_LAWS

    @property
    def size(self) -> int:
        """The number of points of a grid or a list (1 for a random law), counted, not made."""
        if self.law in ("grid", "loggrid"):
            return int(self.arguments[2])
        return len(self.arguments) if self.law == "values" else 1

    def points(self) -> np.ndarray:
        """The values of a grid or a list, SI, in order; WorkLimitError before a grid larger
        than the memory limit is made."""
        if self.law in ("grid", "loggrid"):
            check_memory(f"{self.text} ({self.size} points)", self.size, 8,
                         "Give the grid fewer points")
        if self.law == "grid":
            first, last, count = self.arguments
            return np.linspace(first, last, int(count))
        if self.law == "loggrid":
            first, last, count = self.arguments
            return np.geomspace(first, last, int(count))
        if self.law == "values":
            return np.array(self.arguments)
        raise ValueError(f"{self.law} is drawn at random, not an axis")

    def draw(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` random values, SI, from ``rng``."""
        a, b = self.arguments
        if self.law == "uniform":
            return rng.uniform(a, b, count)
        if self.law == "normal":
            return rng.normal(a, b, count)
        raise ValueError(f"{self.law} is an axis, not drawn at random")


def _example(kind: QuantityKind) -> str:
    return kind.example.strip('"') if kind.dimension else "1.3"


def _usage(law: str, kind: QuantityKind) -> str:
    value = _example(kind)
    return {
        "uniform": f"uniform(low, high), e.g. uniform({value}, ...)",
        "normal": f"normal(mean, sd), e.g. normal({value}, ...)",
        "grid": f"grid(first, last, n), e.g. grid({value}, ..., 5)",
        "loggrid": f"loggrid(first, last, n), e.g. loggrid({value}, ..., 100)",
        "values": f"values(a, b, ...), e.g. values({value}, ...)",
    }[law]


def _arguments(text: str) -> list[str]:
    parts = [part.strip() for part in text.split(",")]
    return [] if parts == [""] else parts


def _quantity(argument: str, kind: QuantityKind, field: str, law: str, index: int) -> float:
    try:
        return parse_quantity(argument, kind.dimension, field)
    except ParameterError as exc:
        raise ParameterError(
            field, argument, f"argument {index + 1} of {law}(...): {exc.allowed}"
        ) from exc


def parse_spec(text: str, kind: QuantityKind, field: str) -> Variation:
    """Read a SPEC (see the module) whose values are of ``kind``, into SI.

    ParameterError(``field``) for an unknown law, a wrong number of arguments, an argument
    without its unit or of the wrong dimension, uniform's low not below its high, a normal's
    sd not positive, or a grid of fewer than 2 points.
    """
    laws = " | ".join(LAWS)
    if not isinstance(text, str):
        raise ParameterError(field, text, f"must be a string: {laws}")
    call = _CALL.match(text)
    if call is None:
        raise ParameterError(
            field, text, f"must be one of {laws} with its arguments in parentheses, "
            f"e.g. {_usage('uniform', kind)}",
        )
    law = call["law"]
    if law not in LAWS:
        raise ParameterError(
            field, text, f"{law!r} is not a law of variation; {suggest(law, list(LAWS))}"
        )
    arguments = _arguments(call["arguments"])
    counts = {"uniform": 2, "normal": 2, "grid": 3, "loggrid": 3}
    if (law in counts and len(arguments) != counts[law]) or (law == "values" and not arguments):
        wanted = f"{counts[law]} arguments" if law in counts else "at least one value"
        raise ParameterError(field, text, f"{law} takes {wanted}: {_usage(law, kind)}")
    if law in ("grid", "loggrid"):
        if not _WHOLE.match(arguments[2]) or int(arguments[2]) < 2:
            raise ParameterError(
                field, text, f"the number of points of a grid is a whole number >= 2, no unit: "
                f"{_usage(law, kind)}",
            )
        ends = [_quantity(a, kind, field, law, i) for i, a in enumerate(arguments[:2])]
        if law == "loggrid" and not (ends[0] > 0.0 and ends[1] > 0.0):
            raise ParameterError(
                field, text, f"both ends of a loggrid must be > 0: {_usage(law, kind)}"
            )
        return Variation(law, (*ends, float(int(arguments[2]))), text)
    values = tuple(_quantity(a, kind, field, law, i) for i, a in enumerate(arguments))
    if law == "uniform" and not values[0] < values[1]:
        raise ParameterError(
            field, text, f"uniform(low, high) needs low < high: {_usage(law, kind)}"
        )
    if law == "normal" and not values[1] > 0.0:
        raise ParameterError(
            field, text, f"the sd of normal(mean, sd) must be > 0: {_usage(law, kind)}"
        )
    return Variation(law, values, text)
