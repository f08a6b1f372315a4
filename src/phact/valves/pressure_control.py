"""A pressure-control servovalve: a flow valve whose spool is fed back the load pressure (6.2.1).

Section 6.2.1: "a pressure control servovalve is a flow control valve with a physical (i.e.
non-electronic) pressure feedback loop to regulate the pressure difference between the two
output ports proportional to an input (usually a current in the coils of a torque motor)".
Here the spool of the thesis's four-way valve (critically lapped or underlapped, eq. 3.5)
follows the current less the load pressure its feedback sees at the valve's ports:

    T dz/dt = K_s (I - (P_Lv - P_Rv) / G_p) - z        (eq. 3.22 with the pressure feedback)

so that with its ports blocked the spool comes to rest at null where P_Lv - P_Rv = G_p I: the
current sets the load pressure, with the pressure gain G_p (Pa/A), instead of the load flow.
A moving ram needs flow, which needs spool opening, which needs a pressure error: the valve
itself then looks like an effort source with a flow-dependent droop (the "effort source"
6.4.1-6 asks for).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.elements.spool import spool_rate
from phact.units import LENGTH, PRESSURE, QuantityKind
from phact.validation import positive
from phact.valves.base import Valve, check_spool_options, pilot_fed_lag_rate, pilot_scale
from phact.valves.spool import spool_openings

__all__ = ["PRESSURE_GAIN", "PressureControlValve"]

PRESSURE_GAIN = QuantityKind("[pressure]/[current]", 'a pressure gain such as "10 psi/mA"')


@njit(error_model="numpy", cache=True, inline="always")
def pressure_feedback_spool_rate(
    t: float, z: float, current: float, spool_gain: float, time_constant: float,
    max_spool: float, supply: float, port_left: float, port_right: float, states: tuple,
    parameters: tuple,
) -> float:
    """dz/dt of T dz/dt = K_s (I - (P_Lv - P_Rv)/G_p) - z, m/s; T shortened by the pilot."""
    _underlap, pilot_pressure, pressure_gain = parameters
    error_current = current - (port_left - port_right) / pressure_gain
    speed = pilot_scale(supply, pilot_pressure)
    return spool_rate(z, error_current, spool_gain, time_constant / speed, max_spool)


@dataclass(frozen=True)
class PressureControlValve(Valve):
    """A four-way spool valve with its load pressure fed back to the spool: with the ports
    blocked, P_L - P_R = ``pressure_gain`` x I (Pa/A). The spool keeps the set's first-order
    lag T; the valve may be underlapped and its pilot fed from the supply, as ``spool``."""

    pressure_gain: float
    underlap: float = 0.0
    pilot_pressure: float = 0.0

    KIND = "pressure_control"
    KEYS = (
        Key("pressure_gain", PRESSURE_GAIN, "G_p, the load pressure P_L - P_R per current with "
            "the ports blocked (e.g. the supply's gauge pressure over the rated current)"),
        Key("underlap", LENGTH, "each metering edge's opening at null; 0: critically lapped",
            0.0),
        Key("pilot_pressure", PRESSURE, "the supply the spool's dynamics are rated at, when "
            "the pilot is fed from the supply; 0: a pilot fed separately", 0.0),
    )
    PACKED = ("underlap", "pilot_pressure", "pressure_gain")
    openings = spool_openings
    spool_rate = pressure_feedback_spool_rate

    def __post_init__(self) -> None:
        positive("valve.pressure_gain", self.pressure_gain,
                 'must be a pressure per current > 0, e.g. "10 psi/mA"')
        check_spool_options(self.underlap, self.pilot_pressure)

    @classmethod
    def rated(cls, supply_pressure: float, atmospheric_pressure: float, rated_current: float,
              **options: float) -> PressureControlValve:
        """The valve whose rated current I* sets the whole supply's gauge pressure across the
        load: G_p = (P_s - P_atm) / I*."""
        positive("rated_current", rated_current, "must be a current > 0 A")
        return cls((supply_pressure - atmospheric_pressure) / rated_current, **options)

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """1/T, faster with a supply-fed pilot above its rated supply, 1/s (the pressure
        feedback's own loop is as fast as the chambers', which the air spring resolves)."""
        return pilot_fed_lag_rate(spool_time_constant, supply_pressure, self.pilot_pressure)
