"""The impedance controller with a lead-lag filter in its inner force loop (Section 6.3.2.1).

Section 6.3.2.1: "It was suggested that instabilities arising in the impedance controlled
actuator might be alleviated by introducing a lead-lag filter into the inner force feedback
loop ... The low pass filter provides attenuation of high frequency noise while adding the
feedforward path reduces phase lag in order to maintain stability." The force error of eq.
5.11, e = -K_x (x - x_set) - K_v (v - v_set) - F_td, passes through

    C(s) = (1 + s / omega_z) / (1 + s / omega_p),   omega_z = 2 pi f_z, omega_p = 2 pi f_p,

before the gain K_aK_F: a lead for f_z < f_p (phase lead up to asin((a - 1)/(a + 1)), a =
f_p / f_z, at sqrt(f_z f_p), high-frequency gain a), a lag for f_z > f_p (the low-pass that
attenuates noise, high-frequency gain a < 1). C(0) = 1, so the static stiffness and damping
asked of the port are eq. 5.11's. Realised with one state, the low-pass w of the error,
w' = omega_p (e - w), and C e = w + (omega_p / omega_z)(e - w).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.control.base import Controller, check_open_loop_gain
from phact.control.feedback import KF
from phact.control.impedance import DAMPING_KEY, STIFFNESS_KEY, VELOCITY_SETPOINT_KEY
from phact.control.position import COMMAND_KEY
from phact.elements.lag import bandwidth_lag_rate
from phact.signals import Signal
from phact.units import FORCE_GAIN, FREQUENCY
from phact.validation import finite, positive

__all__ = ["ImpedanceLeadLag", "lead_lag_for_phase"]

_TWO_PI = 2.0 * math.pi


@njit(error_model="numpy", cache=True, inline="always")
def _force_error(x, v, sensor_force, command, parameters):
    stiffness, damping, _gain, velocity_setpoint, _zero, _pole = parameters
    return -stiffness * (x - command) - damping * (v - velocity_setpoint) - sensor_force


@njit(error_model="numpy", cache=True, inline="always")
def lead_lag_current(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> float:
    """K_aK_F C(s) e, A: eq. 5.11's force error through the lead-lag."""
    error = _force_error(x, v, sensor_force, command, parameters)
    gain, zero, pole = parameters[2], parameters[4], parameters[5]
    filtered = states[0] + (pole / zero) * (error - states[0])
    return gain * filtered


@njit(error_model="numpy", cache=True, inline="always")
def lead_lag_rates(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> tuple:
    """(dw/dt,), N/s: the low-pass of the force error at omega_p."""
    error = _force_error(x, v, sensor_force, command, parameters)
    return (bandwidth_lag_rate(states[0], error, parameters[5]),)


def lead_lag_for_phase(centre: float, ratio: float) -> tuple[float, float]:
    """(f_z, f_p), Hz: the lead-lag whose phase is most (ratio > 1: lead) or least (ratio < 1:
    lag) at ``centre`` Hz, with f_p / f_z = ``ratio``: f_z = centre / sqrt(ratio), f_p =
    centre sqrt(ratio). The phase there is asin((ratio - 1)/(ratio + 1))."""
    positive("centre", centre, "must be a frequency > 0 Hz")
    positive("ratio", ratio, "must be a ratio f_p/f_z > 0 (> 1 for a lead)")
    return centre / math.sqrt(ratio), centre * math.sqrt(ratio)


@dataclass(frozen=True)
class ImpedanceLeadLag(Controller):
    """Eq. 5.11 with the force error through C(s) = (1 + s/omega_z)/(1 + s/omega_p): ``signal``
    is x_set (m), ``stiffness`` K_x (N/m), ``damping`` K_v (N s/m), ``force_gain`` K_aK_F
    (A/N), ``lead_frequency`` f_z and ``lag_frequency`` f_p (Hz; f_z < f_p is a lead).
    State: ``force_error_lowpass`` w (N)."""

    signal: Signal
    stiffness: float
    force_gain: float
    lead_frequency: float
    lag_frequency: float
    damping: float = 0.0
    velocity_setpoint: float = 0.0

    KIND = "impedance_lead_lag"
    KEYS = (
        COMMAND_KEY,
        STIFFNESS_KEY,
        Key("force_gain", FORCE_GAIN, "inner force-loop gain K_aK_F", dimensionless=KF),
        Key("lead_frequency", FREQUENCY, "f_z, the lead-lag's zero (1 + s/omega_z): below "
            "lag_frequency, a phase lead centred at sqrt(f_z f_p)"),
        Key("lag_frequency", FREQUENCY, "f_p, the lead-lag's pole (1 + s/omega_p): below "
            "lead_frequency, a low-pass that attenuates the force loop's high frequencies"),
        DAMPING_KEY,
        VELOCITY_SETPOINT_KEY,
    )
    PACKED = ("stiffness", "damping", "force_gain", "velocity_setpoint", "lead_frequency",
              "lag_frequency")
    N_STATES = 1
    STATE_NAMES = ("force_error_lowpass",)
    STATE_UNITS = ("N",)
    current = lead_lag_current
    derivatives = lead_lag_rates

    def __post_init__(self) -> None:
        check_open_loop_gain("control.stiffness", self.stiffness, 'in N/m (e.g. "300 lbf/ft")',
                             "a negative stiffness pushes the ram away from its set-point")
        check_open_loop_gain("control.damping", self.damping, 'in N s/m (e.g. "5 lbf*s/ft")',
                             "a negative damping feeds the motion it measures")
        positive("control.force_gain", self.force_gain,
                 'must be a positive force gain K_aK_F in A/N (e.g. "0.5 mA/lbf")')
        positive("control.lead_frequency", self.lead_frequency,
                 'must be a frequency > 0, e.g. "30 Hz" (equal to lag_frequency: no filter)')
        positive("control.lag_frequency", self.lag_frequency,
                 'must be a frequency > 0, e.g. "250 Hz" (equal to lead_frequency: no filter)')
        finite("control.velocity_setpoint", self.velocity_setpoint,
               'must be a finite velocity (e.g. "0 in/s")')

    @property
    def high_frequency_gain(self) -> float:
        """C(inf) = f_p / f_z: how much the filter multiplies the force loop's gain at high
        frequency (a lead's noise amplification)."""
        return self.lag_frequency / self.lead_frequency

    def phase(self, frequency: float) -> float:
        """The filter's phase at ``frequency`` Hz, rad: atan(f/f_z) - atan(f/f_p)."""
        return math.atan(frequency / self.lead_frequency) - math.atan(
            frequency / self.lag_frequency)

    def fastest_rate(self) -> float:
        """omega_p, 1/s: the rate of its low-pass state."""
        return _TWO_PI * self.lag_frequency
