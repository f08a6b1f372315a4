"""The impedance controller of Section 5.4: an inner force loop under outer stiffness and damping.

I = -K_a K_F [K_x (x - x_set) + K_v (v - v_set) + F_td] (eq. 5.11 with the sign of F_td of
eq. B.4; F_td is the force the ram passes to its environment, +x, as in eq. B.1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numba import njit

from phact.components import Dimensionless, Key
from phact.control.base import check_open_loop_gain
from phact.control.feedback import KF
from phact.control.position import COMMAND_KEY
from phact.control.pressure import (
    PRESSURE_STATES,
    PRESSURE_UNITS,
    pressure_feedback,
    pressure_initial_state,
    pressure_rates,
)
from phact.control.signal_path import (
    PRESSURE_FEEDBACK_PACKED,
    SIGNAL_PATH_KEYS,
    SIGNAL_PATH_PACKED,
    SIGNAL_PATH_STATES,
    SIGNAL_PATH_UNITS,
    SignalPathController,
    amplifier_output,
    measured_signals,
    signal_path_rates,
)
from phact.parameters.reference import ReferenceVariables
from phact.signals import Signal
from phact.units import DAMPING, FORCE_GAIN, STIFFNESS, VELOCITY
from phact.validation import finite, positive

if TYPE_CHECKING:  # annotations only (phact.simulation is a layer above this one)
    from phact.parameters import ActuatorParameters
    from phact.simulation import InitialState

__all__ = ["ImpedanceController", "ImpedanceWithPressureSensors", "ImpedanceWithSignalPath"]


@njit(error_model="numpy", cache=True, inline="always")
def impedance_current(
    t: float,
    command: float,
    x: float,
    v: float,
    sensor_force: float,
    pressure_left: float,
    pressure_right: float,
    states: tuple,
    parameters: tuple,
) -> float:
    # The bracket is the force error: the force the environment should feel,
    # -K_x (x - x_set) - K_v (v - v_set), less the force it does feel, F_td (B.4).
    stiffness, damping, force_gain, velocity_setpoint = parameters
    desired_force = -stiffness * (x - command) - damping * (v - velocity_setpoint)
    return force_gain * (desired_force - sensor_force)


@njit(error_model="numpy", cache=True, inline="always")
def sensed_impedance_current(
    t: float,
    command: float,
    x: float,
    v: float,
    sensor_force: float,
    pressure_left: float,
    pressure_right: float,
    states: tuple,
    parameters: tuple,
) -> float:
    """Eq. 5.11 on the measured velocity and force, through the servo amplifier, A."""
    law, path = parameters[:4], parameters[4:]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    demand = impedance_current(
        t, command, x, velocity, force, pressure_left, pressure_right, (), law
    )
    return amplifier_output(demand, states, path)


@njit(error_model="numpy", cache=True, inline="always")
def sensed_impedance_derivatives(
    t: float,
    command: float,
    x: float,
    v: float,
    sensor_force: float,
    pressure_left: float,
    pressure_right: float,
    states: tuple,
    parameters: tuple,
) -> tuple[float, float, float]:
    """Rates of the signal path's states (v_m, F_m, I), the amplifier driven by eq. 5.11."""
    law, path = parameters[:4], parameters[4:]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    demand = impedance_current(
        t, command, x, velocity, force, pressure_left, pressure_right, (), law
    )
    return signal_path_rates(t, v, sensor_force, demand, states, path)


_STIFFNESS = (
    "zero asks for a backdrivable ram (pure force control), a negative stiffness pushes the "
    "ram away from its set-point"
)
_DAMPING = "a negative damping feeds the motion it measures"
_FORCE_GAIN = (
    'must be a positive force gain K_aK_F in A/N (e.g. "0.5 mA/lbf"); without the inner force '
    "loop the outer stiffness and damping have no effect"
)


