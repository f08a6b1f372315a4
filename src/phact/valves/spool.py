"""Four-way spool valves: critically lapped or underlapped, with a first- or second-order spool.

The openings (eq. 3.5 with an underlap u): supply to left w max(0, u + z), left to exhaust
w max(0, u - z), supply to right w max(0, u - z), right to exhaust w max(0, u + z). With u = 0
(the thesis) one pair opens at a time and nothing flows at null; with u > 0 all four ports are
open at null, so the valve passes a null flow and its flow gain near null is that of both
metering edges (an open-centre valve, section 6.2.1).

The spool: the thesis's first-order lag T dz/dt = K_s I - z (eq. 3.22), or a second-order
spool z'' + 2 zeta omega_v z' + omega_v^2 z = omega_v^2 K_s I (a valve's published bandwidth
and damping); either stops at +-z_max. With a pilot fed from the supply, its speed scales as
sqrt(P_s / P_pilot) (section 6.2.1: the valve's dynamics degrade at low supply).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.elements.spool import against_stop, spool_acceleration, spool_rate
from phact.kernel_cache import plain_python
from phact.units import FREQUENCY, LENGTH, PRESSURE, RATIO
from phact.validation import positive
from phact.valves.base import (
    Valve,
    check_spool_options,
    pilot_fed_lag_rate,
    pilot_scale,
    second_order_fastest_pole,
)

__all__ = ["SecondOrderSpoolValve", "SpoolValve"]


@njit(error_model="numpy", cache=True, inline="always")
def spool_openings(z: float, port_width: float, max_spool: float, states: tuple,
                   parameters: tuple) -> tuple:
    """(A_sL, A_Le, A_sR, A_Re), m^2: the four metering openings at spool position z (m)."""
    underlap = parameters[0]
    return (
        port_width * max(0.0, underlap + z),
        port_width * max(0.0, underlap - z),
        port_width * max(0.0, underlap - z),
        port_width * max(0.0, underlap + z),
    )


@njit(error_model="numpy", cache=True, inline="always")
def first_order_spool_rate(
    t: float, z: float, current: float, spool_gain: float, time_constant: float,
    max_spool: float, supply: float, port_left: float, port_right: float, states: tuple,
    parameters: tuple,
) -> float:
    """dz/dt of T dz/dt = K_s I - z (eq. 3.22), m/s; T shortened by the pilot's speed."""
    speed = pilot_scale(supply, parameters[1])
    return spool_rate(z, current, spool_gain, time_constant / speed, max_spool)


@njit(error_model="numpy", cache=True, inline="always")
def second_order_spool_rate(
    t: float, z: float, current: float, spool_gain: float, time_constant: float,
    max_spool: float, supply: float, port_left: float, port_right: float, states: tuple,
    parameters: tuple,
) -> float:
    """dz/dt of the second-order spool: its velocity state, m/s (zero against a stop)."""
    velocity = states[0]
    return 0.0 if against_stop(z, velocity, max_spool) else velocity


@njit(error_model="numpy", cache=True, inline="always")
def second_order_spool_acceleration(
    t: float, z: float, current: float, spool_gain: float, time_constant: float,
    max_spool: float, supply: float, port_left: float, port_right: float, states: tuple,
    parameters: tuple,
) -> tuple:
    """(dz'/dt,) of z'' + 2 zeta omega z' + omega^2 z = omega^2 K_s I, m/s^2; against a stop
    the spool's velocity relaxes to rest at the valve's own rate."""
    omega = 2.0 * math.pi * parameters[2] * pilot_scale(supply, parameters[1])
    return (spool_acceleration(z, states[0], current, spool_gain, omega, parameters[3],
                               max_spool),)


_UNDERLAP = Key("underlap", LENGTH, "each metering edge's opening at null (an open-centre "
                "valve); 0: critically lapped, the thesis's valve", 0.0)
_PILOT = Key("pilot_pressure", PRESSURE, "the supply the spool's dynamics are rated at, when "
             "the pilot stage is fed from the supply (its speed scales as sqrt(P_s / P_pilot)); "
             "0: a pilot fed separately", 0.0)


@dataclass(frozen=True)
class SpoolValve(Valve):
    """A four-way spool valve with the thesis's first-order spool lag T (the set's
    spool_time_constant): critically lapped (the thesis) or underlapped."""

    underlap: float = 0.0
    pilot_pressure: float = 0.0

    KIND = "spool"
    KEYS = (_UNDERLAP, _PILOT)
    PACKED = ("underlap", "pilot_pressure")
    openings = spool_openings
    spool_rate = first_order_spool_rate

    def __post_init__(self) -> None:
        check_spool_options(self.underlap, self.pilot_pressure)

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """1/T, faster with a supply-fed pilot above its rated supply, 1/s."""
        return pilot_fed_lag_rate(spool_time_constant, supply_pressure, self.pilot_pressure)

    @property
    def is_thesis(self) -> bool:
        """Critically lapped, its pilot not fed from the supply: the thesis's valve."""
        return self.underlap == 0.0 and self.pilot_pressure == 0.0


@dataclass(frozen=True)
class SecondOrderSpoolValve(Valve):
    """A four-way spool valve whose spool is a second-order system of natural frequency
    ``bandwidth`` (Hz) and damping ratio ``damping_ratio``, as valve data sheets give it;
    critically lapped or underlapped. The set's spool_time_constant is not used."""

    bandwidth: float = 100.0
    damping_ratio: float = 0.7
    underlap: float = 0.0
    pilot_pressure: float = 0.0

    KIND = "spool_second_order"
    KEYS = (
        Key("bandwidth", FREQUENCY, "natural frequency f_v of the spool, omega_v = 2 pi f_v",
            100.0),
        Key("damping_ratio", RATIO, "damping ratio zeta of the spool", 0.7),
        _UNDERLAP,
        _PILOT,
    )
    PACKED = ("underlap", "pilot_pressure", "bandwidth", "damping_ratio")
    N_STATES = 1
    STATE_NAMES = ("spool_velocity",)
    STATE_UNITS = ("m/s",)
    openings = spool_openings
    spool_rate = second_order_spool_rate
    derivatives = second_order_spool_acceleration

    def __post_init__(self) -> None:
        positive("valve.bandwidth", self.bandwidth, 'must be a frequency > 0, e.g. "80 Hz"')
        positive("valve.damping_ratio", self.damping_ratio, "must be a number > 0, e.g. 0.7")
        check_spool_options(self.underlap, self.pilot_pressure)

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """The spool's fastest pole, omega_v (zeta + sqrt(zeta^2 - 1)) past critical damping,
        1/s, faster with a supply-fed pilot above its rated supply."""
        omega = 2.0 * math.pi * self.bandwidth * plain_python(pilot_scale)(
            supply_pressure, self.pilot_pressure
        )
        return second_order_fastest_pole(omega, self.damping_ratio)
