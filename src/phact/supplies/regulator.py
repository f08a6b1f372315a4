"""A pressure regulator whose output droops with the flow, feeding the valve through a volume.

Section 3.2.1.1: "the pressure regulator, located immediately upstream of the servovalve,
tends to lose output pressure at high flowrates". The regulator is set to the set's supply
pressure P_s and, at a steady flow m, delivers P_s - R_reg m (a linear droop: R_reg =
droop / rated flow, from its flow characteristic). Between it and the valve's supply port lies
a volume V_r (its outlet, the hose, the manifold), filled at the gas's k: the pressure there,
P_v = P_s - delta, is what the valve draws on,

    d delta / dt = (k R T* / V_r) (m_valve - delta / R_reg),    m_valve = rho_av Q_supply,

a first-order lag of time constant tau = R_reg V_r / (k R T*) towards the steady droop
R_reg m_valve. The rated flow is the valve's own unless given: one opening wide open from
supply to exhaust, rho_av C_d w z_max sqrt(2 (P_s - P_atm) / rho_av).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.elements.orifice import rated_mass_flow
from phact.kernel_cache import plain_python
from phact.supplies.base import Supply
from phact.units import QuantityKind
from phact.validation import non_negative, positive

__all__ = ["MASS_FLOW", "PRESSURE_DROP", "VOLUME", "Regulator"]

VOLUME = QuantityKind("[length]**3", 'a volume such as "20 cm**3"')
PRESSURE_DROP = QuantityKind("[pressure]", 'a pressure drop such as "5 psi"')
MASS_FLOW = QuantityKind("[mass]/[time]", 'a mass flow such as "5 g/s"')


@njit(error_model="numpy", cache=True, inline="always")
def regulated_pressure(supply, states, parameters):
    """P_v = P_s - delta, Pa: the pressure at the valve's supply port."""
    return supply - states[0]


@njit(error_model="numpy", cache=True, inline="always")
def droop_rate(supply, supply_flow, atmospheric, discharge_coefficient, full_area, density,
               heat_capacity_ratio, gas_constant, temperature, states, parameters):
    """(d delta/dt,), Pa/s: the volume V_r filled by the regulator and drained by the valve."""
    droop, volume, rated_flow = parameters
    if rated_flow <= 0.0:
        rated_flow = rated_mass_flow(discharge_coefficient, full_area, density, supply,
                                     atmospheric)
    resistance = droop / rated_flow
    rate = heat_capacity_ratio * gas_constant * temperature / volume
    return (rate * (density * supply_flow - states[0] / resistance),)


@dataclass(frozen=True)
class Regulator(Supply):
    """A regulator set to the supply pressure P_s whose output falls by `droop` at the
    `rated_flow` (linearly with the flow), feeding the valve through a volume V_r: a lag
    towards the steady droop. State: `supply_droop` (Pa), P_s less the pressure at the valve's
    supply port."""

    droop: float
    volume: float
    rated_flow: float = 0.0

    KIND = "regulator"
    KEYS = (
        Key("droop", PRESSURE_DROP,
            "the fall of the regulator's output pressure at the rated flow"),
        Key("volume", VOLUME, "volume V_r between the regulator and the valve's supply port "
            "(its outlet, the hose, the manifold)"),
        Key("rated_flow", MASS_FLOW, "the mass flow at which the output has fallen by droop; "
            "0: the valve's rated flow, one opening wide open from supply to exhaust, "
            "C_d w z_max sqrt(2 rho_av (P_s - P_atm))", 0.0),
    )
    PACKED = ("droop", "volume", "rated_flow")
    N_STATES = 1
    STATE_NAMES = ("supply_droop",)
    STATE_UNITS = ("Pa",)
    pressure = regulated_pressure
    derivatives = droop_rate

    def __post_init__(self) -> None:
        positive("supply.droop", self.droop,
                 'must be a pressure drop > 0, e.g. "5 psi" (no droop: kind = "ideal")')
        positive("supply.volume", self.volume, 'must be a volume > 0, e.g. "20 cm**3"')
        non_negative("supply.rated_flow", self.rated_flow,
                     'must be a mass flow > 0, e.g. "5 g/s", or 0 for the valve\'s rated flow')

    def resistance(self, supply_pressure: float, atmospheric_pressure: float,
                   discharge_coefficient: float, full_area: float, density: float) -> float:
        """R_reg = droop / rated flow, Pa s/kg."""
        rated = self.rated_flow or plain_python(rated_mass_flow)(
            discharge_coefficient, full_area, density, supply_pressure, atmospheric_pressure
        )
        return self.droop / rated

    def fastest_rate(self, supply_pressure: float, atmospheric_pressure: float,
                     discharge_coefficient: float, full_area: float, density: float,
                     heat_capacity_ratio: float, gas_constant: float,
                     temperature: float) -> float:
        """1 / tau = k R T* / (R_reg V_r), 1/s."""
        resistance = self.resistance(supply_pressure, atmospheric_pressure,
                                     discharge_coefficient, full_area, density)
        return heat_capacity_ratio * gas_constant * temperature / (resistance * self.volume)
