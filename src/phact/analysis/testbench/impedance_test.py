"""The impedance test (Section 5.5.1): a step force on the payload, the ram's response judged.

The ram rests at its set-point carrying a rigid payload; at t = 0 a constant force F steps onto
the payload (an initial-condition disturbance) and the non-linear model runs. From the position
record come a verdict (does the ram settle?), the static stiffness F / (settled deflection),
and the spring and damper of the equivalent mass-spring-damper M x'' + B x' + K x = F fitted
to the transient (M is known: the moving mass). The same test measures the open-loop actuator
(ports at null, zero current: the air spring of eq. 5.3), whose leakage makes the static part
creep, so that the fit carries a creep term and only the dynamic stiffness is read from it.

Many tests run in parallel on the batch engine (``run_batch``): grouped by composition, in
chunks, with a progress callback per chunk. Sweeps of them into a map are
:mod:`phact.analysis.testbench.impedance_map`'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from phact.analysis.testbench.spring_damper_fit import fit_spring_damper
from phact.analysis.testbench.verdicts import (
    CHAMBER_EMPTIED,
    DIVERGED,
    END_STOP,
    GROWS,
    LIMIT_CYCLE,
    NEVER_MOVED,
    SETTLED,
    STABLE_VERDICTS,
    STILL_DRIFTING,
    STILL_RINGING,
    VERDICTS,
)
from phact.control import Controller, OpenLoop
from phact.engine import Executor, LocalExecutor, Recording
from phact.engine.limits import current_limits, work_limits
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters
from phact.simulation import InitialState, Simulation, run_batch
from phact.validation import finite, non_negative, positive, within

if TYPE_CHECKING:
    from phact.result import SimulationResult

__all__ = [
    "DEFAULT_DURATION",
    "FIT_TOLERANCE",
    "PAYLOAD_MASS_ALLOWED",
    "STABLE_VERDICTS",
    "VERDICTS",
    "ImpedanceMeasurement",
    "ImpedanceTest",
    "Progress",
    "check_duration",
    "disturbance_for",
    "measure_chunk",
    "measure_impedance",
    "measure_impedances",
    "read_verdict",
    "toward_centre",
]

DEFAULT_DURATION = 3.0
"""Length of each test, s: a dozen periods of the slowest well-damped settings (the 6 Hz air
spring of the 10 lb payload), and several time constants of the slow leakage-limited pole."""

RECORD_INTERVAL = 1e-3
"""Sample spacing of a record at a fixed interval, s (the fastest oscillations seen are ~20 Hz):
the coast test's."""

RECORD_STEPS = 2
"""The impedance test records every second step of its batch (1.3 ms for the thesis's set, as
fine as the ~20 Hz oscillations need): a round interval would force the step down to one
that divides it."""

LATE_FRACTION = 0.3
"""The verdict reads the last 30 % of the window ("late") against the 30 % before it ("mid")."""

SETTLED_BAND = 0.05
"""Settled: the late peak-to-peak half-amplitude is below 5 % of the peak deflection."""

GROWTH_RATIO = 1.1
"""Late over mid oscillation amplitude above which the oscillation grows."""

SUSTAINED_RATIO = 0.8
"""Late over mid oscillation amplitude above which it is sustained (a limit cycle)."""

STICTION_MULTIPLE = 3.0
"""The disturbance is at least three times the breakaway friction, so that stiction's band
(+-F_stat/K) is a third of the deflection at most, where the force allows."""

TARGET_DEFLECTION = 0.1
"""Deflection the disturbance aims at, as a fraction of the half stroke (0.5 in)."""

MAX_DEFLECTION = 0.4
"""Largest deflection the disturbance may ask for, as a fraction of the half stroke: an
overshoot of 100 % still leaves the ram off the stops."""

MAX_FORCE_FRACTION = 0.25
"""Largest disturbance as a fraction of the piston's force range A_p (P_s - P_atm), so that
the valve never saturates holding it."""

STUCK_DEFLECTION = 1e-7
"""A ram that moved less than this (m) in the whole window never broke away."""

