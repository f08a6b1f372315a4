"""The datasheet's natural figures: the open-loop actuator's stiffness, damping, force and speed.

Natural means open loop, zero current, the spool at null: the sealed air column's stiffness
(eq. 5.3) over the stroke and the supply range, the seals' and the damper's damping (eqs.
3.19, 5.7), the stall force A_p (P_s - P_atm) (eq. 3.19 at rest) and the no-load speed at full
spool opening (eqs. 3.19, 3.26-3.27), and the stiction to break away.
"""

from __future__ import annotations

import math

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.linear.linearize import OperatingPoint
from phact.analysis.testbench.coast_test import PUSH_VELOCITY
from phact.elements.damper import linearized_damping
from phact.elements.orifice import null_pressure
from phact.errors import ParameterError
from phact.parameters import ActuatorParameters, Payload

from .quantities import Quantity

__all__ = [
    "GRID_POINTS",
    "lowest_supply",
    "maximum_force",
    "maximum_velocity",
    "natural_quantities",
    "natural_stiffness_grid",
]

GRID_POINTS = 41
"""Positions and supplies across which eq. 5.3 is evaluated (each axis)."""


def lowest_supply(actuator: ActuatorParameters) -> float:
    """The lowest supply [Pa, absolute] phact scales the set to: the mean chamber pressure
    P_av, a fixed share of supply (Table 3-IV's p_av), must stay above atmospheric."""
    return actuator.atmospheric_pressure * actuator.supply_pressure / actuator.average_pressure


def natural_stiffness_grid(
    actuator: ActuatorParameters, points: int = GRID_POINTS
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(supplies [Pa], positions [m], K [N/m] of eq. 5.3 at each supply x position).

    Positions span the whole stroke, supplies run from :func:`lowest_supply` to the set's;
    the chambers hold 80 % of each supply (the null pressure), n = k.
    """
    supplies = np.linspace(lowest_supply(actuator), actuator.supply_pressure, points)
    positions = np.linspace(-actuator.half_stroke, actuator.half_stroke, points)
    grid = np.array([
        [natural_stiffness(actuator, position=float(x),
                           chamber_pressure=null_pressure(float(p))) for x in positions]
        for p in supplies
    ])
    return supplies, positions, grid


def maximum_force(actuator: ActuatorParameters) -> float:
    """A_p (P_s - P_atm) [N]: the stall force, one chamber at supply and the other exhausted
    (eq. 3.19 at rest, friction and leakage aside): the peak force."""
    return actuator.piston_area * (actuator.supply_pressure - actuator.atmospheric_pressure)


def maximum_velocity(actuator: ActuatorParameters, payload: Payload | None) -> float:
    """The steady velocity [m/s] at full spool opening z_max with no external force.

    :meth:`OperatingPoint.steady_velocity` gives the spool opening a steady velocity needs
    (eqs. 3.19, 3.26-3.27, Coulomb friction aside); the velocity whose opening is z_max is
    found by bisection. Velocities the supply cannot sustain at all count as beyond it.
    """
    def opening(velocity: float) -> float:
        try:
            point = OperatingPoint.steady_velocity(actuator, payload, velocity)
        except ParameterError:
            return math.inf
        return abs(point.spool_position)

    low, high = 0.0, 1e-3
    while opening(high) < actuator.max_spool_position:
        low, high = high, 2.0 * high
        if high > 1e4:
            raise ParameterError("max_spool_position", actuator.max_spool_position,
                                 "never limits the velocity: check the valve's port_width")
    for _ in range(60):
        middle = 0.5 * (low + high)
        if opening(middle) < actuator.max_spool_position:
            low = middle
        else:
            high = middle
    return low


def natural_quantities(actuator: ActuatorParameters, payload: Payload | None,
                       grid: np.ndarray) -> list[Quantity]:
    """The natural group's quantities; ``grid`` is :func:`natural_stiffness_grid`'s K."""
    q = []
    centred = natural_stiffness(actuator)
    eq53 = "eq. 5.3, n = k, chambers at 80 % of supply"
    q.append(Quantity("natural_stiffness_centred", "natural stiffness, centred", centred, "N/m",
                      "natural", f"{eq53}, ram centred"))
    q.append(Quantity("natural_stiffness_min", "natural stiffness, least", float(grid.min()),
                      "N/m", "natural", f"{eq53}: centred at the lowest supply"))
    q.append(Quantity("natural_stiffness_max", "natural stiffness, greatest", float(grid.max()),
                      "N/m", "natural", f"{eq53}: at an end stop at the set's supply"))
    q.append(Quantity("supply_min", "lowest supply (absolute)", lowest_supply(actuator), "Pa",
                      "natural", "P_av = p_av P_s stays above atmospheric"))
    q.append(Quantity("natural_damping_seals", "natural damping, seals", actuator.viscous_damping,
                      "N*s/m", "natural", "b of eq. 3.19"))
    damper = linearized_damping(actuator.damper_force_coefficient, PUSH_VELOCITY)
    q.append(Quantity("natural_damping", "natural damping, as fitted",
                      actuator.viscous_damping + damper, "N*s/m", "natural",
                      f"b + 2 c |v| (eq. 5.7) at {PUSH_VELOCITY} m/s, damper as the set has it"))
    q.append(Quantity("maximum_velocity", "maximum velocity", maximum_velocity(actuator, payload),
                      "m/s", "natural", "steady, no load force, spool at z_max (eqs. 3.19, "
                      "3.26-3.27)"))
    q.append(Quantity("breakaway_force", "breakaway force, open loop", actuator.stiction, "N",
                      "natural", "stiction F_stat (Table 3-IV's f_stat)"))
    return q
