"""The velocity frequency-response test of Section 4.3 run on the non-linear model.

The thesis drove its hardware with a sine servo current at a set of frequencies and read the
amplitude and phase of the ram velocity (Figs. 4-3 to 4-5). Here the non-linear model of
Chapter 3 stands in for the hardware: one open-loop simulation per frequency, all run in one
compiled batch, then the fundamentals of velocity and current are taken by Fourier
projection over a whole number of periods once the start-up transient has died out. What a
sinusoidal fit hides is reported beside each point: end-stop contact, the fraction of the
time the ram was stuck (static friction halting motion) and the harmonic distortion.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from phact.analysis.linear.linearize import linearize
from phact.control.open_loop import OpenLoop
from phact.engine import RK4, Recording, Solver
from phact.errors import ParameterError
from phact.loads import FreeMass, Load
from phact.model.linear import open_loop
from phact.model.null import cycle_balance_pressure
from phact.parameters import ActuatorParameters
from phact.result import SimulationResult
from phact.signals import Sine
from phact.simulation import InitialState, Simulation, run_batch
from phact.validation import finite, non_negative, positive, whole_number

__all__ = [
    "CSV_COLUMNS",
    "DEFAULT_MEASURE_CYCLES",
    "DEFAULT_SETTLE_CYCLES",
    "FREQUENCY_RESPONSE_COLUMNS",
    "SimulatedFrequencyResponse",
    "balance_pressure",
    "fourier_coefficient",
    "fundamental",
    "minimum_settle_time",
    "simulate_frequency_response",
    "whole_periods",
]

DEFAULT_SETTLE_CYCLES = 4
"""Periods discarded before measuring (at least ``minimum_settle_time`` too). A few periods
let the stick-slip pattern of a ram with friction repeat itself; at low frequency the time
bound below is the longer one anyway."""

DEFAULT_MEASURE_CYCLES = 8
"""Periods measured. Even, so that a period-doubled stick-slip motion (a component at f/2,
which completes a whole number of its own periods in an even count) is orthogonal to the
fundamental and does not leak into it; eight average out cycle-to-cycle scatter."""

SAMPLES_PER_PERIOD = 64
"""Recorded samples per period of the highest frequency. The cubic resampling error of the
fundamental is then ~(2 pi / 64)^4 / 384, below 1e-6 relative."""

MIN_SAMPLES_PER_PERIOD = 40
"""Fewest recorded samples per period of the highest frequency a given solver may leave."""

SETTLE_DECADES = 3.0
"""The minimum settle lasts until the slowest linear transient has decayed by this many
decades (to 0.1 % of its start), ``minimum_settle_time``."""

STUCK_VELOCITY = 1e-9
"""|v| at or below which a sample counts as stuck, m/s. The model holds a stuck ram at exactly
zero velocity (``phact.elements.friction``), so any level far below the motion works; an absolute
one is used because a ram stuck throughout has no motion to be relative to."""

HALTED_STUCK_FRACTION = 0.9
"""Stuck fraction at or above which a point counts as halted: the velocity is then a few
breakaway blips, not a response, and its fundamental says little about the linear model."""

END_STOP_MARGIN = 1e-3
"""A ram within this fraction of half_stroke of an end stop counts as touching it: the engine
puts a ram that reaches a stop exactly at +-half_stroke."""

MAX_RECORDED_VALUES = 150_000_000
"""Recorded floats (about 1.2 GB) beyond which a sweep is refused: the record interval is set
by the highest frequency and the duration by the lowest, so a very wide sweep must be split."""

FREQUENCY_RESPONSE_COLUMNS = ("frequency [Hz]", "magnitude [m/s/A]", "phase [deg]")
"""The three columns every phact frequency-response reader accepts (``frf_data``)."""

CSV_COLUMNS = (
    *FREQUENCY_RESPONSE_COLUMNS,
    "velocity_amplitude [m/s]",
    "stuck_fraction [1]",
    "distortion [1]",
    "end_stop [1]",
)
"""Header of :meth:`SimulatedFrequencyResponse.to_csv`: the response, then the test's flags."""


# ----- Fourier projection ---------------------------------------------------------------------