PAYLOAD_MASS_ALLOWED = 'must be finite and >= 0, a mass such as "10 lb"'
"""What a test's payload mass may be."""

CHUNK = 96
"""Simulations per batch call: a progress report every chunk."""

FIT_TOLERANCE = 0.05
"""A fit whose rms misfit exceeds 5 % of the peak deflection does not describe the response as a
mass-spring-damper (the thesis's "higher order dynamics", p. 95): its K and B are not summarized."""



# ----- the test -----------------------------------------------------------------------------


@dataclass(frozen=True)
class ImpedanceTest:
    """One impedance test: ``actuator`` under ``controller`` carrying ``payload_mass`` kg, at
    rest at ``position`` m with both chambers at 80 % of supply, pushed by
    ``disturbance_force`` N (+x) from t = 0."""

    actuator: ActuatorParameters
    controller: Controller
    payload_mass: float
    disturbance_force: float
    position: float = 0.0

    def __post_init__(self) -> None:
        non_negative("payload_mass", self.payload_mass, PAYLOAD_MASS_ALLOWED)
        pushed = (
            'must be a finite, non-zero force (N), e.g. "15 lbf": the test measures the '
            "deflection it causes"
        )
        if finite("disturbance_force", self.disturbance_force, pushed) == 0.0:
            raise ParameterError("disturbance_force", self.disturbance_force, pushed)
        half = self.actuator.half_stroke
        within(
            "position", self.position, -half, half,
            f"must lie inside the stroke, |x| < {half:.4g} m (half_stroke)",
            include_low=False, include_high=False,
        )

    def simulation(self) -> Simulation:
        """The run: the payload pushed from rest at the set-point."""
        load = RigidPayload(mass=self.payload_mass, external_force=self.disturbance_force)
        initial = InitialState.at_null(self.actuator, position=self.position)
        return Simulation(self.actuator, load, self.controller, initial)

    @property
    def moving_mass(self) -> float:
        """M of the fitted model: actuator plus payload, kg."""
        return self.actuator.actuator_mass + self.payload_mass

    @property
    def natural(self) -> bool:
        """True for the open-loop actuator (no feedback: the air spring alone)."""
        return isinstance(self.controller, OpenLoop)


@dataclass(frozen=True)
class ImpedanceMeasurement:
    """What one test measured, SI. NaN where a quantity does not apply (see ``verdict``).

    ``static_stiffness`` = F / settled deflection (N/m), read only once settled;
    ``dynamic_stiffness`` K (N/m) and ``damping`` B (N s/m) are the fitted mass-spring-damper
    (M = ``moving_mass``), read for every stable test; ``fit_error`` is the rms misfit over
    the peak deflection; ``settling_time`` (s) the last time the deflection was outside 5 %
    of the peak of its final value; ``creep_velocity`` (m/s) the fitted drift (open loop).
    """

    verdict: str
    reason: str
    disturbance_force: float
    moving_mass: float
    peak_deflection: float
    settled_deflection: float
    late_amplitude: float
    static_stiffness: float
    dynamic_stiffness: float
    damping: float
    fit_error: float
    settling_time: float
    creep_velocity: float = 0.0
    run: Any = field(default=None, repr=False, compare=False)
    """The SimulationResult, kept only when asked for (``keep_runs``)."""

    @property
    def stable(self) -> bool:
        """Nothing grows or is sustained and the ram stays off the stops (``STABLE_VERDICTS``)."""
        return self.verdict in STABLE_VERDICTS

    @property
    def settled(self) -> bool:
        """Settled within the window: the static stiffness could be read."""
        return self.verdict == SETTLED


# ----- choosing the disturbance --------------------------------------------------------------


