"""A chamber of ideal gas with a polytropic exponent, at its own pressure, with dead volume.

Mass and energy balance for a chamber of volume V = V* + V_d +- A_p x whose gas changes
polytropically (P rho^-n constant between heat transfer's limits: n = 1 isothermal, n = k
adiabatic) and whose inflow arrives at the supply temperature T* (Richer and Hurmuzlu's form):

    dP/dt = (n / V) (R T* m_in - P dV/dt),   m_in = rho_av (Q - leakage),

with the valve's and the leakage's volume flows at rho_av turned back into mass flows. Unlike
the thesis's k P_av (Q - dV/dt) it uses the chamber's own pressure for the compression term
and R T* for the inflow's (with the thesis's numbers the inflow term is 1/0.79 larger,
the factor docs/thesis-errata.md item 42 discusses).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.chambers.base import ChamberLaw
from phact.components import Key
from phact.units import RATIO, QuantityKind
from phact.validation import non_negative, within

__all__ = ["DEAD_VOLUME", "PolytropicChamber", "check_dead_volume"]

VOLUME = QuantityKind("[length]**3", 'a volume such as "0.5 in**3"')
DEAD_VOLUME = Key("dead_volume", VOLUME, "volume each chamber has beyond V* +- A_p x (ports, "
                  "lines)", 0.0)
"""The key of the dead volume V_d of the chamber laws at their own pressure (this one and
``phact.chambers.heat_transfer``)."""


def check_dead_volume(dead_volume: float) -> None:
    """Raise ParameterError (``chamber.dead_volume``) unless V_d (m^3) is >= 0."""
    non_negative("chamber.dead_volume", dead_volume, 'must be a volume >= 0, e.g. "0.5 in**3"')


@njit(error_model="numpy", cache=True, inline="always")
def polytropic_rates(
    x: float, v: float, pressure_left: float, pressure_right: float, inflow_left: float,
    inflow_right: float, leak: float, piston_area: float, centre_volume: float,
    heat_capacity_ratio: float, average_pressure: float, density: float, gas_constant: float,
    temperature: float, states: tuple, parameters: tuple,
) -> tuple:
    """(dP_L/dt, dP_R/dt) of the polytropic chambers, Pa/s."""
    exponent, dead_volume = parameters
    volume_left = centre_volume + dead_volume + piston_area * x
    volume_right = centre_volume + dead_volume - piston_area * x
    enthalpy = gas_constant * temperature * density
    swept = piston_area * v
    return (
        exponent / volume_left * (enthalpy * (inflow_left - leak) - pressure_left * swept),
        exponent / volume_right * (enthalpy * (inflow_right + leak) + pressure_right * swept),
    )


@dataclass(frozen=True)
class PolytropicChamber(ChamberLaw):
    """dP/dt = (n/V)(R T* m_in - P dV/dt): ideal gas at the chamber's own pressure, polytropic
    exponent n between isothermal (1) and adiabatic (k), and a dead volume V_d in each
    chamber beyond V* +- A_p x."""

    exponent: float = 1.4
    dead_volume: float = 0.0

    KIND = "polytropic"
    KEYS = (
        Key("exponent", RATIO, "polytropic exponent n: 1 isothermal, k adiabatic (1.4 air)",
            1.4),
        DEAD_VOLUME,
    )
    PACKED = ("exponent", "dead_volume")
    pressure_rates = polytropic_rates

    def __post_init__(self) -> None:
        within("chamber.exponent", self.exponent, 1.0, 5.0 / 3.0,
               "must lie between 1 (isothermal) and the gas's k (1.4 for air, 5/3 at most)")
        check_dead_volume(self.dead_volume)

    def spring_terms(self, heat_capacity_ratio: float, average_pressure: float,
                     supply_pressure: float) -> tuple[float, float]:
        """(n, P_s): the stiffest spring, with the chambers at supply."""
        return self.exponent, supply_pressure

    def extra_volume(self) -> float:
        """V_d, m^3."""
        return self.dead_volume
