"""The impedance law's controlled figures read off a port model: stability, stiffness, bandwidths.

A :class:`~phact.analysis.linear.passivity.PortModel` (the inner force loop K_aK_F closed,
inputs the desired force F_d and the environment's push F_ext, outputs x and v) is all the
outer law F_d = -K_x (x - x_set) - K_v v of eq. 5.11 needs: its closed loop is
dX/dt = (A - b_d (K_x c_x + K_v c_v)) X + b_d K_x x_set + b_e F_ext. So the same figures come
from the linear model's port (``passivity.actuator_port``, eqs. 4.3-4.5) and from the compiled
system's, linearized numerically (``phact.analysis.testbench.port.numerical_port``), which
holds for a set with lines or another valve. The datasheet (``phact.analysis.datasheet``)
reads its controlled numbers here when the linear model does not describe the set.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from phact.analysis.linear.passivity import PortModel

__all__ = [
    "FREQUENCIES_HZ",
    "bandwidth_hz",
    "blocked_force_magnitude",
    "largest_stable",
    "loop_stable",
    "position_magnitude",
    "stability_edge",
    "static_stiffness",
]

FREQUENCIES_HZ = np.logspace(-3, 4, 2801)
"""Where the -3 dB points are searched, Hz: 400 a decade, so the crossing, interpolated in
log frequency between neighbours, is good to far below 0.1 %."""
_SEARCH_DECADES = 8


def loop_stable(port: PortModel, stiffness: float, damping: float) -> bool:
    """Every pole of the loop with the outer law K_x = ``stiffness`` [N/m], K_v = ``damping``
    [N s/m] in the left half plane; with K_x = 0 the free position's pole at the origin is
    not an instability (it is dropped)."""
    poles = port.loop_poles(stiffness, damping)
    if stiffness == 0.0:
        poles = poles[np.argsort(np.abs(poles))][1:]
    return bool(np.max(poles.real) < 0.0)


def largest_stable(port: PortModel, start: float, *, vary: str) -> float:
    """The largest K_x (``vary = "stiffness"``, K_v = 0) or K_v (``"damping"``, K_x = 0) for
    which the loop is stable, by bisection in log from ``start`` (SI); ``math.inf`` if it stays
    stable over eight decades, 0.0 if even ``start`` is unstable."""
    def stable(value: float) -> bool:
        return loop_stable(port, *((value, 0.0) if vary == "stiffness" else (0.0, value)))

    return stability_edge(stable, start, _SEARCH_DECADES)


def stability_edge(stable: Callable[[float], bool], start: float, decades: int) -> float:
    """The largest gain ``stable`` holds for, from ``start`` up: decade steps until it fails,
    then 50 bisections in log between the last stable decade and the first unstable one;
    ``math.inf`` if it stays stable over ``decades`` decades, 0.0 if even ``start`` fails."""
    if not stable(start):
        return 0.0
    low, high = start, start
    while stable(high):
        low, high = high, 10.0 * high
        if high > start * 10.0**decades:
            return math.inf
    for _ in range(50):
        middle = math.sqrt(low * high)
        low, high = (middle, high) if stable(middle) else (low, middle)
    return low


def _closed(port: PortModel, stiffness: float, damping: float) -> np.ndarray:
    row = stiffness * port.C[0] + damping * port.C[1]
    return port.A - np.outer(port.B[:, 0], row)


def static_stiffness(port: PortModel, stiffness: float, damping: float = 0.0) -> float:
    """F_ext over the deflection it holds [N/m] under the outer law (s = 0 of the closed
    loop; eq. 5.12's K_x G_o K_aK_F/(C_1 + G_o K_aK_F) on the linear model); inf where the
    deflection is not positive."""
    deflection = float(port.C[0] @ np.linalg.solve(-_closed(port, stiffness, damping),
                                                    port.B[:, 1]))
    return 1.0 / deflection if deflection > 0.0 else math.inf


def blocked_force_magnitude(port: PortModel, frequency_hz: np.ndarray) -> np.ndarray:
    """|F_td/F_d| of the force loop with the ram blocked, over its value at the lowest
    frequency: the push that holds the ram still is G(jw) F_d (``PortModel.responses`` with
    v = 0 imposed), which the blocked ram's sensor carries."""
    _, gain = port.responses(2.0 * math.pi * np.asarray(frequency_hz, float))
    magnitude = np.abs(gain)
    return magnitude / magnitude[0]


def position_magnitude(port: PortModel, stiffness: float, damping: float,
                       frequency_hz: np.ndarray) -> np.ndarray:
    """|x/x_set| of the outer law about the set-point, port free (F_ext = 0), over its
    static value K_x c_x (-A_cl)^-1 b_d."""
    A = _closed(port, stiffness, damping)
    b = stiffness * port.B[:, 0]
    n = A.shape[0]
    s = 2j * math.pi * np.asarray(frequency_hz, float)
    response = np.array([port.C[0] @ np.linalg.solve(w * np.eye(n) - A, b) for w in s])
    static = float(port.C[0] @ np.linalg.solve(-A, b))
    return np.abs(response) / abs(static)


def bandwidth_hz(magnitude: np.ndarray, frequency_hz: np.ndarray = FREQUENCIES_HZ) -> float:
    """The first frequency [Hz] where a relative magnitude falls to 1/sqrt(2) (-3 dB),
    interpolated in log frequency; inf if it never does on the grid."""
    below = np.flatnonzero(magnitude < 1.0 / math.sqrt(2.0))
    if below.size == 0:
        return math.inf
    i = int(below[0])
    if i == 0:
        return float(frequency_hz[0])
    f0, f1 = math.log(frequency_hz[i - 1]), math.log(frequency_hz[i])
    m0, m1 = magnitude[i - 1], magnitude[i]
    level = 1.0 / math.sqrt(2.0)
    return float(math.exp(f0 + (f1 - f0) * (m0 - level) / (m0 - m1)))
