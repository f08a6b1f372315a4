"""A payload on the ram tied to ground by a spring: the bungee cord of Section 5.5.2."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.loads.immobilized import _no_states
from phact.loads.mass import _payload_mass, check_load_values


@njit(error_model="numpy", cache=True, inline="always")
def _tethered_force(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int
) -> float:
    # [mass, damping, stiffness, rest_position, external_force]
    return -p[at + 1] * v - p[at + 2] * (x - p[at + 3]) + p[at + 4]


@dataclass(frozen=True)
class TetheredPayload:
    """Payload of ``mass`` kg rigidly on the ram, held to ground by a spring and a damper.

    The spring (``stiffness`` N/m) is unstretched with the ram at ``rest_position`` m: the
    environment's stiffness of the tracking test of Section 5.5.2, where a bungee cord ran
    from payload to ground. ``damping`` N s/m is viscous drag on the payload and
    ``external_force`` N a constant push along +x. The sensor reads F_td = M_L dv/dt + b_L v
    + K_e (x - x_e) - F_ext. The spring acts both ways (a taut cord that never goes slack).
    """

    mass: float = 0.0
    stiffness: float = 0.0
    rest_position: float = 0.0
    damping: float = 0.0
    external_force: float = 0.0

    locked: ClassVar[bool] = False
    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    added_mass: ClassVar = _payload_mass
    force: ClassVar = _tethered_force
    derivatives: ClassVar = _no_states

    def __post_init__(self) -> None:
        check_load_values(
            self, ("mass", "damping", "stiffness"), ("rest_position", "external_force")
        )

    def fastest_rate(self, moving_mass: float) -> float:
        """The spring's own rate sqrt(K_e/M), 1/s, with ``moving_mass`` kg on it."""
        return math.sqrt(self.stiffness / moving_mass)

    def parameters(self) -> np.ndarray:
        """Packed [mass, damping, stiffness, rest_position, external_force] for the kernels."""
        return np.array(
            [self.mass, self.damping, self.stiffness, self.rest_position, self.external_force]
        )

    def initial_state(self) -> np.ndarray:
        """No states of its own: it moves with the ram."""
        return np.zeros(0)
