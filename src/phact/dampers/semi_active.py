"""The semi-active damper (Sections 6.2.3, 6.3.2.2, 6.4.1-4): its orifice driven online.

The thesis recommends "a second control input in the form of dynamic modulation of the
hydraulic damper flow area" (6.4.1, item 4). Here the orifice's opening a_d = A_d/A_d* is a
state, set by its own drive (a proportional valve's actuator): a first-order lag of
``bandwidth`` f toward the commanded opening held within the drive's travel
[``min_opening``, ``max_opening``], its speed at most ``rate_limit`` (openings per second):

    a_d' = clip(2 pi f (clip(a_cmd, a_min, a_max) - a_d), -r_max, r_max).

A lag toward a target inside the travel never leaves it, so a_d stays in [a_min, a_max] (the
default step resolves 2 pi f). The command a_cmd is the controller's (its ``damper_command``);
a controller without one leaves the opening at the set's a_d. ``environment_side`` 1 puts the
damper beyond the force sensor (as ``phact.dampers.passive.EnvironmentSideDamper``), 0 keeps it
on the ram inside the force loop as on the thesis's rig. The force is eq. 5.6 at the present
opening: c(a_d) = c_set (a_set/a_d)^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.components import Key
from phact.dampers.base import Damper
from phact.elements.lag import bandwidth_lag_rate
from phact.errors import ParameterError
from phact.units import FREQUENCY, RATIO, QuantityKind
from phact.validation import positive, within

__all__ = ["SemiActiveDamper"]

_TWO_PI = 2.0 * math.pi
OPENING_RATE = QuantityKind("1/[time]", 'a rate of opening such as "20 1/s" (full travel in 50 ms)')
SIDE = QuantityKind("", "1 (environment side of the force sensor) or 0 (actuator side)")


@njit(error_model="numpy", cache=True, inline="always")
def driven_opening(opening_set, states, parameters):
    """The present opening a_d: the drive's state."""
    return states[0]


@njit(error_model="numpy", cache=True, inline="always")
def drive_side(parameters):
    """1.0 beyond the force sensor, 0.0 on the ram."""
    return parameters[4]


@njit(error_model="numpy", cache=True, inline="always")
def drive_rate(command, opening_set, states, parameters):
    """(a_d',): the drive's lag toward the commanded opening within its travel and rate
    limit; a negative command (none) holds the set's opening."""
    bandwidth, lowest, highest, fastest = parameters[0], parameters[1], parameters[2], parameters[3]
    target = opening_set if command < 0.0 else command
    target = min(max(target, lowest), highest)
    rate = bandwidth_lag_rate(states[0], target, bandwidth)
    return (min(max(rate, -fastest), fastest),)


@dataclass(frozen=True)
class SemiActiveDamper(Damper):
    """The damper's orifice driven online: ``bandwidth`` f (Hz) of its drive's first-order lag,
    its travel ``min_opening`` .. ``max_opening`` (fractions of A_d*, 0 < a_min <= a_max <= 1),
    ``rate_limit`` (openings per second; inf: none) and ``environment_side`` (1: beyond the
    force sensor, 0: on the ram). Its state ``damper_opening`` starts at the set's opening
    (within the travel)."""

    bandwidth: float = 20.0
    min_opening: float = 0.05
    max_opening: float = 1.0
    rate_limit: float = math.inf
    environment_side: float = 1.0

    KIND = "semi_active"
    KEYS = (
        Key("bandwidth", FREQUENCY, "bandwidth f of the orifice drive's first-order lag", 20.0),
        Key("min_opening", RATIO, "least opening a_min = A_d/A_d* the drive reaches (> 0: a "
            "shut orifice would lock the ram)", 0.05),
        Key("max_opening", RATIO, "largest opening a_max the drive reaches (<= 1)", 1.0),
        Key("rate_limit", OPENING_RATE, "fastest change of the opening, openings per second; "
            "inf: none", math.inf),
        Key("environment_side", SIDE, "1: the damper beyond the force sensor (outside the "
            "force loop, 6.4.1-5); 0: on the ram, inside it, as on the rig", 1.0),
    )
    PACKED = ("bandwidth", "min_opening", "max_opening", "rate_limit", "environment_side")
    N_STATES = 1
    STATE_NAMES = ("damper_opening",)
    STATE_UNITS = ("1",)
    opening = driven_opening
    outside = drive_side
    derivatives = drive_rate

    def __post_init__(self) -> None:
        positive("damper.bandwidth", self.bandwidth,
                 'must be a positive, finite frequency of the orifice drive (e.g. "20 Hz")')
        if math.isinf(self.bandwidth):
            raise ParameterError("damper.bandwidth", self.bandwidth,
                                 'must be finite (e.g. "20 Hz"): the drive is a lag')
        within("damper.min_opening", self.min_opening, 0.0, 1.0,
               "must lie in (0, 1]: a fraction of A_d* (a shut orifice would lock the ram)",
               include_low=False)
        within("damper.max_opening", self.max_opening, 0.0, 1.0,
               "must lie in (0, 1]: a fraction of A_d*", include_low=False)
        if self.max_opening < self.min_opening:
            raise ParameterError("damper.max_opening", self.max_opening,
                                 f"must be at least min_opening = {self.min_opening}")
        if not (self.rate_limit > 0.0):
            raise ParameterError("damper.rate_limit", self.rate_limit,
                                 'must be a positive rate (e.g. "20 1/s"), or inf for none')
        if self.environment_side not in (0.0, 1.0):
            raise ParameterError("damper.environment_side", self.environment_side,
                                 "must be 1 (beyond the force sensor) or 0 (on the ram)")

    def initial_state_in(self, actuator, initial) -> np.ndarray:
        """The opening at t = 0: the set's a_d, within the drive's travel."""
        return np.array([min(max(actuator.damper_opening, self.min_opening), self.max_opening)])

    def least_opening(self, opening_set: float) -> float:
        """Its travel's lower end a_min."""
        return self.min_opening

    def fastest_rate(self) -> float:
        """2 pi f of the drive, 1/s."""
        return _TWO_PI * self.bandwidth

    @property
    def outside_force_loop(self) -> bool:
        """Whether it is beyond the force sensor."""
        return self.environment_side == 1.0
