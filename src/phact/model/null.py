"""Where the chambers rest with the spool at null: the valve's own balance, or the thesis's 0.8 P_s.

Section 3.3.5.2: "Because of the nature of the servovalve, it is not possible for the pressures
in each chamber to be initially at atmospheric pressure. These pressures equalize at a value
dependent upon the valve's leakage in the null position (approximately 80% of the supply
pressure)." A valve whose edges are open at null (a leaking or underlapped spool) fixes that
value itself: each chamber, blocked, settles where its supply edge's inflow equals its exhaust
edge's outflow, both through the set's orifice law. A valve closed at null (the thesis's
critically lapped spool) holds any pressure; there the thesis's 0.8 P_s is taken.
"""

from __future__ import annotations

import math

import numpy as np

from phact.elements.orifice import null_pressure
from phact.kernel_cache import plain_python
from phact.parameters import ActuatorParameters

__all__ = [
    "cycle_balance_pressure",
    "edge_flow",
    "null_equilibrium_pressure",
    "null_leakage_openings",
    "valve_coefficients",
]


def null_leakage_openings(params: ActuatorParameters) -> tuple[float, float, float, float]:
    """(A_sL, A_Le, A_sR, A_Re), m^2: the valve's four openings with its spool at null."""
    valve = params.valve
    openings = plain_python(type(valve).openings)
    states = tuple(float(s) for s in valve.initial_state())
    return openings(0.0, params.port_width, params.max_spool_position, states,
                    valve.kernel_parameters())


def edge_flow(params: ActuatorParameters, area: float, upstream: float,
              downstream: float) -> float:
    """The volume flow (at rho_av, m^3/s) through one of the valve's openings of ``area`` m^2
    from ``upstream`` to ``downstream`` Pa, by the set's orifice law."""
    law = params.orifice
    flow = plain_python(type(law).volume_flow)
    return flow(area, params.port_width * params.max_spool_position, upstream, downstream,
                params.discharge_coefficient, params.average_density, params.supply_temperature,
                params.gas_constant, params.heat_capacity_ratio, law.kernel_parameters())


def null_equilibrium_pressure(params: ActuatorParameters) -> float:
    """The left chamber's rest pressure with the spool at null and the ports blocked, Pa
    (absolute): where the supply edge's flow in equals the exhaust edge's flow out; the thesis's
    0.8 P_s where the valve is closed at null (or its edges feed only one way)."""
    supply_left, left_exhaust, _, _ = null_leakage_openings(params)
    if supply_left <= 0.0 or left_exhaust <= 0.0:
        return null_pressure(params.supply_pressure)
    supply, atmosphere = params.supply_pressure, params.atmospheric_pressure

    def net_inflow(pressure: float) -> float:
        return (edge_flow(params, supply_left, supply, pressure)
                - edge_flow(params, left_exhaust, pressure, atmosphere))

    from scipy.optimize import brentq  # here: the step's bound reads edge_flow, not this

    span = supply - atmosphere
    return brentq(net_inflow, atmosphere + 1e-9 * span, supply - 1e-9 * span, xtol=1e-9,
                  rtol=1e-13)


CYCLE_POINTS = 256
"""Points over one cycle of the spool in :func:`cycle_balance_pressure`'s average."""


def cycle_balance_pressure(params: ActuatorParameters, spool_amplitude: float) -> float:
    """Where a zero-mean sine of the spool, z = z_1 cos(theta), leaves a blocked chamber's
    mean pressure, Pa (absolute): the cycle-mean of the left chamber's net inflow (its supply
    edge in, its exhaust edge out, through the set's orifice law) is zero there.

    For the thesis's valve and law the two half cycles mirror each other and the balance is
    where sqrt(P_s - P) = sqrt(P - P_atm), (P_s + P_atm)/2, which is returned exactly; another
    valve or law (an edge open at null, a compressible law that chokes) is averaged over
    ``CYCLE_POINTS`` points of the cycle."""
    supply, atmosphere = params.supply_pressure, params.atmospheric_pressure
    if params.thesis_parts or (params.orifice.is_thesis and not any(
            area > 0.0 for area in null_leakage_openings(params))):
        return 0.5 * (supply + atmosphere)
    valve = params.valve
    openings = plain_python(type(valve).openings)
    states = tuple(float(s) for s in valve.initial_state())
    theta = (np.arange(CYCLE_POINTS) + 0.5) * (2.0 * np.pi / CYCLE_POINTS)
    areas = [openings(spool_amplitude * math.cos(angle), params.port_width,
                      params.max_spool_position, states, valve.kernel_parameters())
             for angle in theta]

    def mean_inflow(pressure: float) -> float:
        return sum(edge_flow(params, supply_left, supply, pressure)
                   - edge_flow(params, left_exhaust, pressure, atmosphere)
                   for supply_left, left_exhaust, _, _ in areas) / CYCLE_POINTS

    from scipy.optimize import brentq  # here: the step's bound reads edge_flow, not this

    span = supply - atmosphere
    return brentq(mean_inflow, atmosphere + 1e-9 * span, supply - 1e-9 * span, xtol=1e-9,
                  rtol=1e-13)


def valve_coefficients(params: ActuatorParameters, pressure: float | None = None
                       ) -> tuple[float, float]:
    """(C_z, C_P) of eqs. 4.1-4.2 for the left chamber at ``pressure`` (default: the null
    equilibrium) with the spool at null: the flow gain dQ_L/dz, m^2/s, and the load-pressure
    flow sensitivity -dQ_L/dP_L, m^3/(s Pa), of the valve's two edges on that chamber through
    the set's orifice law (volume flows at rho_av), by central differences. Zero C_P for a
    valve closed at null."""
    p0 = null_equilibrium_pressure(params) if pressure is None else pressure
    valve = params.valve
    openings = plain_python(type(valve).openings)
    states = tuple(float(s) for s in valve.initial_state())
    supply, atmosphere = params.supply_pressure, params.atmospheric_pressure

    def inflow(z: float, p: float) -> float:
        supply_left, left_exhaust, _, _ = openings(z, params.port_width,
                                                   params.max_spool_position, states,
                                                   valve.kernel_parameters())
        return (edge_flow(params, supply_left, supply, p)
                - edge_flow(params, left_exhaust, p, atmosphere))

    dz = 1e-6 * params.max_spool_position
    dp = 1e-6 * (supply - atmosphere)
    # Central differences: for a valve closed at null this is the mean of the supply and the
    # exhaust edge's slopes, the load-flow gain of eq. 4.4 (the right chamber mirrors it).
    gain = (inflow(dz, p0) - inflow(-dz, p0)) / (2.0 * dz)
    sensitivity = -(inflow(0.0, p0 + dp) - inflow(0.0, p0 - dp)) / (2.0 * dp)
    return gain, sensitivity
