"""What every input signal is: a compiled function of time, and a switch at its jumps.

A signal subclasses :class:`Signal` (see :mod:`phact.components`) and gives two kernels of
time and its ``parameters`` tuple: ``value(t, parameters) -> float``, and
``switch(t, parameters) -> float``, whose sign changes where the signal jumps, so that the
integrators place a step boundary on each jump. A signal's unit is that of what it drives:
amperes for an open-loop current, metres for a position command.
"""

from __future__ import annotations

from typing import ClassVar

from phact.components import Component, Key, Role, Slot
from phact.kernel_cache import plain_python
from phact.slot_table import slot_order
from phact.units import TIME, QuantityKind
from phact.validation import finite, non_negative

__all__ = ["SIGNAL", "SIGNAL_VALUE", "Signal", "check_timing"]

SIGNAL = Slot(
    "signal",
    "An input signal: the servo current of an open loop (`control.current`) or the command "
    "of a closed one (`control.command`). Either is a unit string (a step at t = 0, "
    '`current = "10 mA"`) or a table with a `kind`. Amplitudes and offsets are in the unit of '
    "what the signal drives.",
    (Role("value", "t, parameters", "0.0"), Role("switch", "t, parameters", "1.0")),
    order=slot_order("signal"),
)

SIGNAL_VALUE = QuantityKind("", "a value in the unit of what the signal drives")
"""The quantity of amplitudes and offsets: the scenario puts in the driven key's own."""

AMPLITUDE = Key("amplitude", SIGNAL_VALUE, "size of the step, pulse or sine")
OFFSET = Key("offset", SIGNAL_VALUE, "value before the start (and added after it)", 0.0)
START = Key("start", TIME, "when it starts", 0.0)


def check_timing(signal: object, *finite_fields: str) -> None:
    """Raise ParameterError unless the named fields are finite and ``start`` is >= 0 s."""
    for name in finite_fields:
        finite(name, getattr(signal, name))
    non_negative("start", signal.start, "must not be negative")  # type: ignore[attr-defined]


class Signal(Component):
    """Base of the input signals; calling one gives its value at ``t`` (s)."""

    SLOT: ClassVar[Slot] = SIGNAL

    def __call__(self, t: float) -> float:
        kernel = type(self).value  # type: ignore[attr-defined]  # each kind's kernel
        return float(plain_python(kernel)(t, self.kernel_parameters()))
