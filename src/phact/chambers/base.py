"""The chamber slot: both chambers' pressure rates from their flows and the ram's motion.

A law receives the ram position x and velocity v, both chamber pressures, the valve's net
inflows to each chamber Q_L and Q_R and the leakage past the piston (left to right), all
volume flows at the mean density rho_av (:mod:`phact.orifices`), and the actuator's piston
area, centre volume, k, P_av, rho_av, R and supply temperature, and returns (dP_L/dt, dP_R/dt).
"""

from __future__ import annotations

from typing import ClassVar

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order

__all__ = ["CHAMBER", "ChamberLaw"]

CHAMBER = Slot(
    "chamber",
    "The law of the air chambers' pressures, chosen in a parameter set's `[chamber]` table; "
    "without one, the thesis's compliance V/(k P_av) at the mean pressure (eqs. 3.16, 3.20).",
    (
        Role("pressure_rates", "x, v, pressure_left, pressure_right, inflow_left, inflow_right, "
             "leak, piston_area, centre_volume, heat_capacity_ratio, average_pressure, density, "
             "gas_constant, temperature, states, parameters", "(0.0, 0.0)"),
        Role("derivatives", "x, v, pressure_left, pressure_right, inflow_left, inflow_right, "
             "leak, piston_area, centre_volume, heat_capacity_ratio, average_pressure, density, "
             "gas_constant, temperature, states, parameters", "()", rates=True),
    ),
    order=slot_order("chamber"),
)


class ChamberLaw(Component):
    """Base of the chamber laws."""

    SLOT: ClassVar[Slot] = CHAMBER
    derivatives = None

    def spring_terms(self, heat_capacity_ratio: float, average_pressure: float,
                     supply_pressure: float) -> tuple[float, float]:
        """(n, P) of the stiffest air spring n P A_p^2 (1/V_L + 1/V_R) this law makes: what
        the default integration step must resolve (the thesis's k and P_av)."""
        return heat_capacity_ratio, average_pressure

    def fastest_rate(self) -> float:
        """The fastest rate of the law's own states, 1/s (0: it has none)."""
        return 0.0

    def extra_volume(self) -> float:
        """Volume each chamber has beyond V* +- A_p x (ports, lines), m^3."""
        return 0.0

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's law, the only one its linear model describes."""
        return False
