"""A measured time series as an experiment to fit: the simulation it asks for, and its misfit.

The record's own drive is replayed into the non-linear model: its ``current`` column drives
an open loop (Sections 3.3.5.2-3.3.5.3), or its ``command`` column replaces the signal of a
given controller, interpolated linearly between samples (:class:`~phact.signals.Tabulated`).
The load is the setup's (an immobilized ram, a payload, a scenario's load). Each measured
channel's misfit, simulated minus measured at the record's own sample times, is divided by the
channel's scale: its noise where that is given, else its standard deviation, so that channels
of different units weigh alike until the fit has measured each one's noise.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from phact.control import Controller, OpenLoop
from phact.elements.orifice import null_pressure
from phact.engine import RK4, Recording
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import Load
from phact.parameters import ActuatorParameters
from phact.signals import Tabulated
from phact.simulation import InitialState, Simulation, run_batch
from phact.units import describe_dimension, ureg

from .records import ALIASES, MEASURED_CHANNELS, MeasuredRecord

__all__ = [
    "REST_SAMPLES",
    "RecordSetup",
    "StateParameter",
    "TimeSeriesExperiment",
    "time_series_experiment",
]

REST_SAMPLES = 10
"""At most this many first samples, while the drive has not yet changed, are averaged for the
initial position and pressures (a record is expected to start with the ram at rest)."""


@dataclass(frozen=True)
class StateParameter:
    """A value of a record's initial state fitted beside the free parameters (a nuisance):
    the InitialState ``field`` it sets, its ``name`` in reports, SI unit, starting value,
    scale and bounds (SI)."""

    field: str
    name: str
    si_unit: str
    start: float
    scale: float
    low: float
    high: float


@dataclass(frozen=True)
class RecordSetup:
    """How a record was taken: its load, controller and initial state.

    Attributes
    ----------
    load : Load
        What the ram carried.
    controller : Controller or None
        The controller whose command signal the record's ``command`` column replaces; None
        (default): an open loop driven by the ``current`` column.
    initial : InitialState or None
        The initial state; None (default): read off the record's first samples, the ram at
        rest.
    """

    load: Load
    controller: Controller | None = None
    initial: InitialState | None = None


@dataclass(frozen=True, eq=False)
class TimeSeriesExperiment:
    """A record, the simulation that replays its drive, and the scale of each channel (SI)."""

    record: MeasuredRecord
    simulation: Simulation
    channels: tuple[str, ...]
    scales: np.ndarray
    solver: RK4
    recording: Recording
    known_noise: tuple[bool, ...] = ()
    """Per channel, whether its scale is a given noise (else the fit measures it)."""
    nuisance: tuple[StateParameter, ...] = ()
    """The initial state's values fitted with the parameters (where the record measures
    them and the setup does not give the state)."""

    @property
    def label(self) -> str:
        """The record's file name."""
        return self.record.label

    @property
    def channel_labels(self) -> tuple[str, ...]:
        """``file: channel`` of each channel fitted."""
        return tuple(f"{self.label}: {name}" for name in self.channels)

    @property
    def channel_units(self) -> tuple[str, ...]:
        """The SI unit of each channel's residual."""
        units = dict(zip(self.simulation.output_names(), self.simulation.output_units(),
                         strict=True))
        return tuple(units[name] for name in self.channels)

    @property
    def sizes(self) -> tuple[int, ...]:
        """Residuals per channel: one per sample."""
        return (self.record.time.size,) * len(self.channels)

    @property
    def duration(self) -> float:
        """The simulated time, s: the record's span."""
        return float(self.record.time[-1] - self.record.time[0])

    def with_scales(self, scales: Sequence[float]) -> TimeSeriesExperiment:
        """The same experiment with each channel divided by ``scales`` (SI) instead."""
        return dataclasses.replace(self, scales=np.asarray(scales, dtype=float))

    def residuals(
        self,
        actuators: Sequence[ActuatorParameters],
        states: Sequence[Sequence[float]] | None = None,
    ) -> list[np.ndarray | None]:
        """(simulated - measured) / scale of every channel, concatenated, for each actuator
        (and the values of :attr:`nuisance` of each, SI; default their starts); None where
        its parameters are refused or its run fails (a chamber emptied)."""
        if states is None:
            states = [[state.start for state in self.nuisance]] * len(actuators)
        runs: list[Simulation | None] = []
        for actuator, values in zip(actuators, states, strict=True):
            changes = {state.field: float(value)
                       for state, value in zip(self.nuisance, values, strict=True)}
            try:
                initial = dataclasses.replace(self.simulation.initial, **changes)
                runs.append(dataclasses.replace(self.simulation, actuator=actuator,
                                                initial=initial))
            except ParameterError:
                runs.append(None)
        valid = [run for run in runs if run is not None]
        results = iter(run_batch(valid, self.duration, self.solver, errors="keep",
                                 recording=self.recording))
        times = self.record.time - self.record.time[0]
        out: list[np.ndarray | None] = []
        for run in runs:
            result = None if run is None else next(results)
            if result is None or isinstance(result, PhysicalRangeError):
                out.append(None)
                continue
            blocks = [
                (np.interp(times, result.time, result[name]) - self.record.columns[name]) / scale
                for name, scale in zip(self.channels, self.scales, strict=True)
            ]
            misfit = np.concatenate(blocks)
            out.append(misfit if np.all(np.isfinite(misfit)) else None)
        return out


