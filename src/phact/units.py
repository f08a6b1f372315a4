"""One pint unit registry, and the parsing of unit strings into SI floats for all of phact."""

from __future__ import annotations

import math
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from phact.errors import ParameterError


def _pint() -> ModuleType:
    """pint, imported as if Dask were not installed (unless something imported Dask first):
    pint's support for quantities in Dask arrays imports Dask, its HTML widgets and psutil,
    about a tenth of what a command spends before printing, and phact never puts quantities
    in Dask arrays (a sweep's Dask cluster handles plain floats)."""
    if "dask" in sys.modules:
        import pint

        return pint
    # importlib.util.find_spec then finds no Dask (None is the import system's "not here",
    # which typeshed's dict[str, ModuleType] does not spell).
    sys.modules["dask"] = None  # type: ignore[assignment]
    try:
        import pint
    finally:
        del sys.modules["dask"]
    return pint


if TYPE_CHECKING:  # pint's own types for the checker; at run time, _pint()'s import
    import pint
else:
    pint = _pint()

__all__ = [
    "ANGLE",
    "CURRENT",
    "DAMPING",
    "DIMENSION_EXAMPLES",
    "FORCE",
    "FORCE_GAIN",
    "FREQUENCY",
    "LENGTH",
    "MASS",
    "MAX_UNIT_CHARACTERS",
    "MAX_UNIT_NESTING",
    "MAX_UNIT_POWER",
    "POSITION_GAIN",
    "PRESSURE",
    "RATIO",
    "STIFFNESS",
    "TIME",
    "VELOCITY",
    "VELOCITY_GAIN",
    "Quantity",
    "QuantityKind",
    "check_unit_text",
    "convert",
    "describe_dimension",
    "format_si",
    "parse_quantity",
    "pretty_unit",
    "si_unit",
    "unit_quantity",
    "ureg",
]



def _registry() -> pint.UnitRegistry:
    """pint's default units, their parse cached on disk beside the compiled kernels
    (``$PHACT_CACHE_DIR/pint``, else ``~/.cache/phact/pint``): parsing pint's definitions
    file is most of what a command spends before it prints. Any fault with the cache (a
    folder that cannot be written, a damaged file) parses afresh instead."""
    folder = Path(os.environ.get("PHACT_CACHE_DIR") or Path.home() / ".cache" / "phact") / "pint"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=False, cache_folder=folder)
    except Exception:  # the cache only saves time; parsing always works
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=False)


#: The single unit registry of phact; every unit string goes through it.
ureg: pint.UnitRegistry = _registry()
# The thesis writes pressures as "psia" (absolute) and differences as "psid"; both are psi.
ureg.define("psia = pound_force_per_square_inch")
ureg.define("psid = pound_force_per_square_inch")
# The thesis writes pound mass as "lb_m"; pint's "lb" is already the pound mass.
ureg.define("@alias pound = lbm = lb_m")
ureg.define("@alias pound_force = lb_f")

Quantity = ureg.Quantity

# A number, then (optionally) a unit. The number is parsed apart from the unit so that
# offset units ("60 degF") are never multiplied, which pint refuses.
_NUMBER_UNIT = re.compile(
    r"^\s*(?P<number>[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity))"
    r"\s*(?P<unit>.*?)\s*$",
    re.IGNORECASE,
)

MAX_UNIT_CHARACTERS = 80
"""Longest unit expression read (``ft**5/(lbf*s)`` is 13): pint's parser is not for essays."""
MAX_UNIT_NESTING = 6
"""Deepest parentheses in a unit expression (``mA/(ft/s)`` is 1)."""
MAX_UNIT_POWER = 1000
"""Largest power any unit or number of an expression is raised to, through every enclosing
parenthesis (``(km/m)**400`` is 400). pint raises whole numbers to whole powers exactly, so
``(m/m)**(9**9**9)`` would compute a number of 370 million digits for hours."""

_UNIT_TOKEN = re.compile(
    r"\s+|(?P<number>(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)|(?P<power>\*\*|\^)"
    r"|(?P<name>[^\W\d]\w*)|(?P<symbol>[°%‰])|(?P<operator>[*/+\-()])"
)


def _unit_tokens(unit: str) -> list[tuple[str, str]] | str:
    """(kind, text) of each token of ``unit`` (no spaces), or why it is not a unit expression."""
    tokens, at = [], 0
    while at < len(unit):
        found = _UNIT_TOKEN.match(unit, at)
        if found is None:
            return f"the character {unit[at]!r} is not part of one"
        if found.lastgroup is not None:
            tokens.append((found.lastgroup, found.group()))
        at = found.end()
    return tokens


