"""Servovalve spool: first-order lag behind the current, stopped at its maximum travel (3.22)."""

from __future__ import annotations

from numba import njit


@njit(error_model="numpy", cache=True, inline="always")
def spool_rate(
    spool_position: float,
    current: float,
    spool_gain: float,
    time_constant: float,
    max_spool_position: float,
) -> float:
    """dz/dt of T dz/dt = -z + K_s I, m/s (eq. 3.9/3.22), zero against a travel stop."""
    rate = (spool_gain * current - spool_position) / time_constant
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
