"""Full-state feedback through a position observer (Section 6.3.2.2), as a controller with states.

I = -K (x_hat - x_ref), x_ref = [x_set, 0, 0, 0]; the estimate x_hat = [x, v, P_L - P_R, z]
follows the linear model of eqs. 4.3-4.5 corrected by the position measurement:
x_hat' = A x_hat + B I + L (x - x_hat_1). Its four states are the controller's own. The
gain, model and observer come from :mod:`phact.analysis.linear.state_feedback` (``phact
design``); the load pressure is the deviation from the operating point the model was
linearized at (equal chamber pressures at the centre of the stroke).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.control.base import Controller
from phact.control.position import COMMAND_KEY
from phact.errors import ParameterError
from phact.signals import Signal

__all__ = ["ObserverStateFeedback"]

_N = 4


@njit(error_model="numpy", cache=True, inline="always")
def observer_feedback_current(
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
    """-K (x_hat - x_ref), A: the gain K packed first."""
    return -(parameters[0] * (states[0] - command) + parameters[1] * states[1]
             + parameters[2] * states[2] + parameters[3] * states[3])


@njit(error_model="numpy", cache=True, inline="always")
def observer_rates(
    t: float,
    command: float,
    x: float,
    v: float,
    sensor_force: float,
    pressure_left: float,
    pressure_right: float,
    states: tuple,
    parameters: tuple,
) -> tuple[float, float, float, float]:
    """x_hat' = A x_hat + B I + L (x - x_hat_1), packed [K | A row-major | B | L]."""
    current = observer_feedback_current(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    innovation = x - states[0]
    # Unrolled: compiled without the runtime that lists need.
    p, e = parameters, states
    r0 = p[4] * e[0] + p[5] * e[1] + p[6] * e[2] + p[7] * e[3]
    r1 = p[8] * e[0] + p[9] * e[1] + p[10] * e[2] + p[11] * e[3]
    r2 = p[12] * e[0] + p[13] * e[1] + p[14] * e[2] + p[15] * e[3]
    r3 = p[16] * e[0] + p[17] * e[1] + p[18] * e[2] + p[19] * e[3]
    return (
        r0 + p[20] * current + p[24] * innovation,
        r1 + p[21] * current + p[25] * innovation,
        r2 + p[22] * current + p[26] * innovation,
        r3 + p[23] * current + p[27] * innovation,
    )


def _vector(name: str, values, size: int) -> tuple[float, ...]:
    array = np.asarray(values, float).reshape(-1)
    if array.size != size or not np.all(np.isfinite(array)):
        raise ParameterError(
            f"control.{name}", values,
            f"must be {size} finite numbers (SI, states x, v, P_L - P_R, z)",
        )
    return tuple(float(value) for value in array)


@dataclass(frozen=True)
class ObserverStateFeedback(Controller):
    """State feedback ``gain`` K [A/m, A s/m, A/Pa, A/m] on the estimate of a position
    observer of the model ``state_matrix`` A (4 x 4, 1/s etc.), ``input_vector`` B (per A)
    with observer gain ``observer_gain`` L; ``signal`` is the set-point x_set (m);
    ``initial_estimate`` x_hat(0) (SI, default the ram at rest at 0).

    Built in Python from a design (:meth:`from_design`); scenario files do not name it.
    """

    signal: Signal
    gain: tuple[float, ...]
    state_matrix: tuple[float, ...]
    input_vector: tuple[float, ...]
    observer_gain: tuple[float, ...]
    initial_estimate: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)

    KIND = "observer_state_feedback"
    KEYS = (COMMAND_KEY,)
    # One entry per packed float, named by the field it comes from (parameters() flattens).
    PACKED = (("gain",) * _N + ("state_matrix",) * (_N * _N) + ("input_vector",) * _N
              + ("observer_gain",) * _N)
    N_STATES = _N
    STATE_NAMES = ("estimated_position", "estimated_velocity", "estimated_load_pressure",
                   "estimated_spool_position")
    STATE_UNITS = ("m", "m/s", "Pa", "m")
    current = observer_feedback_current
    derivatives = observer_rates

    def __post_init__(self) -> None:
        for name, size in (("gain", _N), ("state_matrix", _N * _N), ("input_vector", _N),
                           ("observer_gain", _N), ("initial_estimate", _N)):
            object.__setattr__(self, name, _vector(name, getattr(self, name), size))

    @classmethod
    def from_design(cls, signal: Signal, design, observer_gain, **others) -> ObserverStateFeedback:
        """From a :class:`~phact.analysis.linear.state_feedback.StateFeedbackDesign` with
        spool dynamics (four states) and its observer gain L."""
        if len(design.states) != _N:
            raise ParameterError(
                "design", design.states,
                "must be designed with spool dynamics (four states: --spool), the non-linear "
                "model's spool has its lag",
            )
        return cls(signal, tuple(design.gain), tuple(np.asarray(design.A).ravel()),
                   tuple(np.asarray(design.B).ravel()), tuple(observer_gain), **others)

    def parameters(self) -> np.ndarray:
        """[K | A row-major | B | L], 28 floats, SI."""
        return np.concatenate([self.gain, self.state_matrix, self.input_vector,
                               self.observer_gain]).astype(float)

    def initial_state(self) -> np.ndarray:
        """The observer's estimate at t = 0."""
        return np.asarray(self.initial_estimate, float)

    def fastest_rate(self) -> float | None:
        """The fastest observer error pole, 1/s, so that the default step resolves it."""
        A = np.asarray(self.state_matrix).reshape(_N, _N)
        C = np.zeros(_N)
        C[0] = 1.0
        return float(np.max(np.abs(np.linalg.eigvals(A - np.outer(self.observer_gain, C)))))
