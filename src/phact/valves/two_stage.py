"""The thesis's servovalve as built: a jet-pipe first stage moving a four-way spool leaking at null.

Section 2.2: "the servovalve is of the jet-pipe design with a first-stage torque motor and
jet-pipe preamplifier and a second-stage four-way sliding spool with mechanical force feedback".
The air to the cylinder is metered by the spool; the jet only moves it.

**First stage** (eqs. 3.6-3.9). The torque motor deflects the jet pipe; the receivers' flow
moves the spool until the feedback spring balances the motor, T dz/dt = K_s I - z with
T = r A_s / K_theta. K_theta is the receivers' flow per jet deflection, which grows with the jet's
velocity, the square root of the pilot's pressure drop: "the dynamic response of the spool is
substantially degraded as the pilot pressure drops" (Section 6.2.1). With the pilot fed from the
supply, as in the standard valve, T is the set's spool time constant at the supply the valve is
rated at, P_r, and at supply P_s

    T(P_s) = T sqrt((P_r - P_v) / (P_s - P_v)),

P_v being the pressure the jet vents into (the atmosphere). A pilot fed through a fifth port
(``pilot_rated_supply = 0``) keeps T at every supply. The ``two_stage_second_order`` kind puts a
second-order lag of a rated bandwidth and damping in place of T, its frequency scaled alike.

**Second stage**: a four-way spool whose four metering edges each leak at null. Edge j opens a
length x_j of port (supply to left and right to exhaust open as z grows, x = +z; the other two
close, x = -z), and passes air through the set's orifice law (:mod:`phact.orifices`) with the
area w a(x), where the edge's opening a(x) is

- ``clearance`` (a line-on-line spool with radial clearance c): a(x) = (x + sqrt(x^2 + 4 c^2))/2,
  which is c at null, tends to x as the edge opens and to c^2/|x| as it overlaps (the leakage
  path lengthens with the overlap, as through an annulus);
- ``underlap`` (an open-centre spool, section 6.2.1): a(x) = max(0, u + x).

With c = u = 0 both are the thesis's critically lapped valve, a(x) = max(0, x) (eq. 3.5). A
leaking valve, blocked at null, holds each chamber where the supply edge's inflow balances the
exhaust edge's outflow: with ISO 6358's law and the exhaust choked, at the r = P/P_s solving
(1 - b)^2 (1 - r^2) = (r - b)^2, 0.80 of supply for b = 0.5 (section 3.3.5.2's "approximately
80% of the supply pressure"), whatever the chamber started at.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.elements.spool import spool_acceleration, spool_rate
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.units import FREQUENCY, LENGTH, PRESSURE, RATIO
from phact.validation import non_negative, positive
from phact.valves.base import Valve, second_order_fastest_pole
from phact.valves.spool import second_order_spool_rate

__all__ = [
    "EDGE_SHAPES",
    "TwoStageSecondOrderValve",
    "TwoStageValve",
    "edge_opening",
    "pilot_speed",
]

EDGE_SHAPES = ("clearance", "underlap")
"""How a metering edge leaks at null: through a radial clearance, or an underlap."""

STANDARD_ATMOSPHERE = 101325.0
"""Pa: the default pressure the jet pipe vents into."""


@njit(error_model="numpy", cache=True, inline="always")
def edge_opening(travel: float, null_opening: float, shape: float) -> float:
    """a(x), m: one metering edge's opening per unit port width when it has opened a length
    ``travel`` x (m, negative when it overlaps), with null opening ``null_opening`` (the
    clearance c or underlap u, m); ``shape`` 0 for a clearance, 1 for an underlap."""
    if shape == 0.0:
        return 0.5 * (travel + math.sqrt(travel * travel + 4.0 * null_opening * null_opening))
    return max(0.0, null_opening + travel)


@njit(error_model="numpy", cache=True, inline="always")
def two_stage_openings(z: float, port_width: float, max_spool: float, states: tuple,
                       parameters: tuple) -> tuple:
    """(A_sL, A_Le, A_sR, A_Re), m^2: the four metering edges' areas at spool position z (m)."""
    null_opening, shape = parameters[0], parameters[1]
    opening = port_width * edge_opening(z, null_opening, shape)
    closing = port_width * edge_opening(-z, null_opening, shape)
    return (opening, closing, closing, opening)


@njit(error_model="numpy", cache=True, inline="always")
def pilot_speed(supply: float, rated_supply: float, vent: float) -> float:
    """How fast the first stage moves the spool at ``supply`` (Pa) against its rated speed:
    sqrt((P_s - P_v) / (P_r - P_v)) for a pilot fed from the supply and rated at
    ``rated_supply``, venting at ``vent``; 1 for a pilot fed separately (``rated_supply`` 0)."""
    if rated_supply <= 0.0:
        return 1.0
    return math.sqrt(max(supply - vent, 0.0) / (rated_supply - vent))


@njit(error_model="numpy", cache=True, inline="always")
def two_stage_spool_rate(
    t: float, z: float, current: float, spool_gain: float, time_constant: float,
    max_spool: float, supply: float, port_left: float, port_right: float, states: tuple,
    parameters: tuple,
) -> float:
    """dz/dt of T(P_s) dz/dt = K_s I - z (eq. 3.9), m/s; a pilot without pressure holds the
    spool where it is."""
    speed = pilot_speed(supply, parameters[2], parameters[3])
    if speed <= 0.0:
        return 0.0
    return spool_rate(z, current, spool_gain, time_constant / speed, max_spool)


