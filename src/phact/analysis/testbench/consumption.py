"""Air drawn from the supply on the non-linear model: held at rest, and over a cycle of motion.

What the valve draws from its supply port is the sum of what its supply-side openings pass,
m' = rho_av (Q_sL + Q_sR) (eqs. 3.26-3.27 through the set's orifice law, at the pressures
the set's supply and lines leave at the valve). It is not a recorded channel, so it is read
off each state with the compiled system's own valve, orifice, line and supply kernels (the
generated module's ``valve_inflows``): every part a set has is in it.

- :func:`held_at_rest`: the ram held still at the centre, the valve at a fixed current
  (open loop; the rated current opens it fully): its steady state, simulated until the
  chambers have filled and then solved exactly on the compiled right-hand side (``root``).
  At full opening it is the *continuous* force, the force held indefinitely with the piston
  leakage R_al (P_L - P_R) fed through the valve, and what feeding it draws. A critically
  lapped valve at rest draws only what the piston leakage passes.
- :func:`cycle_consumption`: a run's supply mass integrated over its last cycle.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid
from scipy.optimize import root

from phact.control import Controller, OpenLoop
from phact.engine import Executor, Recording
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import Immobilized, RigidPayload
from phact.model import actuator as model
from phact.parameters import ActuatorParameters
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.system import OUTPUT_NAMES
from phact.validation import finite, non_negative, positive

__all__ = [
    "FILL_DURATION",
    "CycleConsumption",
    "HeldRest",
    "cycle_consumption",
    "cycle_consumptions",
    "held_at_rest",
    "state_columns",
    "supply_flow",
]

FILL_DURATION = 1.0
"""s simulated before the rest state is solved for: the chambers fill through the valve in a
few tens of ms; the leakage's relaxation C_air/R_al (0.55 s for thesis1983) is what the
solve finishes."""

REST_TOLERANCE = 1e-9
"""The rest state's residual: each state's rate times the spool lag T, over its size."""

_STATE_CHANNELS = OUTPUT_NAMES[1:1 + model.N_STATES]
"""The recorded channels that are the model's own states, in state order."""

_BASE_CHANNELS = len(OUTPUT_NAMES)
"""Recorded channels before the parts' states (which follow in state order)."""


def supply_flow(simulation: Simulation) -> Callable[[np.ndarray], float]:
    """A function of a state vector of ``simulation`` giving the supply mass flow [kg/s] the
    valve draws there, rho_av (Q_sL + Q_sR), by the compiled system's own kernels."""
    kernels = importlib.import_module(simulation.kernels.module_name)
    p = simulation.parameter_vector()
    density = simulation.actuator.average_density

    def flow(y: np.ndarray) -> float:
        y = np.ascontiguousarray(y, dtype=float)
        supply = kernels.supply_at_valve(y, p)
        left, right = kernels.port_pressures(y, p)
        return density * float(kernels.valve_inflows(y, p, supply, left, right)[2])

    return flow


def state_columns(simulation: Simulation, result) -> np.ndarray:
    """The state vector at every recorded row of a run of ``simulation`` (rows x states): the
    model's own states, then its parts' (recorded after the base channels, in state order)."""
    names = simulation.output_names()
    own = [np.asarray(result[name], float) for name in _STATE_CHANNELS]
    parts = [np.asarray(result[name], float) for name in names[_BASE_CHANNELS:]]
    return np.column_stack(own + parts)


@dataclass(frozen=True)
class HeldRest:
    """The steady state of the ram held still at the centre with the valve at ``current`` [A]:
    the force on the held ram ``force`` = A_p (P_L - P_R) [N], the chambers' absolute
    pressures [Pa], the supply mass flow [kg/s], and the whole state vector; ``solved`` False
    where no exact rest state was found and these are the end of a longer run's (after
    ``FILL_DURATION`` and ten times that)."""

    current: float
    force: float
    pressure_left: float
    pressure_right: float
    supply_mass_flow: float
    state: np.ndarray
    solved: bool = True


def _solve_rest(simulation: Simulation, start: np.ndarray) -> np.ndarray | None:
    """The state where every rate but the held ram's vanishes, from ``start``, by ``root`` on
    the compiled right-hand side (each state scaled by its size); None if it finds none."""
    p, modes = simulation.parameter_vector(), simulation.mode_vector()
    rhs = simulation.kernels.rhs
    free = [i for i in range(start.size) if i not in (model.POSITION, model.VELOCITY)]
    scale = np.abs(start)
    scale = np.where(scale > 0.0, scale, np.where(simulation.state_scale() > 0.0,
                                                   simulation.state_scale(), 1.0))
    rates = np.empty_like(start)

    def residual(u: np.ndarray) -> np.ndarray:
        y = start.copy()
        y[free] = u * scale[free]
        rhs(0.0, y, modes.copy(), p, rates)
        return rates[free] * (simulation.actuator.spool_time_constant / scale[free])

    found = root(residual, start[free] / scale[free], method="hybr", options={"xtol": 1e-13})
    # hybr may report slow progress at a root it has reached (the rates' square-root laws
    # are steep there): the residual, each rate over its state's size per spool lag, judges.
    if not np.all(np.isfinite(found.x)) or np.max(np.abs(residual(found.x))) > REST_TOLERANCE:
        return None
    settled = start.copy()
    settled[free] = found.x * scale[free]
    return settled


