"""The valve slot: the servovalve's port openings and its spool's dynamics.

A valve gives the four orifice areas its spool position opens (supply to the left chamber,
left chamber to exhaust, supply to the right, right to exhaust), the spool's rate for the servo
current, and the rates of any states of its own (a second-order spool's velocity). The flow
through each opening is the orifice law's (:mod:`phact.orifices`).
"""

from __future__ import annotations

import math
from typing import ClassVar

from numba import njit

from phact.components import Component, Role, Slot
from phact.kernel_cache import plain_python
from phact.slot_table import slot_order
from phact.validation import non_negative

__all__ = [
    "VALVE",
    "Valve",
    "check_spool_options",
    "pilot_fed_lag_rate",
    "pilot_scale",
    "second_order_fastest_pole",
]

VALVE = Slot(
    "valve",
    "The servovalve, chosen in a parameter set's `[valve]` table (`kind`, then each value as "
    '`{ value = "...", source = "..." }`); without one, the thesis\'s critically lapped spool '
    "valve with its first-order spool lag (eqs. 3.5, 3.22).",
    (
        Role("openings", "z, port_width, max_spool, states, parameters",
             "(0.0, 0.0, 0.0, 0.0)"),
        Role("spool_rate", "t, z, current, spool_gain, time_constant, max_spool, supply, "
             "port_left, port_right, states, parameters", "0.0"),
        Role("derivatives", "t, z, current, spool_gain, time_constant, max_spool, supply, "
             "port_left, port_right, states, parameters", "()", rates=True),
    ),
    order=slot_order("valve"),
)


@njit(error_model="numpy", cache=True, inline="always")
def pilot_scale(supply_pressure: float, pilot_pressure: float) -> float:
    """How much faster the spool moves at ``supply_pressure`` than at ``pilot_pressure`` (the
    supply its dynamics were rated at) when the pilot stage is fed from the supply: the
    pilot's flow, and with it the spool's speed, grows as the square root of its pressure
    drop (section 6.2.1). 1.0 when ``pilot_pressure`` is 0 (a pilot fed separately)."""
    if pilot_pressure <= 0.0:
        return 1.0
    return math.sqrt(supply_pressure / pilot_pressure)


def pilot_fed_lag_rate(spool_time_constant: float, supply_pressure: float,
                       pilot_pressure: float) -> float:
    """1/T of a first-order spool (eq. 3.22, T in s), faster by :func:`pilot_scale` with a
    pilot fed from the supply at ``supply_pressure`` and rated at ``pilot_pressure`` (Pa), 1/s."""
    return plain_python(pilot_scale)(supply_pressure, pilot_pressure) / spool_time_constant


def second_order_fastest_pole(natural_frequency: float, damping_ratio: float) -> float:
    """The fastest pole of a second-order spool of ``natural_frequency`` omega (rad/s) and
    ``damping_ratio`` zeta, 1/s: omega (zeta + sqrt(zeta^2 - 1)) past critical damping, omega
    below it."""
    zeta = damping_ratio
    return natural_frequency * (zeta + math.sqrt(zeta * zeta - 1.0) if zeta > 1.0 else 1.0)


def check_spool_options(underlap: float, pilot_pressure: float) -> None:
    """Raise ParameterError (``valve.underlap``, ``valve.pilot_pressure``) unless the spool's
    underlap (m) and the supply its pilot is rated at (Pa; 0: a pilot fed separately) are
    each >= 0."""
    non_negative("valve.underlap", underlap,
                 'must be a length >= 0 (0: critically lapped), e.g. "0.0005 in"')
    non_negative("valve.pilot_pressure", pilot_pressure,
                 'must be an absolute pressure > 0, e.g. "125 psi", or 0 for a separate pilot')


class Valve(Component):
    """Base of the servovalves."""

    SLOT: ClassVar[Slot] = VALVE
    derivatives = None

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """The spool's fastest rate, 1/s, with the set's time constant T (s) at supply
        ``supply_pressure`` (Pa): what the default integration step must resolve."""
        return 1.0 / spool_time_constant

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's valve, the only one the linear model describes."""
        return False