@njit(error_model="numpy", cache=True, inline="always")
def second_order_two_stage_acceleration(
    t: float, z: float, current: float, spool_gain: float, time_constant: float,
    max_spool: float, supply: float, port_left: float, port_right: float, states: tuple,
    parameters: tuple,
) -> tuple:
    """(dz'/dt,) of z'' + 2 zeta omega z' + omega^2 z = omega^2 K_s I with omega the rated
    2 pi f_v times the pilot's speed, m/s^2; against a stop the velocity relaxes to rest."""
    omega = 2.0 * math.pi * parameters[4] * pilot_speed(supply, parameters[2], parameters[3])
    return (spool_acceleration(z, states[0], current, spool_gain, omega, parameters[5],
                               max_spool),)


_KEYS = (
    Key("null_opening", LENGTH, "each metering edge's opening at null: the radial clearance c "
        "(edge = \"clearance\") or the underlap u (edge = \"underlap\"); 0: critically lapped",
        0.0),
    Key("edge", None, "how an edge leaks at null: \"clearance\" (opening (x + sqrt(x^2 + "
        "4 c^2))/2) or \"underlap\" (max(0, u + x))", "clearance", choices=EDGE_SHAPES),
    Key("pilot_rated_supply", PRESSURE, "the supply the first stage's dynamics are rated at, "
        "for a pilot fed from the supply (speed ~ sqrt((P_s - P_v)/(P_r - P_v)), sec. 6.2.1); "
        "0: a pilot fed through a fifth port", 0.0),
    Key("pilot_vent_pressure", PRESSURE, "P_v, the pressure the jet pipe vents into",
        STANDARD_ATMOSPHERE),
)


@dataclass(frozen=True)
class TwoStageValve(Valve):
    """The thesis's two-stage servovalve: a jet-pipe first stage with the set's first-order lag
    T (its speed following a supply-fed pilot's pressure) and a four-way spool whose edges
    leak at null."""

    null_opening: float = 0.0
    edge: str = "clearance"
    pilot_rated_supply: float = 0.0
    pilot_vent_pressure: float = STANDARD_ATMOSPHERE

    KIND = "two_stage"
    KEYS = _KEYS
    PACKED = ("null_opening", "edge_shape", "pilot_rated_supply", "pilot_vent_pressure")
    openings = two_stage_openings
    spool_rate = two_stage_spool_rate

    def __post_init__(self) -> None:
        non_negative("valve.null_opening", self.null_opening,
                     'must be a length >= 0 (0: critically lapped), e.g. "0.0002 in"')
        if self.edge not in EDGE_SHAPES:
            raise ParameterError("valve.edge", self.edge,
                                 f"must be one of {', '.join(EDGE_SHAPES)}")
        non_negative("valve.pilot_vent_pressure", self.pilot_vent_pressure,
                     'must be an absolute pressure >= 0, e.g. "14.7 psi"')
        if self.pilot_rated_supply != 0.0 and self.pilot_rated_supply <= (
                self.pilot_vent_pressure):
            raise ParameterError(
                "valve.pilot_rated_supply", self.pilot_rated_supply,
                "must be an absolute pressure above the pilot's vent pressure (e.g. \"125 "
                "psi\"), or 0 for a pilot fed through a fifth port")

    @property
    def edge_shape(self) -> float:
        """The edge shape's code in the kernels: 0 for a clearance, 1 for an underlap."""
        return float(EDGE_SHAPES.index(self.edge))

    def speed(self, supply_pressure: float) -> float:
        """The first stage's speed at ``supply_pressure`` (Pa) over its rated speed."""
        return plain_python(pilot_speed)(supply_pressure, self.pilot_rated_supply,
                                         self.pilot_vent_pressure)

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """1/T(P_s), 1/s: the rated lag T, faster or slower with a supply-fed pilot."""
        return max(self.speed(supply_pressure), 1e-12) / spool_time_constant


@dataclass(frozen=True)
class TwoStageSecondOrderValve(TwoStageValve):
    """The two-stage servovalve with a second-order first stage of natural frequency
    ``bandwidth`` (Hz) and damping ratio ``damping_ratio`` at its rated pilot pressure, as a
    valve's data sheet gives them; the set's spool time constant is not used."""

    bandwidth: float = 20.0
    damping_ratio: float = 0.7

    KIND = "two_stage_second_order"
    KEYS = (
        *_KEYS,
        Key("bandwidth", FREQUENCY, "natural frequency f_v of the first stage and spool at the "
            "rated pilot pressure", 20.0),
        Key("damping_ratio", RATIO, "damping ratio zeta of the first stage and spool", 0.7),
    )
    PACKED = (*TwoStageValve.PACKED, "bandwidth", "damping_ratio")
    N_STATES = 1
    STATE_NAMES = ("spool_velocity",)
    STATE_UNITS = ("m/s",)
    spool_rate = second_order_spool_rate  # dz/dt is the velocity state, as the spool's
    derivatives = second_order_two_stage_acceleration

    def __post_init__(self) -> None:
        super().__post_init__()
        positive("valve.bandwidth", self.bandwidth, 'must be a frequency > 0, e.g. "20 Hz"')
        positive("valve.damping_ratio", self.damping_ratio, "must be a number > 0, e.g. 0.7")

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """The spool's fastest pole, omega (zeta + sqrt(zeta^2 - 1)) past critical damping,
        1/s, with omega scaled by the pilot's speed."""
        omega = 2.0 * math.pi * self.bandwidth * max(self.speed(supply_pressure), 1e-12)
        return second_order_fastest_pole(omega, self.damping_ratio)
