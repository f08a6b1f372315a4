"""Servo-orifice volume flow in the P-Q domain (eqs. 3.17, 3.26, 3.27)."""

from __future__ import annotations

import math

from numba import njit


@njit(error_model="numpy", cache=True, inline="always")
def orifice_volume_flow(
    discharge_coefficient: float,
    area: float,
    density: float,
    upstream_pressure: float,
    chamber_pressure: float,
) -> float:
    """Volume flow into a chamber through one orifice, m^3/s (eq. 3.26).

    ``upstream_pressure`` is the port the orifice connects the chamber to (supply or exhaust),
    Pa; the flow is positive into the chamber and reverses with the pressure difference.
    """
    difference = upstream_pressure - chamber_pressure
    magnitude = discharge_coefficient * area * math.sqrt(2.0 / density * abs(difference))
    return magnitude if difference >= 0.0 else -magnitude


@njit(error_model="numpy", cache=True, inline="always")
def servovalve_flows(
    spool_position: float,
    pressure_left: float,
    pressure_right: float,
    supply_pressure: float,
    exhaust_pressure: float,
    port_width: float,
    discharge_coefficient: float,
    density: float,
) -> tuple[float, float]:
    """Flows (Q_L, Q_R) into the left and right chambers of a four-way spool valve, m^3/s.

    A positive spool position connects the left chamber to supply and the right one to exhaust;
    a negative one the reverse; at null both orifices are closed (critical lap, eqs. 3.26-3.27,
    A.9-A.10). The orifice area is w |z| (eq. 3.5).
    """
    area = port_width * abs(spool_position)
    if spool_position > 0.0:
        source_left, source_right = supply_pressure, exhaust_pressure
    else:
        source_left, source_right = exhaust_pressure, supply_pressure
    flow_left = orifice_volume_flow(
        discharge_coefficient, area, density, source_left, pressure_left
    )
    flow_right = orifice_volume_flow(
        discharge_coefficient, area, density, source_right, pressure_right
    )
    return flow_left, flow_right


NULL_PRESSURE_FRACTION = 0.8
"""Chamber pressures with the spool at null, as a fraction of supply: the servovalve's leakage
at null equalizes them near 80 % of supply (Section 3.3.5.2, p. 52)."""


def null_pressure(supply_pressure: float) -> float:
    """Both chambers' pressure with the spool held at null, Pa (absolute): 0.8 P_s (p. 52)."""
    return NULL_PRESSURE_FRACTION * supply_pressure


@njit(error_model="numpy", cache=True, inline="always")
def rated_mass_flow(
    discharge_coefficient: float,
    full_area: float,
    density: float,
    supply_pressure: float,
    exhaust_pressure: float,
) -> float:
    """The valve's rated mass flow, kg/s: one metering opening wide open (w z_max) from supply
    to exhaust by eq. 3.26, rho_av C_d w z_max sqrt(2 (P_s - P_atm) / rho_av), the most one
    opening passes."""
    return discharge_coefficient * full_area * math.sqrt(
        2.0 * density * max(supply_pressure - exhaust_pressure, 0.0)
    )
