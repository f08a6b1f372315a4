"""LuGre friction: the seals as bristles whose deflection gives presliding and the Stribeck curve.

Canudas de Wit, Olsson, Astrom & Lischinsky, "A new model for control of systems with
friction", IEEE TAC 40(3), 1995: the mean deflection z of the contact's bristles obeys
dz/dt = v - sigma_0 |v| z / g(v) and the friction is F = sigma_0 z + sigma_1 dz/dt + sigma_2 v,
with g(v) the Stribeck curve from the set's stiction F_s down to its slip level F_c. At rest
the bristles act as a spring of stiffness sigma_0 (presliding: a ram under a force below
breakaway creeps by F/sigma_0 instead of being held exactly still); at steady sliding
F = g(v) sgn(v) + sigma_2 v. There is no stick/slip switch: the ram is never held by a mode.

The paper's typical values, for a unit mass with F_c = 1 N and F_s = 1.5 N: sigma_0 = 1e5 N/m,
sigma_1 = sqrt(1e5) N s/m, sigma_2 = 0.4 N s/m, v_s = 0.001 m/s. For another contact
:meth:`LuGreFriction.scaled` keeps the presliding displacement F_s / sigma_0 (15 um) and the
bristles' damping ratio sigma_1 / (2 sqrt(sigma_0 m)) (0.5) of the paper's, and scales
sigma_2 with the Coulomb level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.elements.friction import bristle_rate, lugre_friction, stribeck_level
from phact.friction.base import Friction
from phact.friction.stribeck import check_stribeck_curve
from phact.kernel_cache import plain_python
from phact.units import DAMPING, RATIO, STIFFNESS, VELOCITY
from phact.validation import non_negative, positive

__all__ = ["PAPER", "LuGreFriction"]

PAPER = {
    "stiffness": 1e5, "damping": math.sqrt(1e5), "viscous": 0.4, "stribeck_velocity": 1e-3,
    "coulomb": 1.0, "breakaway": 1.5, "mass": 1.0,
}
"""The typical values of Canudas de Wit et al. (1995), SI, and the contact they were for."""


@njit(error_model="numpy", cache=True, inline="always")
def lugre_force(velocity, direction, stiction, slip, states, parameters):
    """-(sigma_0 z + sigma_1 dz/dt + sigma_2 v), N."""
    stiffness, damping, viscous, stribeck_velocity, exponent = parameters
    level = stribeck_level(velocity, stiction, slip, stribeck_velocity, exponent)
    return lugre_friction(velocity, states[0], stiffness, damping, viscous, level)


@njit(error_model="numpy", cache=True, inline="always")
def lugre_rates(velocity, stiction, slip, states, parameters):
    """(dz/dt,), m/s."""
    stiffness, _damping, _viscous, stribeck_velocity, exponent = parameters
    level = stribeck_level(velocity, stiction, slip, stribeck_velocity, exponent)
    return (bristle_rate(velocity, states[0], stiffness, level),)


@dataclass(frozen=True)
class LuGreFriction(Friction):
    """LuGre friction with bristle stiffness sigma_0, bristle damping sigma_1, viscous sigma_2
    and the Stribeck curve from the set's stiction to its slip level. State:
    `bristle_deflection` (m)."""

    bristle_stiffness: float
    bristle_damping: float
    viscous: float = 0.0
    stribeck_velocity: float = 1e-3
    exponent: float = 2.0

    KIND = "lugre"
    KEYS = (
        Key("bristle_stiffness", STIFFNESS, "sigma_0, the presliding stiffness of the seals "
            "(Canudas de Wit et al. 1995: 1e5 N/m for F_s = 1.5 N)"),
        Key("bristle_damping", DAMPING, "sigma_1, the bristles' damping (the paper: sqrt(1e5) "
            "N s/m for a 1 kg mass)"),
        Key("viscous", DAMPING, "sigma_2, viscous friction of the seals beyond the set's "
            "viscous_damping (0: the set's b is the whole viscous term)", 0.0),
        Key("stribeck_velocity", VELOCITY, "v_s of the Stribeck curve g(v) (the paper: "
            "0.001 m/s)", 1e-3),
        Key("exponent", RATIO, "delta of the Stribeck curve (2: Gaussian)", 2.0),
    )
    PACKED = ("bristle_stiffness", "bristle_damping", "viscous", "stribeck_velocity",
              "exponent")
    N_STATES = 1
    STATE_NAMES = ("bristle_deflection",)
    STATE_UNITS = ("m",)
    STICKS = False
    force = lugre_force
    derivatives = lugre_rates

    def __post_init__(self) -> None:
        positive("friction.bristle_stiffness", self.bristle_stiffness,
                 'must be a stiffness > 0, e.g. "2e6 N/m"')
        non_negative("friction.bristle_damping", self.bristle_damping,
                     'must be a damping >= 0, e.g. "6000 N*s/m"')
        non_negative("friction.viscous", self.viscous,
                     'must be a damping >= 0, e.g. "0 N*s/m"')
        check_stribeck_curve(self.stribeck_velocity, self.exponent)

    @classmethod
    def scaled(cls, stiction: float, slip: float, moving_mass: float,
               viscous: float | None = None) -> LuGreFriction:
        """The paper's typical contact scaled to breakaway ``stiction`` N, Coulomb level
        ``slip`` N and ``moving_mass`` kg: sigma_0 = 1e5 N/m x F_s / 1.5 N (the same presliding
        displacement F_s / sigma_0), sigma_1 = sqrt(sigma_0 m) (the paper's damping ratio
        0.5), sigma_2 = 0.4 N s/m x F_c / 1 N unless ``viscous`` is given, v_s = 1 mm/s."""
        positive("stiction", stiction, "must be a breakaway force > 0 N to scale LuGre to")
        positive("moving_mass", moving_mass, "must be a mass > 0 kg")
        stiffness = PAPER["stiffness"] * stiction / PAPER["breakaway"]
        damping = math.sqrt(stiffness * moving_mass) * (
            PAPER["damping"] / math.sqrt(PAPER["stiffness"] * PAPER["mass"]))
        sigma_2 = PAPER["viscous"] * slip / PAPER["coulomb"] if viscous is None else viscous
        return cls(stiffness, damping, sigma_2, PAPER["stribeck_velocity"])

    def state_scale(self, stiction: float) -> tuple[float, ...]:
        """The bristles' deflection at breakaway, F_s / sigma_0, m."""
        return (max(stiction, 1e-3) / self.bristle_stiffness,)

    def fastest_rate(self, stiction: float, slip: float, moving_mass: float,
                     speed: float) -> float:
        """The largest of the bristles' natural frequency sqrt(sigma_0 / m), their damping
        rate (sigma_1 + sigma_2) / m, and a tenth of the deflection's relaxation
        sigma_0 |v| / g(v) at ``speed``, 1/s.

        The relaxation is a real, stable pole whose state is slaved to the velocity (it only
        carries the Stribeck level while sliding): RK4 needs it inside its stability interval
        (h lambda < 2.78), not resolved, so at 5 steps per time scale it counts at a tenth
        (h lambda = 2 at ``speed``). On Fig. 3-14 a step three times the default's gives the
        same limit cycle to 0.1 % (tests/integration/test_chapter6_friction.py)."""
        level = max(plain_python(stribeck_level)(speed, stiction, slip, self.stribeck_velocity,
                                                 self.exponent), 1e-3 * stiction, 1e-9)
        return max(math.sqrt(self.bristle_stiffness / moving_mass),
                   (self.bristle_damping + self.viscous) / moving_mass,
                   0.1 * self.bristle_stiffness * speed / level)