def _exponent(tokens: list[tuple[str, str]], at: int) -> tuple[float, int] | str:
    """The exponent after a power at ``tokens[at - 1]``: a number, signed, or a fraction of two
    numbers, in parentheses or not; (its value, the index after it), or why not."""
    wanted = "an exponent must be a plain number: 2, -1, 0.5 or (1/2)"
    inside = at < len(tokens) and tokens[at][1] == "("
    index = at + 1 if inside else at
    sign = 1.0
    if index < len(tokens) and tokens[index][1] in "+-":
        sign, index = (-1.0 if tokens[index][1] == "-" else 1.0), index + 1
    if index >= len(tokens) or tokens[index][0] != "number":
        return wanted
    value, index = sign * float(tokens[index][1]), index + 1
    if inside and index + 1 < len(tokens) and tokens[index][1] == "/" \
            and tokens[index + 1][0] == "number":
        value, index = value / (float(tokens[index + 1][1]) or math.nan), index + 2
    if inside:
        if index >= len(tokens) or tokens[index][1] != ")":
            return wanted
        index += 1
    if index < len(tokens) and tokens[index][0] == "power":
        return "a power of a power, such as 9**9**9"
    return value, index


def check_unit_text(unit: str) -> str | None:
    """Why the unit expression ``unit`` is refused before pint reads it (a phrase: "a power
    of a power, such as 9**9**9"), or None if pint may.

    Its length (at most :data:`MAX_UNIT_CHARACTERS`), its parentheses (nested at most
    :data:`MAX_UNIT_NESTING` deep), and its powers: each a plain number, no power of a power,
    no unit or number raised past :data:`MAX_UNIT_POWER` through its parentheses. Whatever
    passes is read by pint in well under a second; what pint then refuses is its own error.
    """
    if len(unit) > MAX_UNIT_CHARACTERS:
        return f"{len(unit)} characters, more than {MAX_UNIT_CHARACTERS}"
    tokens = _unit_tokens(unit)
    if isinstance(tokens, str):
        return tokens
    open_at: list[int] = []  # the index of each enclosing "(" not yet closed
    groups: dict[int, int] = {}  # "(" index -> its ")" index
    for index, (_, text) in enumerate(tokens):
        if text == "(":
            open_at.append(index)
            if len(open_at) > MAX_UNIT_NESTING:
                return f"parentheses nested deeper than {MAX_UNIT_NESTING}"
        elif text == ")" and open_at:
            groups[open_at.pop()] = index
    powers: list[tuple[int, int, float]] = []  # (first, last token index raised, power)
    index = 0
    while index < len(tokens):
        if tokens[index][0] != "power":
            index += 1
            continue
        exponent = _exponent(tokens, index + 1)
        if isinstance(exponent, str):
            return exponent
        value, after = exponent
        if not abs(value) <= MAX_UNIT_POWER:
            return f"a power of {value:g}, past {MAX_UNIT_POWER}"
        before = index - 1
        first = next((start for start, stop in groups.items() if stop == before), before)
        powers.append((first, before, value))
        index = after
    for first, last, value in powers:
        total = abs(value)
        for other_first, other_last, other in powers:
            if other_first < first and last <= other_last:
                total *= abs(other)
        if total > MAX_UNIT_POWER:
            return f"a power of {total:g} through its parentheses, past {MAX_UNIT_POWER}"
    return None


def unit_quantity(unit: str, field: str, given: object = None) -> pint.Quantity:
    """``1 unit`` as a pint Quantity, the unit checked first (:func:`check_unit_text`):
    ParameterError naming ``field`` and ``given`` (default: the unit) if it is refused.
    pint's own errors (an unknown unit, bad syntax) pass to the caller."""
    why = check_unit_text(unit)
    if why is not None:
        raise ParameterError(field, unit if given is None else given,
                             f"is not a unit expression phact reads ({why}); write a unit "
                             'such as "psi" or "lbf*s/ft"')
    return ureg.Quantity(1.0, unit)


