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
        if not math.isfinite(self.gain) or self.gain <= 0.0:
            raise ParameterError(
                "control.gain",
                self.gain,
                "must be a positive position gain in A/m (e.g. \"28 mA/ft\"); a negative gain "
                "is positive feedback and drives the ram into an end stop",
            )

    @classmethod
    def from_dimensionless(
        cls, signal: Signal, kx: float, reference_position: float, reference_current: float
    ) -> PositionFeedback:
        """Build from k_x = K_a K_x x*/I* (eq. 3.32), with x* (m) and I* (A)."""
        if not math.isfinite(kx) or kx <= 0.0:
            raise ParameterError("control.kx", kx, "must be a positive dimensionless gain")
        return cls(signal=signal, gain=kx * reference_current / reference_position)

    def parameters(self) -> np.ndarray:
        """Packed [gain] for the compiled kernel."""
        return np.array([self.gain])

    def initial_state(self) -> np.ndarray:
        """No states of its own."""
        return np.zeros(0)