def _drive(record: MeasuredRecord, controller: Controller) -> tuple[str, np.ndarray]:
    """(the column, its SI values) that drives ``controller``."""
    if isinstance(controller, OpenLoop):
        if "current" in record.columns:
            return "current", record.columns["current"]
        if "command" in record.columns:
            return "command", record.command_in("[current]", "A")
        raise ParameterError(
            f"{record.label} columns", ", ".join(record.columns) or "none",
            "an open loop is driven by the servo current: give a current column, "
            "current_A or current [mA]",
        )
    unit = controller.COMMAND_UNIT
    if "command" not in record.columns:
        raise ParameterError(
            f"{record.label} columns", ", ".join(record.columns) or "none",
            f"the {controller.KIND} controller is driven by its command, "
            f"{describe_dimension(str(ureg.Quantity(1.0, unit).dimensionality))}: give a "
            f"command column, command_{unit} or command [{unit}]",
        )
    return "command", record.command_in(str(ureg.Quantity(1.0, unit).dimensionality), unit)


def _check_excitation(record: MeasuredRecord, column: str, drive: np.ndarray) -> None:
    size = float(np.max(np.abs(drive)))
    if np.ptp(drive) <= 1e-9 * size or size == 0.0:
        unit = record.units.get(column, "")
        shown = drive[0] / ureg.Quantity(1.0, unit).to_base_units().magnitude
        raise ParameterError(
            f"{record.label} column {column}", f"{shown:.6g} {unit} throughout",
            "the drive is constant: it excites nothing, so the record cannot tell one "
            "parameter from another; identify from a record whose drive varies (steps, "
            "sines, a random signal)",
        )


def _channels(record: MeasuredRecord, channels: Sequence[str] | None,
              noise: Mapping[str, float], load: Load) -> tuple[str, ...]:
    """The channels of ``record`` to fit: those asked for that it holds (every measured one
    by default, but an immobilized ram's position and velocity, which do not move)."""
    if channels is None:
        chosen = tuple(name for name in record.measured
                       if not (load.locked and name in ("position", "velocity")))
    else:
        for name in channels:
            if name not in MEASURED_CHANNELS:
                raise ParameterError("--channels", name, "is not a channel that can be "
                                     "fitted; choose from " + ", ".join(MEASURED_CHANNELS))
        chosen = tuple(name for name in channels if name in record.columns)
    if not chosen:
        wanted = ", ".join(channels) if channels is not None else ", ".join(MEASURED_CHANNELS)
        raise ParameterError(
            f"{record.label} columns", ", ".join(record.columns) or "none",
            f"no channel to fit: give at least one of {wanted} (with its unit, e.g. "
            "position_m)",
        )
    for name in chosen:
        if name in noise:
            continue
        column = record.columns[name]
        if np.ptp(column) == 0.0:
            raise ParameterError(
                f"{record.label} column {name}", float(column[0]),
                "is constant over the record: it has no variation to weigh the fit by; "
                "leave it out (--channels) or give its noise (--noise)",
            )
        with np.errstate(over="ignore", under="ignore", invalid="ignore"):
            spread = float(np.std(column))
        # Its standard deviation is its scale: one that over- or underflows (values near
        # 1e300, or 1e-320, in SI) would weigh the channel by infinity or nothing.
        if not 1e-150 < spread < 1e150:
            raise ParameterError(
                f"{record.label} column {name}", f"standard deviation {spread:.3g} in SI",
                "its spread is too large or too small to weigh the fit by: check the "
                "column's unit, or give its noise (--noise)",
            )
    return chosen


def _initial(record: MeasuredRecord, actuator: ActuatorParameters, load: Load,
             controller: Controller, drive: np.ndarray) -> InitialState:
    """The ram at rest where the record's first samples put it: position and pressures the
    mean of the samples before the drive first changes (at most REST_SAMPLES), else centred
    at the null pressure; an open loop's spool where its first current holds it (eq. 3.22)."""
    changed = np.flatnonzero(drive != drive[0])
    rest = int(min(REST_SAMPLES, changed[0] if changed.size else REST_SAMPLES))
    rest = max(rest, 1)

    def first(name: str, default: float) -> float:
        column = record.columns.get(name)
        return default if column is None else float(np.mean(column[:rest]))

    null = null_pressure(actuator.supply_pressure)
    position = 0.0 if load.locked else first("position", 0.0)
    limit = actuator.half_stroke
    spool = 0.0
    if isinstance(controller, OpenLoop):
        spool = float(np.clip(actuator.spool_gain * drive[0], -actuator.max_spool_position,
                              actuator.max_spool_position))
    return InitialState(
        pressure_left=first("pressure_left", null),
        pressure_right=first("pressure_right", null),
        position=float(np.clip(position, -limit, limit)),
        spool_position=spool,
    )