#: Examples shown in error messages, by pint dimensionality string.
DIMENSION_EXAMPLES: dict[str, str] = {
    "": 'a dimensionless number such as "0.65"',
    "[length]": 'a length such as "5.0 in"',
    "[length]**2": 'an area such as "1.1 in**2"',
    "[length]**3": 'a volume such as "6.0 in**3"',
    "[mass]": 'a mass such as "1.6 lb"',
    "[mass]/[time]": 'a viscous damping such as "14 lbf*s/ft"',
    "[length]**3/([time]*[pressure])": 'a leakage coefficient such as "2.0e-7 ft**5/(lbf*s)"',
    "[pressure]": 'an absolute pressure such as "125 psi"',
    "[temperature]": 'an absolute temperature such as "520 degR"',
    "[length]**2/([time]**2*[temperature])": 'a gas constant such as "1716 ft*lbf/(slug*degR)"',
    "[mass]/[length]**3": 'a density such as "1.836 slug/ft**3"',
    "[current]": 'a current such as "10 mA"',
    "[time]": 'a time such as "8 ms"',
    "[force]": 'a force such as "6.0 lbf"',
    "[current]/[length]": 'a gain such as "28 mA/ft"',
}


@dataclass(frozen=True)
class QuantityKind:
    """How a value of one kind is written: its pint dimension and an example, for messages."""

    dimension: str
    """pint dimensionality ("[length]/[time]"); "" for a dimensionless number."""
    description: str
    """In words, with an example: 'a velocity such as "0 in/s"'."""

    @property
    def example(self) -> str:
        """The example alone: '"0 in/s"'."""
        return self.description.split(" such as ")[-1]


TIME = QuantityKind("[time]", 'a time such as "0.3 s" or "20 us"')
LENGTH = QuantityKind("[length]", 'a length such as "1 in" or "25 mm"')
VELOCITY = QuantityKind("[length]/[time]", 'a velocity such as "0 in/s"')
PRESSURE = QuantityKind("[pressure]", 'an absolute pressure such as "100 psi"')
MASS = QuantityKind("[mass]", 'a mass such as "0.32 slug"')
DAMPING = QuantityKind("[mass]/[time]", 'a viscous damping such as "5 lbf*s/ft"')
FORCE = QuantityKind("[force]", 'a force such as "0 lbf"')
STIFFNESS = QuantityKind("[force]/[length]", 'a stiffness such as "300 lbf/ft"')
CURRENT = QuantityKind("[current]", 'a current such as "10 mA"')
FREQUENCY = QuantityKind("1/[time]", 'a frequency such as "5 Hz"')
ANGLE = QuantityKind("", 'an angle such as "0 deg" or "1.57 rad" (a bare number is radians)')
POSITION_GAIN = QuantityKind("[current]/[length]", 'a position gain such as "28 mA/ft"')
VELOCITY_GAIN = QuantityKind(
    "[current]*[time]/[length]", 'a velocity gain such as "0.5 mA/(ft/s)"'
)
FORCE_GAIN = QuantityKind("[current]/[force]", 'a force gain such as "0.1 mA/lbf"')
RATIO = QuantityKind("", "a dimensionless number such as 1.3")


def _dimensionality(dimension: str) -> pint.util.UnitsContainer:
    """Return pint's dimensionality for a dimension string ("" means dimensionless)."""
    if dimension.strip() == "":
        return ureg.Quantity(1.0).dimensionality
    return ureg.get_dimensionality(dimension)


def describe_dimension(dimension: str) -> str:
    """Say in words what a value of ``dimension`` looks like, for error messages."""
    if dimension in DIMENSION_EXAMPLES:
        return DIMENSION_EXAMPLES[dimension]
    want = _dimensionality(dimension)
    for key, text in DIMENSION_EXAMPLES.items():
        if _dimensionality(key) == want:
            return text
    return f"a quantity of dimension {dimension}"


