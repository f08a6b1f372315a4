"""A simulation: an actuator, a load, a controller and an initial state meet a solver.

Model, parameter values, experiment and solver are separate values (as in PyBaMM): build a
``Simulation`` from them, then ``run`` it with any solver and any recording, or ``run_batch``
many (of any compositions) in parallel over the cores. A batch goes in chunks to an executor
(``phact.engine.Executor``: this process, or a cluster's workers); its step is fixed once for
the whole batch, so that its results do not depend on where the chunks are computed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from phact import slot_table
from phact.components import Component, registry_version
from phact.control import Controller, OpenLoop, PositionFeedback
from phact.engine import RK4, Executor, LocalExecutor, RawTrajectory, Recording, Solver, Summary
from phact.engine.limits import check_work, planned_work
from phact.engine.rk4 import precompile
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import Immobilized, Load, RigidPayload
from phact.model import actuator as model
from phact.model.null import null_equilibrium_pressure
from phact.model.timescales import default_step
from phact.packed_runs import (
    CHUNK,
    LazilyPacked,
    PackedRuns,
    integrate_packed,
    summarize_packed,
    summary_chunks,
    trajectory_chunks,
)
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.result import SimulationResult, SummaryTable
from phact.signals import Step
from phact.system import (
    OUTPUT_NAMES,
    OUTPUT_UNITS,
    Extensions,
    SystemKernels,
    compiled_system,
    is_thesis_composition,
    n_states,
    parameter_vector,
    specialized_system,
    specializing,
    state_parts,
)
from phact.validation import finite, positive, within

if TYPE_CHECKING:
    from phact.engine.dask_executor import DaskExecutor

__all__ = [
    "CHUNK",
    "InitialState",
    "PackedRuns",
    "Simulation",
    "cluster_executor",
    "integrate_packed",
    "load_kernels",
    "run_batch",
    "summarize_batch",
    "summarize_packed",
]

_Built = TypeVar("_Built")
"""What a ``Simulation._memo`` entry holds (typing only)."""


@dataclass(frozen=True)
class InitialState:
    """State at t = 0, SI: ram position and velocity, chamber pressures (absolute), spool."""

    pressure_left: float
    """P_L, the left chamber's pressure, Pa absolute."""
    pressure_right: float
    """P_R, the right chamber's pressure, Pa absolute."""
    position: float = 0.0
    """The ram's position x, m (0: centred)."""
    velocity: float = 0.0
    """The ram's velocity v, m/s."""
    spool_position: float = 0.0
    """The spool's position z, m (0: at null)."""

    @classmethod
    def at_pressure(cls, pressure: float, **others: float) -> InitialState:
        """Both chambers at ``pressure`` Pa (absolute)."""
        return cls(pressure_left=pressure, pressure_right=pressure, **others)

    @classmethod
    def at_null(cls, params: ActuatorParameters, **others: float) -> InitialState:
        """Both chambers at the null-leakage equilibrium (Section 3.3.5.2): where a valve
        leaking at null balances, else the thesis's 0.8 of supply."""
        return cls.at_pressure(null_equilibrium_pressure(params), **others)


_STATUS_STATE = {
    model.STATUS_PRESSURE_LEFT: "pressure_left",
    model.STATUS_PRESSURE_RIGHT: "pressure_right",
}