def fourier_coefficient(samples: np.ndarray, cycles: int, harmonic: int = 1) -> complex:
    """Complex amplitude c of harmonic ``harmonic`` of uniformly spaced ``samples``.

    ``samples`` must span exactly ``cycles`` periods of the fundamental, the end point left
    out; then ``samples`` ~ Re(c exp(j h omega t)) + ..., t measured from the first sample, in
    the samples' unit. The discrete projection is exact for every harmonic below the Nyquist
    limit (the sampled exponentials are orthogonal over whole periods).
    """
    values = np.asarray(samples, dtype=float)
    count = values.size
    k = np.arange(count)
    basis = np.exp(-2j * np.pi * harmonic * cycles * k / count)
    return complex(2.0 / count * np.dot(values, basis))


def _uniform_window(
    time: np.ndarray, signal: np.ndarray, frequency: float, start: float, cycles: int
) -> tuple[np.ndarray, np.ndarray]:
    """(grid, values): ``signal`` resampled (cubic spline) on a uniform grid of whole periods.

    As many points per period as the record holds (at least 8), so nothing is thrown away.
    """
    spacing = float(np.median(np.diff(time)))
    points = max(8, math.ceil(1.0 / (frequency * spacing)))
    grid = start + np.arange(points * cycles) / (points * frequency)
    if start < time[0] or start + cycles / frequency > time[-1] + 1e-9 * spacing:
        raise ParameterError(
            "start", start,
            f"the window of {cycles} periods at {frequency:g} Hz must lie within the record, "
            f"{time[0]:.6g} to {time[-1]:.6g} s",
        )
    inside = (time >= start - 4.0 * spacing) & (time <= grid[-1] + 4.0 * spacing)
    return grid, CubicSpline(time[inside], signal[inside])(grid)


def fundamental(
    time: np.ndarray, signal: np.ndarray, frequency: float, start: float, cycles: int
) -> complex:
    """Complex amplitude of ``signal``'s component at ``frequency`` Hz over ``cycles`` periods.

    ``time`` (s) need not fall on the periods: the window [start, start + cycles/frequency)
    is resampled by cubic spline first. The phase is referred to t = 0 (not to ``start``),
    so two signals' coefficients from different windows still compare.
    """
    grid, values = _uniform_window(time, signal, frequency, start, cycles)
    return _referred_to_zero(fourier_coefficient(values, cycles), frequency, grid[0])


def _referred_to_zero(coefficient: complex, frequency: float, start: float) -> complex:
    """A coefficient of a window starting at ``start`` s, with its phase referred to t = 0."""
    return coefficient * complex(np.exp(-2j * np.pi * frequency * start))


# ----- defaults derived from the actuator -----------------------------------------------------


def balance_pressure(actuator: ActuatorParameters, amplitude: float | None = None) -> float:
    """Where a zero-mean sine current of ``amplitude`` A leaves the mean chamber pressure,
    Pa absolute (``phact.model.null.cycle_balance_pressure`` with the spool's amplitude
    K_s I_1).

    With the thesis's critically lapped valve and law each chamber is open to supply half the
    cycle and to exhaust the other half; over a cycle the two orifice flows, ~sqrt(P_s - P)
    and ~sqrt(P - P_atm) (eq. 3.26), balance where the two pressure drops are equal, (P_s +
    P_atm)/2, at any amplitude. A valve that leaks at null, or a law that chokes, balances
    elsewhere, and where depends on the amplitude (default: a tenth of rated current). The
    null pressure of Section 3.3.5.2 holds only with the spool at rest.
    """
    current = 0.1 * actuator.rated_current if amplitude is None else amplitude
    spool = min(abs(current) * actuator.spool_gain, actuator.max_spool_position)
    return cycle_balance_pressure(actuator, spool)


