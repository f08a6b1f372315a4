"""What an optimization is asked: the freed NAMEs with their ranges, and the figures it aims at.

Written as ``phact optimize`` takes them, each value with its unit:

- ``--free NAME=LOW..HIGH``: a parameter field (``supply_pressure``, also
  ``actuator.supply_pressure``), a part's key (``valve.underlap``), the payload
  (``payload.mass``) or a gain of the impedance law (``control.force_gain``,
  ``control.stiffness``, ``control.damping``), between LOW and HIGH (``50 psi..150 psi``);
- ``--target FIGURE=VALUE``: a figure to reach (``natural_stiffness_centred=500 lbf/ft``);
- ``--minimize FIGURE`` / ``--maximize FIGURE``: a figure to make least or greatest (two of
  them ask for a Pareto front);
- ``--constraint "FIGURE<=VALUE"`` (or ``>=``): a bound a design must keep.

A FIGURE is a datasheet figure (:mod:`.figures`) or a freeable NAME. Every problem raises
ParameterError naming the option, the text and the fix.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass

from phact.errors import ParameterError
from phact.units import parse_quantity

__all__ = ["Bound", "Constraint", "Goal", "Range", "parse_constraint", "parse_free",
           "parse_target"]

_RANGE = re.compile(r"^(?P<low>.+?)\.\.(?P<high>.+)$")
_BOUND = re.compile(r"^(?P<figure>[^<>=]+?)\s*(?P<op><=|>=)\s*(?P<value>.+)$")


@dataclass(frozen=True)
class Range:
    """A freed NAME between ``low`` and ``high`` (SI ``unit``), as written in ``text``; searched
    in log where both are positive and span a decade or more."""

    name: str
    low: float
    high: float
    unit: str
    text: str

    @property
    def logarithmic(self) -> bool:
        """Whether the search is even in log (low > 0 and high >= 10 low)."""
        return self.low > 0.0 and self.high >= 10.0 * self.low

    def value(self, share: float) -> float:
        """The value at ``share`` of the way from low (0) to high (1), SI."""
        if self.logarithmic:
            return float(self.low * (self.high / self.low) ** share)
        return float(self.low + share * (self.high - self.low))


@dataclass(frozen=True)
class Goal:
    """A figure to reach (``kind`` "target", at ``value`` SI), or to make least or greatest
    (``kind`` "minimize" or "maximize", ``value`` None)."""

    figure: str
    kind: str
    value: float | None = None
    unit: str = ""


@dataclass(frozen=True)
class Bound:
    """``figure <= value`` (``upper``) or ``figure >= value``, SI ``unit``, as ``text``."""

    figure: str
    value: float
    upper: bool
    unit: str
    text: str

    def violation(self, reached: float) -> float:
        """How far ``reached`` lies beyond the bound, relative to it (<= 0: kept)."""
        scale = abs(self.value) if self.value != 0.0 else 1.0
        excess = reached - self.value if self.upper else self.value - reached
        return excess / scale


Constraint = Bound


def closest(name: str, known: list[str]) -> str:
    """A hint naming the known names closest to ``name``, or listing them all."""
    close = difflib.get_close_matches(name, known, n=3, cutoff=0.5)
    if close:
        return "did you mean " + " or ".join(repr(c) for c in close) + "?"
    return "known: " + ", ".join(known)


def parse_free(text: str, dimensions: dict[str, tuple[str, str]]) -> Range:
    """Read ``NAME=LOW..HIGH``; ``dimensions`` maps each freeable NAME to (its dimension, its
    SI unit).

    ParameterError("--free") for a text not of that form, an unknown NAME (naming the
    closest), a value without its unit or of another dimension, or LOW not below HIGH."""
    name, sep, span = str(text).partition("=")
    name, span = name.strip(), span.strip()
    example = '--free "supply_pressure=50 psi..150 psi"'
    if not sep or not name or not span:
        raise ParameterError("--free", text, f"must be NAME=LOW..HIGH with units, e.g. {example}")
    if name not in dimensions:
        raise ParameterError("--free", name, "is not a parameter field, part key, payload "
                             "field or controller gain to free; "
                             + closest(name, sorted(dimensions)))
    found = _RANGE.match(span)
    if found is None:
        raise ParameterError("--free", text, f"its range must be LOW..HIGH, e.g. {example}")
    dimension, unit = dimensions[name]
    low = parse_quantity(found["low"].strip(), dimension, f"--free {name} (LOW)")
    high = parse_quantity(found["high"].strip(), dimension, f"--free {name} (HIGH)")
    if not low < high:
        raise ParameterError("--free", text, f"LOW must be below HIGH ({low:.6g} >= "
                             f"{high:.6g} {unit}): give the range low to high")
    return Range(name, low, high, unit, str(text))


def parse_target(text: str, dimensions: dict[str, tuple[str, str]]) -> Goal:
    """Read ``FIGURE=VALUE``; ``dimensions`` maps each FIGURE to (its dimension, SI unit).
    ParameterError("--target") for the wrong form, an unknown figure or a bad value."""
    figure, sep, value = str(text).partition("=")
    figure, value = figure.strip(), value.strip()
    if not sep or not figure or not value:
        raise ParameterError("--target", text, "must be FIGURE=VALUE with its unit, e.g. "
                             '--target "natural_stiffness_centred=500 lbf/ft"')
    dimension, unit = figure_dimension(figure, dimensions, "--target")
    return Goal(figure, "target", parse_quantity(value, dimension, f"--target {figure}"), unit)


def parse_constraint(text: str, dimensions: dict[str, tuple[str, str]]) -> Bound:
    """Read ``FIGURE<=VALUE`` or ``FIGURE>=VALUE``. ParameterError("--constraint") for the
    wrong form, an unknown figure or a bad value."""
    found = _BOUND.match(str(text).strip())
    if found is None:
        raise ParameterError("--constraint", text, 'must be "FIGURE<=VALUE" or '
                             '"FIGURE>=VALUE" with its unit, e.g. --constraint '
                             '"air_consumption_at_rest<=1 g/s"')
    figure = found["figure"].strip()
    dimension, unit = figure_dimension(figure, dimensions, "--constraint")
    value = parse_quantity(found["value"].strip(), dimension, f"--constraint {figure}")
    return Bound(figure, value, found["op"] == "<=", unit, str(text))


def figure_dimension(figure: str, dimensions: dict[str, tuple[str, str]],
                     option: str) -> tuple[str, str]:
    """(dimension, SI unit) of ``figure``; ParameterError(``option``) naming the closest if
    unknown."""
    if figure not in dimensions:
        raise ParameterError(option, figure, "is not a datasheet figure or parameter; "
                             + closest(figure, sorted(dimensions)))
    return dimensions[figure]
