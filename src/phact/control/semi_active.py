"""A two-input impedance law (6.3.2.2, 6.4.1-4): spring from the valve, damping from the orifice.

The thesis: "Adding a second control input in the form of dynamic modulation of the damper flow
area ... will further enhance the system's controllability" (6.3.2.2), and "When controlling
impedance artificially, place the hydraulic damper outside of the force feedback loop to give
control of damping independent of force control in the pneumatic actuator" (6.4.1-5). This law
splits the impedance K_x, K_v asked of the port between the two inputs:

- the servovalve's force loop renders the spring (eq. 5.11 without its damping term, or with a
  ``servo_damping`` K_vs left to it): I = K_aK_F [-K_x (x - x_set) - K_vs v - F_td];
- the damper's orifice renders the damping: the square-law damper F_d = c(a_d) |v| v (eq. 5.6)
  with c(a_d) = c_1 / a_d^2 (c_1 the coefficient with the orifice full open) gives the linear
  F_d = K_v v where c(a_d) |v| = K_v, so the law commands the opening
  a_cmd = sqrt(c_1 |v| / K_v), which the drive (``phact.dampers.SemiActiveDamper``) follows
  within its travel (at rest it closes to its least opening; fast, it opens fully, and the
  rendered damping falls below K_v: an orifice only dissipates, and its range is
  c_1 |v| / a_max^2 .. c_1 |v| / a_min^2). K_v = 0 asks for the orifice full open.

It is meant for the damper beyond the force sensor (``[damper] kind = "semi_active"`` with
``environment_side = 1``): on the ram's side the sensor reads the damper's force and the force
loop works against it (Section 6.2.3.1), which the same law on that placement shows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.control.base import Controller
from phact.control.feedback import KF
from phact.control.position import COMMAND_KEY
from phact.parameters import ActuatorParameters
from phact.signals import Signal
from phact.units import DAMPING, FORCE_GAIN, STIFFNESS, QuantityKind
from phact.validation import non_negative, positive

__all__ = ["SemiActiveImpedance", "full_open_damper_coefficient"]

DAMPER_COEFFICIENT = QuantityKind(
    "[force]/([length]/[time])**2", 'a damper coefficient such as "30 lbf/(ft/s)**2"'
)


@njit(error_model="numpy", cache=True, inline="always")
def two_input_current(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
                      parameters):
    """The servovalve's share, A: eq. 5.11 with the spring (and K_vs) only."""
    stiffness, _damping, force_gain, _coefficient, servo_damping = parameters
    desired_force = -stiffness * (x - command) - servo_damping * v
    return force_gain * (desired_force - sensor_force)


@njit(error_model="numpy", cache=True, inline="always")
def two_input_opening(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
                      parameters):
    """The orifice's share: the opening a_cmd = sqrt(c_1 |v| / K_v) at which eq. 5.6 gives
    K_v v (1, full open, for K_v = 0); the drive holds it within its travel."""
    damping, coefficient = parameters[1], parameters[3]
    if damping == 0.0:
        return 1.0
    return math.sqrt(coefficient * abs(v) / damping)


def full_open_damper_coefficient(actuator: ActuatorParameters) -> float:
    """c_1 = rho_oil A_h^3 / (2 (C_do A_d*)^2), N/(m/s)^2: eq. 5.6's coefficient with the
    orifice full open (the set's c times its a_d^2)."""
    return actuator.damper_force_coefficient * actuator.damper_opening ** 2


@dataclass(frozen=True)
class SemiActiveImpedance(Controller):
    """Impedance control with two inputs: ``stiffness`` K_x (N/m) from the servovalve's force
    loop of gain ``force_gain`` K_aK_F (A/N), ``damping`` K_v (N s/m) from the damper's orifice
    of full-open coefficient ``damper_coefficient`` c_1 (N/(m/s)^2, eq. 5.6;
    :func:`full_open_damper_coefficient` of the set), and ``servo_damping`` K_vs (N s/m)
    left to the servovalve (default none). ``signal`` is the set-point x_set (m). Build with
    :meth:`for_actuator` to take c_1 from the parameter set."""

    signal: Signal
    stiffness: float
    damping: float
    force_gain: float
    damper_coefficient: float
    servo_damping: float = 0.0

    KIND = "semi_active_impedance"
    KEYS = (
        COMMAND_KEY,
        Key("stiffness", STIFFNESS, "stiffness K_x the servovalve's force loop renders"),
        Key("damping", DAMPING, "damping K_v the damper's orifice renders (0: full open)"),
        Key("force_gain", FORCE_GAIN, "inner force-loop gain K_aK_F", dimensionless=KF),
        Key("damper_coefficient", DAMPER_COEFFICIENT, "c_1 of eq. 5.6 with the orifice full "
            "open: rho_oil A_h^3 / (2 (C_do A_d*)^2), 2.73 lbf/(ft/s)**2 for thesis1983"),
        Key("servo_damping", DAMPING, "damping K_vs left to the servovalve's force loop", 0.0),
    )
    PACKED = ("stiffness", "damping", "force_gain", "damper_coefficient", "servo_damping")
    current = two_input_current
    damper_command = two_input_opening

    def __post_init__(self) -> None:
        non_negative("control.stiffness", self.stiffness,
                     'must be a stiffness >= 0 in N/m (e.g. "300 lbf/ft")')
        non_negative("control.damping", self.damping,
                     'must be a damping >= 0 in N s/m (e.g. "5 lbf*s/ft"); an orifice only '
                     "dissipates")
        positive("control.force_gain", self.force_gain,
                 'must be a positive force gain K_aK_F in A/N (e.g. "0.1 mA/lbf")')
        positive("control.damper_coefficient", self.damper_coefficient,
                 'must be the damper\'s positive c_1 in N/(m/s)^2 (e.g. "2.7 lbf/(ft/s)**2"): '
                 "without it the law cannot set the opening")
        non_negative("control.servo_damping", self.servo_damping,
                     'must be a damping >= 0 in N s/m (e.g. "0 lbf*s/ft")')

    @classmethod
    def for_actuator(cls, signal: Signal, actuator: ActuatorParameters, stiffness: float,
                     damping: float, force_gain: float,
                     servo_damping: float = 0.0) -> SemiActiveImpedance:
        """With c_1 from ``actuator`` (:func:`full_open_damper_coefficient`), SI."""
        return cls(signal, stiffness, damping, force_gain,
                   full_open_damper_coefficient(actuator), servo_damping)

    @property
    def loop_gains(self) -> tuple[float, float, float]:
        """(K_aK_F K_x, K_aK_F K_vs, K_aK_F) of eq. B.1: the servovalve's loop (the orifice's
        square law has no slope at rest, so a small signal does not see it)."""
        return (self.force_gain * self.stiffness, self.force_gain * self.servo_damping,
                self.force_gain)