def minimum_settle_time(actuator: ActuatorParameters, load: Load) -> float:
    """Time for the slowest linear transient to decay ``SETTLE_DECADES`` decades, s.

    The transients are the spool lag 1/T (eq. 4.5) and the two roots of eq. 4.7's
    denominator s^2 + (C_1/C_air + B_o/M_T) s + (C_1 B_o + A_p^2)/(C_air M_T), with C_1 the
    piston leakage and B_o the actuator's and payload's viscous damping: the hydraulic
    damper and friction only add dissipation, so leaving them out errs on the long side.

    The mean chamber pressure is slower still (its time constant, the chamber compliance
    over the orifices' cycle-mean pressure sensitivity, is seconds at a fraction of rated
    current), but the run starts it at ``balance_pressure``, and the load-pressure flow gain
    C_z ~ sqrt(P_s - P_0) + sqrt(P_0 - P_atm) is stationary there, so what is left of that
    drift changes the response only to second order.
    """
    # At rest linearize gives exactly that: B_o = b + b_L, C_1 = R_al, C_air of eq. 4.4. The
    # slow transients are the ram's and the air's, which other valve, orifice or chamber
    # parts barely move: the thesis's parts stand in for them here.
    # linearize reads a Payload's mass and damping, which a payload load (rigid, shaken,
    # tethered) has too; a FreeMass has no damping and fails here (not refused: mypy found it).
    velocity_model = open_loop(linearize(actuator.with_thesis_parts(),
                                         load),  # type: ignore[arg-type]
                               spool_dynamics=True,
                               with_position=False)
    slowest = float(np.min(-velocity_model.poles().real))
    return SETTLE_DECADES * math.log(10.0) / slowest


# ----- the result -----------------------------------------------------------------------------


