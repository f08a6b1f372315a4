"""How long a supply change takes to change the natural stiffness, on the non-linear model.

The open-loop actuator's stiffness is set by its chambers' pressure (eq. 5.3, K = n P_i A_p^2
(1/V_Li + 1/V_Ri)), and that pressure by the supply through the valve at null: the rig's
chambers sit near 80 % of supply (Section 3.3.5.2), kept there by the valve's own leakage.
A variable-stiffness actuator's datasheet asks how fast a preset changes (Grioli et al.,
2015): here the supply steps from one pressure to another at t = 0, the ram held still at the
centre and the valve at null (zero current), and the time is that for eq. 5.3 at the
chambers' mean pressure to cover 95 % of its change to the new rest state.

A valve that seals the chambers at null (a critically lapped spool, eq. 3.5, or the rig's
jet pipe, whose openings vanish at null) never passes the supply's change to them: the time
does not exist, and :func:`stiffness_change` says so (``sealed``) rather than timing a run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.testbench.consumption import held_at_rest, state_columns
from phact.control import OpenLoop
from phact.engine import Recording
from phact.loads import Immobilized
from phact.model import actuator as model
from phact.parameters import ActuatorParameters
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.validation import positive

__all__ = ["CHANGE_FRACTION", "CHANGE_WINDOW", "StiffnessChange", "stiffness_change"]

CHANGE_FRACTION = 0.95
"""The share of the stiffness change that counts as changed."""

CHANGE_WINDOW = 10.0
"""s: the longest run timed; a change slower than this is reported as not reached."""

_SAMPLES = 4000
"""Rows recorded over the window."""


@dataclass(frozen=True)
class StiffnessChange:
    """A supply step from ``from_supply`` to ``to_supply`` [Pa, absolute], the ram held still:
    eq. 5.3 at the chambers' mean pressure before and after [N/m], and ``time`` [s] to 95 %
    of the change; None where the valve at null seals the chambers (``sealed``) or the change
    is slower than :data:`CHANGE_WINDOW` (``reached`` False)."""

    from_supply: float
    to_supply: float
    stiffness_before: float
    stiffness_after: float
    time: float | None
    sealed: bool
    reached: bool


def _stiffness(actuator: ActuatorParameters, mean_pressure: float) -> float:
    return natural_stiffness(actuator, chamber_pressure=mean_pressure)


def _sealed_at_null(actuator: ActuatorParameters) -> bool:
    """Whether the valve at null passes nothing into either chamber, whatever the supply: its
    four openings (eq. 3.5 or the set's valve law) all shut at zero spool position."""
    valve = actuator.valve
    openings = type(valve).openings(0.0, actuator.port_width, actuator.max_spool_position,
                                    tuple(0.0 for _ in range(valve.N_STATES)),
                                    tuple(float(v) for v in valve.parameters()))
    return all(opening == 0.0 for opening in openings)


def stiffness_change(actuator: ActuatorParameters, from_supply: float) -> StiffnessChange:
    """Step the supply of ``actuator`` from ``from_supply`` [Pa, absolute] to its own, the ram
    held still at the centre and the valve at null, and time eq. 5.3's change (module
    docstring). The chambers start at the rest state of the lower supply."""
    positive("from_supply", from_supply, "must be an absolute supply pressure > 0 in Pa")
    before_set = actuator.with_supply_pressure(from_supply)
    if _sealed_at_null(actuator):
        before = _stiffness(actuator, 0.8 * from_supply)
        return StiffnessChange(from_supply, actuator.supply_pressure, before, before, None,
                               True, False)
    start = held_at_rest(before_set, current=0.0)
    end = held_at_rest(actuator, current=0.0, initial=InitialState(
        pressure_left=start.pressure_left, pressure_right=start.pressure_right))
    initial = InitialState(pressure_left=start.pressure_left,
                           pressure_right=start.pressure_right)
    simulation = Simulation(actuator, Immobilized(), OpenLoop(Step(0.0)), initial)
    result = simulation.run(CHANGE_WINDOW, recording=Recording(samples=_SAMPLES))
    states = state_columns(simulation, result)
    mean = 0.5 * (states[:, model.PRESSURE_LEFT] + states[:, model.PRESSURE_RIGHT])
    stiffness = np.array([_stiffness(actuator, float(p)) for p in mean])
    before = _stiffness(actuator, 0.5 * (start.pressure_left + start.pressure_right))
    after = _stiffness(actuator, 0.5 * (end.pressure_left + end.pressure_right))
    goal = before + CHANGE_FRACTION * (after - before)
    crossed = np.flatnonzero((stiffness - goal) * math.copysign(1.0, after - before) >= 0.0)
    if after == before or crossed.size == 0:
        return StiffnessChange(from_supply, actuator.supply_pressure, before, after, None,
                               False, after == before)
    time = np.asarray(result.time)
    index = int(crossed[0])
    if index == 0:
        return StiffnessChange(from_supply, actuator.supply_pressure, before, after, 0.0,
                               False, True)
    # Between the recorded rows either side of the crossing, linearly.
    t0, t1 = time[index - 1], time[index]
    k0, k1 = stiffness[index - 1], stiffness[index]
    crossing = float(t0 + (goal - k0) * (t1 - t0) / (k1 - k0))
    return StiffnessChange(from_supply, actuator.supply_pressure, before, after, crossing,
                           False, True)
