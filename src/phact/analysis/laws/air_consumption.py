"""Air drawn from the supply in the units it is bought in: normal litres, SCFM, air power.

A mass flow of air [kg/s] is quoted by compressor and valve makers as a volume flow at a
reference state: normal litres per minute (NL/min, DIN 1343: 101.325 kPa and 0 degC) in SI
catalogues, standard cubic feet per minute (SCFM: 14.696 psia and 60 degF, the thesis's
unit in Section 6.2.1) in American ones. Both are the mass flow over the ideal-gas density
at that state, rho = P/(R T), with the set's gas constant R.

What that air costs is its *air power*, the isothermal work of compressing it from the
atmosphere to the supply, P_air = m' R T ln(P_s/P_atm) (the measure of compressed-air energy
of Cai and Kagawa, "Energy consumption assessment of pneumatic systems", ISO 6358's flow
rate taken at supply temperature T): the least power a compressor at T needs to deliver
that flow at that pressure.
"""

from __future__ import annotations

import math

from phact.units import convert
from phact.validation import non_negative, positive

__all__ = [
    "NORMAL_PRESSURE",
    "NORMAL_TEMPERATURE",
    "STANDARD_PRESSURE",
    "STANDARD_TEMPERATURE",
    "air_power",
    "normal_litres_per_minute",
    "standard_cubic_feet_per_minute",
]

NORMAL_PRESSURE = 101325.0
"""Pa: the normal state of DIN 1343 (NL, normal litres)."""

NORMAL_TEMPERATURE = 273.15
"""K: 0 degC, the normal state of DIN 1343."""

STANDARD_PRESSURE = convert(14.696, "psi", "Pa")
"""Pa: 14.696 psia, the standard state of SCFM."""

STANDARD_TEMPERATURE = convert(60.0, "degF", "K")
"""K: 60 degF (519.67 degR), the standard state of SCFM."""


def _volume_flow(mass_flow: float, gas_constant: float, pressure: float,
                 temperature: float) -> float:
    """m^3/s of ``mass_flow`` kg/s at (``pressure`` Pa, ``temperature`` K): m' R T/P."""
    non_negative("mass_flow", mass_flow, "must be a mass flow >= 0 in kg/s")
    positive("gas_constant", gas_constant, "must be a gas constant > 0 in J/(kg K)")
    return mass_flow * gas_constant * temperature / pressure


def normal_litres_per_minute(mass_flow: float, gas_constant: float) -> float:
    """``mass_flow`` kg/s as normal litres per minute (DIN 1343: 101.325 kPa, 0 degC), NL/min."""
    return 60e3 * _volume_flow(mass_flow, gas_constant, NORMAL_PRESSURE, NORMAL_TEMPERATURE)


def standard_cubic_feet_per_minute(mass_flow: float, gas_constant: float) -> float:
    """``mass_flow`` kg/s as standard cubic feet per minute (14.696 psia, 60 degF), SCFM."""
    cubic_metres = _volume_flow(mass_flow, gas_constant, STANDARD_PRESSURE,
                                STANDARD_TEMPERATURE)
    return 60.0 * convert(cubic_metres, "m**3", "ft**3")


def air_power(mass_flow: float, supply_pressure: float, atmospheric_pressure: float,
              gas_constant: float, temperature: float) -> float:
    """W: m' R T ln(P_s/P_atm), the isothermal work per second of compressing ``mass_flow``
    kg/s at ``temperature`` K from ``atmospheric_pressure`` to ``supply_pressure`` (Pa,
    absolute)."""
    non_negative("mass_flow", mass_flow, "must be a mass flow >= 0 in kg/s")
    positive("supply_pressure", supply_pressure, "must be an absolute pressure > 0 in Pa")
    positive("atmospheric_pressure", atmospheric_pressure,
             "must be an absolute pressure > 0 in Pa")
    return mass_flow * gas_constant * temperature * math.log(
        supply_pressure / atmospheric_pressure)