def held_at_rest(actuator: ActuatorParameters, current: float | None = None,
                 initial: InitialState | None = None) -> HeldRest:
    """The ram held still at the centre (``Immobilized``) under ``current`` [A] (default the
    rated current I*, which opens the valve fully toward +x), from ``initial`` (default both
    chambers at the null pressure 0.8 P_s): simulated for :data:`FILL_DURATION`, then solved
    exactly for its steady state."""
    current = actuator.rated_current if current is None else current
    finite("current", current, "must be a current in A, e.g. 0.01")
    initial = InitialState.at_null(actuator) if initial is None else initial
    simulation = Simulation(actuator, Immobilized(), OpenLoop(Step(current)), initial)
    filled = state_columns(simulation, simulation.run(
        FILL_DURATION, recording=Recording(samples=8)))[-1]
    state = _solve_rest(simulation, filled)
    solved = state is not None
    if not solved:  # a slow relaxation: run ten times as long and try again from there
        longer = state_columns(simulation, simulation.run(
            10.0 * FILL_DURATION, recording=Recording(samples=8)))[-1]
        state = _solve_rest(simulation, longer)
        solved = state is not None
        state = longer if state is None else state
    flow = supply_flow(simulation)(state)
    return HeldRest(current, actuator.piston_area * (state[model.PRESSURE_LEFT]
                                                     - state[model.PRESSURE_RIGHT]),
                    float(state[model.PRESSURE_LEFT]), float(state[model.PRESSURE_RIGHT]),
                    flow, state, solved)


@dataclass(frozen=True)
class CycleConsumption:
    """The supply air a run drew over its last cycle of ``period`` s: ``mass`` [kg] and its
    mean flow ``mass / period`` [kg/s]; ``peak_flow`` the largest instantaneous draw [kg/s]."""

    period: float
    mass: float
    peak_flow: float

    @property
    def mean_flow(self) -> float:
        """kg/s: the mass over the period."""
        return self.mass / self.period


CYCLE_SAMPLES = 400
"""Recorded rows per cycle the supply flow is integrated over (trapezoids)."""


def cycle_consumption(actuator: ActuatorParameters, controller: Controller, payload_mass: float,
                      period: float, cycles: int = 2,
                      initial: InitialState | None = None) -> CycleConsumption:
    """Run ``controller`` on ``actuator`` carrying ``payload_mass`` [kg] for ``cycles`` periods
    of ``period`` s (the controller's command a periodic set-point of that period) and
    integrate the supply mass flow over the last one (the first is the start's transient)."""
    (found,) = cycle_consumptions([(actuator, controller, payload_mass)], period, cycles,
                                  initial=initial)
    if isinstance(found, PhysicalRangeError):
        raise found
    return found


def cycle_consumptions(cases, period: float, cycles: int = 2, *,
                       initial: InitialState | None = None,
                       executor: Executor | None = None) -> list:
    """:func:`cycle_consumption` for many ``(actuator, controller, payload_mass)`` cases, run
    as one of the engine's batches on ``executor`` (this process by default, or a Dask
    cluster's); a case whose run leaves the model's range gives its PhysicalRangeError."""
    positive("period", period, "must be a cycle's period > 0 in s")
    if not isinstance(cycles, int) or cycles < 1:
        raise ParameterError("cycles", cycles, "must be a whole number of cycles >= 1")
    simulations = []
    for actuator, controller, payload_mass in cases:
        non_negative("payload_mass", payload_mass, "must be a payload mass >= 0 in kg")
        start = InitialState.at_null(actuator) if initial is None else initial
        simulations.append(Simulation(actuator, RigidPayload(mass=payload_mass), controller,
                                      start))
    results = run_batch(simulations, cycles * period, errors="keep", executor=executor,
                        recording=Recording(interval=period / CYCLE_SAMPLES))
    return [result if isinstance(result, PhysicalRangeError)
            else _last_cycle(simulation, result, period, cycles)
            for simulation, result in zip(simulations, results, strict=True)]


def _last_cycle(simulation: Simulation, result, period: float,
                cycles: int) -> CycleConsumption:
    time = np.asarray(result.time)
    states = state_columns(simulation, result)
    last = time >= (cycles - 1) * period - 1e-12 * period
    flow = supply_flow(simulation)
    draws = np.array([flow(y) for y in states[last]])
    mass = float(trapezoid(draws, time[last]))
    span = float(time[last][-1] - time[last][0])
    return CycleConsumption(span if span > 0 else period, mass,
                            float(np.max(draws)) if draws.size else math.nan)
