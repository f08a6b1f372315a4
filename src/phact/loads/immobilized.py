"""The ram clamped in place: the force-response test of Section 3.3.5.2 (Fig. 3-12)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit


@njit(error_model="numpy", cache=True, inline="always")
def _no_mass(p: np.ndarray, at: int) -> float:
    return 0.0


@njit(error_model="numpy", cache=True, inline="always")
def _no_force(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int
) -> float:
    return 0.0


@njit(error_model="numpy", cache=True, inline="always")
def _no_states(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int, dy: np.ndarray
) -> None:
    return None


@dataclass(frozen=True)
class Immobilized:
    """A fixture holding the ram at its initial position; the sensor reads the held force."""

    locked: ClassVar[bool] = True
    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    added_mass: ClassVar = _no_mass
    force: ClassVar = _no_force
    derivatives: ClassVar = _no_states

    def parameters(self) -> np.ndarray:
        """No parameters: the position is the simulation's initial position."""
        return np.zeros(0)

    def initial_state(self) -> np.ndarray:
        """No states of its own."""
        return np.zeros(0)
