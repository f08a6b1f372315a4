"""A first-order lag: the rate at which a state follows its target, by time constant or bandwidth.

T dy/dt = u - y, or with a bandwidth f (Hz) dy/dt = 2 pi f (u - y). The servovalve's spool
behind its current (eq. 3.22, T the spool time constant), the servo amplifier and the sensors'
low-pass filters of the signal path (Sections 2.4-2.5, 6.3.1), the lead-lag's low-pass of the
force error (6.3.2.1) and the semi-active damper's orifice drive (6.3.2.2) are each this one
element. The two forms are kept apart rather than one made from the other: (u - y) / T and
2 pi f (u - y) with T = 1/(2 pi f) are not the same floating-point operations, and each
caller keeps the arithmetic it was validated with.

LuGre's bristles (``phact.elements.friction.bristle_rate``) relax like a lag too, towards
g(v) sgn(v) / sigma_0 at the rate sigma_0 |v| / g(v), but are written as the paper's
v - sigma_0 |v| z / g(v) (LuGre eq. 1), whose rounding differs from this form's; they keep it.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["bandwidth_lag_rate", "lag_rate"]

_TWO_PI = 2.0 * math.pi


@njit(error_model="numpy", cache=True, inline="always")
def lag_rate(state: float, target: float, time_constant: float) -> float:
    """dy/dt = (u - y) / T: the rate of a lag of time constant T (s) at ``state`` y towards
    ``target`` u, in y's unit per second."""
    return (target - state) / time_constant


@njit(error_model="numpy", cache=True, inline="always")
def bandwidth_lag_rate(state: float, target: float, bandwidth: float) -> float:
    """dy/dt = 2 pi f (u - y): the rate of a lag of ``bandwidth`` f (Hz) at ``state`` y towards
    ``target`` u, in y's unit per second."""
    return _TWO_PI * bandwidth * (target - state)
