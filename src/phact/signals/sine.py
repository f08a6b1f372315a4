"""A sine from ``start``: ``offset + amplitude sin(2 pi f (t - start) + phase)``."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.signals.base import AMPLITUDE, OFFSET, START, Signal, check_timing
from phact.units import ANGLE, FREQUENCY
from phact.validation import finite, positive

__all__ = ["Sine"]


@njit(error_model="numpy", cache=True, inline="always")
def sine_value(t: float, parameters: tuple) -> float:
    amplitude, offset, frequency, phase, start = parameters
    if t < start:
        return offset
    return offset + amplitude * math.sin(2.0 * math.pi * frequency * (t - start) + phase)


@njit(error_model="numpy", cache=True, inline="always")
def sine_starts(t: float, parameters: tuple) -> float:
    return t - parameters[4]


@dataclass(frozen=True)
class Sine(Signal):
    """``offset + amplitude sin(2 pi f (t - start) + phase)`` from ``start`` (frequency in Hz).

    Before ``start`` it is ``offset``. Values are in the unit of what the signal drives.

    Attributes
    ----------
    amplitude : float
        The sine's amplitude.
    frequency : float
        f, Hz.
    phase : float
        The phase at the start, rad (default 0).
    offset : float
        Added throughout (default 0).
    start : float
        When the sine starts, s, >= 0 (default 0).
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    start: float = 0.0

    KIND = "sine"
    KEYS = (
        AMPLITUDE,
        Key("frequency", FREQUENCY, "frequency f"),
        Key("phase", ANGLE, "phase at the start", 0.0),
        OFFSET,
        START,
    )
    PACKED = ("amplitude", "offset", "frequency", "phase", "start")
    value = sine_value
    switch = sine_starts

    def __post_init__(self) -> None:
        check_timing(self, "amplitude", "phase", "offset")
        finite("frequency", self.frequency)
        positive("frequency", self.frequency, "must be a positive frequency")
