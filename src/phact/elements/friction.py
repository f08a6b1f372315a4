"""Coulomb friction with separate stiction and slip levels, and the stick/slip switch (3.3.3).

A stuck ram has no velocity and stays exactly stuck while the force on it lies within
stiction; once broken away it slides against the (lower) slip level until its velocity comes
back to zero. The direction of sliding is held as a discrete mode between integration steps,
so the friction force is constant within a step and the integrator never sees sgn(0).
"""

from __future__ import annotations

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