@dataclass(frozen=True)
class Simulation:
    """One actuator driven by one controller against one load, from an initial state."""

    actuator: ActuatorParameters
    """The actuator and its parts, SI."""
    load: Load
    """What the ram meets at its force sensor."""
    controller: Controller
    """The control law, with its command signal."""
    initial: InitialState
    """The state at t = 0."""
    extensions: Extensions = field(default_factory=dict, hash=False)
    """The components of the slot table's extension slots it fills, by slot name
    (``phact.slot_table.EXTENSION_ROWS``, an installed package's ``phact.slots``); those it
    does not name are empty."""

    def __post_init__(self) -> None:
        self._check_initial_state()
        if not isinstance(self.extensions, Mapping):
            raise ParameterError("extensions", self.extensions,
                                 'must map extension slots to components: {"tether": ...}')
        installed = [row.name for row in slot_table.EXTENSION_ROWS]
        for name, component in self.extensions.items():
            if name not in installed:
                raise ParameterError(f"extensions.{name}", component,
                                     "is no extension slot of phact.slot_table (installed: "
                                     f"{', '.join(installed) or 'none'})")
            if not isinstance(component, Component) or component.SLOT.name != name:
                raise ParameterError(f"extensions.{name}", component,
                                     f"must be a registered component of the slot {name!r}")

    def _memo(self, key: str, compute: Callable[[], _Built]) -> _Built:
        """``compute()``, once per registry (kind codes come from it): every field is frozen,
        so what is built from them is built once, and a run repeated costs the run alone."""
        memo = self.__dict__.get("_built")
        if memo is None:
            memo = {}
            object.__setattr__(self, "_built", memo)  # not a field: no part of eq, repr
        version = registry_version()
        if key not in memo or memo[key][0] != version:
            memo[key] = (version, compute())
        return memo[key][1]

    def _check_initial_state(self) -> None:
        a, s = self.actuator, self.initial
        for name in ("pressure_left", "pressure_right"):
            positive(
                f"initial.{name}", getattr(s, name),
                'must be a positive absolute pressure, e.g. "100 psi"',
            )
        within(
            "initial.position", s.position, -a.half_stroke, a.half_stroke,
            f"must lie within the stroke, |x| <= {a.half_stroke:.6g} m (half_stroke)",
        )
        finite("initial.velocity", s.velocity, "must be finite")
        if self.load.locked and s.velocity != 0.0:
            raise ParameterError("initial.velocity", s.velocity, "an immobilized ram cannot move")
        within(
            "initial.spool_position", s.spool_position, -a.max_spool_position,
            a.max_spool_position,
            f"must lie within the spool travel, |z| <= {a.max_spool_position:.6g} m",
        )

    @property
    def kernels(self) -> SystemKernels:
        """The compiled kernels: the one program for every composition, compiled once, or for
        the thesis's own composition the program specialized to it (``phact.system``)."""
        if specializing() and self._memo("thesis", lambda: is_thesis_composition(
                self.actuator, self.load, self.controller, self.extensions)):
            return specialized_system()
        return compiled_system()

    @property
    def n_states(self) -> int:
        """States of this composition: the actuator's five, then the load's and controller's."""
        return n_states(self.actuator, self.load, self.controller, self.extensions)

    def parameter_vector(self) -> np.ndarray:
        """[actuator | layout | load | controller | signal] parameters as one SI array."""
        return self._memo("parameters", lambda: parameter_vector(
            self.actuator, self.load, self.controller, self.extensions)).copy()

    def state_vector(self) -> np.ndarray:
        """Initial [x, v, P_L, P_R, z | load | controller | valve | chamber | line | supply]
        states; a line starts at rest at its chamber's pressure."""
        return self._memo("states", self._state_vector).copy()

    def _state_vector(self) -> np.ndarray:
        s = self.initial
        own = np.array(
            [s.position, s.velocity, s.pressure_left, s.pressure_right, s.spool_position]
        )
        line = self.actuator.line
        parts = state_parts(self.actuator, self.load, self.controller, self.extensions)
        return np.concatenate([own, *(
            line.initial_state_at(s.pressure_left, s.pressure_right) if part is line
            # A part whose states start from the actuator's (a damper drive at the set's
            # opening, pressure sensors at the chambers' pressures) says so.
            else part.initial_state_in(self.actuator, s) if hasattr(part, "initial_state_in")
            else part.initial_state() for part in parts
        )])

    def mode_vector(self) -> np.ndarray:
        """Initial discrete modes: a ram at rest starts stuck."""
        modes = np.zeros(model.N_MODES)
        model.initial_modes(self.initial.velocity, modes, self.actuator.friction.STICKS)
        return modes

    def state_scale(self) -> np.ndarray:
        """Typical magnitude of each state, for absolute tolerances of adaptive solvers."""
        a = self.actuator
        own = [a.half_stroke, 1.0, a.supply_pressure, a.supply_pressure, a.max_spool_position]
        # Each part's states where ``state_parts`` puts them: the friction law's have scales of
        # their own (LuGre's bristles deflect by micrometres); a damper's and the extensions'
        # follow them.
        parts = state_parts(a, self.load, self.controller, self.extensions)
        scales = [list(a.friction.state_scale(a.stiction)) if part is a.friction
                  else [1.0] * part.N_STATES for part in parts]
        return np.array(own + [scale for part in scales for scale in part])

    def output_names(self) -> tuple[str, ...]:
        """Names of the recorded channels."""
        return self._memo("names", self._output_names)

    def _output_names(self) -> tuple[str, ...]:
        parts = state_parts(self.actuator, self.load, self.controller, self.extensions)
        return OUTPUT_NAMES + tuple(name for part in parts for name in part.STATE_NAMES)

    def output_units(self) -> tuple[str, ...]:
        """SI units of the recorded channels."""
        return self._memo("units", self._output_units)

    def _output_units(self) -> tuple[str, ...]:
        parts = state_parts(self.actuator, self.load, self.controller, self.extensions)
        extra = tuple(unit for part in parts
                      for unit in (part.STATE_UNITS or ("",) * part.N_STATES))
        units = tuple(u if u is not None else self.controller.COMMAND_UNIT for u in OUTPUT_UNITS)
        return units + extra

    def moving_mass(self) -> float | None:
        """Mass moving with the ram (actuator plus rigidly coupled load), kg; None if locked."""
        if self.load.locked:
            return None
        return self.actuator.actuator_mass + self.load.coupled_mass()

    def default_step(self) -> float:
        """The RK4 step used when none is given, s (``phact.model.timescales``).

        A load with a fast mode of its own (a stiff spring, a contact) shortens it, and so
        does a fast element of the controller's signal path (a filter, the amplifier).
        """
        return self._memo("step", self._default_step)

    def _default_step(self) -> float:
        moving_mass = self.moving_mass()
        load_rate = None if moving_mass is None else self.load.fastest_rate(moving_mass)
        # The controller's own states (the signal path's filters and amplifier) too.
        # An extension's kind may say its own (a stiff tether), as a load does.
        extended = [part.fastest_rate(moving_mass) for part in self.extensions.values()
                    if moving_mass is not None and hasattr(part, "fastest_rate")]
        rates = [r for r in (load_rate, self.controller.fastest_rate(), *extended)
                 if r is not None]
        return default_step(self.actuator, moving_mass, max(rates) if rates else None)

    def run(
        self,
        duration: float,
        solver: Solver | None = None,
        recording: Recording | None = None,
    ) -> SimulationResult:
        """Simulate ``duration`` seconds with ``solver`` (default: RK4 at the default step),
        keeping what ``recording`` says (default: every channel, about 2000 samples)."""
        recording = Recording() if recording is None else recording
        solver = (RK4() if solver is None else solver).for_run(
            self.default_step(), duration, recording
        )
        _check_work(solver, duration, recording, len(self.output_names()))
        raw = solver.integrate(
            self.kernels, self.state_vector(), self.mode_vector(), self.parameter_vector(),
            duration, recording, scale=self.state_scale(),
        )
        return self._result(raw, solver, recording)

    def summarize(
        self, duration: float, solver: Solver | None = None, summary: Summary | None = None
    ) -> dict[str, float | str]:
        """Simulate ``duration`` seconds keeping only the figures of merit of ``summary``
        (default ``Summary()``): final values, extrema, settling time, how the run ended."""
        table = summarize_batch([self], duration, solver, summary)
        return {**{name: float(v[0]) for name, v in table.columns.items()},
                "status": table.statuses[0]}

    def _result(self, raw: RawTrajectory, solver: Solver, recording: Recording) -> SimulationResult:
        if raw.failed:
            self._raise_range_error(raw)
        names, units = self.output_names(), self.output_units()
        kept = recording.keep(names)
        rows = raw.outputs if len(kept) == raw.outputs.shape[1] else raw.outputs[:, kept]
        return SimulationResult.from_rows(
            rows, [names[i] for i in kept], [units[i] for i in kept],
            simulation=self, solver=solver,
        )

    def _raise_range_error(self, raw: RawTrajectory) -> None:
        status = raw.final_modes[model.MODE_STATUS]
        last = raw.outputs[-1]
        time = last[0]
        names = self.output_names()
        if status in _STATUS_STATE:
            name = _STATUS_STATE[status]
            value = last[names.index(name)]
            raise PhysicalRangeError(
                f"{name} fell to {value:.4g} Pa (absolute) at t = {time:.6g} s: the chamber "
                "was emptied below vacuum. Check the supply and atmospheric pressures, the "
                "initial state, and try a smaller step."
            )
        if status == model.STATUS_LINE_PRESSURE:
            line = [(names[i], last[i]) for i in range(len(names))
                    if names[i].startswith("line_") and "_pressure_" in names[i]]
            name, value = min(line, key=lambda item: item[1])
            raise PhysicalRangeError(
                f"{name} fell to {value:.4g} Pa (absolute) at t = {time:.6g} s: a line was "
                "emptied below vacuum. Check its length and bore, the supply pressure, and "
                "try a smaller step."
            )
        raise PhysicalRangeError(
            f"a state became NaN or infinite at t = {time:.6g} s: the integration diverged. "
            "Try a smaller step; check gains and parameter values."
        )


