"""A step: ``offset`` until ``start``, then ``offset + amplitude``."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.signals.base import AMPLITUDE, OFFSET, START, Signal, check_timing

__all__ = ["Step", "starts"]


@njit(error_model="numpy", cache=True, inline="always")
def step_value(t: float, parameters: tuple) -> float:
    amplitude, offset, start = parameters
    return offset + (amplitude if t >= start else 0.0)


@njit(error_model="numpy", cache=True, inline="always")
def starts(t: float, parameters: tuple) -> float:
    """Changes sign at the start time, packed third."""
    return t - parameters[2]


@dataclass(frozen=True)
class Step(Signal):
    """``offset`` until ``start`` (s), then ``offset + amplitude``.

    Values are in the unit of what the signal drives.

    Attributes
    ----------
    amplitude : float
        The size of the step.
    start : float
        When it steps, s, >= 0 (default 0).
    offset : float
        The value before the step, added after it (default 0).
    """

    amplitude: float
    start: float = 0.0
    offset: float = 0.0

    KIND = "step"
    KEYS = (AMPLITUDE, START, OFFSET)
    PACKED = ("amplitude", "offset", "start")
    value = step_value
    switch = starts

    def __post_init__(self) -> None:
        check_timing(self, "amplitude", "offset")
