"""The thesis's orifice law: incompressible flow at the mean density (eqs. 3.17, 3.26)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.elements.orifice import orifice_volume_flow
from phact.orifices.base import OrificeLaw

__all__ = ["IncompressibleOrifice"]


@njit(error_model="numpy", cache=True, inline="always")
def incompressible_flow(
    area: float, full_area: float, upstream: float, downstream: float,
    discharge_coefficient: float, density: float, temperature: float, gas_constant: float,
    heat_capacity_ratio: float, parameters: tuple,
) -> float:
    """Q = C_d A sqrt(2 |P_u - P_d| / rho_av), signed, m^3/s (eq. 3.26)."""
    return orifice_volume_flow(discharge_coefficient, area, density, upstream, downstream)


@dataclass(frozen=True)
class IncompressibleOrifice(OrificeLaw):
    """Q = C_d A sqrt(2 dP / rho_av): the thesis's law (eq. 3.26), with the set's C_d and
    mean density rho_av; it never chokes."""

    KIND = "incompressible"
    volume_flow = incompressible_flow

    @property
    def is_thesis(self) -> bool:
        """The thesis's law."""
        return True
