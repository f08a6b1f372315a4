"""A pneumatic line (a tube): its wave speed, wall friction and the closed forms they give.

The tube of inner diameter D carries a mass flow m with a pressure gradient and a wall friction
(momentum, the convective term neglected, as in Richer and Hurmuzlu's line model):

    dm/dt = -A dP/dx - f(Re) |m| m / (2 rho A D),      Re = |m| D / (A mu),

with the Darcy friction factor f = 64/Re of laminar (Hagen-Poiseuille) flow, whose loss per
length is 32 mu u / D^2, or Blasius's f = 0.316 Re^-1/4 of smooth-tube turbulent flow, whichever
is larger (the two meet at Re = 1190; laminar holds below, and at every Re near zero flow). Mass
conservation with the gas's polytropic exponent n gives dP/dt = -(c^2 / A) dm/dx, c =
sqrt(n R T): a pressure wave travels the length L in L/c, and a line closed at one end and held
at a pressure at the other rings first at the quarter-wave frequency c / (4 L).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = [
    "BLASIUS_COEFFICIENT",
    "LAMINAR_REYNOLDS",
    "bore_area",
    "face_friction_rate",
    "friction_rate",
    "hagen_poiseuille_drop",
    "quarter_wave_frequency",
    "sound_speed",
]

BLASIUS_COEFFICIENT = 0.316
"""Blasius's smooth-tube turbulent friction factor f = 0.316 Re^-1/4 (Darcy), valid to
Re ~ 1e5 (Blasius 1913)."""

LAMINAR_REYNOLDS = 1180.0
"""A Reynolds number below which the laminar loss 64/Re is the larger, whatever the rounding:
0.316 Re^-1/4 = 64/Re at Re = (64/0.316)^(4/3) = 1189.4."""


@njit(error_model="numpy", cache=True, inline="always")
def bore_area(diameter: float) -> float:
    """A = pi D^2 / 4, the tube's flow area, m^2."""
    return 0.25 * math.pi * diameter * diameter


@njit(error_model="numpy", cache=True, inline="always")
def sound_speed(exponent: float, gas_constant: float, temperature: float) -> float:
    """c = sqrt(n R T), m/s: the speed of a pressure wave in the gas (n = k: adiabatic)."""
    return math.sqrt(exponent * gas_constant * temperature)


@njit(error_model="numpy", cache=True, inline="always")
def friction_rate(mass_flow: float, density: float, diameter: float, viscosity: float) -> float:
    """f(Re) |m| / (2 rho A D), 1/s: the wall friction's rate in dm/dt = ... - rate m.

    Laminar, 64/Re, it is 32 mu / (rho D^2) whatever the flow (Hagen-Poiseuille); Blasius's
    turbulent 0.316 Re^-1/4 takes over where it is larger (Re > 1190).
    """
    laminar = 32.0 * viscosity / (density * diameter * diameter)
    flow = abs(mass_flow)
    if flow == 0.0 or viscosity == 0.0:
        return laminar
    area = bore_area(diameter)
    reynolds = flow * diameter / (area * viscosity)
    # Below LAMINAR_REYNOLDS the laminar rate is the larger: the power need not be taken.
    if reynolds < LAMINAR_REYNOLDS:
        return laminar
    turbulent = BLASIUS_COEFFICIENT * reynolds ** -0.25 * flow / (2.0 * density * area * diameter)
    return max(laminar, turbulent)


@njit(error_model="numpy", cache=True, inline="always")
def face_friction_rate(mass_flow: float, pressure_sum: float, laminar_factor: float,
                       reynolds_factor: float, turbulent_factor: float) -> float:
    """``friction_rate`` at the density (P_i + P_(i+1)) / (2 R T) of a face between pressures
    summing to ``pressure_sum`` Pa, with the tube's constants folded in, 1/s: one division
    instead of five (what a line's right-hand side evaluates at every face of every stage).

    ``laminar_factor`` = 64 mu R T / D^2 (so that 32 mu / (rho D^2) = laminar_factor /
    pressure_sum), ``reynolds_factor`` = D / (A mu) (Re = |m| reynolds_factor) and
    ``turbulent_factor`` = 0.316 R T / (A D) (Blasius's rate = turbulent_factor Re^-1/4 |m| /
    pressure_sum); a lossless tube (mu = 0) has all three 0 and no friction.
    """
    inverse = 1.0 / pressure_sum
    laminar = laminar_factor * inverse
    flow = abs(mass_flow)
    reynolds = flow * reynolds_factor
    if reynolds < LAMINAR_REYNOLDS:
        return laminar
    turbulent = turbulent_factor * flow * inverse / math.sqrt(math.sqrt(reynolds))
    return max(laminar, turbulent)


def hagen_poiseuille_drop(
    mass_flow: float, length: float, diameter: float, viscosity: float, density: float
) -> float:
    """Delta P = 32 mu L u / D^2 = 128 mu L m / (pi rho D^4), Pa: laminar steady flow's
    pressure drop along ``length`` m of tube at ``mass_flow`` kg/s and ``density`` kg/m^3."""
    return 128.0 * viscosity * length * mass_flow / (math.pi * density * diameter**4)


def quarter_wave_frequency(length: float, speed: float) -> float:
    """c / (4 L), Hz: the first resonance of a lossless line closed at one end and held at a
    pressure at the other."""
    return speed / (4.0 * length)
