"""Open loop: the servo current is the input signal itself (Sections 3.3.5.2-3.3.5.3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.signals import Signal


@njit(error_model="numpy", cache=True, inline="always")
def _current_is_command(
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
    return command


@njit(error_model="numpy", cache=True, inline="always")
def _stateless(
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
    dy: np.ndarray,
) -> None:
    return None


@dataclass(frozen=True)
class OpenLoop:
    """Drive the servovalve with the current ``signal`` (A)."""

    signal: Signal

    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    COMMAND_UNIT: ClassVar[str] = "A"
    current: ClassVar = _current_is_command
    derivatives: ClassVar = _stateless

    @property
    def loop_gains(self) -> None:
        """No feedback loop (see PositionVelocityForceFeedback.loop_gains)."""
        return None

    def parameters(self) -> np.ndarray:
        """No parameters of its own."""
        return np.zeros(0)

    def initial_state(self) -> np.ndarray:
        """No states of its own."""
        return np.zeros(0)
