"""A chamber of ideal gas exchanging heat with its walls over a thermal time constant.

Each chamber's gas temperature T is a state (kept as theta = T / T*, the wall and the supply
both at T*). Mass and energy balance for a chamber of volume V = V* + V_d +- A_p x, the gas
entering at T* and leaving at the chamber's own T, with a heat flow (m c_v / tau)(T* - T) from
the walls (a Newton law whose time constant tau is the gas's thermal time constant):

    dP/dt = (k / V) (R T_flow m - P dV/dt) + P (1/theta - 1) / tau,
    dtheta/dt = theta (dP/dt / P + dV/dt / V) - m R T* theta^2 / (P V),

where m = rho_av (Q - leakage) is the net mass inflow and T_flow is T* when it enters and T when
it leaves. tau -> infinity is the adiabatic chamber (n = k); a tau much shorter than the motion
is the isothermal one (n = 1): between the two the effective exponent depends on frequency,
which is what a fixed polytropic exponent cannot show.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.chambers.base import ChamberLaw
from phact.chambers.polytropic import DEAD_VOLUME, check_dead_volume
from phact.components import Key
from phact.units import TIME
from phact.validation import positive

__all__ = ["HeatTransferChamber"]


@njit(error_model="numpy", cache=True, inline="always")
def _chamber(volume: float, volume_rate: float, pressure: float, theta: float,
             mass_inflow: float, heat_capacity_ratio: float, gas_constant: float,
             temperature: float, time_constant: float) -> tuple:
    """(dP/dt, dtheta/dt) of one chamber, Pa/s and 1/s."""
    flow_temperature = temperature if mass_inflow > 0.0 else theta * temperature
    pressure_rate = (
        heat_capacity_ratio / volume
        * (gas_constant * flow_temperature * mass_inflow - pressure * volume_rate)
        + pressure * (1.0 / theta - 1.0) / time_constant
    )
    theta_rate = theta * (pressure_rate / pressure + volume_rate / volume) - (
        mass_inflow * gas_constant * temperature * theta * theta / (pressure * volume)
    )
    return pressure_rate, theta_rate


@njit(error_model="numpy", cache=True, inline="always")
def _both(x: float, v: float, pressure_left: float, pressure_right: float, inflow_left: float,
          inflow_right: float, leak: float, piston_area: float, centre_volume: float,
          heat_capacity_ratio: float, density: float, gas_constant: float,
          temperature: float, states: tuple, parameters: tuple) -> tuple:
    time_constant, dead_volume = parameters
    left = _chamber(centre_volume + dead_volume + piston_area * x, piston_area * v,
                    pressure_left, states[0], density * (inflow_left - leak),
                    heat_capacity_ratio, gas_constant, temperature, time_constant)
    right = _chamber(centre_volume + dead_volume - piston_area * x, -piston_area * v,
                     pressure_right, states[1], density * (inflow_right + leak),
                     heat_capacity_ratio, gas_constant, temperature, time_constant)
    return left, right


@njit(error_model="numpy", cache=True, inline="always")
def heat_transfer_pressure_rates(
    x: float, v: float, pressure_left: float, pressure_right: float, inflow_left: float,
    inflow_right: float, leak: float, piston_area: float, centre_volume: float,
    heat_capacity_ratio: float, average_pressure: float, density: float, gas_constant: float,
    temperature: float, states: tuple, parameters: tuple,
) -> tuple:
    """(dP_L/dt, dP_R/dt), Pa/s."""
    left, right = _both(x, v, pressure_left, pressure_right, inflow_left, inflow_right, leak,
                        piston_area, centre_volume, heat_capacity_ratio, density,
                        gas_constant, temperature, states, parameters)
    return (left[0], right[0])


@njit(error_model="numpy", cache=True, inline="always")
def heat_transfer_temperature_rates(
    x: float, v: float, pressure_left: float, pressure_right: float, inflow_left: float,
    inflow_right: float, leak: float, piston_area: float, centre_volume: float,
    heat_capacity_ratio: float, average_pressure: float, density: float, gas_constant: float,
    temperature: float, states: tuple, parameters: tuple,
) -> tuple:
    """(dtheta_L/dt, dtheta_R/dt), 1/s."""
    left, right = _both(x, v, pressure_left, pressure_right, inflow_left, inflow_right, leak,
                        piston_area, centre_volume, heat_capacity_ratio, density,
                        gas_constant, temperature, states, parameters)
    return (left[1], right[1])


@dataclass(frozen=True)
class HeatTransferChamber(ChamberLaw):
    """Ideal gas at the chamber's own pressure and temperature, adiabatic on fast changes and
    relaxing to the wall temperature T* over the thermal time constant ``time_constant``;
    a dead volume V_d in each chamber beyond V* +- A_p x."""

    time_constant: float = 1.0
    dead_volume: float = 0.0

    KIND = "heat_transfer"
    KEYS = (
        Key("time_constant", TIME, "thermal time constant tau of the gas against the walls "
            "(seconds in cylinders of a few cm bore)", 1.0),
        DEAD_VOLUME,
    )
    PACKED = ("time_constant", "dead_volume")
    N_STATES = 2
    STATE_NAMES = ("temperature_ratio_left", "temperature_ratio_right")
    STATE_UNITS = ("", "")
    pressure_rates = heat_transfer_pressure_rates
    derivatives = heat_transfer_temperature_rates

    def __post_init__(self) -> None:
        positive("chamber.time_constant", self.time_constant,
                 'must be a time > 0, e.g. "1 s" (a shorter one is nearer isothermal)')
        check_dead_volume(self.dead_volume)

    def initial_state(self) -> np.ndarray:
        """Both chambers start at the wall temperature: theta = 1."""
        return np.ones(2)

    def spring_terms(self, heat_capacity_ratio: float, average_pressure: float,
                     supply_pressure: float) -> tuple[float, float]:
        """(k, P_s): adiabatic, with the chambers at supply."""
        return heat_capacity_ratio, supply_pressure

    def extra_volume(self) -> float:
        """V_d, m^3."""
        return self.dead_volume

    def fastest_rate(self) -> float:
        """1/tau, 1/s."""
        return 1.0 / self.time_constant
