"""Measure the impedance the ram shows its payload, as a test engineer would, over many settings.

The test (Section 5.5.1): the ram rests at its set-point carrying a rigid payload; at t = 0 a
constant force F steps onto the payload (an initial-condition disturbance) and the non-linear
model runs. From the position record come a verdict (does the ram settle?), the static
stiffness F / (settled deflection), and the spring and damper of the equivalent
mass-spring-damper M x'' + B x' + K x = F fitted to the transient (M is known: the moving
mass). The same test measures the open-loop actuator (ports at null, zero current: the air
spring of eq. 5.3), whose leakage makes the static part creep, so that the fit carries a creep
term and only the dynamic stiffness is read from it.

Sweeps run in parallel on the batch engine (``run_batch``): grouped by composition, in chunks,
with a progress callback per chunk.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from scipy.optimize import least_squares

from phact.analysis.air_stiffness import model_stiffness, natural_stiffness
from phact.analysis.second_order_fit import free_response
from phact.control import Controller, ImpedanceController, OpenLoop
from phact.engine import Recording
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch

__all__ = [
    "DEFAULT_DURATION",
    "VERDICTS",
    "CoastMeasurement",
    "ImpedanceMap",
    "ImpedanceMeasurement",
    "ImpedanceTest",
    "NaturalRange",
    "check_duration",
    "coast",
    "disturbance_for",
    "end_of_travel",
    "impedance_map",
    "impedance_tests",
    "measure_impedance",
    "measure_impedances",
    "natural_range",
]

DEFAULT_DURATION = 3.0
"""Length of each test, s: a dozen periods of the slowest well-damped settings (the 6 Hz air
spring of the 10 lb payload), and several time constants of the slow leakage-limited pole."""

RECORD_INTERVAL = 1e-3
"""Sample spacing of the position record, s (the fastest oscillations seen are ~20 Hz)."""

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

END_FRACTION = 0.8
"""Where the end-of-travel tests put the ram: 0.8 of the half stroke from centre (4 in)."""

PUSH_VELOCITY = 0.3
"""Speed of the coast test's push, m/s (1 ft/s: a push of the hand)."""

CHUNK = 96
"""Simulations per batch call: a progress report every chunk."""

FIT_POINTS = 600
"""Samples the fit reads (the record is decimated to about this many)."""

MIN_RATE, MAX_RATE = 0.1, 1e4
"""Bounds of the fitted natural frequency sqrt(K/M), rad/s."""

MIN_DAMPING_RATIO, MAX_DAMPING_RATIO = 1e-3, 20.0
"""Bounds of the fitted damping ratio B / (2 sqrt(K M)): beyond 20 the response is a first-order
creep that no spring and damper describe (the fit error says so)."""

FIT_TOLERANCE = 0.05
"""A fit whose rms misfit exceeds 5 % of the peak deflection does not describe the response as a
mass-spring-damper (the thesis's "higher order dynamics", p. 95): its K and B are not summarized."""

VERDICTS: dict[str, str] = {
    "decays": "settles: the late oscillation is within 5 % of the peak deflection",
    "stuck": "the ram never moved: friction held it and the controller did not free it",
    "rings": "still oscillating at the end of the window, but decaying",
    "creeps": "no oscillation left, but still drifting (a slow, stable mode or leakage)",
    "limit cycle": "a sustained oscillation (late amplitude within 20 % of the mid one)",
    "grows": "the oscillation grows",
    "end stop": "the ram struck an end stop",
    "chamber emptied": "a chamber pressure fell to vacuum (PhysicalRangeError)",
    "diverged": "the integration diverged (a state became NaN or infinite)",
}
"""Every verdict of a measurement and what it means."""

