"""Two chamber pressure sensors and transient-pressure feedback (Sections 6.3.1, 6.4.2-2).

The thesis: "it may prove helpful to instrument the air cylinder with dynamic pressure
transducers (one for each chamber) as *transient pressure feedback* (the negative derivative of
pressure) has been shown to be an effective method of increasing closed-loop stability in
pneumatic servo-systems" (6.3.1). Here each chamber's sensor reads its pressure with noise
(``pressure_noise`` Pa RMS of bandwidth ``pressure_noise_bandwidth``, the force sensor's kind of
noise, ``phact.control.signal_path.force_noise``, on streams of its own from ``noise_seed``)
through a first-order lag of ``pressure_sensor_bandwidth`` f_p:

    P_Lm' = 2 pi f_p (P_L + n_L - P_Lm),  P_Rm' = 2 pi f_p (P_R + n_R - P_Rm)

(the reading itself where f_p is infinite). The feedback is the measured load pressure
high-passed, HP(s) = s / (s + w_c), w_c = 2 pi ``pressure_feedback_corner``, taken off the law's
current:

    I = I_law - K_aK_p (dP_m - w),  w' = w_c (dP_m - w),  dP_m = P_Lm - P_Rm,

so that below the corner it leaves the static stiffness alone and above it is a pressure loop
that damps the air spring (well above it, the derivative feedback K_aK_p/w_c s dP). With the
corner 0 it is plain load-pressure feedback about the starting load pressure. The three states
start where the sensors and the filter are settled: at the chambers' initial pressures, w at
their difference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from phact.control.signal_path import SIGNAL_PATH_STATES, SIGNAL_PATH_UNITS, force_noise

__all__ = [
    "PRESSURE_STATES",
    "PRESSURE_UNITS",
    "measured_pressures",
    "pressure_feedback",
    "pressure_initial_state",
    "pressure_rates",
]

PRESSURE_STATES = (*SIGNAL_PATH_STATES, "measured_pressure_left", "measured_pressure_right",
                   "pressure_baseline")
"""The states of a controller with pressure sensors: the signal path's three, then these."""
PRESSURE_UNITS = (*SIGNAL_PATH_UNITS, "Pa", "Pa", "Pa")

_TWO_PI = 2.0 * math.pi


@njit(error_model="numpy", cache=True, inline="always")
def _reading(t: float, pressure: float, sensors: tuple, seed: float) -> float:
    """A chamber pressure plus its sensor's noise, Pa (``seed`` picks the stream)."""
    return pressure + force_noise(t, sensors[3], sensors[4], seed)


@njit(error_model="numpy", cache=True, inline="always")
def measured_pressures(
    t: float, pressure_left: float, pressure_right: float, states: tuple, sensors: tuple,
    seed: float,
) -> tuple[float, float]:
    """(P_Lm, P_Rm), Pa: each sensor's reading, or its lagged state (``states`` the
    controller's own, the sensors' at 3 and 4; ``sensors`` the PRESSURE_FEEDBACK_PACKED
    tuple; the streams 2 s + 1 and 2 s + 2 of the signal path's seed s)."""
    if math.isinf(sensors[2]):
        return (_reading(t, pressure_left, sensors, 2.0 * seed + 1.0),
                _reading(t, pressure_right, sensors, 2.0 * seed + 2.0))
    return states[3], states[4]


@njit(error_model="numpy", cache=True, inline="always")
def pressure_feedback(
    t: float, pressure_left: float, pressure_right: float, states: tuple, sensors: tuple,
    seed: float,
) -> float:
    """K_aK_p (dP_m - w), A: the current the transient-pressure feedback takes off the law's."""
    left, right = measured_pressures(t, pressure_left, pressure_right, states, sensors, seed)
    return sensors[0] * (left - right - states[5])


@njit(error_model="numpy", cache=True, inline="always")
def pressure_rates(
    t: float, pressure_left: float, pressure_right: float, states: tuple, sensors: tuple,
    seed: float,
) -> tuple[float, float, float]:
    """(P_Lm', P_Rm', w'): the sensors' lags (0 where ideal) and the high-pass's baseline."""
    if math.isinf(sensors[2]):
        left_rate = right_rate = 0.0
    else:
        rate = _TWO_PI * sensors[2]
        left_rate = rate * (_reading(t, pressure_left, sensors, 2.0 * seed + 1.0) - states[3])
        right_rate = rate * (_reading(t, pressure_right, sensors, 2.0 * seed + 2.0) - states[4])
    left, right = measured_pressures(t, pressure_left, pressure_right, states, sensors, seed)
    baseline_rate = _TWO_PI * sensors[1] * (left - right - states[5])
    return left_rate, right_rate, baseline_rate


def pressure_initial_state(pressure_left: float, pressure_right: float) -> np.ndarray:
    """The six states at t = 0: the signal path's at rest, the sensors at the chambers'
    pressures, the baseline at their difference (no feedback at the start)."""
    return np.array([0.0, 0.0, 0.0, pressure_left, pressure_right,
                     pressure_left - pressure_right])
