"""A payload mass with viscous friction rigidly coupled to the ram (M_L, b_L of eq. 3.19)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.errors import ParameterError
from phact.loads.immobilized import _no_states


@njit(error_model="numpy", cache=True, inline="always")
def _payload_mass(p: np.ndarray, at: int) -> float:
    return p[at]


@njit(error_model="numpy", cache=True, inline="always")
def _payload_force(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int
) -> float:
    return -p[at + 1] * v + p[at + 2]


def check_load_values(load: object, non_negative: tuple[str, ...], finite: tuple[str, ...]) -> None:
    """Raise ParameterError naming ``load.<field>`` unless the named fields are finite (SI),
    and those in ``non_negative`` also >= 0 (masses, dampings, stiffnesses)."""
    for field in non_negative:
        value = getattr(load, field)
        if not math.isfinite(value) or value < 0.0:
            raise ParameterError(
                f"load.{field}", value, "must be a finite, non-negative number (SI)"
            )
    for field in finite:
        value = getattr(load, field)
        if not math.isfinite(value):
            raise ParameterError(f"load.{field}", value, "must be finite (SI)")


@dataclass(frozen=True)
class RigidPayload:
    """Payload of ``mass`` kg and viscous ``damping`` N s/m, pushed by ``external_force`` N.

    The sensor between ram and payload reads F_td = M_L dv/dt + b_L v - F_ext (eq. 4.9).
    """

    mass: float = 0.0
    damping: float = 0.0
    external_force: float = 0.0

    locked: ClassVar[bool] = False
    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    added_mass: ClassVar = _payload_mass
    force: ClassVar = _payload_force
    derivatives: ClassVar = _no_states

    def __post_init__(self) -> None:
        check_load_values(self, ("mass", "damping"), ("external_force",))

    def parameters(self) -> np.ndarray:
        """Packed [mass, damping, external_force] for the compiled kernels."""
        return np.array([self.mass, self.damping, self.external_force])

    def initial_state(self) -> np.ndarray:
        """No states of its own: it moves with the ram."""
        return np.zeros(0)
