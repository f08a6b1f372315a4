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
