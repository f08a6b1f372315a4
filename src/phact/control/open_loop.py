"""Open loop: the servo current is the input signal itself (Sections 3.3.5.2-3.3.5.3)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.control.base import Controller
from phact.signals import Signal
from phact.units import CURRENT

__all__ = ["OpenLoop"]


@njit(error_model="numpy", cache=True, inline="always")
def current_is_command(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> float:
    return command


@dataclass(frozen=True)
class OpenLoop(Controller):
    """Drive the servovalve with the current ``signal`` (A).

    Attributes
    ----------
    signal : Signal
        The servo current I, A, at each time (scenario key ``current``).
    """

    signal: Signal

    KIND = "open_loop"
    KEYS = (Key("current", CURRENT, "the servo current I", field="signal", signal=True),)
    COMMAND_UNIT = "A"
    current = current_is_command
