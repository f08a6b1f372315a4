"""A free mass that meets the ram through a compliant contact and can leave it (Sec. 5.5.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.errors import ParameterError
from phact.loads.immobilized import _no_mass

MASS_POSITION = 0
MASS_VELOCITY = 1


@njit(error_model="numpy", cache=True, inline="always")
def _contact_push(x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int) -> float:
    """Force the contact pushes the mass with, along ``side`` (>= 0: a contact cannot pull), N."""
    # [mass, contact_stiffness, contact_damping, side]
    side = p[at + 3]
    compression = side * (x - y[offset + MASS_POSITION])
    if compression <= 0.0:
        return 0.0
    closing_speed = side * (v - y[offset + MASS_VELOCITY])
    return max(0.0, p[at + 1] * compression + p[at + 2] * closing_speed)


@njit(error_model="numpy", cache=True, inline="always")
def _free_mass_force(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int
) -> float:
    return -p[at + 3] * _contact_push(x, v, y, offset, p, at)


@njit(error_model="numpy", cache=True, inline="always")
def _free_mass_derivatives(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int, dy: np.ndarray
) -> None:
    dy[offset + MASS_POSITION] = y[offset + MASS_VELOCITY]
    dy[offset + MASS_VELOCITY] = p[at + 3] * _contact_push(x, v, y, offset, p, at) / p[at]


@dataclass(frozen=True)
class FreeMass:
    """A mass of ``mass`` kg moving freely until it strikes the ram's force sensor.

    ``position`` (m) is where the mass's contact face starts, in the ram's coordinate (the
    sensor face is at the ram position x); ``velocity`` (m/s) its initial velocity. The mass
    lies on the ``side`` = +1 (x > ram) or -1 side of the ram; to be caught it must move
    toward it. In contact the sensor is a spring ``contact_stiffness`` N/m (the thesis's load
    cell: 500 lbf at 0.005 in, Section 2.4) with ``contact_damping`` N s/m beside it; the
    contact only pushes, so the mass leaves when the ram stops pushing. The ram's sensor
    reads the contact force, F_td >= 0 toward the mass.
    """

    mass: float
    position: float
    velocity: float
    contact_stiffness: float
    contact_damping: float = 0.0
    side: int = 1

    locked: ClassVar[bool] = False
    N_STATES: ClassVar[int] = 2
    STATE_NAMES: ClassVar[tuple[str, ...]] = ("mass_position", "mass_velocity")
    STATE_UNITS: ClassVar[tuple[str, ...]] = ("m", "m/s")
    added_mass: ClassVar = _no_mass
    force: ClassVar = _free_mass_force
    derivatives: ClassVar = _free_mass_derivatives

    def __post_init__(self) -> None:
        for field, value in (
            ("mass", self.mass), ("contact_stiffness", self.contact_stiffness)
        ):
            if not math.isfinite(value) or value <= 0.0:
                raise ParameterError(
                    f"load.{field}", value,
                    "must be a finite, positive number (SI); a contact of the thesis's load "
                    'cell is "500 lbf / 0.005 in"',
                )
        if not math.isfinite(self.contact_damping) or self.contact_damping < 0.0:
            raise ParameterError(
                "load.contact_damping", self.contact_damping, "must be finite and >= 0 (N s/m)"
            )
        for field, value in (("position", self.position), ("velocity", self.velocity)):
            if not math.isfinite(value):
                raise ParameterError(f"load.{field}", value, "must be finite (SI)")
        if self.side not in (1, -1):
            raise ParameterError(
                "load.side", self.side, "must be +1 (mass on the +x side) or -1 (on the -x side)"
            )

    def fastest_rate(self, moving_mass: float) -> float:
        """Contact rate with the ram: sqrt(k_c (1/m + 1/M)) plus c_c (1/m + 1/M), 1/s."""
        inverse_mass = 1.0 / moving_mass + 1.0 / self.mass
        return math.sqrt(self.contact_stiffness * inverse_mass) + (
            self.contact_damping * inverse_mass
        )

    def kinetic_energy(self) -> float:
        """Kinetic energy the mass arrives with, J."""
        return 0.5 * self.mass * self.velocity**2

    def parameters(self) -> np.ndarray:
        """Packed [mass, contact_stiffness, contact_damping, side] for the kernels."""
        return np.array(
            [self.mass, self.contact_stiffness, self.contact_damping, float(self.side)]
        )

    def initial_state(self) -> np.ndarray:
        """[position, velocity] of the mass at t = 0."""
        return np.array([self.position, self.velocity])
