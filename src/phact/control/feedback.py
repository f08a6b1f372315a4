"""Position, velocity and force feedback, I = -K_a [K_F F_td + K_v v + K_x (x - x_set)] (B.1)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numba import njit

from phact.components import Dimensionless, Key
from phact.control.base import (
    check_open_loop_gain,
    check_position_gain,
    dimensional_gain,
)
from phact.control.position import COMMAND_KEY, KX, position_error_current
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
from phact.units import FORCE_GAIN, POSITION_GAIN, VELOCITY_GAIN

if TYPE_CHECKING:  # annotations only (phact.simulation is a layer above this one)
    from phact.parameters import ActuatorParameters
    from phact.simulation import InitialState

__all__ = ["FeedbackWithPressureSensors", "FeedbackWithSignalPath", "PositionVelocityForceFeedback"]


@njit(error_model="numpy", cache=True, inline="always")
def feedback_current(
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
    # Eq. B.1 with v_o = 0 and x_o = x_set. The position term is PositionFeedback's own kernel
    # (it reads K_a K_x packed first). With K_a K_v and K_a K_F zero the result is the
    # position term minus exact zeros, so a pure position loop is the same arithmetic.
    _position_gain, velocity_gain, force_gain = parameters
    position_term = position_error_current(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    return position_term - velocity_gain * v - force_gain * sensor_force


@njit(error_model="numpy", cache=True, inline="always")
def sensed_feedback_current(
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
    """Eq. B.1 on the measured velocity and force, through the servo amplifier, A."""
    law, path = parameters[:3], parameters[3:]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    demand = feedback_current(
        t, command, x, velocity, force, pressure_left, pressure_right, (), law
    )
    return amplifier_output(demand, states, path)


@njit(error_model="numpy", cache=True, inline="always")
def sensed_feedback_derivatives(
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
    """Rates of the signal path's states (v_m, F_m, I), the amplifier driven by eq. B.1."""
    law, path = parameters[:3], parameters[3:]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    demand = feedback_current(
        t, command, x, velocity, force, pressure_left, pressure_right, (), law
    )
    return signal_path_rates(t, v, sensor_force, demand, states, path)


_VELOCITY = "velocity (negative damping)"
_FORCE = "the sensor force (it drives the chamber pressures to supply and exhaust)"


def _check_rate_gain(field: str, gain: float, unit: str, measured: str) -> None:
    """Raise ParameterError unless a velocity or force gain is finite and >= 0."""
    check_open_loop_gain(
        field, gain, unit,
        f"a negative gain is positive feedback of {measured}, which feeds the motion or force "
        "it measures instead of opposing it",
    )


KV = Dimensionless(
    "kv", "dimensionless k_v = K_a K_v v*/I*, B.3", lambda ref: ref.current / ref.velocity
)
KF = Dimensionless(
    "kf", "dimensionless k_f = K_a K_F A_p P*/I*, B.3", lambda ref: ref.current / ref.force
)


@dataclass(frozen=True)
class PositionVelocityForceFeedback(SignalPathController):
    """Servo current from position error, velocity and sensor force (eq. B.1, Section 4.4).

    I = K_aK_x (x_set - x) - K_aK_v v - K_aK_F F_td. F_td is the force transducer's reading at
    the interaction port, the force the ram passes to its environment, positive along +x (eqs.
    4.8/4.9). With the velocity and force gains zero this is
    :class:`~phact.control.PositionFeedback`. The thesis's dimensionless gains (Appendix B,
    B.3) are k_x = K_aK_x x*/I*, k_v = K_aK_v v*/I*, k_f = K_aK_F A_p P*/I*: build from them
    with ``from_dimensionless``, read them back with
    ``phact.parameters.reference.dimensionless_{position,velocity,force}_gain``.

    The law sees the rig's signal path (``phact.control.signal_path``): the keyword-only
    ``velocity_filter``, ``force_filter``, ``force_noise``, ``force_noise_bandwidth``,
    ``noise_seed``, ``amplifier_bandwidth`` and ``current_limit``, ideal by default; any of
    them set makes this a :class:`FeedbackWithSignalPath`.

    Attributes
    ----------
    signal : Signal
        The command position x_set, m.
    position_gain : float
        K_aK_x, A/m, > 0 (the only gain that must be positive).
    velocity_gain : float
        K_aK_v, A/(m/s), >= 0 (default 0).
    force_gain : float
        K_aK_F, A/N, >= 0 (default 0).
    """

    signal: Signal
    position_gain: float
    velocity_gain: float = 0.0
    force_gain: float = 0.0

    KIND = "feedback"
    KEYS = (
        COMMAND_KEY,
        Key("position_gain", POSITION_GAIN, "position gain K_aK_x", dimensionless=KX),
        Key("velocity_gain", VELOCITY_GAIN, "velocity gain K_aK_v", 0.0, dimensionless=KV),
        Key("force_gain", FORCE_GAIN, "force gain K_aK_F", 0.0, dimensionless=KF),
        *SIGNAL_PATH_KEYS,
    )
    PACKED: ClassVar[tuple[str, ...]] = ("position_gain", "velocity_gain", "force_gain")
    current = feedback_current

    def __post_init__(self) -> None:
        check_position_gain(
            "control.position_gain", self.position_gain, 'in A/m (e.g. "28 mA/ft")'
        )
        _check_rate_gain(
            "control.velocity_gain", self.velocity_gain, 'in A/(m/s) (e.g. "0.5 mA/(ft/s)")',
            _VELOCITY,
        )
        _check_rate_gain(
            "control.force_gain", self.force_gain, 'in A/N (e.g. "0.1 mA/lbf")', _FORCE
        )
        self.check_signal_path()

    @classmethod
    def from_dimensionless(
        cls,
        signal: Signal,
        kx: float,
        kv: float = 0.0,
        kf: float = 0.0,
        *,
        reference: ReferenceVariables,
        **signal_path: float,
    ) -> PositionVelocityForceFeedback:
        """Build from the dimensionless gains k_x, k_v, k_f of Appendix B (B.3).

        ``reference`` is ``phact.parameters.reference_variables(params)``: its x* (m), v*
        (m/s), A_p P* (N) and I* (A) make the gains dimensional; ``signal_path`` are the
        signal path's options (SI, see the class).
        """
        check_position_gain("control.kx", kx, "(dimensionless k_x = K_a K_x x*/I*)")
        _check_rate_gain("control.kv", kv, "(dimensionless k_v = K_a K_v v*/I*)", _VELOCITY)
        _check_rate_gain("control.kf", kf, "(dimensionless k_f = K_a K_F A_p P*/I*)", _FORCE)
        current = reference.current
        return cls(
            signal=signal,
            position_gain=dimensional_gain(kx, reference.position, current),
            velocity_gain=dimensional_gain(kv, reference.velocity, current),
            force_gain=dimensional_gain(kf, reference.force, current),
            **signal_path,
        )

    @property
    def loop_gains(self) -> tuple[float, float, float]:
        """(K_aK_x [A/m], K_aK_v [A/(m/s)], K_aK_F [A/N]) of eq. B.1."""
        return (self.position_gain, self.velocity_gain, self.force_gain)


