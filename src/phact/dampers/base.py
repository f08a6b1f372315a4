"""The damper slot: the opening of the damper's orifice and the side of the force sensor it is on.

The damper's force is eq. 5.6, F_d = c |v| v, with c = rho A_h^3 / (2 (C_do a_d A_d*)^2): at an
opening a_d other than the set's a_set it is c_set (a_set / a_d)^2. A damper part gives

- ``opening(opening_set, states, parameters)``: the present opening a_d (default the set's);
- ``outside(parameters)``: 1.0 if the damper acts on the environment side of the force sensor
  (Sections 5.5.1, 6.2.3.1: outside the force loop, the sensor does not read its force), 0.0
  on the actuator side as on the thesis's rig;
- ``derivatives(command, opening_set, states, parameters)``: the rates of its own states (an
  orifice drive's), from the opening the controller commands (its ``damper_command`` kernel;
  a negative command means none: hold the set's opening).
"""

from __future__ import annotations

from typing import ClassVar

from numba import njit

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order

__all__ = ["DAMPER", "Damper"]

DAMPER = Slot(
    "damper",
    "Where the hydraulic damper sits and how its orifice is set, chosen in a parameter set's "
    "`[damper]` table; without one (`actuator_side`), the thesis's rig: the set's fixed "
    "opening, the damper inside the force loop (between the ram and the force sensor).",
    (
        Role("opening", "opening_set, states, parameters", "opening_set"),
        Role("outside", "parameters", "0.0"),
        Role("derivatives", "command, opening_set, states, parameters", "()", rates=True),
    ),
    order=slot_order("damper"),
)


@njit(error_model="numpy", cache=True, inline="always")
def set_opening(opening_set, states, parameters):
    """A fixed orifice: the set's opening a_d."""
    return opening_set


@njit(error_model="numpy", cache=True, inline="always")
def on_the_ram(parameters):
    """0.0: the damper's force acts on the ram's side of the force sensor, as on the rig."""
    return 0.0


class Damper(Component):
    """Base of the damper parts."""

    SLOT: ClassVar[Slot] = DAMPER
    opening = set_opening
    outside = on_the_ram
    derivatives = None

    def fastest_rate(self) -> float:
        """The fastest rate of its states, 1/s (0: it has none)."""
        return 0.0

    def least_opening(self, opening_set: float) -> float:
        """The smallest opening a_d it can take (the set's ``opening_set`` for a fixed one),
        for the default step: the damper's rate grows as 1/a_d^2."""
        return opening_set

    @property
    def outside_force_loop(self) -> bool:
        """Whether the force sensor does not read the damper's force."""
        return False

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's (fixed opening, inside the force loop)."""
        return False
