"""One home for checking the numbers a user gives: finite, positive, non-negative, in a range.

Every check raises :class:`~phact.errors.ParameterError` naming the field, the value given and
what is allowed (``allowed`` is the caller's own words: "must be a positive area, e.g. ..."),
and returns the value as a float, so a constructor reads ``self.mass = positive(...)``-style
checks top to bottom. :func:`relabelled` re-raises a deeper error under the key a user wrote.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from phact.errors import ParameterError, ScenarioError

__all__ = [
    "finite",
    "finite_values",
    "first_not_increasing",
    "non_negative",
    "positive",
    "positive_values",
    "relabelled",
    "whole_number",
    "within",
]

_UNSET = object()


def _number(field: str, value: object, allowed: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(field, value, allowed)
    number = float(value)
    if not math.isfinite(number):
        raise ParameterError(field, value, allowed)
    return number


def finite(field: str, value: object, allowed: str = "must be a finite number") -> float:
    """``value`` as a float, or ParameterError(field) if it is not a finite number."""
    return _number(field, value, allowed)


def positive(field: str, value: object, allowed: str) -> float:
    """``value`` as a float if it is finite and > 0, else ParameterError(field, allowed)."""
    number = _number(field, value, allowed)
    if number <= 0.0:
        raise ParameterError(field, value, allowed)
    return number


def non_negative(field: str, value: object, allowed: str) -> float:
    """``value`` as a float if it is finite and >= 0, else ParameterError(field, allowed)."""
    number = _number(field, value, allowed)
    if number < 0.0:
        raise ParameterError(field, value, allowed)
    return number


def within(
    field: str,
    value: object,
    low: float,
    high: float,
    allowed: str,
    *,
    include_low: bool = True,
    include_high: bool = True,
) -> float:
    """``value`` as a float if it lies in [low, high] (ends as given), else ParameterError."""
    number = _number(field, value, allowed)
    above = number >= low if include_low else number > low
    below = number <= high if include_high else number < high
    if not (above and below):
        raise ParameterError(field, value, allowed)
    return number


def whole_number(field: str, value: object, minimum: int, allowed: str) -> int:
    """``value`` as an int if it is a whole number >= ``minimum`` (not a bool), else
    ParameterError(field, allowed)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ParameterError(field, value, allowed)
    return int(value)


def positive_values(field: str, values: object, allowed: str) -> np.ndarray:
    """``values`` (a number or an array) as a float array if every element is finite and > 0,
    else ParameterError naming the first bad element, ``field[i]`` (``field`` for a number)."""
    array = np.asarray(values, dtype=float)
    bad = ~(np.isfinite(array) & (array > 0.0))
    if np.any(bad):
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        name = f"{field}[{', '.join(map(str, index))}]" if array.ndim else field
        raise ParameterError(name, float(array[index]), allowed)
    return array


def finite_values(field: str, values: object, allowed: str) -> np.ndarray:
    """``values`` (a number or an array) as a float array if every element is finite, else
    ParameterError(field, values, allowed)."""
    array = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(array)):
        raise ParameterError(field, values, allowed)
    return array


def first_not_increasing(values: np.ndarray) -> int | None:
    """The index of the first of ``values`` not greater than the one before it, or None where
    they increase strictly (sample times, say): the caller words the error for its own data."""
    steps = np.flatnonzero(np.diff(values) <= 0.0)
    return int(steps[0]) + 1 if steps.size else None


@contextmanager
def relabelled(key: str, given: object = _UNSET, note: str = "") -> Iterator[None]:
    """Re-raise any ParameterError inside the block as a ScenarioError under ``key``.

    ``given`` is the value as the user wrote it ("-1 kg"), shown instead of the SI value the
    deeper check saw; ``note`` is appended to what is allowed. An error already naming
    ``key`` passes through unchanged.
    """
    try:
        yield
    except ParameterError as exc:
        if isinstance(exc, ScenarioError) and exc.field == key and not note:
            raise
        value = exc.value if given is _UNSET else given
        raise ScenarioError(key, value, exc.allowed + note) from exc