def _check_work(solver: Solver, duration: float, recording: Recording, width: int,
                runs: int = 1) -> None:
    """WorkLimitError before anything runs if ``runs`` runs of ``duration`` s would take too
    many steps or keep too much (``phact.engine.limits``)."""
    steps, rows = planned_work(solver, duration, recording.spacing(duration))
    check_work(steps, rows, width, runs, getattr(solver, "step", None))


def _check_chunk(chunk: int) -> None:
    if not isinstance(chunk, int) or isinstance(chunk, bool) or chunk < 1:
        raise ParameterError("chunk", chunk, "must be a whole number of runs >= 1, e.g. 4096")


def load_kernels(summaries: bool = True, specialized: bool = True) -> None:
    """Compile the one system and its integrators now, or load them from the disk cache
    (``PHACT_CACHE_DIR``): what a worker process runs once before its first chunk.
    ``summaries=False`` leaves the summary batch to its first use (``precompile``);
    ``specialized=False`` the system specialized to the thesis's own composition."""
    params = load_parameter_set(THESIS_SET)
    simulations = [
        Simulation(params, Immobilized(), OpenLoop(Step(0.0)), InitialState.at_null(params))
    ]
    if specialized:
        simulations.append(Simulation(
            params, RigidPayload(mass=1.0), PositionFeedback(Step(0.0), gain=1.0),
            InitialState.at_null(params),
        ))
    for simulation in simulations:
        precompile(
            simulation.kernels, simulation.state_vector(), simulation.mode_vector(),
            simulation.parameter_vector(), summaries=summaries,
        )