def _frozen(values: object, dtype: type) -> np.ndarray:
    array: np.ndarray = np.array(values, dtype=dtype)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class SimulatedFrequencyResponse:
    """A simulated velocity-per-current frequency response and how each point was obtained.

    Arrays are read-only, one value per frequency in the order asked for:

    - ``frequency``: test frequency, Hz;
    - ``response``: V_1 / I_1, fundamental of velocity over that of current, (m/s)/A;
    - ``velocity_amplitude``: |V_1|, m/s;
    - ``stuck_fraction``: fraction of the measured window with the ram stuck, [-];
    - ``distortion``: RMS of velocity less its fundamental over the fundamental's RMS, [-]
      (the mean velocity counts as distortion; NaN where the ram never moved);
    - ``end_stop``: True where the ram touched an end stop during the run;
    - ``mean_pressure``: mean chamber pressure (P_L + P_R)/2 over the window, Pa absolute.

    ``amplitude`` and ``offset`` are the current's, A; ``label`` names the sweep.
    """

    frequency: np.ndarray
    response: np.ndarray
    velocity_amplitude: np.ndarray
    stuck_fraction: np.ndarray
    distortion: np.ndarray
    end_stop: np.ndarray
    mean_pressure: np.ndarray
    amplitude: float
    offset: float = 0.0
    label: str = ""

    def __post_init__(self) -> None:
        kinds = {"response": complex, "end_stop": bool}
        for name in (
            "frequency", "response", "velocity_amplitude", "stuck_fraction",
            "distortion", "end_stop", "mean_pressure",
        ):
            object.__setattr__(self, name, _frozen(getattr(self, name), kinds.get(name, float)))

    def magnitude(self) -> np.ndarray:
        """|v/I| at each frequency, (m/s)/A."""
        return np.abs(self.response)

    def phase_deg(self) -> np.ndarray:
        """Phase of v/I, degrees, unwrapped along increasing frequency (no 360 deg jumps).

        NaN where the response is zero (a ram stuck throughout has no phase); those points
        are skipped by the unwrapping, so they do not put jumps into the others.
        """
        order = np.argsort(self.frequency, kind="stable")
        order = order[self.response[order] != 0.0]
        phase = np.full(self.frequency.size, np.nan)
        phase[order] = np.degrees(np.unwrap(np.angle(self.response[order])))
        return phase

    def valid(self) -> np.ndarray:
        """True where the ram stayed clear of the end stops, so the point is a response."""
        return ~self.end_stop

    def halted(self) -> np.ndarray:
        """True where static friction all but stopped the ram (stuck_fraction >= 0.9)."""
        return self.stuck_fraction >= HALTED_STUCK_FRACTION

    def usable(self) -> np.ndarray:
        """True where the point is a response to fit: valid, not halted, non-zero."""
        return self.valid() & ~self.halted() & (self.response != 0.0)

    def _rows(self) -> list[tuple[float, ...]]:
        return list(
            zip(
                self.frequency, self.magnitude(), self.phase_deg(), self.velocity_amplitude,
                self.stuck_fraction, self.distortion, self.end_stop.astype(float), strict=True,
            )
        )

    def to_csv(self, path: str | Path) -> Path:
        """Write ``CSV_COLUMNS``: the response, then amplitude, stuck fraction, distortion and
        end-stop flag (1/0). The extra columns are not for frequency-response readers: give
        those :meth:`to_frequency_response_csv`. Returns the path."""
        return _write_csv(path, CSV_COLUMNS, self._rows())

    def to_frequency_response_csv(self, path: str | Path, *, usable_only: bool = True) -> Path:
        """Write only ``FREQUENCY_RESPONSE_COLUMNS`` (frequency, magnitude, phase), the format
        ``phact.analysis.linear.frf_data`` reads; returns the path.

        By default only the :meth:`usable` points: that reader takes every row as a response
        and refuses a zero magnitude or a NaN phase, which a halted ram gives. With
        ``usable_only=False`` every point is written as it is.
        """
        keep = self.usable() if usable_only else np.ones(self.frequency.size, dtype=bool)
        rows = [row[:3] for row, kept in zip(self._rows(), keep, strict=True) if kept]
        return _write_csv(path, FREQUENCY_RESPONSE_COLUMNS, rows)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: SI lists per frequency (response as real and imaginary parts)."""
        return {
            "label": self.label,
            "amplitude": self.amplitude,
            "offset": self.offset,
            "frequency": self.frequency.tolist(),
            "response_real": self.response.real.tolist(),
            "response_imag": self.response.imag.tolist(),
            "magnitude": self.magnitude().tolist(),
            "phase_deg": _json_floats(self.phase_deg()),
            "velocity_amplitude": self.velocity_amplitude.tolist(),
            "stuck_fraction": self.stuck_fraction.tolist(),
            "distortion": _json_floats(self.distortion),
            "end_stop": self.end_stop.tolist(),
            "mean_pressure": self.mean_pressure.tolist(),
            "valid": self.valid().tolist(),
            "halted": self.halted().tolist(),
            "usable": self.usable().tolist(),
        }


def _json_floats(values: np.ndarray) -> list[float | None]:
    # JSON has no NaN: a ram that never moved has no phase or distortion to give.
    return [None if math.isnan(value) else value for value in values.tolist()]


def _write_csv(path: str | Path, header: Sequence[str], rows: list[tuple[float, ...]]) -> Path:
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        # 12 significant figures, as frf_data writes: far below any response's resolution.
        for row in rows:
            writer.writerow([f"{value:.12g}" for value in row])
    return path


# ----- input checks ---------------------------------------------------------------------------


def _checked_frequencies(frequencies: Sequence[float] | np.ndarray) -> np.ndarray:
    try:
        values = np.array(frequencies, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ParameterError("frequencies", frequencies, "must be numbers, Hz") from exc
    if values.size == 0:
        raise ParameterError("frequencies", list(values), "give at least one frequency, Hz")
    for index, value in enumerate(values):
        positive(f"frequencies[{index}]", float(value), "must be a finite frequency > 0 Hz")
    return values


def _check_current(actuator: ActuatorParameters, amplitude: float, offset: float) -> None:
    rated = actuator.rated_current
    positive("amplitude", amplitude, "must be a finite current > 0 A")
    if amplitude > rated:
        raise ParameterError(
            "amplitude", amplitude,
            f"exceeds the rated current {rated:.6g} A: the spool would saturate at its travel "
            "limit; use at most rated_current",
        )
    finite("offset", offset, "must be a finite current, A")
    if abs(offset) + amplitude > rated:
        raise ParameterError(
            "offset", offset,
            f"|offset| + amplitude = {abs(offset) + amplitude:.6g} A exceeds the rated current "
            f"{rated:.6g} A and would saturate the spool travel; reduce the offset or amplitude",
        )


def whole_periods(name: str, value: int) -> int:
    """``value`` as an int if it is a whole number of periods >= 1 (a numpy integer too), else
    ParameterError(``name``)."""
    if isinstance(value, np.integer):
        value = int(value)
    return whole_number(name, value, 1, "must be a whole number of periods >= 1")


def _check_load(load: Load) -> None:
    if load.locked:
        raise ParameterError(
            "load", type(load).__name__,
            "an immobilized ram has no velocity to measure; use a RigidPayload",
        )
    if isinstance(load, FreeMass):
        # The linear model that times the settling carries a payload on the ram; a free mass
        # only strikes it now and then, so it has no payload's damping to read.
        raise ParameterError(
            "load", type(load).__name__,
            "a free mass is not carried by the ram, which the frequency test drives with its "
            "payload; use a RigidPayload (or a TetheredPayload)",
        )


def _recording(recording: Recording | None, solver: Solver, highest: float) -> Recording:
    """The recording, by default ``SAMPLES_PER_PERIOD`` samples a period at ``highest`` Hz;
    refused if it gives fewer than ``MIN_SAMPLES_PER_PERIOD``."""
    if recording is None or recording.interval is None:
        recording = Recording(interval=1.0 / (SAMPLES_PER_PERIOD * highest))
    spacing: float = recording.interval  # type: ignore[assignment]  # set just above
    step = getattr(solver, "step", None)
    if step is not None:
        spacing = max(1, round(recording.interval / step)) * step
    if spacing * highest * MIN_SAMPLES_PER_PERIOD > 1.0 + 1e-9:
        raise ParameterError(
            "recording.interval", spacing,
            f"records fewer than {MIN_SAMPLES_PER_PERIOD} samples per period at {highest:g} Hz; "
            f"use at most {1.0 / (MIN_SAMPLES_PER_PERIOD * highest):.3g} s",
        )
    return recording


def _check_size(duration: float, recording: Recording, count: int, n_outputs: int) -> None:
    # The recording _recording gave, whose interval is set.
    values = duration / recording.interval * count * n_outputs  # type: ignore[operator]
    if values > MAX_RECORDED_VALUES:
        raise ParameterError(
            "frequencies", f"{count} from a {duration:.3g} s run",
            "span too wide for one batch (the lowest sets the duration, the highest the "
            "record interval); split the sweep into narrower ones",
        )


# ----- the test -------------------------------------------------------------------------------


def _measure(
    result: SimulationResult, frequency: float, cycles: int, half_stroke: float
) -> tuple[complex, float, float, float, bool, float]:
    """(response, |V_1|, stuck fraction, distortion, end-stop contact, mean pressure) of one
    run, from its last ``cycles`` periods."""
    time, velocity = result.time, result["velocity"]
    start = time[-1] - cycles / frequency
    grid, v = _uniform_window(time, velocity, frequency, start, cycles)
    v1 = _referred_to_zero(fourier_coefficient(v, cycles), frequency, grid[0])
    i1 = fundamental(time, result["current"], frequency, start, cycles)
    residual = v - (v1 * np.exp(2j * np.pi * frequency * grid)).real
    fundamental_rms = abs(v1) / math.sqrt(2.0)
    distortion = (
        float(np.sqrt(np.mean(residual**2)) / fundamental_rms) if fundamental_rms > 0 else math.nan
    )
    window = time >= start
    stuck = float(np.mean(np.abs(velocity[window]) <= STUCK_VELOCITY))
    # Contact anywhere in the run counts: one during the settle shifts the ram off centre.
    touched = bool(np.any(np.abs(result["position"]) >= (1.0 - END_STOP_MARGIN) * half_stroke))
    pressure = 0.5 * (result["pressure_left"] + result["pressure_right"])
    return v1 / i1, abs(v1), stuck, distortion, touched, float(np.mean(pressure[window]))


def simulate_frequency_response(
    actuator: ActuatorParameters,
    load: Load,
    frequencies: Sequence[float] | np.ndarray,
    amplitude: float,
    *,
    offset: float = 0.0,
    settle_cycles: int = DEFAULT_SETTLE_CYCLES,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
    initial: InitialState | None = None,
    solver: Solver | None = None,
    min_settle: float | None = None,
    label: str | None = None,
    recording: Recording | None = None,
) -> SimulatedFrequencyResponse:
    """The velocity frequency response of the non-linear model to a sine servo current.

    At each frequency the servovalve is driven open loop with ``offset + amplitude
    cos(2 pi f t)`` A; all frequencies run in parallel in one batch. The cosine makes the
    current's integral zero-mean, so a ram whose velocity follows the current oscillates about
    its starting position instead of walking off towards a stop. Each run discards its settling
    periods, then takes the fundamentals V_1 and I_1 of velocity and current over its last
    ``measure_cycles`` periods: response = V_1/I_1, (m/s)/A.

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    load : Load
        What the ram carries (a :class:`~phact.loads.RigidPayload`); not an immobilized ram.
    frequencies : sequence of float
        The frequencies f, Hz, finite and > 0.
    amplitude : float
        The current's amplitude, A, > 0 and at most the rated current.
    offset : float, optional
        The current's offset, A (default 0); |offset| + amplitude at most the rated current
        (the spool would saturate).
    settle_cycles : int, optional
        Periods discarded at least, >= 1 (default ``DEFAULT_SETTLE_CYCLES``).
    measure_cycles : int, optional
        Periods measured, >= 1 (default ``DEFAULT_MEASURE_CYCLES``).
    initial : InitialState, optional
        The start; default the ram centred at rest with both chambers at
        :func:`balance_pressure`, where a zero-mean sine leaves them, so that no slow drift of
        the mean pressure has to be waited out.
    solver : Solver, optional
        Default RK4 at phact's default step.
    min_settle : float, optional
        Seconds discarded at least; default :func:`minimum_settle_time`.
    label : str, optional
        The response's label.
    recording : Recording, optional
        Default ``SAMPLES_PER_PERIOD`` samples per period of the highest frequency.

    Returns
    -------
    SimulatedFrequencyResponse
        One point per frequency, in the order asked for: the response [(m/s)/A], |V_1|, and
        how each point was obtained (stuck fraction, distortion, end-stop contact, mean
        pressure).

    Raises
    ------
    ParameterError
        For empty, non-finite or non-positive frequencies, an amplitude <= 0 or above the
        rated current, |offset| + amplitude above it, fewer than 1 settle or measure cycle, and
        an immobilized load.
    """
    values = _checked_frequencies(frequencies)
    _check_current(actuator, amplitude, offset)
    whole_periods("settle_cycles", settle_cycles)
    whole_periods("measure_cycles", measure_cycles)
    _check_load(load)
    if min_settle is None:
        min_settle = minimum_settle_time(actuator, load)
    else:
        non_negative("min_settle", min_settle, "must be a finite time >= 0 s")
    solver = RK4() if solver is None else solver
    recording = _recording(recording, solver, float(values.max()))
    if initial is None:
        initial = InitialState.at_pressure(balance_pressure(actuator, amplitude))
    simulations = [
        Simulation(actuator, load, OpenLoop(Sine(amplitude, f, math.pi / 2, offset)), initial)
        for f in values
    ]
    settle = np.maximum(settle_cycles / values, min_settle)
    # One record interval more: the last sample may fall up to one interval before the end.
    duration = (float(np.max(settle + measure_cycles / values))  # type: ignore[operator]
                + recording.interval)  # _recording set the interval
    _check_size(duration, recording, values.size, len(simulations[0].output_names()))
    results = run_batch(simulations, duration, solver, recording=recording)
    measured = [
        # run_batch raises a failed run's PhysicalRangeError (errors="raise"): results only.
        _measure(result, f, measure_cycles, actuator.half_stroke)  # type: ignore[arg-type]
        for result, f in zip(results, values, strict=True)
    ]
    # Tuples, which SimulatedFrequencyResponse's __post_init__ freezes as arrays.
    columns: list[Any] = list(zip(*measured, strict=True))
    return SimulatedFrequencyResponse(
        frequency=values,
        response=columns[0],
        velocity_amplitude=columns[1],
        stuck_fraction=columns[2],
        distortion=columns[3],
        end_stop=columns[4],
        mean_pressure=columns[5],
        amplitude=float(amplitude),
        offset=float(offset),
        label=label if label is not None else f"{actuator.name}, {amplitude * 1e3:.4g} mA",
    )
