"""The thesis's chamber law: the compliance V/(k P_av) at a fixed mean pressure (eq. 3.20)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.chambers.base import ChamberLaw
from phact.elements.chamber import chamber_volumes, pressure_rate

__all__ = ["MeanPressureChamber"]


@njit(error_model="numpy", cache=True, inline="always")
def mean_pressure_rates(
    x: float, v: float, pressure_left: float, pressure_right: float, inflow_left: float,
    inflow_right: float, leak: float, piston_area: float, centre_volume: float,
    heat_capacity_ratio: float, average_pressure: float, density: float, gas_constant: float,
    temperature: float, states: tuple, parameters: tuple,
) -> tuple:
    """dP/dt = k P_av (Q - dV/dt - leakage) / V for each chamber, Pa/s (eqs. 3.20-3.21)."""
    volume_left, volume_right = chamber_volumes(centre_volume, piston_area, x)
    swept = piston_area * v
    return (
        pressure_rate(volume_left, heat_capacity_ratio, average_pressure,
                      inflow_left - swept - leak),
        pressure_rate(volume_right, heat_capacity_ratio, average_pressure,
                      inflow_right + swept + leak),
    )


@dataclass(frozen=True)
class MeanPressureChamber(ChamberLaw):
    """dP/dt = k P_av (Q - A_p v) / V: the thesis's law, whose compliance V/(k P_av) holds at
    the set's mean pressure P_av whatever the chamber's own pressure."""

    KIND = "mean_pressure"
    pressure_rates = mean_pressure_rates

    @property
    def is_thesis(self) -> bool:
        """The thesis's law."""
        return True