def disturbance_for(
    actuator: ActuatorParameters, target_stiffness: float, *, through_valve: bool = True
) -> float:
    """The step force (N) for a test of a spring of ``target_stiffness`` N/m.

    It asks for a deflection of ``TARGET_DEFLECTION`` of the half stroke, is raised to
    ``STICTION_MULTIPLE`` times the breakaway friction (so that stiction blurs the static
    stiffness by a third at most), then capped at ``MAX_DEFLECTION`` of the half stroke (off
    the stops even with full overshoot) and, when the controller must hold it
    (``through_valve``), at ``MAX_FORCE_FRACTION`` of A_p (P_s - P_atm) (the valve does not
    saturate holding it; the sealed open-loop cylinder needs no such cap). The caps win: a
    soft spring or a low supply is tested below three times stiction.
    """
    positive(
        "target_stiffness", target_stiffness,
        "must be a positive stiffness (N/m) to size the disturbance for",
    )
    stroke = actuator.half_stroke
    wanted = target_stiffness * TARGET_DEFLECTION * stroke
    force = min(max(wanted, STICTION_MULTIPLE * actuator.stiction),
                target_stiffness * MAX_DEFLECTION * stroke)
    if through_valve:
        span = actuator.supply_pressure - actuator.atmospheric_pressure
        force = min(force, MAX_FORCE_FRACTION * actuator.piston_area * span)
    return force


def toward_centre(position: float) -> float:
    """+1 or -1: the direction from ``position`` toward the centre (+1 at the centre), so that
    a push there moves the ram away from the nearer stop."""
    return -1.0 if position > 0.0 else 1.0


# ----- reading a record -----------------------------------------------------------------------


def _half_range(values: np.ndarray) -> float:
    return 0.5 * float(np.ptp(values)) if values.size else 0.0


def _detrended_half_range(time: np.ndarray, values: np.ndarray) -> float:
    """Half the peak-to-peak of ``values`` about their straight-line trend."""
    if values.size < 3:
        return 0.0
    slope, intercept = np.polyfit(time, values, 1)
    return _half_range(values - (slope * time + intercept))


def read_verdict(time: np.ndarray, deflection: np.ndarray, hit_stop: bool,
                 scale: float | None = None) -> tuple[str, float]:
    """(verdict, late half-amplitude, m) of any record of a deflection [m] against time [s]
    (see ``VERDICTS``), by the step-force test's rules: the last 30 % of the window against
    the 30 % before it, settled within 5 % of ``scale`` (the peak |deflection| unless
    given: the motion the run was asked to make)."""
    end = time[-1]
    late = time >= (1.0 - LATE_FRACTION) * end
    mid = (time >= (1.0 - 2.0 * LATE_FRACTION) * end) & ~late
    late_amplitude = _half_range(deflection[late])
    if hit_stop:
        return END_STOP, late_amplitude
    peak = float(np.max(np.abs(deflection))) if scale is None else float(scale)
    if peak <= STUCK_DEFLECTION:
        return NEVER_MOVED, late_amplitude
    if late_amplitude <= SETTLED_BAND * peak:
        return SETTLED, late_amplitude
    late_swing = _detrended_half_range(time[late], deflection[late])
    mid_swing = _detrended_half_range(time[mid], deflection[mid])
    if late_swing <= SETTLED_BAND * peak:
        return STILL_DRIFTING, late_amplitude
    if late_swing > GROWTH_RATIO * mid_swing:
        return GROWS, late_amplitude
    if late_swing >= SUSTAINED_RATIO * mid_swing:
        return LIMIT_CYCLE, late_amplitude
    return STILL_RINGING, late_amplitude


def _settling_time(time: np.ndarray, deflection: np.ndarray, final: float, peak: float) -> float:
    outside = np.nonzero(np.abs(deflection - final) > SETTLED_BAND * peak)[0]
    if outside.size == 0:
        return 0.0
    if outside[-1] == deflection.size - 1:
        return math.nan
    return float(time[outside[-1] + 1])


def _failure(test: ImpedanceTest, failure: PhysicalRangeError) -> ImpedanceMeasurement:
    text = str(failure)
    verdict = CHAMBER_EMPTIED if "emptied" in text else DIVERGED
    nan = math.nan
    return ImpedanceMeasurement(
        verdict=verdict, reason=text, disturbance_force=test.disturbance_force,
        moving_mass=test.moving_mass, peak_deflection=nan, settled_deflection=nan,
        late_amplitude=nan, static_stiffness=nan, dynamic_stiffness=nan, damping=nan,
        fit_error=nan, settling_time=nan,
    )


