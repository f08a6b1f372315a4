"""A free mass that meets the ram through a compliant contact and can leave it (Sec. 5.5.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.components import Key
from phact.errors import ParameterError
from phact.loads.base import Load
from phact.units import DAMPING, LENGTH, MASS, STIFFNESS, VELOCITY
from phact.validation import finite, non_negative, positive

__all__ = ["FreeMass"]

@njit(error_model="numpy", cache=True, inline="always")
def contact_push(x: float, v: float, states: tuple, parameters: tuple) -> float:
    """Force the contact pushes the mass with, along ``side`` (>= 0: a contact cannot pull), N."""
    _mass, contact_stiffness, contact_damping, side = parameters
    mass_position, mass_velocity = states
    compression = side * (x - mass_position)
    if compression <= 0.0:
        return 0.0
    closing_speed = side * (v - mass_velocity)
    return max(0.0, contact_stiffness * compression + contact_damping * closing_speed)


@njit(error_model="numpy", cache=True, inline="always")
def free_mass_force(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """The contact's push on the ram, N (it pushes the ram away from the mass)."""
    side = parameters[3]
    return -side * contact_push(x, v, states, parameters)


@njit(error_model="numpy", cache=True, inline="always")
def free_mass_derivatives(
    t: float, x: float, v: float, states: tuple, parameters: tuple
) -> tuple[float, float]:
    """(velocity, acceleration) of the free mass: pushed by the contact alone."""
    mass, side = parameters[0], parameters[3]
    return states[1], side * contact_push(x, v, states, parameters) / mass


@njit(error_model="numpy", cache=True, inline="always")
def free_mass_guard(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """The contact's compression, m: its sign changes as the contact closes or opens, where
    the damper's force c_c (closing speed) steps on."""
    return parameters[3] * (x - states[0])


_POSITIVE = (
    "must be a finite, positive number (SI); a contact of the thesis's load cell is "
    '"500 lbf / 0.005 in"'
)


@dataclass(frozen=True)
class FreeMass(Load):
    """A mass of ``mass`` kg moving freely until it strikes the ram's force sensor.

    To be caught the mass must move toward the ram. In contact the sensor is a spring with a
    damper beside it; the contact only pushes, so the mass leaves when the ram stops pushing.
    The ram's sensor reads the contact force, F_td >= 0 toward the mass.

    Attributes
    ----------
    mass : float
        The free body's mass, kg (scenario key ``mass``).
    position : float
        Where its contact face starts, m, in the ram's coordinate (the sensor face is at the
        ram position x; key ``mass_position``).
    velocity : float
        Its initial velocity, m/s (key ``mass_velocity``).
    contact_stiffness : float
        The contact's stiffness, N/m (the thesis's load cell: 500 lbf at 0.005 in,
        Section 2.4).
    contact_damping : float
        The contact's damping, N s/m (default 0).
    side : int
        The side of the ram it lies on: +1 (x > ram, the default) or -1.
    """

    mass: float
    position: float
    velocity: float
    contact_stiffness: float
    contact_damping: float = 0.0
    side: int = 1

    KIND = "free_mass"
    KEYS = (
        Key("mass", MASS, "mass of the free body"),
        Key("mass_position", LENGTH, "where its contact face starts (ram coordinate)", 0.0,
            field="position"),
        Key("mass_velocity", VELOCITY, "its initial velocity", 0.0, field="velocity"),
        Key("contact_stiffness", STIFFNESS, "stiffness of the contact (the load cell)"),
        Key("contact_damping", DAMPING, "damping of the contact", 0.0),
        Key("side", None, "side of the ram it lies on: +1 (x > ram) or -1", 1, choices=(1, -1)),
    )
    PACKED = ("mass", "contact_stiffness", "contact_damping", "side")
    N_STATES = 2
    STATE_NAMES = ("mass_position", "mass_velocity")
    STATE_UNITS = ("m", "m/s")
    force = free_mass_force
    derivatives = free_mass_derivatives
    guard = free_mass_guard

    def __post_init__(self) -> None:
        positive("load.mass", self.mass, _POSITIVE)
        positive("load.contact_stiffness", self.contact_stiffness, _POSITIVE)
        non_negative(
            "load.contact_damping", self.contact_damping, "must be finite and >= 0 (N s/m)"
        )
        finite("load.position", self.position, "must be finite (SI)")
        finite("load.velocity", self.velocity, "must be finite (SI)")
        if self.side not in (1, -1) or isinstance(self.side, bool):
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

    def initial_state(self) -> np.ndarray:
        """[position, velocity] of the mass at t = 0."""
        return np.array([self.position, self.velocity])