def cluster_executor(address: str) -> DaskExecutor:
    """An executor on a Dask cluster for ``run_batch``, ``summarize_batch`` and
    ``phact.sweep``: ``"local:N"`` starts N worker processes here (one thread each),
    ``"tcp://host:port"`` joins a running scheduler, a ``.json`` path reads a scheduler file.
    Each worker loads the compiled kernels once first (:func:`load_kernels`). Use it as a
    context manager (or ``close()`` it): leaving it stops a local cluster. Needs the
    ``[dask]`` extra; results are the same as in this process, to the last bit.

    Parameters
    ----------
    address : str
        ``"local:N"`` (N worker processes on this machine), ``"tcp://host:port"`` (a running
        scheduler) or the path of a scheduler's ``.json`` file.

    Returns
    -------
    DaskExecutor
        The executor, every worker warm; pass it as ``executor=``.
    """
    from phact.engine.dask_executor import connect

    return connect(address, warm=load_kernels)


def run_batch(
    simulations: Sequence[Simulation],
    duration: float,
    solver: Solver | None = None,
    errors: str = "raise",
    recording: Recording | None = None,
    executor: Executor | None = None,
    chunk: int = CHUNK,
) -> list[SimulationResult | PhysicalRangeError]:
    """Run many simulations in parallel (compiled, over the free cores); results come in order.

    The simulations may differ in anything, the kinds of load, controller and signal
    included. Without a step, the batch runs at the smallest default step of its members.
    ``errors="raise"`` raises the first member's ``PhysicalRangeError``; ``errors="keep"``
    returns it in that member's place. The batch goes in chunks of ``chunk`` runs to
    ``executor`` (default: this process, each chunk over the free cores); the results do not
    depend on either.

    Parameters
    ----------
    simulations : sequence of Simulation
        The runs, of any compositions.
    duration : float
        Each run's length, s.
    solver : Solver, optional
        Default: ``RK4()`` at the members' smallest default step.
    errors : {"raise", "keep"}, optional
        What a member that leaves the physical range gives (default ``"raise"``).
    recording : Recording, optional
        What each run keeps (default: every channel, about 2000 samples).
    executor : Executor, optional
        Where the chunks run (default: this process, over the free cores).
    chunk : int, optional
        Runs per chunk handed to the executor (default ``CHUNK``).

    Returns
    -------
    list of SimulationResult or PhysicalRangeError
        One per member, in order (a PhysicalRangeError only with ``errors="keep"``).

    Raises
    ------
    ParameterError
        For ``errors`` other than "raise" or "keep", or a ``chunk`` that is no whole number
        >= 1.
    WorkLimitError
        If the batch would take more steps or keep more samples than the work limits allow.
    PhysicalRangeError
        With ``errors="raise"``, the first member's.
    """
    if errors not in ("raise", "keep"):
        raise ParameterError("errors", errors, 'must be "raise" or "keep"')
    _check_chunk(chunk)
    if not simulations:
        return []
    recording = Recording() if recording is None else recording
    smallest = min(sim.default_step() for sim in simulations)
    solver = (RK4() if solver is None else solver).for_run(smallest, duration, recording)
    width = max(len(recording.keep(sim.output_names())) for sim in simulations)
    _check_work(solver, duration, recording, width, len(simulations))
    executor = LocalExecutor() if executor is None else executor
    work = trajectory_chunks(simulations, chunk, duration, solver, recording)
    raws = (raw for part in executor.map(integrate_packed, work) for raw in part)
    results: list[SimulationResult | PhysicalRangeError] = []
    for sim, raw in zip(simulations, raws, strict=True):
        try:
            results.append(sim._result(raw, solver, recording))
        except PhysicalRangeError as failure:
            if errors == "raise":
                raise
            results.append(failure)
    return results


