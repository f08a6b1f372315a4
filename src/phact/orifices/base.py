"""The orifice slot: volume flow through one metering opening of the servovalve.

Every law returns the flow as the thesis's P-Q domain carries it: a volume flow at the mean
density rho_av (eq. 3.17), m^3/s, positive from ``upstream`` to ``downstream`` (it reverses
with the pressure difference), so that the chamber law (:mod:`phact.chambers`) reads every law
alike; a compressible law's mass flow m is returned as m / rho_av. ``full_area`` is the
opening at the spool's rated travel, w z*, which a law given by a conductance scales from.
Gas entering from either port is taken at the supply temperature T*.
"""

from __future__ import annotations

from typing import ClassVar

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order

__all__ = ["ORIFICE", "OrificeLaw"]

ORIFICE = Slot(
    "orifice",
    "The law of flow through each of the servovalve's metering openings, chosen in a parameter "
    "set's `[orifice]` table; without one, the thesis's incompressible law (eq. 3.26).",
    (
        Role("volume_flow", "area, full_area, upstream, downstream, discharge_coefficient, "
             "density, temperature, gas_constant, heat_capacity_ratio, parameters", "0.0"),
    ),
    order=slot_order("orifice"),
)


class OrificeLaw(Component):
    """Base of the orifice laws."""

    SLOT: ClassVar[Slot] = ORIFICE

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's law, the only one its linear model linearizes."""
        return False
