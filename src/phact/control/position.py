"""Proportional position feedback, I = K_a K_x (x_set - x) (eq. 3.32, Section 3.3.5.4)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.control.open_loop import _stateless
from phact.errors import ParameterError
from phact.signals import Signal


@njit(error_model="numpy", cache=True, inline="always")
def _position_error_current(
    t: float,
    command: float,
    x: float,
    v: float,
    sensor_force: float,
    pressure_left: float,
    pressure_right: float,
    y: np.ndarray,
    offset: int,
    p: np.ndarray,
    at: int,
) -> float:
    return p[at] * (command - x)


def check_position_gain(field: str, gain: float, unit: str) -> None:
    """Raise ParameterError naming ``field`` unless ``gain`` (given ``unit``) is finite and > 0.

    Shared by every controller with a position loop: a negative position gain is positive
    feedback, a zero one no loop at all.
    """
    if not math.isfinite(gain) or gain <= 0.0:
        raise ParameterError(
            field,
            gain,
            f"must be a positive position gain {unit}; a negative gain is positive feedback "
            "and drives the ram into an end stop",
        )


def check_non_negative(field: str, value: float, unit: str, why: str) -> None:
    """Raise ParameterError naming ``field`` unless ``value`` (given ``unit``) is finite and
    >= 0; ``why`` says what a negative one would do. For the loops that may be left open."""
    if not math.isfinite(value) or value < 0.0:
        raise ParameterError(field, value, f"must be a finite value >= 0 {unit}; {why}")


def dimensional_gain(gain: float, reference_measurement: float, reference_current: float) -> float:
    """K_a K = k I*/m*: a dimensionless gain of eq. 3.32/B.3 made dimensional, SI.

    ``reference_measurement`` m* is the reference of what the loop measures (x* in m, v* in
    m/s, A_p P* in N) and ``reference_current`` I* is in A; the result is in A per unit of the
    measurement. The inverse is ``phact.parameters.reference.dimensionless_*_gain``.
    """
    return gain * reference_current / reference_measurement


@dataclass(frozen=True)
class PositionFeedback:
    """Servo current proportional to the position error: ``gain`` A/m times (x_set - x).

    ``signal`` is the command position x_set (m). The thesis's dimensionless gain is
    k_x = K_a K_x x*/I* (eq. 3.32); build from it with ``from_dimensionless``, read it back
    with ``phact.parameters.reference.dimensionless_position_gain``.
    """

    signal: Signal
    gain: float

    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    COMMAND_UNIT: ClassVar[str] = "m"
    current: ClassVar = _position_error_current
    derivatives: ClassVar = _stateless

    def __post_init__(self) -> None:
        check_position_gain("control.gain", self.gain, 'in A/m (e.g. "28 mA/ft")')

    @classmethod
    def from_dimensionless(
        cls, signal: Signal, kx: float, reference_position: float, reference_current: float
    ) -> PositionFeedback:
        """Build from k_x = K_a K_x x*/I* (eq. 3.32), with x* (m) and I* (A)."""
        check_position_gain("control.kx", kx, "(dimensionless k_x = K_a K_x x*/I*)")
        return cls(signal=signal, gain=dimensional_gain(kx, reference_position, reference_current))

    @property
    def loop_gains(self) -> tuple[float, float, float]:
        """(K_aK_x, K_aK_v, K_aK_F) of eq. B.1, SI: this law's position loop alone."""
        return (self.gain, 0.0, 0.0)

    def parameters(self) -> np.ndarray:
        """Packed [gain] for the compiled kernel."""
        return np.array([self.gain])

    def initial_state(self) -> np.ndarray:
        """No states of its own."""
        return np.zeros(0)