_STATUS_WORDS = {
    model.STATUS_PRESSURE_LEFT: "pressure_left fell to vacuum",
    model.STATUS_PRESSURE_RIGHT: "pressure_right fell to vacuum",
    model.STATUS_LINE_PRESSURE: "a line's pressure fell to vacuum",
    model.STATUS_NOT_FINITE: "diverged (a state became NaN or infinite)",
}


def summarize_batch(
    simulations: Sequence[Simulation] | PackedRuns,
    duration: float,
    solver: Solver | None = None,
    summary: Summary | None = None,
    executor: Executor | None = None,
    chunk: int = CHUNK,
    progress: Callable[[int, int], None] | None = None,
    *,
    done: np.ndarray | None = None,
    on_chunk: Callable[[int, np.ndarray], None] | None = None,
) -> SummaryTable:
    """Run many simulations keeping only their summaries: one row per run, in order.

    Memory is the number of runs times the number of figures (``Summary``), plus one chunk's
    arrays: the batch goes in chunks of ``chunk`` runs to ``executor`` (default: this process,
    each chunk over the free cores), and ``progress(done, total)`` follows each chunk. Without a
    step, the batch runs at the smallest default step of its members. A run that fails (a
    chamber emptied) is a row with that status, not an error. ``simulations`` may come
    packed already (:class:`PackedRuns`).

    To resume a batch that was interrupted, ``done`` holds the summary rows of its first runs
    (as computed before, at the same step): they are not run again. ``on_chunk(start, rows)``
    receives each chunk's rows as it completes (a sweep's checkpoint).
    """
    _check_chunk(chunk)
    summary = Summary() if summary is None else summary
    names = SystemKernels.summary_names
    if not len(simulations):
        return SummaryTable({name: np.zeros(0) for name in names}, dict(_STATUS_WORDS))
    if not isinstance(simulations, PackedRuns):
        # LazilyPacked reads as PackedRuns does (smallest_step, chunks), packing as it goes.
        simulations = LazilyPacked(simulations)  # type: ignore[assignment]
    solver = (RK4() if solver is None else solver).for_run(
        simulations.smallest_step(), duration, summary.as_recording()  # type: ignore[union-attr]
    )
    # A chunk at a time holds one position trace per run, and the table one row per run.
    _check_work(solver, duration, summary.as_recording(), 1, min(chunk, len(simulations)))
    executor = LocalExecutor() if executor is None else executor
    parts = [] if done is None else [np.asarray(done, dtype=float).reshape(-1, len(names))]
    finished = sum(part.shape[0] for part in parts)
    if finished > len(simulations):
        raise ParameterError("done", finished, f"must hold at most {len(simulations)} rows")
    work = summary_chunks(simulations,  # type: ignore[arg-type]  # packed, as above
                           chunk, duration, solver, summary, finished)
    for part in executor.map(summarize_packed, work):
        if on_chunk is not None:
            on_chunk(finished, part)
        parts.append(part)
        finished += part.shape[0]
        if progress is not None:
            progress(finished, len(simulations))
    rows = np.concatenate(parts)
    return SummaryTable(
        {name: rows[:, i] for i, name in enumerate(names)}, dict(_STATUS_WORDS)
    )
