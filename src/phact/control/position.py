"""Proportional position feedback, I = K_a K_x (x_set - x) (eq. 3.32, Section 3.3.5.4)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Dimensionless, Key
from phact.control.base import Controller, check_position_gain, dimensional_gain
from phact.signals import Signal
from phact.units import LENGTH, POSITION_GAIN

__all__ = ["COMMAND_KEY", "KX", "PositionFeedback", "position_error_current"]


@njit(error_model="numpy", cache=True, inline="always")
def position_error_current(
    t: float, command: float, x: float, v: float, sensor_force: float, pressure_left: float,
    pressure_right: float, states: tuple, parameters: tuple,
) -> float:
    """K_aK_x (x_set - x) with the position gain K_aK_x packed first, A."""
    return parameters[0] * (command - x)


COMMAND_KEY = Key(
    "command", LENGTH, "the command position x_set", field="signal", signal=True
)
"""The command position of every closed position loop: a signal in metres."""

KX = Dimensionless(
    "kx", "dimensionless k_x = K_a K_x x*/I*, eq. 3.32/B.3, e.g. 1.7",
    lambda ref: ref.current / ref.position,
)


@dataclass(frozen=True)
class PositionFeedback(Controller):
    """Servo current proportional to the position error: ``gain`` A/m times (x_set - x).

    The thesis's dimensionless gain is k_x = K_a K_x x*/I* (eq. 3.32); build from it with
    ``from_dimensionless``, read it back with
    ``phact.parameters.reference.dimensionless_position_gain``.

    Attributes
    ----------
    signal : Signal
        The command position x_set, m.
    gain : float
        The position gain K_aK_x, A/m, > 0.
    """

    signal: Signal
    gain: float

    KIND = "position"
    KEYS = (COMMAND_KEY, Key("gain", POSITION_GAIN, "position gain K_aK_x", dimensionless=KX))
    PACKED = ("gain",)
    current = position_error_current

    def __post_init__(self) -> None:
        check_position_gain("control.gain", self.gain, 'in A/m (e.g. "28 mA/ft")')

    @classmethod
    def from_dimensionless(
        cls, signal: Signal, kx: float, reference_position: float, reference_current: float
    ) -> PositionFeedback:
        """Build from k_x = K_a K_x x*/I* (eq. 3.32), with x* (m) and I* (A)."""
        check_position_gain("control.kx", kx, "(dimensionless k_x = K_a K_x x*/I*)")
        return cls(signal=signal, gain=dimensional_gain(kx, reference_position, reference_current))

    @property
    def loop_gains(self) -> tuple[float, float, float]:
        """(K_aK_x, K_aK_v, K_aK_F) of eq. B.1, SI: this law's position loop alone."""
        return (self.gain, 0.0, 0.0)
