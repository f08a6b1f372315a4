"""What every controller is: the law from command and measurements to servo current.

A controller subclasses :class:`Controller` (see :mod:`phact.components`); its first field is
its ``signal`` (the command, or the current itself for an open loop) and it gives the kernels
of its slot, pure functions of the command, the measurements, its own ``states`` and its
``parameters`` (tuples):

- ``current(t, command, x, v, sensor_force, p_left, p_right, states, parameters) -> I`` (A);
- ``derivatives(...)`` with the same arguments: the tuple of its states' rates (if it has
  states).

The measurements offered are those of the thesis's rig plus the two chamber pressures that
chapter 6 recommends adding.
"""

from __future__ import annotations

from typing import ClassVar

from numba import njit

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order
from phact.validation import non_negative, positive

__all__ = [
    "CONTROLLER",
    "Controller",
    "check_open_loop_gain",
    "check_position_gain",
    "dimensional_gain",
]

_KERNEL = "t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters"

CONTROLLER = Slot(
    "control",
    "The law that sets the servo current from the command and the measurements (position, "
    "velocity, the sensor force, both chamber pressures). Gains may be written dimensional or "
    "as the thesis's dimensionless gains of Appendix B (give one of each pair).",
    (
        Role("current", _KERNEL, "0.0"),
        Role("derivatives", _KERNEL, "()", rates=True),
        # The second input of a semi-active damper (6.4.1-4): the opening a_d it commands;
        # negative for none (the damper holds the set's opening).
        Role("damper_command", _KERNEL, "-1.0"),
    ),
    order=slot_order("control"),
)


@njit(error_model="numpy", cache=True, inline="always")
def no_damper_command(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
                      parameters):
    """No second input: -1, the damper holds the set's opening."""
    return -1.0


class Controller(Component):
    """Base of the control laws. ``COMMAND_UNIT`` is the SI unit of its signal."""

    SLOT: ClassVar[Slot] = CONTROLLER
    COMMAND_UNIT: ClassVar[str] = "m"
    current = None
    derivatives = None
    damper_command = no_damper_command

    @property
    def loop_gains(self) -> tuple[float, float, float] | None:
        """(K_aK_x [A/m], K_aK_v [A/(m/s)], K_aK_F [A/N]) of eq. B.1 that this law equals
        linearly, SI; None for no feedback loop."""
        return None

    def fastest_rate(self) -> float | None:
        """The fastest rate of the controller's own states, 1/s, for the default step; None
        if it has none (see ``phact.control.signal_path``)."""
        return None

    @property
    def linear_signal_path(self) -> dict[str, float]:
        """The linear elements of its signal path, as keywords of
        ``phact.model.linear.closed_loop`` (Hz); empty for ideal sensors and amplifier."""
        return {}


def check_position_gain(field: str, gain: float, unit: str) -> float:
    """``gain`` if finite and > 0, else ParameterError naming ``field`` (given ``unit``).

    Shared by every controller with a position loop: a negative position gain is positive
    feedback, a zero one no loop at all.
    """
    return positive(
        field, gain,
        f"must be a positive position gain {unit}; a negative gain is positive feedback and "
        "drives the ram into an end stop",
    )


def check_open_loop_gain(field: str, value: float, unit: str, why: str) -> float:
    """``value`` if finite and >= 0, else ParameterError naming ``field``; ``why`` says what a
    negative one would do. For the loops that may be left open (gain 0)."""
    return non_negative(field, value, f"must be a finite value >= 0 {unit}; {why}")


def dimensional_gain(gain: float, reference_measurement: float, reference_current: float) -> float:
    """K_a K = k I*/m*: a dimensionless gain of eq. 3.32/B.3 made dimensional, SI.

    ``reference_measurement`` m* is the reference of what the loop measures (x* in m, v* in
    m/s, A_p P* in N) and ``reference_current`` I* is in A; the result is in A per unit of the
    measurement. The inverse is ``phact.parameters.reference.dimensionless_*_gain``.
    """
    return gain * reference_current / reference_measurement
