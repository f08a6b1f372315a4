"""The energy check at the port of a run: out no more than in plus what was stored at start.

The port is the force sensor: F_td [N] is the force the ram passes to its environment along
+x and v [m/s] the ram's velocity, so the environment receives the power F_td v and puts in
-F_td v. A passive port obeys, at every time t,

    taken_out(t) = integral_0^t F_td v dt <= stored_at_start,

with stored_at_start the energy the rendered impedance held at the start: the law's spring
(1/2) K_x (x_0 - x_set)^2 (eq. 5.11, the stiffness a controller declares) plus the kinetic
energy (1/2) M v_0^2 of everything moving with the ram (an upper bound: the payload's share
belongs to the environment). The integral is the trapezoid rule on the recorded samples.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from phact.errors import ParameterError

if TYPE_CHECKING:
    from phact.result import SimulationResult

__all__ = ["PortEnergy", "port_energy"]


@dataclass(frozen=True)
class PortEnergy:
    """The port's energy balance over a run, SI (J, s)."""

    time: np.ndarray
    """Sample times [s]."""
    taken_out: np.ndarray
    """integral_0^t F_td v dt [J]: what the environment has taken out (negative: put in)."""
    stored_at_start: float
    """What the rendered impedance held at t = 0 [J] (module docstring)."""

    @property
    def largest_excess(self) -> float:
        """max over t of taken_out - stored_at_start [J]; <= 0 for a passive run."""
        return float(np.max(self.taken_out) - self.stored_at_start)

    def passive(self, tolerance: float) -> bool:
        """The environment never took out more than ``tolerance`` [J] beyond what it put in
        plus what was stored."""
        return self.largest_excess <= tolerance


def port_energy(result: SimulationResult) -> PortEnergy:
    """The energy balance at the force sensor of ``result`` (see the module docstring)."""
    simulation = result.simulation
    if simulation is None:
        raise ParameterError(
            "result.simulation", None, "must carry its Simulation (results of Simulation.run do)"
        )
    t = np.asarray(result.time, float)
    v = np.asarray(result["velocity"], float)
    force = np.asarray(result["sensor_force"], float)
    x = np.asarray(result["position"], float)
    power = force * v
    taken_out = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    stiffness = float(getattr(simulation.controller, "stiffness", 0.0))
    set_point = float(np.asarray(result["command"], float)[0]) if stiffness else 0.0
    moving_mass = simulation.moving_mass() or 0.0
    stored = 0.5 * stiffness * (x[0] - set_point) ** 2 + 0.5 * moving_mass * v[0] ** 2
    return PortEnergy(t, taken_out, stored)
