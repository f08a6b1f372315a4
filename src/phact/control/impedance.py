"""The impedance controller of Section 5.4: an inner force loop under outer stiffness and damping.

I = -K_a K_F [K_x (x - x_set) + K_v (v - v_set) + F_td] (eq. 5.11 with the sign of F_td of
eq. B.4; F_td is the force the ram passes to its environment, +x, as in eq. B.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.control.open_loop import _stateless
from phact.control.position import check_non_negative
from phact.errors import ParameterError
from phact.parameters.reference import ReferenceVariables
from phact.signals import Signal


@njit(error_model="numpy", cache=True, inline="always")
def _impedance_current(
    t: float,
    command: float,
    x: float,
    v: float,
    sensor_force: float,
    pressure_left: float,
    pressure_right: float,
    y: np.ndarray,
    offset: int,
    p: np.ndarray,
    at: int,
) -> float:
    # The bracket is the force error: the force the environment should feel, -K_x (x - x_set)
    # - K_v (v - v_set), less the force it does feel, F_td (eq. B.4).
    desired_force = -p[at] * (x - command) - p[at + 1] * (v - p[at + 3])
    return p[at + 2] * (desired_force - sensor_force)


_STIFFNESS = (
    "zero asks for a backdrivable ram (pure force control), a negative stiffness pushes the "
    "ram away from its set-point"
)
_DAMPING = "a negative damping feeds the motion it measures"


@dataclass(frozen=True)
class ImpedanceController:
    """Servo current that makes the ram feel like a spring and damper (eqs. 5.11, B.4).

    ``signal`` is the set-point position x_set (m); ``stiffness`` K_x (N/m) and ``damping``
    K_v (N s/m) are the impedance asked of the interaction port; ``force_gain`` K_aK_F (A/N)
    is the inner force loop's gain (servo-amplifier gain times force gain); and
    ``velocity_setpoint`` v_set (m/s) is the velocity the damping acts about (zero in all of
    the thesis's tests). As K_F grows the port's impedance tends to M_L s^2 + (b_L + K_v) s
    + K_x (eq. 5.13); a finite K_F is stable only up to a limit (Figs. 5-5 and 6-1).

    Linearly this is eq. B.1 with gains (K_aK_F K_x, K_aK_F K_v, K_aK_F): see ``loop_gains``.
    """

    signal: Signal
    stiffness: float
    force_gain: float
    damping: float = 0.0
    velocity_setpoint: float = 0.0

    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    COMMAND_UNIT: ClassVar[str] = "m"
    current: ClassVar = _impedance_current
    derivatives: ClassVar = _stateless

    def __post_init__(self) -> None:
        check_non_negative(
            "control.stiffness", self.stiffness, 'in N/m (e.g. "300 lbf/ft")', _STIFFNESS
        )
        check_non_negative(
            "control.damping", self.damping, 'in N s/m (e.g. "5 lbf*s/ft")', _DAMPING
        )
        if not math.isfinite(self.force_gain) or self.force_gain <= 0.0:
            raise ParameterError(
                "control.force_gain", self.force_gain,
                'must be a positive force gain K_aK_F in A/N (e.g. "0.5 mA/lbf"); without the '
                "inner force loop the outer stiffness and damping have no effect",
            )
        if not math.isfinite(self.velocity_setpoint):
            raise ParameterError(
                "control.velocity_setpoint", self.velocity_setpoint,
                'must be a finite velocity (e.g. "0 in/s")',
            )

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
    ) -> ImpedanceController:
        """Build from the dimensionless gains of eq. B.5.

        In B.5 k_x s_x and k_v s_v are forces over A_p P*, so k_x = K_x/K* and k_v = K_v/b*
        (not B.3's k_x, which the text says it reuses; docs/thesis-errata.md); k_f =
        K_aK_F A_p P*/I* as in B.3. ``reference`` is ``reference_variables(params)``.
        """
        check_non_negative("control.kx", kx, "(dimensionless k_x = K_x/K*)", _STIFFNESS)
        check_non_negative("control.kv", kv, "(dimensionless k_v = K_v/b*)", _DAMPING)
        if not math.isfinite(kf) or kf <= 0.0:
            raise ParameterError(
                "control.kf", kf, "must be a positive k_f = K_a K_F A_p P*/I* (B.3), e.g. 2"
            )
        return cls(
            signal=signal,
            stiffness=kx * reference.stiffness,
            damping=kv * reference.damping,
            force_gain=kf * reference.current / reference.force,
            velocity_setpoint=velocity_setpoint,
        )

    @property
    def loop_gains(self) -> tuple[float, float, float]:
        """(K_aK_x, K_aK_v, K_aK_F) of eq. B.1 that this law equals, SI (A/m, A s/m, A/N)."""
        return (
            self.force_gain * self.stiffness,
            self.force_gain * self.damping,
            self.force_gain,
        )

    def parameters(self) -> np.ndarray:
        """Packed [K_x, K_v, K_aK_F, v_set] (N/m, N s/m, A/N, m/s) for the compiled kernel."""
        return np.array(
            [self.stiffness, self.damping, self.force_gain, self.velocity_setpoint]
        )

    def initial_state(self) -> np.ndarray:
        """No states of its own."""
        return np.zeros(0)
