"""The supply slot: the pressure at the servovalve's supply port, and how it answers the flow.

A supply gives the pressure the valve's supply openings draw from (the set's P_s for an ideal
source), and the rates of any states of its own, from the volume flow the valve draws (both
supply openings, at the mean density rho_av, as the orifice laws give it).
"""

from __future__ import annotations

from typing import ClassVar

from numba import njit

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order

__all__ = ["SUPPLY", "Supply"]

SUPPLY = Slot(
    "supply",
    "The air supply at the servovalve's supply port, chosen in a parameter set's `[supply]` "
    "table; without one (`ideal`), the set's supply pressure whatever the flow, the thesis's "
    "pressure source (section 3.2.1.1).",
    (
        Role("pressure", "supply, states, parameters", "supply"),
        Role("derivatives", "supply, supply_flow, atmospheric, discharge_coefficient, "
             "full_area, density, heat_capacity_ratio, gas_constant, temperature, states, "
             "parameters", "()", rates=True),
    ),
    order=slot_order("supply"),
)


@njit(error_model="numpy", cache=True, inline="always")
def source_pressure(supply, states, parameters):
    """An ideal source: the set's supply pressure P_s, Pa."""
    return supply


class Supply(Component):
    """Base of the supplies."""

    SLOT: ClassVar[Slot] = SUPPLY
    pressure = source_pressure
    derivatives = None

    def fastest_rate(self, supply_pressure: float, atmospheric_pressure: float,
                     discharge_coefficient: float, full_area: float, density: float,
                     heat_capacity_ratio: float, gas_constant: float,
                     temperature: float) -> float:
        """The fastest rate of its states, 1/s, with the set's P_s, P_atm, C_d, the valve's
        full opening w z_max (m^2), rho_av, k, R and T* (0: it has none)."""
        return 0.0

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's (an ideal source)."""
        return False