def _analyse(test: ImpedanceTest, run: SimulationResult, keep_run: bool
             ) -> ImpedanceMeasurement:
    """Verdict, static stiffness and the fitted spring and damper of one record."""
    time = np.asarray(run.time)
    position = np.asarray(run["position"])
    deflection = position - test.position
    hit_stop = bool(np.any(np.abs(position) >= test.actuator.half_stroke * (1.0 - 1e-9)))
    verdict, late_amplitude = read_verdict(time, deflection, hit_stop)
    if test.natural and verdict in (GROWS, LIMIT_CYCLE):
        # Zero current and a closed valve feed no energy in: what looks like growth is the
        # leakage creep, stopped and restarted by stiction.
        verdict = STILL_DRIFTING
    peak = float(np.max(np.abs(deflection)))
    late = time >= (1.0 - LATE_FRACTION) * time[-1]
    settled_deflection = float(np.mean(deflection[late]))
    force = test.disturbance_force
    nan = math.nan
    static = force / settled_deflection if verdict == SETTLED and settled_deflection else nan
    stiffness = damping = error = nan
    creep_velocity = 0.0
    if verdict in STABLE_VERDICTS:
        fit = fit_spring_damper(time, deflection, test.moving_mass, force, test.natural)
        stiffness, damping, error = fit.stiffness, fit.damping, fit.error
        creep_velocity = fit.creep_velocity
    settling = _settling_time(time, deflection, settled_deflection, peak) if verdict == SETTLED \
        else nan
    return ImpedanceMeasurement(
        verdict=verdict, reason=VERDICTS[verdict], disturbance_force=force,
        moving_mass=test.moving_mass, peak_deflection=peak,
        settled_deflection=settled_deflection, late_amplitude=late_amplitude,
        static_stiffness=static, dynamic_stiffness=stiffness, damping=damping,
        fit_error=error, settling_time=settling, creep_velocity=creep_velocity,
        run=run if keep_run else None,
    )


# ----- running tests ---------------------------------------------------------------------------

Progress = Callable[[int, int], None]
"""progress(done, total): called after each batch chunk with the tests finished so far."""


def check_duration(duration: float) -> None:
    """ParameterError unless ``duration`` (s) is a test window the verdict can read."""
    within(
        "duration", duration, 0.2, math.inf, 'must be a time of at least 0.2 s, e.g. "3 s": '
        "the verdict compares the last 30 % of the window with the 30 % before it",
    )


def measure_chunk(work: tuple) -> list[ImpedanceMeasurement]:
    """One chunk of tests run as one batch and measured: ``(tests, duration, keep_runs,
    limits)``, the work limits those of the caller (a Dask worker has its own process's
    otherwise); what an executor's workers run."""
    tests, duration, keep_runs, limits = work
    batch = [test.simulation() for test in tests]
    step = min(sim.default_step() for sim in batch)
    recording = Recording(interval=min(RECORD_STEPS * step, duration))
    with work_limits(limits.max_steps, limits.max_memory):
        runs = run_batch(batch, duration, errors="keep", recording=recording)
    return [_failure(test, run) if isinstance(run, PhysicalRangeError)
            else _analyse(test, run, keep_runs) for test, run in zip(tests, runs, strict=True)]


