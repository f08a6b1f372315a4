"""Friction on the ram: Coulomb with stick/slip (3.3.3), the Stribeck curve and LuGre bristles.

A stuck ram has no velocity and stays exactly stuck while the force on it lies within
stiction; once broken away it slides against the (lower) slip level until its velocity comes
back to zero. The direction of sliding is held as a discrete mode between integration steps,
so the friction force is constant within a step and the integrator never sees sgn(0).
"""

from __future__ import annotations

import math

from numba import njit


@njit(error_model="numpy", cache=True, inline="always")
def sliding_friction(slip: float, direction: float) -> float:
    """Friction on a ram sliding in ``direction`` (+1 or -1), N (F_coul of eq. 3.19)."""
    return -slip * direction


@njit(error_model="numpy", cache=True, inline="always")
def held_friction(applied_force: float, stiction: float) -> float:
    """Friction on a ram held still against ``applied_force``, N: as much as stiction allows.

    This is the immobilized ram of eq. 3.31, f_out = p_L - p_R - f_coul: the seals resist the
    impending motion up to their breakaway level and the fixture carries the rest.
    """
    if applied_force > stiction:
        return -stiction
    if applied_force < -stiction:
        return stiction
    return -applied_force


@njit(error_model="numpy", cache=True, inline="always")
def breakaway_direction(applied_force: float, stiction: float, end_stop: float) -> float:
    """Direction (+1/-1) a stuck ram starts to slide in, or 0.0 if it stays stuck.

    ``end_stop`` is +1/-1 when the ram rests against the stop at that end: the stop then
    carries any force pushing into it, so only a force away from it can break the ram free.
    """
    if applied_force > stiction and end_stop <= 0.0:
        return 1.0
    if applied_force < -stiction and end_stop >= 0.0:
        return -1.0
    return 0.0


@njit(error_model="numpy", cache=True, inline="always")
def has_come_to_rest(velocity: float, direction: float) -> bool:
    """True once a ram sliding in ``direction`` has reached or crossed zero velocity."""
    return velocity * direction <= 0.0


# ---- velocity-dependent friction: the Stribeck curve and the LuGre bristles ----------------
# Section 3.3.5.4 blames the model's spurious limit cycle on its friction ("a more
# sophisticated model of static friction" is left as further work). The two laws below are
# the standard answers: Stribeck's falling sliding friction, and the LuGre model of Canudas de
# Wit, Olsson, Astrom & Lischinsky (IEEE TAC 40(3), 1995), whose bristles give presliding
# (a stuck ram creeps elastically) and the Stribeck curve at steady sliding.


@njit(error_model="numpy", cache=True, inline="always")
def stribeck_level(
    speed: float, stiction: float, slip: float, stribeck_velocity: float, exponent: float
) -> float:
    """g(v) = F_c + (F_s - F_c) exp(-(|v|/v_s)^delta), N: the Stribeck curve's magnitude.

    Equal to the breakaway level F_s (``stiction``) at rest and falling to the Coulomb level
    F_c (``slip``) once the speed is well past v_s (eq. 8 of Canudas de Wit et al. 1995).
    """
    return slip + (stiction - slip) * math.exp(-((abs(speed) / stribeck_velocity) ** exponent))


@njit(error_model="numpy", cache=True, inline="always")
def bristle_rate(
    velocity: float, deflection: float, stiffness: float, level: float
) -> float:
    """dz/dt = v - sigma_0 |v| z / g(v), m/s: the mean bristle deflection's rate (LuGre eq. 1).

    At steady sliding z = g(v) sgn(v) / sigma_0, so the bristles carry the Stribeck level.
    Frictionless seals (g = 0: the set's levels at zero) carry nothing: z stays where it is.
    """
    if level <= 0.0:
        return 0.0
    return velocity - stiffness * abs(velocity) * deflection / level


@njit(error_model="numpy", cache=True, inline="always")
def lugre_friction(
    velocity: float, deflection: float, stiffness: float, damping: float, viscous: float,
    level: float,
) -> float:
    """Friction on the ram, N: -(sigma_0 z + sigma_1 dz/dt + sigma_2 v) (LuGre eq. 2).

    The sign is phact's: a force on the ram, opposing the bristles' deflection and the motion.
    """
    rate = bristle_rate(velocity, deflection, stiffness, level)
    return -(stiffness * deflection + damping * rate + viscous * velocity)