def time_series_experiment(
    record: MeasuredRecord,
    actuator: ActuatorParameters,
    setup: RecordSetup,
    channels: Sequence[str] | None = None,
    noise: Mapping[str, float] | None = None,
) -> TimeSeriesExperiment:
    """The experiment of ``record`` taken on ``setup``, with ``actuator`` as its start.

    Parameters
    ----------
    record : MeasuredRecord
        The measured time series, from :func:`read_time_series`.
    actuator : ActuatorParameters
        The set the fit starts from, SI.
    setup : RecordSetup
        How the record was taken.
    channels : sequence of str, optional
        The measured channels to fit, those of them the record holds; default every one it
        holds, but an immobilized ram's position and velocity.
    noise : mapping of str to float, optional
        Channels (``force`` for ``sensor_force`` too) to their noise standard deviation, in
        the channel's SI unit, those not fitted here ignored; default: each channel's scale is
        its standard deviation, and the fit measures its noise.

    Returns
    -------
    TimeSeriesExperiment
        The experiment, to give :func:`identify`.

    Raises
    ------
    ParameterError
        For a record without the drive its controller needs, a constant drive (no
        excitation), no channel to fit, an unknown channel, a constant channel (or one whose
        spread over- or underflows a float), or noise <= 0.
    """
    noise = {ALIASES.get(name, name): value for name, value in (noise or {}).items()}
    if channels is not None:
        channels = [ALIASES.get(name, name) for name in channels]
    for name, value in noise.items():
        if name not in MEASURED_CHANNELS:
            raise ParameterError("--noise", name, "is not a channel that can be fitted; "
                                 "choose from " + ", ".join(MEASURED_CHANNELS))
        if not np.isfinite(value) or value <= 0.0:
            raise ParameterError("--noise", f"{name}={value}", "noise must be a standard "
                                 "deviation > 0, in the channel's unit")
    controller = setup.controller if setup.controller is not None else OpenLoop(
        Tabulated((0.0, 1.0), (0.0, 0.0)))
    column, drive = _drive(record, controller)
    _check_excitation(record, column, drive)
    chosen = _channels(record, channels, noise, setup.load)
    scales = np.array([noise.get(name, float(np.std(record.columns[name])))
                       for name in chosen])
    times = record.time - record.time[0]
    # Every controller kind is a dataclass with a signal; Tabulated keeps its samples as
    # tuples of floats (its __post_init__).
    driven = dataclasses.replace(controller,  # type: ignore[type-var]
                                 signal=Tabulated(times, drive))  # type: ignore[arg-type]
    initial = setup.initial if setup.initial is not None else _initial(
        record, actuator, setup.load, controller, drive)
    simulation = Simulation(actuator, setup.load, driven, initial)
    recording = Recording(interval=record.sample_interval, channels=chosen)
    duration = float(times[-1])
    # One step for every trial: a step that followed each trial's time scales would put its
    # discretisation error into the finite-difference Jacobian.
    solver = RK4().for_run(simulation.default_step(), duration, recording)
    nuisance = () if setup.initial is not None else _nuisance(
        record, actuator, setup.load, initial)
    return TimeSeriesExperiment(record, simulation, chosen, scales, solver, recording,
                                tuple(name in noise for name in chosen), nuisance)


_STATE_CHANNELS = (  # InitialState field, the channel that measures it, SI unit
    ("position", "position", "m"),
    ("pressure_left", "pressure_left", "Pa"),
    ("pressure_right", "pressure_right", "Pa"),
)


def _nuisance(record: MeasuredRecord, actuator: ActuatorParameters, load: Load,
              initial: InitialState) -> tuple[StateParameter, ...]:
    """The initial position and pressures the record measures, fitted beside the free
    parameters: read off a few noisy samples they would bias every estimate (a position
    offset lasts the whole record), fitted they carry their own uncertainty."""
    found = []
    for name, channel, unit in _STATE_CHANNELS:
        if channel not in record.columns or (name == "position" and load.locked):
            continue
        if name == "position":
            scale, low, high = actuator.half_stroke, -actuator.half_stroke, actuator.half_stroke
        else:
            scale, low, high = actuator.supply_pressure, 0.0, np.inf
        found.append(StateParameter(name, f"{record.label}: initial {name}", unit,
                                    float(getattr(initial, name)), scale, low, high))
    return tuple(found)
