"""The friction slot: the seals' friction on the ram, chosen by a parameter set's `[friction]`.

A friction law gives the force on a sliding ram from its velocity, the direction it slides in
and the set's breakaway (stiction) and Coulomb (slip) levels, and the rates of any states of
its own (LuGre's bristle deflection). A law that *sticks* (Coulomb, Stribeck) holds a ram at
rest exactly still while the force on it stays within stiction, through the model's stick/slip
modes (3.3.3); a law that does not (LuGre) is a smooth force whatever the motion, its
presliding carried by its own state.
"""

from __future__ import annotations

from typing import ClassVar

from numba import njit

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order

__all__ = ["FRICTION", "Friction"]

FRICTION = Slot(
    "friction",
    "The seals' friction on the ram, chosen in a parameter set's `[friction]` table; without "
    "one (`coulomb`), the thesis's Coulomb friction with separate stiction and slip levels "
    "and its stick/slip switch (section 3.3.3). Its levels are the set's `stiction_*` and "
    "`slip_*` fields for the configuration (damper fitted or not).",
    (
        Role("force", "velocity, direction, stiction, slip, states, parameters",
             "-slip * direction"),
        Role("derivatives", "velocity, stiction, slip, states, parameters", "()", rates=True),
    ),
    order=slot_order("friction"),
)


@njit(error_model="numpy", cache=True, inline="always")
def coulomb_force(velocity, direction, stiction, slip, states, parameters):
    """Friction on a ram sliding in ``direction`` (+1/-1), N: the slip level against it."""
    return -slip * direction


class Friction(Component):
    """Base of the friction laws."""

    SLOT: ClassVar[Slot] = FRICTION
    STICKS: ClassVar[bool] = True
    """Whether a ram at rest is held exactly still within stiction (the stick/slip modes)."""
    force = coulomb_force
    derivatives = None

    def fastest_rate(self, stiction: float, slip: float, moving_mass: float,
                     speed: float) -> float:
        """The fastest rate of its states and of the motion it adds, 1/s, with the set's
        levels (N), the moving mass (kg) and the largest speed to resolve (m/s; the reference
        velocity v*) (0: it adds none)."""
        return 0.0

    def state_scale(self, stiction: float) -> tuple[float, ...]:
        """Typical magnitude of each of its states (SI), for an adaptive solver's absolute
        tolerances, with the set's breakaway level ``stiction`` N."""
        return (1.0,) * self.N_STATES

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's law (Coulomb with stick/slip)."""
        return False
