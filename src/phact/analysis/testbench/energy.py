"""The mechanical energy of a run: moving masses, springs, and the air stored in the chambers.

Used to check a simulation's bookkeeping (with the ports sealed and nothing dissipating, the
total must stay constant) and to measure what a catch returns to the environment (Figs. 5-7,
5-8).

The air's share follows from the model's own chamber law (eqs. 3.16, 3.20), not from an ideal
gas: with the ports sealed and no leakage, dP/dt = -k P_av (dV/dt)/V, which integrates in
closed form to

    P(V) = P_0 - k P_av ln(V/V_0).

The air does work P dV on the piston as its volume grows, so its stored energy relative to
the initial state (P_0, V_0) is E(V) = -integral_{V_0}^{V} P dV':

    E = -P_0 (V - V_0) + k P_av [V ln(V/V_0) - (V - V_0)],

and substituting ln(V/V_0) = (P_0 - P)/(k P_av) from the law itself,

    E = P_0 V_0 - P V - k P_av (V - V_0)   (each chamber; the air's energy is their sum).

That second form is used: it reads the pressures the integrator carried, so it measures the
run's own bookkeeping. Its rate is -P dV/dt + k P_av Q for a net inflow Q (from
d(PV) = P dV + V dP and eq. 3.20), so it is conserved as long as the valve is closed; leakage
past the piston moves volume from one chamber to the other at the same k P_av and leaves the
sum unchanged too. With the valve open it is no longer a conserved quantity but the energy the
valve's flows have brought in. For small motions about equal pressures it is the air spring
(1/2) k_air x^2 of eq. 5.3 with k_air = k P_av A_p^2 (1/V_L + 1/V_R).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from phact.elements.chamber import chamber_volumes
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.parameters import ActuatorParameters
from phact.result import SimulationResult

__all__ = ["EnergyBreakdown", "air_energy", "mechanical_energy"]


def air_energy(
    actuator: ActuatorParameters,
    position: np.ndarray,
    pressure_left: np.ndarray,
    pressure_right: np.ndarray,
    initial_position: float,
    initial_pressure_left: float,
    initial_pressure_right: float,
) -> np.ndarray:
    """Energy the two air chambers hold relative to the initial state [J] (module docstring).

    ``position`` [m] and absolute pressures [Pa] are arrays over time (or floats); the
    initial ram position [m] and chamber pressures [Pa] are the reference (E = 0 there).
    """
    area, centre = actuator.piston_area, actuator.centre_chamber_volume
    stiffness_pressure = actuator.heat_capacity_ratio * actuator.average_pressure
    x = np.asarray(position, float)
    total = np.zeros_like(x)
    for volume, reference_volume, pressure, reference_pressure in zip(
        plain_python(chamber_volumes)(centre, area, x),
        plain_python(chamber_volumes)(centre, area, initial_position),
        (pressure_left, pressure_right),
        (initial_pressure_left, initial_pressure_right),
        strict=True,
    ):
        total = total + (
            reference_pressure * reference_volume
            - np.asarray(pressure, float) * volume
            - stiffness_pressure * (volume - reference_volume)
        )
    return total


@dataclass(frozen=True)
class EnergyBreakdown:
    """Each store of energy of a run over time [J], SI; ``total`` is their sum."""

    time: np.ndarray
    """Sample times [s]."""
    ram_kinetic: np.ndarray
    """(1/2)(m + M_L) v^2: the ram and whatever is rigidly coupled to it."""
    mass_kinetic: np.ndarray
    """(1/2) M v_M^2 of a free mass (zero for other loads)."""
    contact: np.ndarray
    """(1/2) k_c delta^2 in the load cell's contact while it is compressed."""
    environment_spring: np.ndarray
    """(1/2) K_e (x - x_e)^2 of a tethered payload's spring (the bungee)."""
    air: np.ndarray
    """What the chambers store, :func:`air_energy`."""

    @property
    def total(self) -> np.ndarray:
        """Sum of all stores [J]."""
        return (self.ram_kinetic + self.mass_kinetic + self.contact
                + self.environment_spring + self.air)


def mechanical_energy(result: SimulationResult) -> EnergyBreakdown:
    """The energy stores of ``result`` at each recorded sample (see :class:`EnergyBreakdown`).

    The load decides which stores exist: a free mass (``phact.loads.FreeMass``) adds its
    kinetic energy and the contact spring, a tethered payload its spring; the air is taken
    relative to the run's initial state.
    """
    simulation = result.simulation
    if simulation is None:
        raise ParameterError(
            "result.simulation", None, "must carry its Simulation (results of Simulation.run do)"
        )
    actuator, load, initial = simulation.actuator, simulation.load, simulation.initial
    x, v = np.asarray(result["position"]), np.asarray(result["velocity"])
    zero = np.zeros_like(x)
    moving_mass = simulation.moving_mass() or 0.0
    mass_kinetic, contact, spring = zero, zero, zero
    if "mass_position" in result.channels:
        mass_position = np.asarray(result["mass_position"])
        mass_kinetic = 0.5 * load.mass * np.asarray(result["mass_velocity"]) ** 2
        compression = np.maximum(load.side * (x - mass_position), 0.0)
        contact = 0.5 * load.contact_stiffness * compression**2
    if hasattr(load, "rest_position") and hasattr(load, "stiffness"):
        spring = 0.5 * load.stiffness * (x - load.rest_position) ** 2
    air = air_energy(
        actuator, x, result["pressure_left"], result["pressure_right"],
        initial.position, initial.pressure_left, initial.pressure_right,
    )
    return EnergyBreakdown(
        time=np.asarray(result.time),
        ram_kinetic=0.5 * moving_mass * v**2,
        mass_kinetic=mass_kinetic,
        contact=contact,
        environment_spring=spring,
        air=air,
    )
