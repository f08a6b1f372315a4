"""Servovalve spool: a lag behind the current (3.22) or a second-order spool, stopped at z_max."""

from __future__ import annotations

from numba import njit

from phact.elements.lag import lag_rate


@njit(error_model="numpy", cache=True, inline="always")
def spool_rate(
    spool_position: float,
    current: float,
    spool_gain: float,
    time_constant: float,
    max_spool_position: float,
) -> float:
    """dz/dt of T dz/dt = -z + K_s I, m/s (eq. 3.9/3.22), zero against a travel stop."""
    rate = lag_rate(spool_position, spool_gain * current, time_constant)
    if spool_position >= max_spool_position and rate > 0.0:
        return 0.0
    if spool_position <= -max_spool_position and rate < 0.0:
        return 0.0
    return rate


@njit(error_model="numpy", cache=True, inline="always")
def against_stop(spool_position: float, push: float, max_spool_position: float) -> bool:
    """Whether ``push`` (a rate or a force on the spool) drives it into a travel stop it is at."""
    return ((spool_position >= max_spool_position and push > 0.0)
            or (spool_position <= -max_spool_position and push < 0.0))


@njit(error_model="numpy", cache=True, inline="always")
def spool_acceleration(
    spool_position: float,
    spool_velocity: float,
    current: float,
    spool_gain: float,
    natural_frequency: float,
    damping_ratio: float,
    max_spool_position: float,
) -> float:
    """dz'/dt of z'' + 2 zeta omega z' + omega^2 z = omega^2 K_s I, m/s^2, with omega the
    ``natural_frequency`` (rad/s): a second-order spool, as valve data sheets rate it. Against
    a travel stop it pushes into, the spool's velocity relaxes to rest at omega."""
    damping = 2.0 * damping_ratio * natural_frequency
    acceleration = natural_frequency * natural_frequency * (
        spool_gain * current - spool_position) - damping * spool_velocity
    if against_stop(spool_position, acceleration, max_spool_position):
        if against_stop(spool_position, spool_velocity, max_spool_position):
            return -natural_frequency * spool_velocity
        return 0.0
    return acceleration
