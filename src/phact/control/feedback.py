"""Position, velocity and force feedback, I = -K_a [K_F F_td + K_v v + K_x (x - x_set)] (B.1)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Dimensionless, Key
from phact.control.base import (
    check_open_loop_gain,
    check_position_gain,
    dimensional_gain,
)
from phact.control.position import COMMAND_KEY, KX, position_error_current
from phact.control.signal_path import SIGNAL_PATH_KEYS, SignalPathController
from phact.control.variants import measured_variants
from phact.parameters.reference import ReferenceVariables
from phact.signals import Signal
from phact.units import FORCE_GAIN, POSITION_GAIN, VELOCITY_GAIN

__all__ = [
    "KF",
    "KV",
    "FeedbackWithPressureSensors",
    "FeedbackWithSignalPath",
    "PositionVelocityForceFeedback",
]

KV = Dimensionless(
    "kv", "dimensionless k_v = K_a K_v v*/I*, B.3", lambda ref: ref.current / ref.velocity
)
KF = Dimensionless(
    "kf", "dimensionless k_f = K_a K_F A_p P*/I*, B.3", lambda ref: ref.current / ref.force
)


@njit(error_model="numpy", cache=True, inline="always")
def feedback_current(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> float:
    # Eq. B.1 with v_o = 0 and x_o = x_set. The position term is PositionFeedback's own kernel
    # (it reads K_a K_x packed first). With K_a K_v and K_a K_F zero the result is the
    # position term minus exact zeros, so a pure position loop is the same arithmetic.
    _position_gain, velocity_gain, force_gain = parameters
    position_term = position_error_current(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    return position_term - velocity_gain * v - force_gain * sensor_force


_VELOCITY = "velocity (negative damping)"
_FORCE = "the sensor force (it drives the chamber pressures to supply and exhaust)"


def _check_rate_gain(field: str, gain: float, unit: str, measured: str) -> None:
    """Raise ParameterError unless a velocity or force gain is finite and >= 0."""
    check_open_loop_gain(
        field, gain, unit,
        f"a negative gain is positive feedback of {measured}, which feeds the motion or force "
        "it measures instead of opposing it",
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

    The law sees the rig's signal path and pressure sensors, the keyword-only options of
    :class:`~phact.control.signal_path.SignalPathController` (ideal by default): any of them
    set makes this its variant, a :class:`FeedbackWithSignalPath` or, with a
    ``pressure_feedback_gain``, a :class:`FeedbackWithPressureSensors`.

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
    PACKED = ("position_gain", "velocity_gain", "force_gain")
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
        cls, signal: Signal, kx: float, kv: float = 0.0, kf: float = 0.0, *,
        reference: ReferenceVariables, **signal_path: float,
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


# The law through the rig's signal path, and with the chamber pressure sensors besides
# (``phact.control.variants``): the variants its constructor returns for those options.
FeedbackWithSignalPath, FeedbackWithPressureSensors = measured_variants(
    PositionVelocityForceFeedback, "FeedbackWithSignalPath", "FeedbackWithPressureSensors",
    "Eq. B.1",
)
