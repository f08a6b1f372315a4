"""Full-state feedback through a position observer (Section 6.3.2.2), as a controller with states.

I = -K (x_hat - x_ref), x_ref = [x_set, 0, 0, 0]; the estimate x_hat = [x, v, P_L - P_R, z]
follows the linear model of eqs. 4.3-4.5 corrected by the position measurement:
x_hat' = A x_hat + B I + L (x - x_hat_1). Its four states are the controller's own. The
gain, model and observer come from :mod:`phact.analysis.linear.state_feedback` (``phact
design``); the load pressure is the deviation from the operating point the model was
linearized at (equal chamber pressures at the centre of the stroke). Where the two chamber
pressure sensors are present (Section 6.4.2-2), :class:`ObserverWithPressures` also corrects the
estimate by the measured load pressure: x_hat' = ... + L_p (P_L - P_R - x_hat_3).

A scenario names it as ``kind = "observer_state_feedback"`` with the closed-loop ``poles``
(or the ``gain`` itself, as ``phact design ... --json`` prints it) and optionally the
observer's poles: the design is made when the scenario is read, on the linear model of the
scenario's own actuator and payload (:func:`scenario_design_model`), as ``phact design place``
makes it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.components import Key
from phact.control.base import Controller
from phact.control.position import COMMAND_KEY
from phact.control.signal_path import force_noise
from phact.errors import ParameterError, ScenarioError
from phact.model.linear import open_loop
from phact.signals import Signal
from phact.validation import non_negative, positive

__all__ = ["ObserverStateFeedback", "ObserverWithPressures", "scenario_design_model",
           "stable_poles"]

_N = 4


@njit(error_model="numpy", cache=True, inline="always")
def observer_feedback_current(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> float:
    """-K (x_hat - x_ref), A: the gain K packed first."""
    return -(parameters[0] * (states[0] - command) + parameters[1] * states[1]
             + parameters[2] * states[2] + parameters[3] * states[3])


@njit(error_model="numpy", cache=True, inline="always")
def observer_rates(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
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

    Built in Python from a design (:meth:`from_design`); a scenario gives its closed-loop
    ``poles`` or its ``gain`` and the design is made on the scenario's linear model.
    """

    signal: Signal
    gain: tuple[float, ...]
    state_matrix: tuple[float, ...]
    input_vector: tuple[float, ...]
    observer_gain: tuple[float, ...]
    initial_estimate: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)

    KIND = "observer_state_feedback"
    KEYS = (
        COMMAND_KEY,
        Key("poles", None, "closed-loop poles in rad/s, one per state x, v, P_L - P_R, z, each "
            "real part < 0 (as phact design place --poles); or give gain", default=None,
            numbers=_N, complex_numbers=True),
        Key("gain", None, "the gain K in SI (A/m, A s/m, A/Pa, A/m, as phact design --json "
            "prints it) in place of poles", default=None, numbers=_N),
        Key("observer_poles", None, "the observer's error poles in rad/s, each real part < 0 "
            "(default: the closed loop's, 4 times farther out)", default=None, numbers=_N,
            complex_numbers=True),
    )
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
        spool dynamics (four states) and its observer gain L: 4 numbers (the position
        measured), or 4 x 2 (position and load pressure: an :class:`ObserverWithPressures`,
        ``others`` may give its sensors' noise)."""
        gain = np.asarray(observer_gain, float)
        if gain.ndim == 2 and gain.shape == (_N, 2):
            return ObserverWithPressures.from_design(
                signal, design, gain[:, 0], pressure_observer_gain=tuple(gain[:, 1]), **others)
        if len(design.states) != _N:
            raise ParameterError(
                "design", design.states,
                "must be designed with spool dynamics (four states: --spool), the non-linear "
                "model's spool has its lag",
            )
        return cls(signal, tuple(design.gain), tuple(np.asarray(design.A).ravel()),
                   tuple(np.asarray(design.B).ravel()), tuple(observer_gain), **others)

    @classmethod
    def from_scenario(cls, values: dict, context) -> ObserverStateFeedback:
        """Placed on the linear model of the scenario's actuator and payload: at ``poles`` or
        with ``gain`` (exactly one), the observer at ``observer_poles`` (default 4 times the
        closed loop's)."""
        from phact.analysis.linear.state_feedback import (
            StateFeedbackDesign,
            observer_gain,
            place_design,
        )

        poles, gain = values.get("poles"), values.get("gain")
        if (poles is None) == (gain is None):
            raise ScenarioError("control.poles", poles,
                                "give exactly one of control.poles (closed-loop poles in rad/s) "
                                "and control.gain (K in SI)")
        lp = scenario_design_model(context, cls.KIND)
        if poles is not None:
            design = place_design(lp, stable_poles("control.poles", poles), spool_dynamics=True)
        else:
            plant = open_loop(lp, spool_dynamics=True, with_position=True)
            A, B, K = plant.A, plant.B[:, [0]], np.asarray(gain, float)
            design = StateFeedbackDesign(K, tuple(plant.state_labels),
                                         np.linalg.eigvals(A - B @ K[None, :]), A, B)
            if np.max(design.closed_loop_poles.real) >= 0.0:
                raise ScenarioError(
                    "control.gain", list(gain),
                    "leaves the linear model's closed loop unstable (poles "
                    + ", ".join(f"{p:.4g}" for p in np.sort_complex(design.closed_loop_poles))
                    + " rad/s): give a stabilizing gain, or poles")
        observer = values.get("observer_poles")
        L = observer_gain(design, None if observer is None
                          else stable_poles("control.observer_poles", observer))
        return cls.from_design(values["signal"], design, L)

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


@njit(error_model="numpy", cache=True, inline="always")
def pressure_observer_rates(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> tuple[float, float, float, float]:
    """x_hat' = A x_hat + B I + L_x (x - x_hat_1) + L_p (dP_m - x_hat_3): the position
    observer's rates plus the load-pressure innovation, packed [K | A | B | L_x | L_p | noise
    RMS, bandwidth, seed]; dP_m = P_L - P_R with each sensor's noise."""
    rates = observer_rates(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    rms, bandwidth, seed = parameters[32], parameters[33], parameters[34]
    measured = (pressure_left + force_noise(t, rms, bandwidth, 2.0 * seed + 1.0)
                - pressure_right - force_noise(t, rms, bandwidth, 2.0 * seed + 2.0))
    innovation = measured - states[2]
    return (
        rates[0] + parameters[28] * innovation,
        rates[1] + parameters[29] * innovation,
        rates[2] + parameters[30] * innovation,
        rates[3] + parameters[31] * innovation,
    )


@dataclass(frozen=True)
class ObserverWithPressures(ObserverStateFeedback):
    """:class:`ObserverStateFeedback` whose observer also reads the load pressure from the two
    chamber pressure sensors (Section 6.4.2-2): ``pressure_observer_gain`` L_p (the second
    column of L, per Pa of innovation), the sensors' ``pressure_noise`` (Pa RMS, each) of
    bandwidth ``pressure_noise_bandwidth`` (Hz), ``noise_seed`` (a whole number). The load
    pressure is the model's deviation from equal chamber pressures, so P_L - P_R itself."""

    pressure_observer_gain: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    pressure_noise: float = 0.0
    pressure_noise_bandwidth: float = 0.0
    noise_seed: float = 0.0

    KIND = "observer_state_feedback+pressures"
    VARIANT = True
    PACKED = (ObserverStateFeedback.PACKED + ("pressure_observer_gain",) * _N
              + ("pressure_noise", "pressure_noise_bandwidth", "noise_seed"))
    derivatives = pressure_observer_rates

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "pressure_observer_gain",
                           _vector("pressure_observer_gain", self.pressure_observer_gain, _N))
        non_negative("control.pressure_noise", self.pressure_noise,
                     'must be a finite RMS pressure >= 0 (e.g. "0.05 psi")')
        if self.pressure_noise > 0.0:
            positive("control.pressure_noise_bandwidth", self.pressure_noise_bandwidth,
                     'must be a positive frequency when pressure_noise is given (e.g. "500 Hz")')
        seed = non_negative("control.noise_seed", self.noise_seed, "must be a whole number >= 0")
        if not float(seed).is_integer():
            raise ParameterError("control.noise_seed", self.noise_seed,
                                 "must be a whole number >= 0 (e.g. 7)")

    def parameters(self) -> np.ndarray:
        """[K | A | B | L_x | L_p | noise RMS, bandwidth, seed], 35 floats, SI."""
        return np.concatenate([super().parameters(), self.pressure_observer_gain,
                               [self.pressure_noise, self.pressure_noise_bandwidth,
                                self.noise_seed]]).astype(float)

    def fastest_rate(self) -> float | None:
        """The fastest observer error pole, eig(A - L C) with both measurements, 1/s; and the
        noise's 2 pi B, so the default step samples it."""
        A = np.asarray(self.state_matrix).reshape(_N, _N)
        L = np.column_stack([self.observer_gain, self.pressure_observer_gain])
        C = np.zeros((2, _N))
        C[0, 0] = C[1, 2] = 1.0
        rate = float(np.max(np.abs(np.linalg.eigvals(A - L @ C))))
        if self.pressure_noise:
            rate = max(rate, 2.0 * np.pi * self.pressure_noise_bandwidth)
        return rate


def stable_poles(field: str, poles) -> list[complex]:
    """``poles`` [rad/s] if each is in the open left half plane, else ScenarioError at
    ``field``: a law placed there would grow, not hold the ram."""
    values = [complex(p) for p in poles]
    unstable = [p for p in values if not p.real < 0.0]
    if unstable:
        raise ScenarioError(
            field, [str(p) for p in poles],
            "must be stable poles, each with a negative real part in rad/s (e.g. "
            '["-25+25j", "-25-25j", -60, -900]); '
            + ", ".join(f"{p:g}" for p in unstable) + " is not")
    return values


def scenario_design_model(context, kind: str):
    """The linear model (eqs. 4.3-4.5, with the spool) a scenario's state feedback is
    designed on: its actuator linearized at rest, 80 % of supply, carrying its [load]'s mass
    and damping. ScenarioError at ``control.kind`` where the linear model does not describe
    the actuator's parts or the load has no moving mass."""
    # Designed when the scenario is read, so the controller reads the linear analysis from
    # below it (the one such import, listed in pyproject.toml's layer contract).
    from phact.analysis.linear.linearize import linearize
    from phact.parameters import Payload

    actuator, load = context.actuator, getattr(context, "load", None)
    mass = getattr(load, "mass", None)
    if mass is None or getattr(load, "LOCKED", False):
        raise ScenarioError(
            "control.kind", kind,
            "is designed on the linear model of a moving ram: give [load] a payload mass "
            '(kind = "mass")')
    if not actuator.thesis_parts:
        raise ScenarioError(
            "control.kind", kind,
            f"is designed on the linear model (eqs. 4.3-4.5), which does not describe the "
            f"parts of {actuator.name} (a line, another valve or supply): design it in Python "
            "on another model (ObserverStateFeedback.from_design, e.g. on thesis1983_linear)")
    payload = Payload(mass=float(mass), damping=float(getattr(load, "damping", 0.0)))
    try:
        return linearize(actuator, payload)
    except ParameterError as exc:
        raise ScenarioError("control.kind", kind,
                            f"cannot be designed: the linear model is refused ({exc})") from exc
