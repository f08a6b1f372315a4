"""The impedance controller of Section 5.4: an inner force loop under outer stiffness and damping.

I = -K_a K_F [K_x (x - x_set) + K_v (v - v_set) + F_td] (eq. 5.11 with the sign of F_td of
eq. B.4; F_td is the force the ram passes to its environment, +x, as in eq. B.1).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Dimensionless, Key
from phact.control.base import check_open_loop_gain
from phact.control.feedback import KF
from phact.control.position import COMMAND_KEY
from phact.control.signal_path import SIGNAL_PATH_KEYS, SignalPathController
from phact.control.variants import measured_variants
from phact.parameters.reference import ReferenceVariables
from phact.signals import Signal
from phact.units import DAMPING, FORCE_GAIN, STIFFNESS, VELOCITY
from phact.validation import finite, positive

__all__ = [
    "DAMPING_KEY",
    "STIFFNESS_KEY",
    "VELOCITY_SETPOINT_KEY",
    "ImpedanceController",
    "ImpedanceWithPressureSensors",
    "ImpedanceWithSignalPath",
]


@njit(error_model="numpy", cache=True, inline="always")
def impedance_current(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> float:
    # The bracket is the force error: the force the environment should feel,
    # -K_x (x - x_set) - K_v (v - v_set), less the force it does feel, F_td (B.4).
    stiffness, damping, force_gain, velocity_setpoint = parameters
    desired_force = -stiffness * (x - command) - damping * (v - velocity_setpoint)
    return force_gain * (desired_force - sensor_force)


_STIFFNESS = (
    "zero asks for a backdrivable ram (pure force control), a negative stiffness pushes the "
    "ram away from its set-point"
)
_DAMPING = "a negative damping feeds the motion it measures"
_FORCE_GAIN = (
    'must be a positive force gain K_aK_F in A/N (e.g. "0.5 mA/lbf"); without the inner force '
    "loop the outer stiffness and damping have no effect"
)

# The impedance asked of the port (eq. 5.11, its dimensionless gains those of B.5): the keys of
# every law that asks for one.
STIFFNESS_KEY = Key(
    "stiffness", STIFFNESS, "stiffness K_x asked of the port",
    dimensionless=Dimensionless(
        "kx", "dimensionless k_x = K_x/K*, B.5, e.g. 2", lambda ref: ref.stiffness
    ),
)
DAMPING_KEY = Key(
    "damping", DAMPING, "damping K_v asked of the port", 0.0,
    dimensionless=Dimensionless("kv", "dimensionless k_v = K_v/b*, B.5", lambda ref: ref.damping),
)
VELOCITY_SETPOINT_KEY = Key("velocity_setpoint", VELOCITY, "velocity v_set the damping acts about",
                            0.0)


@dataclass(frozen=True)
class ImpedanceController(SignalPathController):
    """Servo current that makes the ram feel like a spring and damper (eqs. 5.11, B.4).

    As K_F grows the port's impedance tends to M_L s^2 + (b_L + K_v) s + K_x (eq. 5.13); a
    finite K_F is stable only up to a limit (Figs. 5-5 and 6-1). Linearly this is eq. B.1 with
    gains (K_aK_F K_x, K_aK_F K_v, K_aK_F): see ``loop_gains``.

    The rig's signal path and pressure sensors are options as for
    :class:`~phact.control.PositionVelocityForceFeedback`; its variants are
    :class:`ImpedanceWithSignalPath` and :class:`ImpedanceWithPressureSensors`.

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
        STIFFNESS_KEY,
        DAMPING_KEY,
        Key("force_gain", FORCE_GAIN, "inner force-loop gain K_aK_F", dimensionless=KF),
        VELOCITY_SETPOINT_KEY,
        *SIGNAL_PATH_KEYS,
    )
    PACKED = ("stiffness", "damping", "force_gain", "velocity_setpoint")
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
        cls, signal: Signal, kx: float, kf: float, kv: float = 0.0, *,
        reference: ReferenceVariables, velocity_setpoint: float = 0.0, **signal_path: float,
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


# The law through the rig's signal path, and with the chamber pressure sensors besides
# (``phact.control.variants``): the variants its constructor returns for those options.
ImpedanceWithSignalPath, ImpedanceWithPressureSensors = measured_variants(
    ImpedanceController, "ImpedanceWithSignalPath", "ImpedanceWithPressureSensors", "Eq. 5.11"
)
