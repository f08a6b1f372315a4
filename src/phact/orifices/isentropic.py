"""Compressible flow through a nozzle: the isentropic law, choked at the critical ratio.

m = C_d A P_u sqrt(2 k / ((k - 1) R T) (r^(2/k) - r^((k+1)/k))),  r = max(P_d / P_u, r*),
r* = (2 / (k + 1))^(k / (k - 1)) (0.528 for air): below r* the throat is sonic and the flow no
longer grows as the downstream pressure falls. The gas enters at the supply temperature T*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.orifices.base import OrificeLaw

__all__ = ["IsentropicNozzle", "critical_pressure_ratio"]


@njit(error_model="numpy", cache=True, inline="always")
def critical_pressure_ratio(heat_capacity_ratio: float) -> float:
    """r* = (2 / (k + 1))^(k / (k - 1)): the pressure ratio at which a nozzle chokes."""
    k = heat_capacity_ratio
    return (2.0 / (k + 1.0)) ** (k / (k - 1.0))


@njit(error_model="numpy", cache=True, inline="always")
def isentropic_mass_flow(
    discharge_coefficient: float, area: float, upstream: float, downstream: float,
    temperature: float, gas_constant: float, heat_capacity_ratio: float,
) -> float:
    """Mass flow from ``upstream`` to ``downstream`` (Pa, upstream >= downstream), kg/s."""
    k = heat_capacity_ratio
    ratio = max(downstream / upstream, critical_pressure_ratio(k))
    expansion = ratio ** (2.0 / k) - ratio ** ((k + 1.0) / k)
    return discharge_coefficient * area * upstream * math.sqrt(
        2.0 * k / ((k - 1.0) * gas_constant * temperature) * expansion
    )


@njit(error_model="numpy", cache=True, inline="always")
def isentropic_flow(
    area: float, full_area: float, upstream: float, downstream: float,
    discharge_coefficient: float, density: float, temperature: float, gas_constant: float,
    heat_capacity_ratio: float, parameters: tuple,
) -> float:
    """The nozzle's mass flow as a volume flow at rho_av, signed, m^3/s."""
    if area <= 0.0 or upstream == downstream:
        return 0.0
    if upstream > downstream:
        return isentropic_mass_flow(discharge_coefficient, area, upstream, downstream,
                                    temperature, gas_constant, heat_capacity_ratio) / density
    return -isentropic_mass_flow(discharge_coefficient, area, downstream, upstream,
                                 temperature, gas_constant, heat_capacity_ratio) / density


@dataclass(frozen=True)
class IsentropicNozzle(OrificeLaw):
    """Isentropic compressible flow with choking at r* = (2/(k+1))^(k/(k-1)), with the set's
    C_d, k, R and supply temperature."""

    KIND = "isentropic"
    volume_flow = isentropic_flow