class FeedbackWithSignalPath(PositionVelocityForceFeedback):
    """Eq. B.1 on the measured velocity and force, through the servo amplifier: the variant of
    ``feedback`` its constructor returns when an element of the signal path is not ideal."""

    KIND = "feedback+signal_path"
    VARIANT = True
    PACKED = PositionVelocityForceFeedback.PACKED + SIGNAL_PATH_PACKED
    N_STATES = len(SIGNAL_PATH_STATES)
    STATE_NAMES = SIGNAL_PATH_STATES
    STATE_UNITS = SIGNAL_PATH_UNITS
    current = sensed_feedback_current
    derivatives = sensed_feedback_derivatives




@njit(error_model="numpy", cache=True, inline="always")
def _pressure_feedback_demand(t, command, x, v, sensor_force, pressure_left, pressure_right,
                            states, parameters):
    """Eq. B.1 on the measured signals less the transient-pressure feedback, A (before the
    amplifier)."""
    law, path, sensors = parameters[:3], parameters[3:10], parameters[10:]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    demand = feedback_current(
        t, command, x, velocity, force, pressure_left, pressure_right, (), law
    )
    return demand - pressure_feedback(t, pressure_left, pressure_right, states, sensors, path[4])


@njit(error_model="numpy", cache=True, inline="always")
def pressure_feedback_current(t, command, x, v, sensor_force, pressure_left, pressure_right,
                            states, parameters):
    """Eq. B.1 with transient-pressure feedback, through the servo amplifier, A."""
    demand = _pressure_feedback_demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    return amplifier_output(demand, states, parameters[3:10])


@njit(error_model="numpy", cache=True, inline="always")
def pressure_feedback_derivatives(t, command, x, v, sensor_force, pressure_left,
                                pressure_right, states, parameters):
    """Rates of (v_m, F_m, I, P_Lm, P_Rm, w): the signal path's and the pressure sensors'."""
    path, sensors = parameters[3:10], parameters[10:]
    demand = _pressure_feedback_demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    a, b, c = signal_path_rates(t, v, sensor_force, demand, states, path)
    d, e, f = pressure_rates(t, pressure_left, pressure_right, states, sensors, path[4])
    return a, b, c, d, e, f


class FeedbackWithPressureSensors(PositionVelocityForceFeedback):
    """Eq. B.1 with two chamber pressure sensors and transient-pressure feedback
    (``phact.control.pressure``) besides the signal path: the variant of ``feedback`` its
    constructor returns when ``pressure_feedback_gain`` is not zero."""

    KIND = "feedback+pressure_sensors"
    VARIANT = True
    PACKED = PositionVelocityForceFeedback.PACKED + SIGNAL_PATH_PACKED + PRESSURE_FEEDBACK_PACKED
    N_STATES = len(PRESSURE_STATES)
    STATE_NAMES = PRESSURE_STATES
    STATE_UNITS = PRESSURE_UNITS
    current = pressure_feedback_current
    derivatives = pressure_feedback_derivatives

    def initial_state_in(self, actuator: ActuatorParameters, initial: InitialState
                         ) -> np.ndarray:
        """The sensors at the chambers' initial pressures (``pressure_initial_state``)."""
        return pressure_initial_state(initial.pressure_left, initial.pressure_right)


PositionVelocityForceFeedback.WITH_SIGNAL_PATH = FeedbackWithSignalPath
PositionVelocityForceFeedback.WITH_PRESSURE_SENSORS = FeedbackWithPressureSensors
