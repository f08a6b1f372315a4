"""A payload on the ram tied to ground by a spring: the bungee cord of Section 5.5.2."""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.loads.base import Load, payload_mass
from phact.loads.mass import PAYLOAD_KEYS, check_payload
from phact.units import LENGTH, STIFFNESS

__all__ = ["TetheredPayload"]


@njit(error_model="numpy", cache=True, inline="always")
def tethered_force(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """Drag, the spring to ground and the push on the ram, N."""
    _mass, damping, stiffness, rest_position, external_force = parameters
    return -damping * v - stiffness * (x - rest_position) + external_force


@dataclass(frozen=True)
class TetheredPayload(Load):
    """Payload of ``mass`` kg rigidly on the ram, held to ground by a spring and a damper.

    The environment of the tracking test of Section 5.5.2, where a bungee cord ran from payload
    to ground. The sensor reads F_td = M_L dv/dt + b_L v + K_e (x - x_e) - F_ext. The spring
    acts both ways (a taut cord that never goes slack).

    Attributes
    ----------
    mass : float
        M_L, the payload's mass, kg (default 0).
    stiffness : float
        K_e, the spring to ground (the bungee cord), N/m (default 0).
    rest_position : float
        x_e, the ram position where the spring is unstretched, m (default 0).
    damping : float
        b_L, viscous drag on the payload, N s/m (default 0).
    external_force : float
        F_ext, a constant push along +x, N (default 0).
    """

    mass: float = 0.0
    stiffness: float = 0.0
    rest_position: float = 0.0
    damping: float = 0.0
    external_force: float = 0.0

    KIND = "tethered"
    KEYS = (
        *PAYLOAD_KEYS,
        Key("stiffness", STIFFNESS, "spring to ground K_e (the bungee cord)"),
        Key("rest_position", LENGTH, "ram position x_e where the spring is unstretched", 0.0),
    )
    PACKED = ("mass", "damping", "stiffness", "rest_position", "external_force")
    added_mass = payload_mass
    force = tethered_force

    def __post_init__(self) -> None:
        check_payload(
            self, "mass", "damping", "stiffness", finite_fields=("rest_position", "external_force")
        )

    def fastest_rate(self, moving_mass: float) -> float:
        """The spring's own rate sqrt(K_e/M), 1/s, with ``moving_mass`` kg on it."""
        return math.sqrt(self.stiffness / moving_mass)