STABLE_VERDICTS = ("decays", "rings", "creeps")
"""Verdicts of a stable test: nothing grows or is sustained, the ram stays off the stops."""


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
        _require_non_negative("payload_mass", self.payload_mass, 'a mass such as "10 lb"')
        if not math.isfinite(self.disturbance_force) or self.disturbance_force == 0.0:
            raise ParameterError(
                "disturbance_force", self.disturbance_force,
                'must be a finite, non-zero force (N), e.g. "15 lbf": the test measures the '
                "deflection it causes",
            )
        half = self.actuator.half_stroke
        if not math.isfinite(self.position) or abs(self.position) >= half:
            raise ParameterError(
                "position", self.position,
                f"must lie inside the stroke, |x| < {half:.4g} m (half_stroke)",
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
        return self.verdict == "decays"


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
    if not math.isfinite(target_stiffness) or target_stiffness <= 0.0:
        raise ParameterError(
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


def _verdict(time: np.ndarray, deflection: np.ndarray, hit_stop: bool) -> tuple[str, float]:
    """(verdict, late half-amplitude) of a deflection record (see ``VERDICTS``)."""
    end = time[-1]
    late = time >= (1.0 - LATE_FRACTION) * end
    mid = (time >= (1.0 - 2.0 * LATE_FRACTION) * end) & ~late
    late_amplitude = _half_range(deflection[late])
    if hit_stop:
        return "end stop", late_amplitude
    peak = float(np.max(np.abs(deflection)))
    if peak <= STUCK_DEFLECTION:
        return "stuck", late_amplitude
    if late_amplitude <= SETTLED_BAND * peak:
        return "decays", late_amplitude
    late_swing = _detrended_half_range(time[late], deflection[late])
    mid_swing = _detrended_half_range(time[mid], deflection[mid])
    if late_swing <= SETTLED_BAND * peak:
        return "creeps", late_amplitude
    if late_swing > GROWTH_RATIO * mid_swing:
        return "grows", late_amplitude
    if late_swing >= SUSTAINED_RATIO * mid_swing:
        return "limit cycle", late_amplitude
    return "rings", late_amplitude


def _settling_time(time: np.ndarray, deflection: np.ndarray, final: float, peak: float) -> float:
    outside = np.nonzero(np.abs(deflection - final) > SETTLED_BAND * peak)[0]
    if outside.size == 0:
        return 0.0
    if outside[-1] == deflection.size - 1:
        return math.nan
    return float(time[outside[-1] + 1])


# ----- the equivalent mass-spring-damper -----------------------------------------------------


def _step_and_ramp(time: np.ndarray, omega: float, zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit step response s(t) of omega^2/(s^2 + 2 zeta omega s + omega^2) from rest, and its
    integral r(t) (the unit ramp response), for any damping ratio.

    Each is its particular solution plus the free response that starts it at rest:
    s = 1 + x_free(X_0 = -1, V_0 = 0), r = t - 2 zeta/omega + x_free(X_0 = 2 zeta/omega, V_0 = -1).
    """
    lag = 2.0 * zeta / omega
    step = 1.0 + free_response(time, omega, zeta, -1.0, 0.0)
    ramp = time - lag + free_response(time, omega, zeta, lag, -1.0)
    return step, ramp


@dataclass(frozen=True)
class _Fit:
    stiffness: float
    damping: float
    final_deflection: float
    creep_velocity: float
    error: float


def _fit_spring_damper(
    time: np.ndarray, deflection: np.ndarray, mass: float, force: float, creep: bool
) -> _Fit:
    """Least-squares fit of d(t) = d_f s(t) + v_c r(t) for M x'' + B x' + K x = K (d_f + v_c t).

    Free: K, B, d_f, and with ``creep`` the drift v_c (the open-loop air spring leaks).
    """
    every = max(1, time.size // FIT_POINTS)
    t, d = time[::every], deflection[::every]
    peak = float(np.max(np.abs(d)))
    late = t >= (1.0 - LATE_FRACTION) * t[-1]
    final_guess = float(np.mean(d[late])) if not creep else 0.5 * float(d[np.argmax(np.abs(d))])
    stiffness_guess = abs(force / final_guess) if final_guess != 0.0 else abs(force) / peak

    def residual(theta: np.ndarray) -> np.ndarray:
        step, ramp = _step_and_ramp(t, math.exp(theta[0]), math.exp(theta[1]))
        drift = theta[3] * ramp if creep else 0.0
        return (theta[2] * step + drift - d) / peak

    omega0 = math.sqrt(stiffness_guess / mass)
    low = [math.log(MIN_RATE), math.log(MIN_DAMPING_RATIO), -np.inf]
    high = [math.log(MAX_RATE), math.log(MAX_DAMPING_RATIO), np.inf]
    if creep:
        low, high = [*low, -np.inf], [*high, np.inf]
    best = None
    for zeta0 in (0.1, 0.5, 1.5):
        start = [math.log(np.clip(omega0, 2 * MIN_RATE, MAX_RATE / 2)), math.log(zeta0),
                 final_guess]
        if creep:
            start.append(0.0)
        found = least_squares(residual, np.array(start), bounds=(low, high), x_scale="jac")
        if best is None or found.cost < best.cost:
            best = found
    theta = best.x
    omega, zeta = math.exp(theta[0]), math.exp(theta[1])
    if not (MIN_RATE < omega < MAX_RATE and zeta < MAX_DAMPING_RATIO * (1.0 - 1e-6)):
        # Pinned at a bound: a first-order creep (or nothing) that no spring and damper
        # describe. Say so with NaN rather than report the bound.
        omega = zeta = math.nan
    return _Fit(
        stiffness=mass * omega**2,
        damping=2.0 * zeta * omega * mass,
        final_deflection=float(theta[2]),
        creep_velocity=float(theta[3]) if creep else 0.0,
        error=float(np.sqrt(np.mean(residual(theta) ** 2))),
    )


def _failure(test: ImpedanceTest, failure: PhysicalRangeError) -> ImpedanceMeasurement:
    text = str(failure)
    verdict = "chamber emptied" if "emptied" in text else "diverged"
    nan = math.nan
    return ImpedanceMeasurement(
        verdict=verdict, reason=text, disturbance_force=test.disturbance_force,
        moving_mass=test.moving_mass, peak_deflection=nan, settled_deflection=nan,
        late_amplitude=nan, static_stiffness=nan, dynamic_stiffness=nan, damping=nan,
        fit_error=nan, settling_time=nan,
    )


def _analyse(test: ImpedanceTest, run, keep_run: bool) -> ImpedanceMeasurement:
    """Verdict, static stiffness and the fitted spring and damper of one record."""
    time = np.asarray(run.time)
    position = np.asarray(run["position"])
    deflection = position - test.position
    hit_stop = bool(np.any(np.abs(position) >= test.actuator.half_stroke * (1.0 - 1e-9)))
    verdict, late_amplitude = _verdict(time, deflection, hit_stop)
    if test.natural and verdict in ("grows", "limit cycle"):
        # Zero current and a closed valve feed no energy in: what looks like growth is the
        # leakage creep, stopped and restarted by stiction.
        verdict = "creeps"
    peak = float(np.max(np.abs(deflection)))
    late = time >= (1.0 - LATE_FRACTION) * time[-1]
    settled_deflection = float(np.mean(deflection[late]))
    force = test.disturbance_force
    nan = math.nan
    static = force / settled_deflection if verdict == "decays" and settled_deflection else nan
    stiffness = damping = error = nan
    creep_velocity = 0.0
    if verdict in STABLE_VERDICTS:
        fit = _fit_spring_damper(time, deflection, test.moving_mass, force, test.natural)
        stiffness, damping, error = fit.stiffness, fit.damping, fit.error
        creep_velocity = fit.creep_velocity
    settling = _settling_time(time, deflection, settled_deflection, peak) if verdict == "decays" \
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
    if not math.isfinite(duration) or duration < 0.2:
        raise ParameterError(
            "duration", duration, 'must be a time of at least 0.2 s, e.g. "3 s": the verdict '
            "compares the last 30 % of the window with the 30 % before it",
        )


def measure_impedances(
    tests: Sequence[ImpedanceTest],
    *,
    duration: float = DEFAULT_DURATION,
    progress: Progress | None = None,
    keep_runs: bool = False,
) -> list[ImpedanceMeasurement]:
    """Run ``tests`` on the batch engine (parallel over the cores) and measure each.

    Tests are grouped by composition (controller kind) and run in chunks of ``CHUNK``;
    ``progress(done, total)`` follows each chunk. Results come back in the order of
    ``tests``. A run that empties a chamber is a measurement with that verdict, not an error.
    """
    check_duration(duration)
    if not tests:
        return []
    recording = Recording(interval=RECORD_INTERVAL)
    simulations = [test.simulation() for test in tests]
    # Grouped by composition: a batch runs at its members' smallest default step, and an
    # open loop's is longer than a closed one's.
    groups: dict[tuple[type, ...], list[int]] = {}
    for index, sim in enumerate(simulations):
        kinds = (type(sim.load), type(sim.controller), type(sim.controller.signal))
        groups.setdefault(kinds, []).append(index)
    results: list[ImpedanceMeasurement | None] = [None] * len(tests)
    done = 0
    for members in groups.values():
        for start in range(0, len(members), CHUNK):
            chunk = members[start:start + CHUNK]
            runs = run_batch([simulations[i] for i in chunk], duration, errors="keep",
                             recording=recording)
            for index, run in zip(chunk, runs, strict=True):
                test = tests[index]
                results[index] = _failure(test, run) if isinstance(run, PhysicalRangeError) \
                    else _analyse(test, run, keep_runs)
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

    ``actuator`` carries ``payload_mass`` kg rigidly, at rest at ``position`` m (the
    controller's set-point) with both chambers at 80 % of supply; ``disturbance_force`` N
    steps on at t = 0 and the non-linear model runs ``duration`` s. Stability, precisely:

    - "stable" means the run stays in range, the ram never touches an end stop, and the
      oscillation is not sustained: over the last 30 % of the window its amplitude about a
      straight line is under 5 % of the peak deflection, or under 80 % of its amplitude in
      the 30 % before (still decaying). A test engineer would call a ram that keeps
      oscillating, or bangs the stops, unstable; one that is still ringing down is stable but
      lightly damped (verdict "rings").
    - "settled" (verdict "decays") means the position over the last 30 % lies within 5 % of
      the peak deflection (a settling band): only then is the static stiffness
      F / (mean deflection over the last 30 %) read, as from a dial gauge.

    The 30 % windows are several periods of every oscillation seen (the air spring's 6 Hz
    and slower), and 5 % is the usual settling band: well above the numerical noise, well
    below the stiction band of a 3x-stiction disturbance (see ``disturbance_for``).

    The fitted K and B are those of M x'' + B x' + K x = F (M = actuator plus payload) that
    best match the whole transient; for the open-loop actuator (``OpenLoop``) a creep term
    takes up the leakage, and K is the dynamic air stiffness.
    """
    test = ImpedanceTest(actuator, controller, payload_mass, disturbance_force, position)
    (measurement,) = measure_impedances([test], duration=duration, keep_runs=keep_run)
    return measurement


# ----- sweeps --------------------------------------------------------------------------------


def _require_non_negative(field: str, value: float, example: str) -> None:
    if not math.isfinite(value) or value < 0.0:
        raise ParameterError(field, value, f"must be finite and >= 0, {example}")


def _grid(field: str, values: Sequence[float], example: str, positive: bool = False) -> list:
    values = [float(v) for v in values]
    if not values:
        raise ParameterError(field, values, f"must list at least one value, e.g. {example}")
    for value in values:
        if not math.isfinite(value) or value < 0.0 or (positive and value == 0.0):
            sign = "> 0" if positive else ">= 0"
            raise ParameterError(field, value, f"every value must be finite and {sign}, "
                                 f"e.g. {example}")
    return values


def _supplies(actuator: ActuatorParameters, pressures: Sequence[float]) -> list[float]:
    """Supply pressures, checked: the scaled mean pressure P_av must stay above atmospheric."""
    pressures = _grid("supply_pressures", pressures, '"125 psi" (absolute)', positive=True)
    lowest = actuator.atmospheric_pressure * actuator.supply_pressure / actuator.average_pressure
    for pressure in pressures:
        if pressure < lowest:
            raise ParameterError(
                "supply_pressures", pressure,
                f"must be an absolute pressure of at least {lowest:.6g} Pa "
                f"({lowest / 6894.757:.3g} psia): the mean chamber pressure P_av, "
                f"{actuator.average_pressure / actuator.supply_pressure:.3g} of supply "
                "(Table 3-IV), must stay above atmospheric",
            )
    return pressures


def _at_supply(actuator: ActuatorParameters, pressure: float) -> ActuatorParameters:
    if pressure == actuator.supply_pressure:
        return actuator
    return actuator.with_supply_pressure(pressure)


@dataclass(frozen=True)
class ImpedanceMap:
    """A sweep's records: one row per test, SI. ``rows`` are dicts with the keys of
    ``COLUMNS``; ``columns(name)`` gives one as an array."""

    rows: list[dict[str, Any]]
    payload_mass: float
    duration: float

    COLUMNS: ClassVar[dict[str, str]] = {
        "stiffness": "N/m", "damping": "N*s/m", "force_gain": "A/N",
        "supply_pressure": "Pa", "position": "m", "disturbance_force": "N",
        "verdict": "", "stable": "", "settled": "",
        "measured_stiffness": "N/m", "dynamic_stiffness": "N/m",
        "measured_damping": "N*s/m", "fit_error": "", "settling_time": "s",
        "peak_deflection": "m",
    }
    """Column -> SI unit. ``stiffness``, ``damping``, ``force_gain`` are the controller's K_x,
    K_v, K_aK_F; ``measured_stiffness`` the static F/deflection (settled rows only);
    ``dynamic_stiffness`` and ``measured_damping`` the fitted K and B (stable rows)."""

    def column(self, name: str) -> np.ndarray:
        """One column over all rows as an array."""
        if name not in self.COLUMNS:
            raise ParameterError("column", name, f"must be one of {', '.join(self.COLUMNS)}")
        return np.array([row[name] for row in self.rows])

    def stable_rows(self) -> list[dict[str, Any]]:
        """The rows of stable tests."""
        return [row for row in self.rows if row["stable"]]

    def settled_rows(self) -> list[dict[str, Any]]:
        """The rows of tests that settled (a static stiffness was read)."""
        return [row for row in self.rows if row["settled"]]

    def max_stable_stiffness(self) -> dict[str, Any] | None:
        """The settled row with the highest measured static stiffness (None if none)."""
        rows = self.settled_rows()
        return max(rows, key=lambda r: r["measured_stiffness"]) if rows else None

    def min_stiffness(self) -> dict[str, Any] | None:
        """The settled row with the lowest measured static stiffness (None if none)."""
        rows = self.settled_rows()
        return min(rows, key=lambda r: r["measured_stiffness"]) if rows else None

    def min_damping(self) -> dict[str, Any] | None:
        """The stable row with the lowest fitted damping (None if none)."""
        rows = [r for r in self.stable_rows() if math.isfinite(r["measured_damping"])]
        return min(rows, key=lambda r: r["measured_damping"]) if rows else None

    def as_json(self) -> dict[str, Any]:
        """A JSON-ready record: units, settings and rows (NaN as None)."""
        def clean(value: Any) -> Any:
            if isinstance(value, float) and not math.isfinite(value):
                return None
            return value

        return {
            "units": dict(self.COLUMNS), "payload_mass": self.payload_mass,
            "duration": self.duration,
            "rows": [{k: clean(v) for k, v in row.items()} for row in self.rows],
        }


def _row(test: ImpedanceTest, measured: ImpedanceMeasurement) -> dict[str, Any]:
    controller = test.controller
    gains = (
        (controller.stiffness, controller.damping, controller.force_gain)
        if isinstance(controller, ImpedanceController) else (math.nan, math.nan, 0.0)
    )
    return {
        "stiffness": gains[0], "damping": gains[1], "force_gain": gains[2],
        "supply_pressure": test.actuator.supply_pressure, "position": test.position,
        "disturbance_force": test.disturbance_force, "verdict": measured.verdict,
        "stable": measured.stable, "settled": measured.settled,
        "measured_stiffness": measured.static_stiffness,
        "dynamic_stiffness": measured.dynamic_stiffness,
        "measured_damping": measured.damping, "fit_error": measured.fit_error,
        "settling_time": measured.settling_time,
        "peak_deflection": measured.peak_deflection,
    }


def impedance_tests(
    actuator: ActuatorParameters,
    *,
    stiffnesses: Sequence[float],
    dampings: Sequence[float],
    force_gains: Sequence[float],
    supply_pressures: Sequence[float],
    payload_mass: float,
    positions: Sequence[float] = (0.0,),
) -> list[ImpedanceTest]:
    """Every combination of the grids as an ImpedanceTest of an ImpedanceController (SI:
    K_x N/m, K_v N s/m, K_aK_F A/N, P_s Pa absolute, x m), each pushed by
    ``disturbance_for(actuator at that supply, K_x)``."""
    stiffnesses = _grid("stiffnesses", stiffnesses, '"300 lbf/ft"', positive=True)
    dampings = _grid("dampings", dampings, '"0 lbf*s/ft"')
    force_gains = _grid("force_gains", force_gains, '"0.3 mA/lbf"', positive=True)
    pressures = _supplies(actuator, supply_pressures)
    positions = [float(p) for p in positions]
    if not positions:
        raise ParameterError("positions", positions, 'must list at least one, e.g. "0 in"')
    _require_non_negative("payload_mass", payload_mass, 'a mass such as "10 lb"')
    tests = []
    for pressure in pressures:
        supplied = _at_supply(actuator, pressure)
        for stiffness in stiffnesses:
            force = disturbance_for(supplied, stiffness)
            for damping in dampings:
                for gain in force_gains:
                    for position in positions:
                        controller = ImpedanceController(
                            Step(0.0, offset=position), stiffness=stiffness,
                            force_gain=gain, damping=damping,
                        )
                        tests.append(ImpedanceTest(supplied, controller, payload_mass, force,
                                                   position))
    return tests


def impedance_map(
    actuator: ActuatorParameters,
    *,
    stiffnesses: Sequence[float],
    dampings: Sequence[float],
    force_gains: Sequence[float],
    supply_pressures: Sequence[float],
    payload_mass: float,
    position: float = 0.0,
    duration: float = DEFAULT_DURATION,
    progress: Progress | None = None,
) -> ImpedanceMap:
    """Measure the impedance controller (eq. 5.11) over the grid of its settings.

    Every combination of ``stiffnesses`` K_x (N/m), ``dampings`` K_v (N s/m), ``force_gains``
    K_aK_F (A/N) and ``supply_pressures`` P_s (Pa, absolute; P_av and rho_av scale with it,
    ``ActuatorParameters.with_supply_pressure``) is tested as in ``measure_impedance`` with
    the payload ``payload_mass`` kg at ``position`` m, pushed by ``disturbance_for`` K_x.
    """
    tests = impedance_tests(
        actuator, stiffnesses=stiffnesses, dampings=dampings, force_gains=force_gains,
        supply_pressures=supply_pressures, payload_mass=payload_mass, positions=(position,),
    )
    measured = measure_impedances(tests, duration=duration, progress=progress)
    return ImpedanceMap([_row(t, m) for t, m in zip(tests, measured, strict=True)],
                        payload_mass, duration)


@dataclass(frozen=True)
class NaturalRange:
    """The open-loop actuator's measured air spring and damping over supply, position and
    damper opening. Each row: ``supply_pressure`` Pa, ``position`` m, ``damper_opening``
    (None: removed), the fitted ``dynamic_stiffness`` N/m and ``measured_damping`` N s/m,
    ``model_stiffness`` (eq. 5.3 with k P_av, the model's own) and ``eq_5_3_stiffness``
    (eq. 5.3 with n = k at the initial 80 % of supply, the thesis's ideal line), N/m."""

    rows: list[dict[str, Any]]
    payload_mass: float
    duration: float

    def column(self, name: str) -> np.ndarray:
        """One column over all rows as an array (None as NaN)."""
        return np.array([math.nan if row[name] is None else row[name] for row in self.rows],
                        dtype=float)

    def centred(self, supply_pressure: float | None = None) -> list[dict[str, Any]]:
        """Rows with the ram centred (at ``supply_pressure`` Pa if given)."""
        return [r for r in self.rows if r["position"] == 0.0
                and (supply_pressure is None or r["supply_pressure"] == supply_pressure)]


def _with_damper(actuator: ActuatorParameters, opening: float | None) -> ActuatorParameters:
    if opening is None:
        return actuator.with_overrides(damper_installed=False)
    if not math.isfinite(opening) or not 0.0 < opening <= 1.0:
        raise ParameterError(
            "damper_openings", opening,
            "each must be a damper valve opening a_d in (0, 1], or None for the damper removed",
        )
    return actuator.with_overrides(damper_installed=True, damper_opening=opening)


def natural_range(
    actuator: ActuatorParameters,
    *,
    supply_pressures: Sequence[float],
    positions: Sequence[float] = (0.0,),
    damper_openings: Sequence[float | None] = (None,),
    payload_mass: float,
    duration: float = 1.0,
    progress: Progress | None = None,
) -> NaturalRange:
    """Measure the open-loop actuator's natural stiffness and damping (Section 5.2).

    Zero current, spool at null, chambers at 80 % of each supply in ``supply_pressures``
    (Pa, absolute), the ram at each of ``positions`` (m), with each of ``damper_openings``
    (a_d in (0, 1], None: damper removed); the payload ``payload_mass`` kg is pushed as in
    ``measure_impedance`` by ``disturbance_for`` the model's own air stiffness there. The
    window is short (1 s by default) because leakage makes the static deflection creep:
    the fitted dynamic stiffness is the one to read, as the thesis did with an oscillating
    force ("approximate measurements", p. 85).
    """
    pressures = _supplies(actuator, supply_pressures)
    positions = [float(p) for p in positions]
    openings = list(damper_openings)
    if not positions or not openings:
        raise ParameterError("positions" if not positions else "damper_openings", [],
                             "must list at least one value")
    _require_non_negative("payload_mass", payload_mass, 'a mass such as "10 lb"')
    tests, rows = [], []
    for opening in openings:
        fitted = _with_damper(actuator, opening)
        for pressure in pressures:
            supplied = _at_supply(fitted, pressure)
            for position in positions:
                model = model_stiffness(supplied, position=position)
                force = toward_centre(position) * disturbance_for(
                    supplied, model, through_valve=False
                )
                tests.append(ImpedanceTest(supplied, OpenLoop(Step(0.0)), payload_mass, force,
                                           position))
                rows.append({
                    "supply_pressure": pressure, "position": position,
                    "damper_opening": opening, "model_stiffness": model,
                    "eq_5_3_stiffness": natural_stiffness(supplied, position=position),
                    "disturbance_force": force,
                })
    measured = measure_impedances(tests, duration=duration, progress=progress)
    for row, m in zip(rows, measured, strict=True):
        row.update(verdict=m.verdict, dynamic_stiffness=m.dynamic_stiffness,
                   measured_damping=m.damping, fit_error=m.fit_error,
                   creep_velocity=m.creep_velocity)
    return NaturalRange(rows, payload_mass, duration)


def end_of_travel(
    actuator: ActuatorParameters,
    rows: Sequence[dict[str, Any]],
    *,
    payload_mass: float,
    fraction: float = END_FRACTION,
    duration: float = DEFAULT_DURATION,
    progress: Progress | None = None,
) -> ImpedanceMap:
    """Repeat the tests of ``rows`` (rows of an ``ImpedanceMap`` of ``actuator``) with the ram
    and its set-point at +-``fraction`` of the half stroke (Section 5.5.1: "less stable at
    the extremes of its travel").

    The disturbance keeps its size but pushes toward the centre, away from the nearer stop,
    so that a stop is struck only by an oscillation that grows. Two rows per row given:
    the -x end first.
    """
    if not math.isfinite(fraction) or not 0.0 < fraction < 1.0:
        raise ParameterError("fraction", fraction, "must lie strictly between 0 and 1 (of the "
                             "half stroke), e.g. 0.8")
    tests = []
    for row in rows:
        supplied = _at_supply(actuator, row["supply_pressure"])
        for side in (-1.0, 1.0):
            position = side * fraction * supplied.half_stroke
            controller = ImpedanceController(
                Step(0.0, offset=position), stiffness=row["stiffness"],
                force_gain=row["force_gain"], damping=row["damping"],
            )
            force = toward_centre(position) * abs(row["disturbance_force"])
            tests.append(ImpedanceTest(supplied, controller, payload_mass, force, position))
    measured = measure_impedances(tests, duration=duration, progress=progress)
    return ImpedanceMap([_row(t, m) for t, m in zip(tests, measured, strict=True)],
                        payload_mass, duration)


# ----- backdrivability: the coast test --------------------------------------------------------


@dataclass(frozen=True)
class CoastMeasurement:
    """How far a pushed payload coasts (Section 4.4.2's "push of the hand"), SI.

    ``coast_distance`` m: travel until the ram first stops or reverses (or strikes a stop:
    ``reached_stop``, or the window ends); ``equivalent_damping`` = M v_0 / distance, N s/m:
    the viscous damping that would stop the mass M in that distance (an upper bound when the
    stop was reached); ``force_gain`` A/N (0: open loop, the air spring).
    """

    supply_pressure: float
    force_gain: float
    push_velocity: float
    coast_distance: float
    coast_time: float
    equivalent_damping: float
    reached_stop: bool


def coast(
    actuator: ActuatorParameters,
    *,
    force_gains: Sequence[float],
    payload_mass: float,
    push_velocity: float = PUSH_VELOCITY,
    duration: float = 1.0,
) -> list[CoastMeasurement]:
    """Push the centred payload to ``push_velocity`` m/s and let it coast, no force applied.

    Each of ``force_gains`` (A/N) is pure force control (eq. 5.11 with K_x = K_v = 0: the
    controller tries to make the ram vanish); a gain of 0 is the open-loop actuator (zero
    current). The thesis's backdrivability test: at about 10 psig supply and the highest
    stable gain "the inertia of the payload alone is enough to sustain motion" (p. 80).
    """
    gains = _grid("force_gains", force_gains, '"3 mA/lbf" (0 for open loop)')
    if not math.isfinite(push_velocity) or push_velocity <= 0.0:
        raise ParameterError("push_velocity", push_velocity, 'must be a speed > 0, e.g. "1 ft/s"')
    _require_non_negative("payload_mass", payload_mass, 'a mass such as "10 lb"')
    check_duration(duration)
    load = RigidPayload(mass=payload_mass)
    initial = InitialState.at_null(actuator, velocity=push_velocity)
    simulations = [
        Simulation(actuator, load, ImpedanceController(Step(0.0), 0.0, gain), initial)
        if gain > 0.0 else Simulation(actuator, load, OpenLoop(Step(0.0)), initial)
        for gain in gains
    ]
    recording = Recording(interval=RECORD_INTERVAL)
    closed = [i for i, g in enumerate(gains) if g > 0.0]
    opened = [i for i, g in enumerate(gains) if g == 0.0]
    runs: dict[int, Any] = {}
    for members in (closed, opened):
        if members:
            batch = run_batch([simulations[i] for i in members], duration, recording=recording)
            runs.update(zip(members, batch, strict=True))
    mass = actuator.actuator_mass + payload_mass
    measured = []
    for index, gain in enumerate(gains):
        run = runs[index]
        velocity, position = np.asarray(run["velocity"]), np.asarray(run["position"])
        stopped = np.nonzero(velocity <= 0.0)[0]
        end = int(stopped[0]) if stopped.size else velocity.size - 1
        distance = float(position[end])
        reached = bool(abs(distance) >= actuator.half_stroke * (1.0 - 1e-9))
        measured.append(CoastMeasurement(
            supply_pressure=actuator.supply_pressure, force_gain=gain,
            push_velocity=push_velocity, coast_distance=distance,
            coast_time=float(run.time[end]),
            equivalent_damping=mass * push_velocity / distance if distance > 0 else math.inf,
            reached_stop=reached,
        ))
    return measured
