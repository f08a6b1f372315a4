"""Stribeck friction: sliding friction falling from stiction to the Coulomb level with speed.

The ram sticks and breaks away as in the thesis's model (section 3.3.3, the set's stiction
F_s), but a sliding ram meets g(v) = F_c + (F_s - F_c) exp(-(|v|/v_s)^delta) instead of the
constant slip level F_c: friction is continuous at breakaway, and the drop from F_s to F_c,
which the thesis's model takes at once, is spread over speeds of order v_s. Typical values
(Canudas de Wit, Olsson, Astrom & Lischinsky, IEEE TAC 40(3), 1995, section II): v_s =
0.001 m/s, delta = 2 (Gaussian; Armstrong-Helouvry's survey gives 0.5 to 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.components import Key
from phact.elements.friction import stribeck_level
from phact.friction.base import Friction
from phact.units import DAMPING, RATIO, VELOCITY
from phact.validation import non_negative, positive

__all__ = ["StribeckFriction", "check_stribeck_curve", "steepest_slope"]


def check_stribeck_curve(stribeck_velocity: float, exponent: float) -> None:
    """Raise ParameterError (``friction.stribeck_velocity``, ``friction.exponent``) unless the
    Stribeck curve's v_s (m/s) and delta are each > 0: the curve of every law that has one."""
    positive("friction.stribeck_velocity", stribeck_velocity,
             'must be a velocity > 0, e.g. "1 mm/s"')
    positive("friction.exponent", exponent, "must be a number > 0, e.g. 2")


@njit(error_model="numpy", cache=True, inline="always")
def stribeck_force(velocity, direction, stiction, slip, states, parameters):
    """-(g(v) sgn(v) + sigma_2 v), N, for a ram sliding in ``direction``."""
    stribeck_velocity, exponent, viscous = parameters
    level = stribeck_level(velocity, stiction, slip, stribeck_velocity, exponent)
    return -level * direction - viscous * velocity


@dataclass(frozen=True)
class StribeckFriction(Friction):
    """Stick/slip at the set's stiction, and, sliding, the Stribeck curve from stiction down
    to the slip level: g(v) = F_c + (F_s - F_c) exp(-(|v|/v_s)^delta), plus sigma_2 v."""

    stribeck_velocity: float = 1e-3
    exponent: float = 2.0
    viscous: float = 0.0

    KIND = "stribeck"
    KEYS = (
        Key("stribeck_velocity", VELOCITY, "v_s, the speed over which sliding friction falls "
            "from stiction to the slip level (Canudas de Wit et al. 1995: 0.001 m/s)", 1e-3),
        Key("exponent", RATIO, "delta, the curve's exponent (2: Gaussian)", 2.0),
        Key("viscous", DAMPING, "sigma_2, viscous friction of the seals beyond the set's "
            "viscous_damping (0: the set's b is the whole viscous term)", 0.0),
    )
    PACKED = ("stribeck_velocity", "exponent", "viscous")
    force = stribeck_force

    def __post_init__(self) -> None:
        check_stribeck_curve(self.stribeck_velocity, self.exponent)
        non_negative("friction.viscous", self.viscous,
                     'must be a damping >= 0, e.g. "0 N*s/m"')

    def fastest_rate(self, stiction: float, slip: float, moving_mass: float,
                     speed: float) -> float:
        """The steepest slope of the curve over the mass, |dg/dv|_max / m, plus sigma_2 / m,
        1/s: the rate at which the falling friction can accelerate the ram (for delta = 2 the
        slope's peak is (F_s - F_c) sqrt(2/e) / v_s)."""
        return (steepest_slope(stiction, slip, self.stribeck_velocity, self.exponent)
                + self.viscous) / moving_mass


def steepest_slope(stiction: float, slip: float, stribeck_velocity: float,
                   exponent: float) -> float:
    """max |dg/dv| of the Stribeck curve, N s/m, over speeds from v_s/1000 to 10 v_s (the
    slope is unbounded at rest for delta < 1: the lowest speed resolved bounds it)."""
    u = np.geomspace(1e-3, 10.0, 2000)
    slope = exponent * u ** (exponent - 1.0) * np.exp(-(u ** exponent))
    return float(abs(stiction - slip) * np.max(slope) / stribeck_velocity)
