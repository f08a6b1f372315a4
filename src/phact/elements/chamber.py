"""Air chambers: volumes changing with ram position, adiabatic compliance, piston leakage."""

from __future__ import annotations

from numba import njit


@njit(error_model="numpy", cache=True, inline="always")
def chamber_volumes(
    centre_volume: float, piston_area: float, position: float
) -> tuple[float, float]:
    """Left and right chamber volumes (V_L, V_R), m^3 (eqs. 3.23-3.24); +x enlarges the left."""
    displaced = piston_area * position
    return centre_volume + displaced, centre_volume - displaced


@njit(error_model="numpy", cache=True, inline="always")
def leakage_flow(leakage_coefficient: float, pressure_left: float, pressure_right: float) -> float:
    """Volume flow leaking past the piston from left to right, m^3/s (R_al term of 3.20)."""
    return leakage_coefficient * (pressure_left - pressure_right)


@njit(error_model="numpy", cache=True, inline="always")
def pressure_rate(
    volume: float, heat_capacity_ratio: float, average_pressure: float, net_inflow: float
) -> float:
    """dP/dt of a chamber of compliance V/(k P_av) fed ``net_inflow`` m^3/s, Pa/s (3.16, 3.20)."""
    return heat_capacity_ratio * average_pressure * net_inflow / volume