def measure_impedances(
    tests: Sequence[ImpedanceTest],
    *,
    duration: float = DEFAULT_DURATION,
    progress: Progress | None = None,
    keep_runs: bool = False,
    executor: Executor | None = None,
) -> list[ImpedanceMeasurement]:
    """Run ``tests`` on the batch engine (parallel over the cores) and measure each.

    Tests are grouped by composition (controller kind) and run in chunks of ``CHUNK``, each
    chunk on ``executor`` (default: this process; a Dask cluster's runs them at once, the
    same numbers); ``progress(done, total)`` follows each chunk. Results come back in the
    order of ``tests``. A run that empties a chamber is a measurement with that verdict, not
    an error. The work limits in force here hold on every worker (WorkLimitError).
    """
    check_duration(duration)
    if not tests:
        return []
    # Grouped by composition: a batch runs at its members' smallest default step, and an
    # open loop's is longer than a closed one's.
    groups: dict[tuple[type, ...], list[int]] = {}
    for index, test in enumerate(tests):
        # Every controller kind has a signal field (phact.system's layout reads it too).
        kinds = (type(test.controller),
                 type(test.controller.signal))  # type: ignore[attr-defined]
        groups.setdefault(kinds, []).append(index)
    chunks = [members[start:start + CHUNK] for members in groups.values()
              for start in range(0, len(members), CHUNK)]
    limits = current_limits()
    work = (([tests[i] for i in chunk], duration, keep_runs, limits) for chunk in chunks)
    results: list[ImpedanceMeasurement | None] = [None] * len(tests)
    done = 0
    executor = LocalExecutor() if executor is None else executor
    for chunk, measured in zip(chunks, executor.map(measure_chunk, work), strict=True):
        for index, measurement in zip(chunk, measured, strict=True):
            results[index] = measurement
        done += len(chunk)
        if progress is not None:
            progress(done, len(tests))
    return [r for r in results if r is not None]


def measure_impedance(
    actuator: ActuatorParameters,
    controller: Controller,
    *,
    payload_mass: float,
    disturbance_force: float,
    position: float = 0.0,
    duration: float = DEFAULT_DURATION,
    keep_run: bool = True,
) -> ImpedanceMeasurement:
    """Push the payload with a step force and measure the impedance the ram shows it.

    The actuator carries the payload rigidly, at rest at ``position`` (the controller's
    set-point) with both chambers at 80 % of supply; the force steps on at t = 0 and the
    non-linear model runs ``duration`` s. Stability, precisely:

    - "stable" means the run stays in range, the ram never touches an end stop, and the
      oscillation is not sustained: over the last 30 % of the window its amplitude about a
      straight line is under 5 % of the peak deflection, or under 80 % of its amplitude in
      the 30 % before (still decaying). A test engineer would call a ram that keeps
      oscillating, or bangs the stops, unstable; one that is still ringing down is stable but
      lightly damped (verdict "still ringing").
    - "settled" (verdict "settled") means the position over the last 30 % lies within 5 % of
      the peak deflection (a settling band): only then is the static stiffness
      F / (mean deflection over the last 30 %) read, as from a dial gauge.

    The 30 % windows are several periods of every oscillation seen (the air spring's 6 Hz
    and slower), and 5 % is the usual settling band: well above the numerical noise, well
    below the stiction band of a 3x-stiction disturbance (see ``disturbance_for``).

    The fitted K and B are those of M x'' + B x' + K x = F (M = actuator plus payload) that
    best match the whole transient; for the open-loop actuator (``OpenLoop``) a creep term
    takes up the leakage, and K is the dynamic air stiffness.

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    controller : Controller
        The control law under test.
    payload_mass : float
        The payload, kg, >= 0.
    disturbance_force : float
        The step force, N, finite and non-zero.
    position : float, optional
        The set-point and start, m, inside the stroke (default 0).
    duration : float, optional
        The run's length, s (default ``DEFAULT_DURATION``).
    keep_run : bool, optional
        Keep the run (its SimulationResult) in the measurement (default True).

    Returns
    -------
    ImpedanceMeasurement
        The verdict, the static and dynamic stiffness [N/m], the damping [N s/m] and the
        fit's error, SI (NaN where a quantity does not apply).

    Raises
    ------
    ParameterError
        For a negative payload mass, a zero or non-finite force, a position outside the
        stroke.
    """
    test = ImpedanceTest(actuator, controller, payload_mass, disturbance_force, position)
    (measurement,) = measure_impedances([test], duration=duration, keep_runs=keep_run)
    return measurement
