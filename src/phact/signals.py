"""Input signals (servo current or command position) as small compiled functions of time.

Each signal is a frozen dataclass holding SI values, a ``parameters()`` array that the
compiled system reads, a ``value`` kernel ``value(t, p, at) -> float`` that reads its
values from ``p[at:]``, and a ``switch`` kernel of the same shape whose sign changes where the
signal jumps, so that the integrators can place a step boundary on each jump. A signal's unit
is given by what it drives: amperes for an open-loop current, metres for a position command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.errors import ParameterError


@njit(error_model="numpy", cache=True, inline="always")
def _step_value(t: float, p: np.ndarray, at: int) -> float:
    return p[at + 1] + (p[at] if t >= p[at + 2] else 0.0)


@njit(error_model="numpy", cache=True, inline="always")
def _pulse_value(t: float, p: np.ndarray, at: int) -> float:
    start = p[at + 2]
    return p[at + 1] + (p[at] if start <= t < start + p[at + 3] else 0.0)


@njit(error_model="numpy", cache=True, inline="always")
def _starts(t: float, p: np.ndarray, at: int) -> float:
    return t - p[at + 2]


@njit(error_model="numpy", cache=True, inline="always")
def _pulse_edges(t: float, p: np.ndarray, at: int) -> float:
    # Positive before the pulse, negative during it, positive after: a sign change per edge.
    start = p[at + 2]
    return (t - start) * (t - start - p[at + 3])


@njit(error_model="numpy", cache=True, inline="always")
def _sine_starts(t: float, p: np.ndarray, at: int) -> float:
    return t - p[at + 4]


@njit(error_model="numpy", cache=True, inline="always")
def _sine_value(t: float, p: np.ndarray, at: int) -> float:
    if t < p[at + 4]:
        return p[at + 1]
    return p[at + 1] + p[at] * math.sin(2.0 * math.pi * p[at + 2] * (t - p[at + 4]) + p[at + 3])


def _require_finite(field: str, value: float) -> None:
    if not math.isfinite(value):
        raise ParameterError(field, value, "must be a finite number")


def _require_non_negative(field: str, value: float) -> None:
    _require_finite(field, value)
    if value < 0.0:
        raise ParameterError(field, value, "must not be negative")


@dataclass(frozen=True)
class Step:
    """``offset`` until ``start`` (s), then ``offset + amplitude``."""

    amplitude: float
    start: float = 0.0
    offset: float = 0.0
    value: ClassVar = _step_value
    switch: ClassVar = _starts

    def __post_init__(self) -> None:
        _require_finite("amplitude", self.amplitude)
        _require_finite("offset", self.offset)
        _require_non_negative("start", self.start)

    def parameters(self) -> np.ndarray:
        """Packed values for the compiled kernel."""
        return np.array([self.amplitude, self.offset, self.start])

    def __call__(self, t: float) -> float:
        return float(_step_value.py_func(t, self.parameters(), 0))


@dataclass(frozen=True)
class Pulse:
    """``offset + amplitude`` from ``start`` for ``width`` seconds, ``offset`` otherwise."""

    amplitude: float
    start: float
    width: float
    offset: float = 0.0
    value: ClassVar = _pulse_value
    switch: ClassVar = _pulse_edges

    def __post_init__(self) -> None:
        _require_finite("amplitude", self.amplitude)
        _require_finite("offset", self.offset)
        _require_non_negative("start", self.start)
        _require_finite("width", self.width)
        if self.width <= 0.0:
            raise ParameterError("width", self.width, "a pulse must last a positive time")

    def parameters(self) -> np.ndarray:
        """Packed values for the compiled kernel."""
        return np.array([self.amplitude, self.offset, self.start, self.width])

    def __call__(self, t: float) -> float:
        return float(_pulse_value.py_func(t, self.parameters(), 0))


@dataclass(frozen=True)
class Sine:
    """``offset + amplitude sin(2 pi f (t - start) + phase)`` from ``start`` (frequency in Hz)."""

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    start: float = 0.0
    value: ClassVar = _sine_value
    switch: ClassVar = _sine_starts

    def __post_init__(self) -> None:
        _require_finite("amplitude", self.amplitude)
        _require_finite("phase", self.phase)
        _require_finite("offset", self.offset)
        _require_non_negative("start", self.start)
        _require_finite("frequency", self.frequency)
        if self.frequency <= 0.0:
            raise ParameterError("frequency", self.frequency, "must be a positive frequency")

    def parameters(self) -> np.ndarray:
        """Packed values for the compiled kernel."""
        return np.array([self.amplitude, self.offset, self.frequency, self.phase, self.start])

    def __call__(self, t: float) -> float:
        return float(_sine_value.py_func(t, self.parameters(), 0))


Signal = Step | Pulse | Sine