@dataclass(frozen=True)
class ImpedanceController(SignalPathController):
    """Servo current that makes the ram feel like a spring and damper (eqs. 5.11, B.4).

    As K_F grows the port's impedance tends to M_L s^2 + (b_L + K_v) s + K_x (eq. 5.13); a
    finite K_F is stable only up to a limit (Figs. 5-5 and 6-1). Linearly this is eq. B.1 with
    gains (K_aK_F K_x, K_aK_F K_v, K_aK_F): see ``loop_gains``.

    The law sees the rig's signal path (``phact.control.signal_path``): the keyword-only
    ``velocity_filter``, ``force_filter``, ``force_noise``, ``force_noise_bandwidth``,
    ``noise_seed``, ``amplifier_bandwidth`` and ``current_limit``, ideal by default; any of
    them set makes this an :class:`ImpedanceWithSignalPath`.

    Attributes
    ----------
    signal : Signal
        The set-point position x_set, m.
    stiffness : float
        K_x, the stiffness asked of the interaction port, N/m, >= 0.
    force_gain : float
        K_aK_F, the inner force loop's gain (servo-amplifier gain times force gain), A/N,
        > 0.
    damping : float
        K_v, the damping asked of the port, N s/m, >= 0 (default 0).
    velocity_setpoint : float
        v_set, the velocity the damping acts about, m/s (default 0, as in all of the
        thesis's tests).
    """

    signal: Signal
    stiffness: float
    force_gain: float
    damping: float = 0.0
    velocity_setpoint: float = 0.0

    KIND = "impedance"
    KEYS = (
        COMMAND_KEY,
        Key("stiffness", STIFFNESS, "stiffness K_x asked of the port", dimensionless=Dimensionless(
            "kx", "dimensionless k_x = K_x/K*, B.5, e.g. 2", lambda ref: ref.stiffness
        )),
        Key("damping", DAMPING, "damping K_v asked of the port", 0.0, dimensionless=Dimensionless(
            "kv", "dimensionless k_v = K_v/b*, B.5", lambda ref: ref.damping
        )),
        Key("force_gain", FORCE_GAIN, "inner force-loop gain K_aK_F", dimensionless=KF),
        Key("velocity_setpoint", VELOCITY, "velocity v_set the damping acts about", 0.0),
        *SIGNAL_PATH_KEYS,
    )
    PACKED: ClassVar[tuple[str, ...]] = ("stiffness", "damping", "force_gain", "velocity_setpoint")
    current = impedance_current

    def __post_init__(self) -> None:
        check_open_loop_gain(
            "control.stiffness", self.stiffness, 'in N/m (e.g. "300 lbf/ft")', _STIFFNESS
        )
        check_open_loop_gain(
            "control.damping", self.damping, 'in N s/m (e.g. "5 lbf*s/ft")', _DAMPING
        )
        positive("control.force_gain", self.force_gain, _FORCE_GAIN)
        finite(
            "control.velocity_setpoint", self.velocity_setpoint,
            'must be a finite velocity (e.g. "0 in/s")',
        )
        self.check_signal_path()

    @classmethod
    def from_dimensionless(
        cls,
        signal: Signal,
        kx: float,
        kf: float,
        kv: float = 0.0,
        *,
        reference: ReferenceVariables,
        velocity_setpoint: float = 0.0,
        **signal_path: float,
    ) -> ImpedanceController:
        """Build from the dimensionless gains of eq. B.5.

        In B.5 k_x s_x and k_v s_v are forces over A_p P*, so k_x = K_x/K* and k_v = K_v/b*
        (not B.3's k_x, which the text says it reuses; docs/thesis-errata.md); k_f =
        K_aK_F A_p P*/I* as in B.3. ``reference`` is ``reference_variables(params)``;
        ``signal_path`` are the signal path's options (SI, see the class).
        """
        check_open_loop_gain("control.kx", kx, "(dimensionless k_x = K_x/K*)", _STIFFNESS)
        check_open_loop_gain("control.kv", kv, "(dimensionless k_v = K_v/b*)", _DAMPING)
        positive("control.kf", kf, "must be a positive k_f = K_a K_F A_p P*/I* (B.3), e.g. 2")
        return cls(
            signal=signal,
            stiffness=kx * reference.stiffness,
            damping=kv * reference.damping,
            force_gain=kf * reference.current / reference.force,
            velocity_setpoint=velocity_setpoint,
            **signal_path,
        )

    @property
    def loop_gains(self) -> tuple[float, float, float]:
        """(K_aK_x, K_aK_v, K_aK_F) of eq. B.1 that this law equals, SI (A/m, A s/m, A/N)."""
        return (
            self.force_gain * self.stiffness,
            self.force_gain * self.damping,
            self.force_gain,
        )


