"""A pulse: ``offset + amplitude`` from ``start`` for ``width`` seconds, ``offset`` otherwise."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.signals.base import AMPLITUDE, OFFSET, START, Signal, check_timing
from phact.units import TIME
from phact.validation import finite, positive

__all__ = ["Pulse"]


@njit(error_model="numpy", cache=True, inline="always")
def pulse_value(t: float, parameters: tuple) -> float:
    amplitude, offset, start, width = parameters
    return offset + (amplitude if start <= t < start + width else 0.0)


@njit(error_model="numpy", cache=True, inline="always")
def pulse_edges(t: float, parameters: tuple) -> float:
    # Positive before the pulse, negative during it, positive after: a sign change per edge.
    start, width = parameters[2], parameters[3]
    return (t - start) * (t - start - width)


@dataclass(frozen=True)
class Pulse(Signal):
    """``offset + amplitude`` from ``start`` for ``width`` seconds, ``offset`` otherwise.

    Values are in the unit of what the signal drives (A for a current, m for a position
    command, N for a force command).

    Attributes
    ----------
    amplitude : float
        The pulse's height above the offset.
    start : float
        When it starts, s, >= 0.
    width : float
        How long it lasts, s, > 0.
    offset : float
        The value before and after it (default 0).
    """

    amplitude: float
    start: float
    width: float
    offset: float = 0.0

    KIND = "pulse"
    KEYS = (AMPLITUDE, START, Key("width", TIME, "how long it lasts"), OFFSET)
    PACKED = ("amplitude", "offset", "start", "width")
    value = pulse_value
    switch = pulse_edges

    def __post_init__(self) -> None:
        check_timing(self, "amplitude", "offset")
        finite("width", self.width)
        positive("width", self.width, "a pulse must last a positive time")
