"""What every load is: the environment at the ram's force sensor, and its kernels' shape.

A load subclasses :class:`Load` (see :mod:`phact.components` for what a component declares)
and may replace the three kernels of its slot, pure functions of the ram's position ``x`` (m)
and velocity ``v`` (m/s), its own ``states`` and its ``parameters`` (tuples):

- ``added_mass(parameters)``: mass rigidly coupled to the ram, kg (M_L of eq. 3.19);
- ``force(t, x, v, states, parameters)``: force it exerts on the ram besides inertia, N;
- ``derivatives(t, x, v, states, parameters)``: the tuple of its states' rates (if it has
  states).

A load whose force jumps where its state crosses a surface (a contact closing, its damper
suddenly engaged) gives a ``guard`` kernel that changes sign there, so that the integrators
locate the instant instead of stepping across the jump.

``LOCKED`` loads hold the ram fixed. A load with a fast mode of its own (a stiff spring, a
contact) says so in ``fastest_rate``, which shortens the default integration step.
"""

from __future__ import annotations

from typing import ClassVar

from numba import njit

from phact.components import Component, Key, Role, Slot
from phact.kernel_cache import plain_python
from phact.slot_table import slot_order
from phact.units import LENGTH, VELOCITY

__all__ = ["LOAD", "Load", "no_added_mass", "no_force", "no_guard", "payload_mass"]

LOAD = Slot(
    "load",
    "The environment the ram meets at its force sensor. Every kind also takes `position` "
    "(the ram's initial position, default 0) and, unless it holds the ram, `velocity` (its "
    "initial velocity, default 0).",
    (
        Role("added_mass", "parameters", "0.0"),
        Role("force", "t, x, v, states, parameters", "0.0"),
        Role("derivatives", "t, x, v, states, parameters", "()", rates=True),
        Role("guard", "t, x, v, states, parameters", "1.0"),
    ),
    order=slot_order("load"),
)

RAM_POSITION = Key("position", LENGTH, "initial ram position x (0 = centred)", 0.0)
RAM_VELOCITY = Key("velocity", VELOCITY, "initial ram velocity v", 0.0)


@njit(error_model="numpy", cache=True, inline="always")
def no_added_mass(parameters: tuple) -> float:
    """No mass rigidly coupled to the ram."""
    return 0.0


@njit(error_model="numpy", cache=True, inline="always")
def payload_mass(parameters: tuple) -> float:
    """The payload mass M_L, packed first, kg."""
    return parameters[0]


@njit(error_model="numpy", cache=True, inline="always")
def no_force(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """No force on the ram besides inertia."""
    return 0.0


@njit(error_model="numpy", cache=True, inline="always")
def no_guard(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """No jump of the load's own: a guard that never changes sign."""
    return 1.0


class Load(Component):
    """Base of the environments at the interaction port (the force sensor)."""

    SLOT: ClassVar[Slot] = LOAD
    LOCKED: ClassVar[bool] = False
    """True for a fixture that holds the ram where it starts (no motion at all)."""
    added_mass = no_added_mass
    force = no_force
    derivatives = None
    guard = no_guard

    @property
    def locked(self) -> bool:
        """Whether this load holds the ram fixed."""
        return self.LOCKED

    def coupled_mass(self) -> float:
        """Mass rigidly coupled to the ram, kg: the ``added_mass`` kernel on this load."""
        kernel = type(self).added_mass
        return float(plain_python(kernel)(self.kernel_parameters()))

    def fastest_rate(self, moving_mass: float) -> float | None:
        """Its own fastest rate, 1/s, with ``moving_mass`` kg on the ram; None if it has none."""
        return None

    @classmethod
    def scenario_keys(cls) -> tuple[Key, ...]:
        """Its own keys after the ram's initial position (and velocity, unless locked)."""
        ram = (RAM_POSITION,) if cls.LOCKED else (RAM_POSITION, RAM_VELOCITY)
        return (*cls.KEYS, *ram)