class ImpedanceWithSignalPath(ImpedanceController):
    """Eq. 5.11 on the measured velocity and force, through the servo amplifier: the variant
    of ``impedance`` its constructor returns when an element of the signal path is not ideal."""

    KIND = "impedance+signal_path"
    VARIANT = True
    PACKED = ImpedanceController.PACKED + SIGNAL_PATH_PACKED
    N_STATES = len(SIGNAL_PATH_STATES)
    STATE_NAMES = SIGNAL_PATH_STATES
    STATE_UNITS = SIGNAL_PATH_UNITS
    current = sensed_impedance_current
    derivatives = sensed_impedance_derivatives




@njit(error_model="numpy", cache=True, inline="always")
def _pressure_impedance_demand(t, command, x, v, sensor_force, pressure_left, pressure_right,
                            states, parameters):
    """Eq. 5.11 on the measured signals less the transient-pressure feedback, A (before the
    amplifier)."""
    law, path, sensors = parameters[:4], parameters[4:11], parameters[11:]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    demand = impedance_current(
        t, command, x, velocity, force, pressure_left, pressure_right, (), law
    )
    return demand - pressure_feedback(t, pressure_left, pressure_right, states, sensors, path[4])


@njit(error_model="numpy", cache=True, inline="always")
def pressure_impedance_current(t, command, x, v, sensor_force, pressure_left, pressure_right,
                            states, parameters):
    """Eq. 5.11 with transient-pressure feedback, through the servo amplifier, A."""
    demand = _pressure_impedance_demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    return amplifier_output(demand, states, parameters[4:11])


@njit(error_model="numpy", cache=True, inline="always")
def pressure_impedance_derivatives(t, command, x, v, sensor_force, pressure_left,
                                pressure_right, states, parameters):
    """Rates of (v_m, F_m, I, P_Lm, P_Rm, w): the signal path's and the pressure sensors'."""
    path, sensors = parameters[4:11], parameters[11:]
    demand = _pressure_impedance_demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    a, b, c = signal_path_rates(t, v, sensor_force, demand, states, path)
    d, e, f = pressure_rates(t, pressure_left, pressure_right, states, sensors, path[4])
    return a, b, c, d, e, f


class ImpedanceWithPressureSensors(ImpedanceController):
    """Eq. 5.11 with two chamber pressure sensors and transient-pressure feedback
    (``phact.control.pressure``) besides the signal path: the variant of ``impedance`` its
    constructor returns when ``pressure_feedback_gain`` is not zero."""

    KIND = "impedance+pressure_sensors"
    VARIANT = True
    PACKED = ImpedanceController.PACKED + SIGNAL_PATH_PACKED + PRESSURE_FEEDBACK_PACKED
    N_STATES = len(PRESSURE_STATES)
    STATE_NAMES = PRESSURE_STATES
    STATE_UNITS = PRESSURE_UNITS
    current = pressure_impedance_current
    derivatives = pressure_impedance_derivatives

    def initial_state_in(self, actuator: ActuatorParameters, initial: InitialState
                         ) -> np.ndarray:
        """The sensors at the chambers' initial pressures (``pressure_initial_state``)."""
        return pressure_initial_state(initial.pressure_left, initial.pressure_right)


ImpedanceController.WITH_SIGNAL_PATH = ImpedanceWithSignalPath
ImpedanceController.WITH_PRESSURE_SENSORS = ImpedanceWithPressureSensors