def parse_quantity(text: str | float | int, dimension: str, field: str) -> float:
    """Parse ``text`` ("125 psi", "60 degF", "1716 ft*lbf/(slug*degR)") into its SI magnitude.

    ``dimension`` is a pint dimensionality string such as ``"[pressure]"`` or ``"[length]**2"``,
    or ``""`` for a dimensionless field. A bare number (int, float or a numeric string) is
    accepted only for dimensionless fields. The result is in SI base units (m, kg, s, K, A, Pa,
    N ...); temperatures are absolute kelvin.

    Raises :class:`ParameterError` naming ``field`` for unparsable text, an unknown unit, a
    wrong dimension or a value that is not finite; never a pint exception.
    """
    expected = describe_dimension(dimension)
    dimensionless = dimension.strip() == ""
    if isinstance(text, bool) or not isinstance(text, str | int | float):
        raise ParameterError(field, text, f"must be {expected}")
    if isinstance(text, int | float):
        if not dimensionless:
            raise ParameterError(
                field, text, f"a bare number needs a unit here: must be {expected}"
            )
        value = float(text)
        if not math.isfinite(value):
            raise ParameterError(field, text, f"is not finite; must be {expected}")
        return value

    if len(text) > MAX_UNIT_CHARACTERS + 40:
        raise ParameterError(field, text, f"is {len(text)} characters long; must be {expected}")
    match = _NUMBER_UNIT.match(text)
    if match is None:
        raise ParameterError(
            field, text, f"cannot be read as a number and a unit; must be {expected}"
        )
    number = float(match.group("number"))
    unit = match.group("unit")
    if not math.isfinite(number):
        raise ParameterError(field, text, f"is not finite; must be {expected}")
    if unit == "":
        if dimensionless:
            return number
        raise ParameterError(field, text, f"has no unit; must be {expected}")
    if re.search(r"\bpsig\b", unit, re.IGNORECASE):
        raise ParameterError(
            field, text, f"gauge pressures are not accepted; must be {expected} (or psia)"
        )
    why = check_unit_text(unit)
    if why is not None:
        raise ParameterError(
            field, text, f"is not a unit expression phact reads ({why}); must be {expected}"
        )
    try:
        quantity = ureg.Quantity(number, unit)
        if quantity.dimensionality != _dimensionality(dimension):
            raise ParameterError(
                field,
                text,
                f"has dimension {quantity.dimensionality or 'dimensionless'}; must be {expected}",
            )
        value = float(quantity.to_base_units().magnitude)
    except ParameterError:
        raise
    except pint.errors.UndefinedUnitError as exc:
        raise ParameterError(field, text, f"unknown unit {unit!r}; must be {expected}") from exc
    except Exception as exc:  # pint raises many kinds for malformed unit text
        raise ParameterError(
            field, text, f"cannot read the unit {unit!r} ({exc}); must be {expected}"
        ) from exc
    if not math.isfinite(value):
        raise ParameterError(field, text, f"is not finite; must be {expected}")
    return value


_SI_NAMED = {
    "": "",
    "1/[time]": "Hz",
    "[mass]/[time]": "N*s/m",
    "[force]/[length]": "N/m",
}
_SI_BASE = {
    "[length]": "m", "[mass]": "kg", "[time]": "s", "[current]": "A", "[temperature]": "K",
    "[pressure]": "Pa", "[force]": "N",
}


def si_unit(dimension: str) -> str:
    """The SI unit phact's values of ``dimension`` are in, as a unit string: ``"Pa"`` for
    ``"[pressure]"``, ``"A/m"`` for ``"[current]/[length]"``, ``"N*s/m"`` for a damping,
    ``"Hz"`` for ``"1/[time]"``, ``""`` dimensionless. A number in SI followed by it parses
    back to the same number."""
    if dimension.strip() in _SI_NAMED:
        return _SI_NAMED[dimension.strip()]
    return re.sub(r"\[\w+\]", lambda found: _SI_BASE[found[0]], dimension)


def convert(value_si: float, si_unit: str, to_unit: str) -> float:
    """Convert ``value_si`` given in ``si_unit`` (e.g. "Pa") to ``to_unit`` (e.g. "lbf/ft**2").

    Parameters
    ----------
    value_si : float
        The value, in ``si_unit``.
    si_unit : str
        Its unit, as pint reads it; "" for dimensionless.
    to_unit : str
        The unit to convert to; "" for dimensionless.

    Returns
    -------
    float
        The value in ``to_unit``.

    Raises
    ------
    ParameterError
        If the units are unknown or of different dimensions.
    """
    try:
        quantity = ureg.Quantity(float(value_si), si_unit or "dimensionless")
        return float(quantity.to(to_unit or "dimensionless").magnitude)
    except Exception as exc:  # pint raises many kinds for unknown or mismatched units
        raise ParameterError("unit", to_unit, f"cannot convert from {si_unit!r} ({exc})") from exc


def format_si(value: float, si_unit: str, digits: int = 4) -> str:
    """Format an SI value with its unit, ``digits`` significant figures: ``"1.241e+05 Pa"``."""
    number = f"{value:.{digits}g}"
    return f"{number} {si_unit}".strip()


def pretty_unit(unit: str) -> str:
    """A pint unit string for people: ``lbf*s/ft**2`` -> ``lbf·s/ft²``; "1" -> "–"."""
    if unit in ("", "1"):
        return "–"
    return unit.replace("**2", "²").replace("**3", "³").replace("**5", "⁵").replace("*", "·")
