"""Flow through a pneumatic component as ISO 6358 rates it: sonic conductance and critical ratio.

m = C rho_0 P_u sqrt(T_0 / T) phi(r),  r = P_d / P_u,  phi = 1 for r <= b (choked), else
phi = (1 - ((r - b) / (1 - b))^2)^m (m = 0.5 in ISO 6358:1989), with the reference state of
ISO 8778 (rho_0 = 1.185 kg/m^3, T_0 = 293.15 K). C is the conductance at the rated opening
w z*; a smaller opening A has C A / (w z*). The gas enters at the supply temperature T*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.orifices.base import OrificeLaw
from phact.units import RATIO, QuantityKind
from phact.validation import positive, within

__all__ = ["REFERENCE_DENSITY", "REFERENCE_TEMPERATURE", "Iso6358Orifice"]

REFERENCE_DENSITY = 1.185
"""rho_0 of ISO 8778's standard reference atmosphere, kg/m^3."""
REFERENCE_TEMPERATURE = 293.15
"""T_0 of ISO 8778, K."""

SONIC_CONDUCTANCE = QuantityKind(
    "[length]**3/[time]/[pressure]", 'a sonic conductance such as "1 dm**3/(s*bar)"'
)


@njit(error_model="numpy", cache=True, inline="always")
def iso6358_mass_flow(
    conductance: float, upstream: float, downstream: float, temperature: float,
    critical_ratio: float, subsonic_index: float,
) -> float:
    """Mass flow from ``upstream`` to ``downstream`` (Pa, upstream >= downstream), kg/s."""
    ratio = downstream / upstream
    choked = conductance * REFERENCE_DENSITY * upstream * math.sqrt(
        REFERENCE_TEMPERATURE / temperature
    )
    if ratio <= critical_ratio:
        return choked
    share = (ratio - critical_ratio) / (1.0 - critical_ratio)
    return choked * (1.0 - share * share) ** subsonic_index


@njit(error_model="numpy", cache=True, inline="always")
def iso6358_flow(
    area: float, full_area: float, upstream: float, downstream: float,
    discharge_coefficient: float, density: float, temperature: float, gas_constant: float,
    heat_capacity_ratio: float, parameters: tuple,
) -> float:
    """The rated component's mass flow as a volume flow at rho_av, signed, m^3/s."""
    if area <= 0.0 or upstream == downstream:
        return 0.0
    conductance_at_full, critical_ratio, subsonic_index = parameters
    conductance = conductance_at_full * area / full_area
    if upstream > downstream:
        return iso6358_mass_flow(conductance, upstream, downstream, temperature,
                                 critical_ratio, subsonic_index) / density
    return -iso6358_mass_flow(conductance, downstream, upstream, temperature,
                              critical_ratio, subsonic_index) / density


@dataclass(frozen=True)
class Iso6358Orifice(OrificeLaw):
    """ISO 6358 flow: the sonic conductance C of each metering opening at the rated spool
    travel, its critical pressure ratio b and subsonic index m."""

    sonic_conductance: float
    critical_pressure_ratio: float = 0.528
    subsonic_index: float = 0.5

    KIND = "iso6358"
    KEYS = (
        Key("sonic_conductance", SONIC_CONDUCTANCE, "C of one metering opening at the rated "
            "spool travel (ISO 6358)"),
        Key("critical_pressure_ratio", RATIO, "b: the pressure ratio below which the flow is "
            "choked (0.528: an ideal nozzle's)", 0.528),
        Key("subsonic_index", RATIO, "m of the subsonic branch (0.5: ISO 6358:1989)", 0.5),
    )
    PACKED = ("sonic_conductance", "critical_pressure_ratio", "subsonic_index")

    def __post_init__(self) -> None:
        positive("orifice.sonic_conductance", self.sonic_conductance,
                 'must be a conductance > 0, e.g. "1 dm**3/(s*bar)"')
        within("orifice.critical_pressure_ratio", self.critical_pressure_ratio, 0.0, 1.0,
               "must lie in [0, 1), e.g. 0.3", include_high=False)
        positive("orifice.subsonic_index", self.subsonic_index, "must be > 0, e.g. 0.5")

    volume_flow = iso6358_flow
