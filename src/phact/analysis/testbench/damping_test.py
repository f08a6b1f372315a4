"""The damping test (Sec. 5.2.2): the passive hydraulic damper's damping measured on the model.

The damper's laws (eq. 5.6, F_d = c |v| v; its tangent b = 2 c |v_ss|, eq. 5.7; the describing
function b_eq = 8 c V / (3 pi) an amplitude-ratio measurement sees) are
:mod:`phact.elements.damper`'s; this test measures what the non-linear model gives beside them.

The thesis measured its damper "with the pneumatic portion acting as a force generator": a sine
current into the servovalve, minimal inertial load, the load cell reading the force that drives
the damper. In phact the damper sits on the ram, on the actuator side of the sensor, so the
force driving it is reconstructed from the recorded channels by the ram's force balance
(eq. 3.19): what the piston pushes, less the ram's inertia and viscous friction, plus the seal
friction the ram felt, is what the orifice resisted. ``measure_damping`` does that on the
non-linear model and reports the first-harmonic force over velocity amplitude, beside the
describing function and eq. 5.7.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from phact.analysis.laws.damper import damper_seal_friction
from phact.analysis.testbench.frequency_test import balance_pressure, fundamental, whole_periods
from phact.control.open_loop import OpenLoop
from phact.elements.damper import (
    coulomb_describing_function_damping,
    damper_opening,
    describing_function_damping,
    linearized_damping,
)
from phact.engine import RK4, Recording, Solver
from phact.errors import ParameterError
from phact.loads import RigidPayload
from phact.model.timescales import STEPS_PER_TIME_SCALE, fastest_rate, line_step_limit
from phact.parameters import ActuatorParameters
from phact.parameters.reference import reference_variables
from phact.result import SimulationResult
from phact.signals import Sine
from phact.simulation import InitialState, Simulation, run_batch
from phact.validation import positive

__all__ = [
    "DEFAULT_MEASURE_CYCLES",
    "DEFAULT_SETTLE_CYCLES",
    "DampingMeasurement",
    "damper_input_force",
    "measure_damping",
    "measure_dampings",
]

DEFAULT_SETTLE_CYCLES = 4
"""Periods discarded before measuring: the start-up transient (spool lag, air spring, the mean
chamber pressure settling from its balance value) is gone after a few."""

DEFAULT_MEASURE_CYCLES = 8
"""Periods measured; even, so that a period-doubled stick-slip pattern does not leak into the
fundamental (as in ``phact.analysis.testbench.frequency_test``)."""

SAMPLES_PER_PERIOD = 128
"""Recorded samples per period: the force-velocity loops are drawn from them."""

END_STOP_MARGIN = 1e-3
"""Fraction of the half stroke within which the ram counts as having reached an end stop."""

HALTED_STUCK_FRACTION = 0.9
"""A ram stuck this much of the time gives no velocity amplitude worth dividing by."""


# ----- the measurement ----------------------------------------------------------------------


@dataclass(frozen=True)
class DampingMeasurement:
    """Damping read off one sine-current run of the non-linear model, SI.

    Every damping is a first-harmonic force amplitude over the velocity amplitude |V_1|:

    - ``damping``: the force driving the damper orifice (N s/m), reconstructed by the ram's
      force balance, F = A_p (P_L - P_R) - m dv/dt - b v + F_friction (eq. 3.19);
    - ``load_cell_damping``: that plus the damper's own seal friction (its share of the ram's
      friction, ``seal_friction`` / slip), what a load cell between pneumatic cylinder and
      damper reads, as in the thesis's test (N s/m);
    - ``total_damping``: everything the piston pushes against except inertia, the orifice,
      all seals and the viscous b (N s/m): the actuator's own damping when the damper is off;
    - ``describing_function``: 8 c |V_1| / (3 pi), the prediction for ``damping`` (N s/m);
    - ``linearized``: eq. 5.7, 2 c |V_1|, the tangent at v_ss = |V_1| (N s/m);
    - ``predicted_load_cell_damping``: describing function plus 4 F_seal / (pi |V_1|).

    ``opening`` is a_d (None with the damper removed); ``current_amplitude`` A and
    ``frequency`` Hz the sine current's; ``velocity_amplitude`` |V_1| m/s;
    ``damper_force_amplitude`` the orifice force's first harmonic, N; ``force_coefficient``
    c, N/(m/s)^2; ``seal_friction`` N; ``stuck_fraction`` the share of the window the ram was
    held by friction; ``velocity_distortion`` the RMS of velocity less its fundamental over
    the fundamental's RMS. ``result`` is the run itself.
    """

    opening: float | None
    current_amplitude: float
    frequency: float
    velocity_amplitude: float
    damper_force_amplitude: float
    damping: float
    load_cell_damping: float
    total_damping: float
    force_coefficient: float
    seal_friction: float
    stuck_fraction: float
    velocity_distortion: float
    result: SimulationResult | None = field(default=None, repr=False, compare=False)

    @property
    def describing_function(self) -> float:
        """8 c V / (3 pi) at the measured velocity amplitude, N s/m."""
        return describing_function_damping(self.force_coefficient, self.velocity_amplitude)

    @property
    def linearized(self) -> float:
        """Eq. 5.7 at v_ss = the measured velocity amplitude, 2 c V, N s/m."""
        return linearized_damping(self.force_coefficient, self.velocity_amplitude)

    @property
    def predicted_load_cell_damping(self) -> float:
        """Describing function of orifice plus damper seals, 8cV/(3 pi) + 4 F_seal/(pi V)."""
        return self.describing_function + coulomb_describing_function_damping(
            self.seal_friction, self.velocity_amplitude)

    def as_dict(self) -> dict[str, float | None]:
        """JSON-ready SI values, the derived predictions included."""
        names = ("opening", "current_amplitude", "frequency", "velocity_amplitude",
                 "damper_force_amplitude", "damping", "load_cell_damping", "total_damping",
                 "force_coefficient", "seal_friction", "stuck_fraction", "velocity_distortion",
                 "describing_function", "linearized", "predicted_load_cell_damping")
        return {name: getattr(self, name) for name in names}


def _configured(actuator: ActuatorParameters, opening: float | None) -> ActuatorParameters:
    if opening is None:
        return actuator
    return actuator.with_overrides(damper_installed=True, damper_opening=damper_opening(opening))


def _check_current(actuator: ActuatorParameters, amplitude: float, name: str) -> float:
    rated = actuator.rated_current
    positive(name, amplitude, "must be a finite current > 0 A")
    if amplitude > rated:
        raise ParameterError(
            name, amplitude,
            f"exceeds the rated current {rated:.6g} A, where the spool reaches its travel "
            "limit; use at most the rated current",
        )
    return float(amplitude)


def _damper_rate(actuator: ActuatorParameters) -> float:
    """Fastest rate (1/s) the damper sets: its tangent damping over the ram's mass.

    Eq. 5.7 at the fastest the ram can go against the damper alone, where the largest piston
    force A_p (P_s - P_atm) equals c v^2 (but not above v*). Sizing the step at v* instead,
    as ``default_step`` does, would cost a nearly closed damper a hundred times more steps.
    """
    c = actuator.damper_force_coefficient
    if c == 0.0:
        return 0.0
    largest_force = actuator.piston_area * (
        actuator.supply_pressure - actuator.atmospheric_pressure)
    fastest = min(reference_variables(actuator).velocity, math.sqrt(largest_force / c))
    return linearized_damping(c, fastest) / actuator.actuator_mass


def _step(actuators: Sequence[ActuatorParameters]) -> float:
    rates = []
    for a in actuators:
        bare = a.with_overrides(damper_installed=False)
        rates.append(max(fastest_rate(bare, a.actuator_mass), _damper_rate(a)))
    # A line bounds the step apart from the rates (its waves are propagated exactly).
    return min(1.0 / (STEPS_PER_TIME_SCALE * max(rates)),
               *(line_step_limit(a) for a in actuators))


def _solver(
    solver: Solver | None,
    recording: Recording | None,
    actuators: Sequence[ActuatorParameters],
    frequency: float,
) -> tuple[Solver, Recording]:
    """RK4 at a step the damper needs, recording ``SAMPLES_PER_PERIOD`` samples a period."""
    if recording is None or recording.interval is None:
        recording = Recording(interval=1.0 / (SAMPLES_PER_PERIOD * frequency))
    elif recording.interval > 1.0 / (16.0 * frequency):
        raise ParameterError("recording.interval", recording.interval,
                             f"records fewer than 16 samples per period at {frequency:g} Hz; "
                             f"use at most {1.0 / (16.0 * frequency):.3g} s")
    if solver is None:
        step = _step(actuators)
        span: float = recording.interval  # type: ignore[assignment]  # set or checked above
        solver = RK4(step=span / math.ceil(span / step - 1e-9))
    return solver, recording


def _harmonics(result: SimulationResult, frequency: float, cycles: int) -> dict[str, complex]:
    time = result.time
    start = time[-1] - cycles / frequency
    return {
        name: fundamental(time, result[name], frequency, start, cycles)
        for name in ("velocity", "piston_force", "friction_force", "current")
    }


def _friction_share(actuator: ActuatorParameters) -> float:
    """Fraction of the ram's friction that belongs to the damper's seals (0 without one)."""
    slip = actuator.slip
    return damper_seal_friction(actuator) / slip if slip > 0.0 else 0.0


def damper_input_force(result: SimulationResult) -> np.ndarray:
    """Force driving the damper orifice at each sample, N, from the recorded channels.

    The ram's force balance (eq. 3.19) solved for the orifice force:
    A_p (P_L - P_R) - m dv/dt - b v + F_friction, with dv/dt by central differences. Equals
    eq. 5.6's c |v| v to the differencing error; zero (to it) with the damper removed.
    """
    actuator = result.simulation.actuator
    velocity = result["velocity"]
    acceleration = np.gradient(velocity, result.time)
    return (result["piston_force"] - actuator.actuator_mass * acceleration
            - actuator.viscous_damping * velocity + result["friction_force"])


def _measurement(result: SimulationResult, amplitude: float, frequency: float,
                 cycles: int, name: str) -> DampingMeasurement:
    actuator = result.simulation.actuator
    if np.any(np.abs(result["position"]) >= (1.0 - END_STOP_MARGIN) * actuator.half_stroke):
        raise ParameterError(
            name, amplitude,
            f"the ram reached an end stop at {frequency:g} Hz (stroke amplitude ~ velocity / "
            "(2 pi f)); lower the current amplitude or raise the frequency",
        )
    h = _harmonics(result, frequency, cycles)
    velocity = h["velocity"]
    start = result.time[-1] - cycles / frequency
    window = result.time >= start
    speed = result["velocity"][window]
    stuck = float(np.mean(np.abs(speed) <= 1e-9))
    if abs(velocity) == 0.0 or stuck >= HALTED_STUCK_FRACTION:
        raise ParameterError(
            name, amplitude,
            f"friction held the ram {stuck:.0%} of the time: no velocity to measure; raise the "
            "current amplitude",
        )
    omega = 2.0 * math.pi * frequency
    inertia = 1j * omega * actuator.actuator_mass * velocity
    # The fundamental of dv/dt over whole periods of a periodic motion is exactly j w V_1.
    into_orifice = (h["piston_force"] - inertia - actuator.viscous_damping * velocity
                    + h["friction_force"])
    load_cell = into_orifice - _friction_share(actuator) * h["friction_force"]
    total = h["piston_force"] - inertia
    fitted = (velocity * np.exp(1j * omega * result.time[window])).real
    fundamental_rms = abs(velocity) / math.sqrt(2.0)
    return DampingMeasurement(
        opening=actuator.damper_opening if actuator.damper_installed else None,
        current_amplitude=amplitude,
        frequency=frequency,
        velocity_amplitude=abs(velocity),
        damper_force_amplitude=abs(into_orifice),
        damping=abs(into_orifice) / abs(velocity),
        load_cell_damping=abs(load_cell) / abs(velocity),
        total_damping=abs(total) / abs(velocity),
        force_coefficient=actuator.damper_force_coefficient,
        seal_friction=damper_seal_friction(actuator),
        stuck_fraction=stuck,
        velocity_distortion=float(np.sqrt(np.mean((speed - fitted) ** 2)) / fundamental_rms),
        result=result,
    )


def measure_dampings(
    actuators: Sequence[ActuatorParameters],
    current_amplitudes: Sequence[float],
    *,
    frequency: float,
    settle_cycles: int = DEFAULT_SETTLE_CYCLES,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> list[DampingMeasurement]:
    """``measure_damping`` for many cases at one ``frequency`` (Hz), run as one batch.

    ``actuators[i]`` (each with its own damper configuration) is driven with
    ``current_amplitudes[i]`` A. See ``measure_damping`` for the measurement and the errors.
    """
    actuators, amplitudes = list(actuators), list(current_amplitudes)
    if not actuators or len(actuators) != len(amplitudes):
        raise ParameterError(
            "current_amplitudes", amplitudes,
            f"give one current amplitude per actuator ({len(actuators)} actuators, at least 1)",
        )
    positive("frequency", frequency, "must be a finite frequency > 0 Hz")
    whole_periods("settle_cycles", settle_cycles)
    whole_periods("measure_cycles", measure_cycles)
    names = ["current_amplitude" if len(amplitudes) == 1 else f"current_amplitudes[{i}]"
             for i in range(len(amplitudes))]
    for a, amplitude, name in zip(actuators, amplitudes, names, strict=True):
        _check_current(a, amplitude, name)
    solver, recording = _solver(solver, recording, actuators, frequency)
    simulations = [
        # The cosine gives a zero-mean stroke about the centre (the current's integral);
        # the chambers start where a zero-mean sine leaves them on average.
        Simulation(a, RigidPayload(), OpenLoop(Sine(amplitude, frequency, math.pi / 2)),
                   InitialState.at_pressure(balance_pressure(a, amplitude)))
        for a, amplitude in zip(actuators, amplitudes, strict=True)
    ]
    duration = ((settle_cycles + measure_cycles) / frequency  # type: ignore[operator]
                + recording.interval)  # _solver set the interval
    results = run_batch(simulations, duration, solver, recording=recording)
    return [
        # run_batch raises a failed run's PhysicalRangeError (errors="raise"): results only.
        _measurement(result, amplitude, frequency, measure_cycles, name)  # type: ignore[arg-type]
        for result, amplitude, name in zip(results, amplitudes, names, strict=True)
    ]


def measure_damping(
    actuator: ActuatorParameters,
    *,
    current_amplitude: float,
    frequency: float,
    opening: float | None = None,
    settle_cycles: int = DEFAULT_SETTLE_CYCLES,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
    solver: Solver | None = None,
    recording: Recording | None = None,
) -> DampingMeasurement:
    """Measure the damper's damping on the non-linear model, the thesis's way (Sec. 5.2.2).

    Open loop, no payload, the servovalve driven with a sine current, so that the pneumatic
    cylinder acts as a force generator on the damper. After ``settle_cycles`` periods the
    fundamentals of force and velocity over ``measure_cycles`` periods give the damping (see
    ``DampingMeasurement`` for which forces).

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    current_amplitude : float
        The current's amplitude, A, > 0 and at most the rated current.
    frequency : float
        Its frequency, Hz, > 0.
    opening : float, optional
        The damper's opening a_d, in (0, 1]; None (default) keeps the actuator's own
        configuration, the damper removed included.
    settle_cycles : int, optional
        Periods discarded, >= 1 (default ``DEFAULT_SETTLE_CYCLES``).
    measure_cycles : int, optional
        Periods measured, >= 1 (default ``DEFAULT_MEASURE_CYCLES``).
    solver : Solver, optional
        Default RK4 with a step from the damper's and air spring's rates.
    recording : Recording, optional
        Default ``SAMPLES_PER_PERIOD`` samples per period.

    Returns
    -------
    DampingMeasurement
        The dampings read off the run, N s/m.

    Raises
    ------
    ParameterError
        For an opening outside (0, 1], a current <= 0 or above the rated current, a frequency
        <= 0, fewer than one cycle, a ram that reaches an end stop (lower the current or raise
        the frequency) or one that friction holds (raise the current).
    """
    configured = _configured(actuator, opening)
    return measure_dampings(
        [configured], [current_amplitude], frequency=frequency, settle_cycles=settle_cycles,
        measure_cycles=measure_cycles, solver=solver, recording=recording,
    )[0]
