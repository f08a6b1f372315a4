"""A simulation: an actuator, a load, a controller and an initial state meet a solver.

Model, parameter values, experiment and solver are separate values (as in PyBaMM): build a
``Simulation`` from them, then ``run`` it with any solver, or ``run_batch`` many of the same
composition (different parameter values) in parallel over the cores.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from phact.control import Controller
from phact.engine import RK4, RawTrajectory
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import Load
from phact.model import actuator as model
from phact.model.timescales import default_step
from phact.parameters import ActuatorParameters
from phact.result import SimulationResult
from phact.system import OUTPUT_NAMES, OUTPUT_UNITS, SystemKernels, build_kernels

NULL_PRESSURE_FRACTION = 0.8
"""Chamber pressures with the spool at null, as a fraction of supply: the servovalve's leakage
at null equalizes them near 80 % of supply (Section 3.3.5.2). The default initial state."""


@dataclass(frozen=True)
class InitialState:
    """State at t = 0, SI: ram position and velocity, chamber pressures (absolute), spool."""

    pressure_left: float
    pressure_right: float
    position: float = 0.0
    velocity: float = 0.0
    spool_position: float = 0.0

    @classmethod
    def at_pressure(cls, pressure: float, **others: float) -> InitialState:
        """Both chambers at ``pressure`` Pa (absolute)."""
        return cls(pressure_left=pressure, pressure_right=pressure, **others)

    @classmethod
    def at_null(cls, params: ActuatorParameters, **others: float) -> InitialState:
        """Both chambers at the null-leakage equilibrium, ``NULL_PRESSURE_FRACTION`` of supply."""
        return cls.at_pressure(NULL_PRESSURE_FRACTION * params.supply_pressure, **others)


_STATUS_STATE = {
    model.STATUS_PRESSURE_LEFT: "pressure_left",
    model.STATUS_PRESSURE_RIGHT: "pressure_right",
}


@dataclass(frozen=True)
class Simulation:
    """One actuator driven by one controller against one load, from an initial state."""

    actuator: ActuatorParameters
    load: Load
    controller: Controller
    initial: InitialState

    def __post_init__(self) -> None:
        self._check_initial_state()

    def _check_initial_state(self) -> None:
        a, s = self.actuator, self.initial
        for name in ("pressure_left", "pressure_right"):
            value = getattr(s, name)
            if not math.isfinite(value) or value <= 0.0:
                raise ParameterError(
                    f"initial.{name}", value,
                    "must be a positive absolute pressure, e.g. \"100 psi\"",
                )
        if not math.isfinite(s.position) or abs(s.position) > a.half_stroke:
            raise ParameterError(
                "initial.position", s.position,
                f"must lie within the stroke, |x| <= {a.half_stroke:.6g} m (half_stroke)",
            )
        if not math.isfinite(s.velocity):
            raise ParameterError("initial.velocity", s.velocity, "must be finite")
        if self.load.locked and s.velocity != 0.0:
            raise ParameterError("initial.velocity", s.velocity, "an immobilized ram cannot move")
        if not math.isfinite(s.spool_position) or abs(s.spool_position) > a.max_spool_position:
            raise ParameterError(
                "initial.spool_position", s.spool_position,
                f"must lie within the spool travel, |z| <= {a.max_spool_position:.6g} m",
            )

    @property
    def kernels(self) -> SystemKernels:
        """The compiled kernels of this composition (built once per composition)."""
        return build_kernels(
            type(self.load),
            type(self.controller),
            type(self.controller.signal),
            self.load.parameters().size,
            self.controller.parameters().size,
        )

    def parameter_vector(self) -> np.ndarray:
        """[actuator | load | controller | signal] parameters as one SI array."""
        return np.concatenate(
            [
                model.pack_actuator(self.actuator),
                self.load.parameters(),
                self.controller.parameters(),
                self.controller.signal.parameters(),
            ]
        )

    def state_vector(self) -> np.ndarray:
        """Initial [x, v, P_L, P_R, z | load | controller] states."""
        s = self.initial
        own = np.array(
            [s.position, s.velocity, s.pressure_left, s.pressure_right, s.spool_position]
        )
        return np.concatenate([own, self.load.initial_state(), self.controller.initial_state()])

    def mode_vector(self) -> np.ndarray:
        """Initial discrete modes: a ram at rest starts stuck."""
        modes = np.zeros(model.N_MODES)
        model.initial_modes(self.initial.velocity, modes)
        return modes

    def state_scale(self) -> np.ndarray:
        """Typical magnitude of each state, for absolute tolerances of adaptive solvers."""
        a = self.actuator
        own = [a.half_stroke, 1.0, a.supply_pressure, a.supply_pressure, a.max_spool_position]
        extra = self.kernels.n_states - model.N_STATES
        return np.array(own + [1.0] * extra)

    def output_names(self) -> tuple[str, ...]:
        """Names of the recorded channels."""
        return OUTPUT_NAMES + self.load.STATE_NAMES + self.controller.STATE_NAMES

    def output_units(self) -> tuple[str, ...]:
        """SI units of the recorded channels."""
        extra = tuple(
            getattr(part, "STATE_UNITS", ("",) * len(part.STATE_NAMES))
            for part in (self.load, self.controller)
        )
        units = tuple(u if u is not None else self.controller.COMMAND_UNIT for u in OUTPUT_UNITS)
        return units + extra[0] + extra[1]

    def moving_mass(self) -> float | None:
        """Mass moving with the ram (actuator plus rigidly coupled load), kg; None if locked."""
        if self.load.locked:
            return None
        added_mass = type(self.load).added_mass
        added = getattr(added_mass, "py_func", added_mass)(self.load.parameters(), 0)
        return self.actuator.actuator_mass + added

    def default_step(self) -> float:
        """The RK4 step used when none is given, s (``phact.model.timescales``).

        A load with a fast mode of its own (a stiff spring, a contact) shortens it.
        """
        moving_mass = self.moving_mass()
        own_rate = getattr(self.load, "fastest_rate", None)
        load_rate = None if own_rate is None or moving_mass is None else own_rate(moving_mass)
        return default_step(self.actuator, moving_mass, load_rate)

    def resolve_solver(self, solver=None, duration: float | None = None, step: float | None = None):
        """``solver`` with its step filled in (RK4 at the default step if None).

        The default step (or ``step``, if given) is shortened so that it divides the record
        interval, if one is set, or else the ``duration``: samples fall on steps and the run
        ends exactly at ``duration``.
        """
        solver = RK4() if solver is None else solver
        if isinstance(solver, RK4) and solver.step is None:
            step = self.default_step() if step is None else step
            span = solver.record_interval or duration
            if span is not None and span > step:
                step = span / math.ceil(span / step - 1e-9)
            solver = replace(solver, step=step)
        return solver

    def run(self, duration: float, solver=None) -> SimulationResult:
        """Simulate ``duration`` seconds with ``solver`` (default: RK4 at the default step)."""
        solver = self.resolve_solver(solver, duration)
        raw = solver.integrate(
            self.kernels, self.state_vector(), self.mode_vector(), self.parameter_vector(),
            duration, scale=self.state_scale(),
        )
        return self._result(raw, solver)

    def _result(self, raw: RawTrajectory, solver) -> SimulationResult:
        if raw.failed:
            self._raise_range_error(raw)
        return SimulationResult.from_rows(
            raw.outputs, self.output_names(), self.output_units(), simulation=self, solver=solver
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
        raise PhysicalRangeError(
            f"a state became NaN or infinite at t = {time:.6g} s: the integration diverged. "
            "Try a smaller step; check gains and parameter values."
        )


def run_batch(
    simulations: Sequence[Simulation],
    duration: float,
    solver: RK4 | None = None,
    errors: str = "raise",
) -> list[SimulationResult | PhysicalRangeError]:
    """Run many simulations of one composition in parallel (compiled, over all cores).

    All simulations must share the load, controller and signal types; their parameter values
    and initial states may differ. Results come back in order. Without a step, the batch runs
    at the smallest default step of its members. ``errors="raise"`` raises the first
    member's ``PhysicalRangeError``; ``errors="keep"`` returns it in that member's place.
    """
    if errors not in ("raise", "keep"):
        raise ParameterError("errors", errors, 'must be "raise" or "keep"')
    if not simulations:
        return []
    first = simulations[0]
    kernels = first.kernels
    for index, sim in enumerate(simulations):
        if sim.kernels is not kernels:
            raise ParameterError(
                f"simulations[{index}]", type(sim.load).__name__,
                "every simulation of a batch must have the same load, controller and signal "
                "kinds as the first",
            )
    smallest = min(sim.default_step() for sim in simulations)
    solver = first.resolve_solver(solver, duration, step=smallest)
    raws = solver.integrate_batch(
        kernels,
        np.stack([s.state_vector() for s in simulations]),
        np.stack([s.mode_vector() for s in simulations]),
        np.stack([s.parameter_vector() for s in simulations]),
        duration,
    )
    results: list[SimulationResult | PhysicalRangeError] = []
    for sim, raw in zip(simulations, raws, strict=True):
        try:
            results.append(sim._result(raw, solver))
        except PhysicalRangeError as failure:
            if errors == "raise":
                raise
            results.append(failure)
    return results
