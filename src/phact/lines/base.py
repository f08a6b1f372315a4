"""The line slot: what lies between each of the valve's two load ports and its chamber.

A line gives the pressure the valve's openings see at each load port (the chamber's own with
no line), the flow each chamber receives from it (the valve's with no line), and the rates of
its own states. Flows are volume flows at the mean density rho_av, as every orifice law gives
them (:mod:`phact.orifices`). A line's number of states is one of its keys (its segments), so
its kernels take the state and parameter arrays (``Role(arrays=True)``) and it sets
``N_STATES``, ``STATE_NAMES`` and ``STATE_UNITS`` on each instance.

A line whose fast dynamics are linear and lossless (its waves) gives them as a
``linear_part``: the integrator then propagates them exactly (``phact.engine.exponential``)
and the step need only satisfy its ``step_limit``, not resolve its waves.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numba import njit

from phact.components import Component, Role, Slot
from phact.slot_table import slot_order

__all__ = ["LINE", "Line"]

LINE = Slot(
    "line",
    "The pneumatic lines from the servovalve's two load ports to the chambers, chosen in a "
    "parameter set's `[line]` table; without one (`none`), the valve's ports open straight "
    "into the chambers, as in the thesis.",
    (
        Role("valve_pressures", "pressure_left, pressure_right, states, parameters",
             "(pressure_left, pressure_right)", arrays=True),
        Role("chamber_inflows", "valve_left, valve_right, density, states, parameters",
             "(valve_left, valve_right)", arrays=True),
        Role("derivatives", "valve_left, valve_right, pressure_left, pressure_right, density, "
             "gas_constant, temperature, states, parameters", "()", rates=True, arrays=True),
        Role("lowest_pressure", "states, parameters", "np.inf", arrays=True),
    ),
    order=slot_order("line"),
)


@njit(error_model="numpy", cache=True, inline="always")
def direct_valve_pressures(pressure_left, pressure_right, y, offset, p, at):
    """No line: the valve's openings see the chambers' pressures, Pa."""
    return pressure_left, pressure_right


@njit(error_model="numpy", cache=True, inline="always")
def direct_chamber_inflows(valve_left, valve_right, density, y, offset, p, at):
    """No line: each chamber receives what the valve passes, m^3/s at rho_av."""
    return valve_left, valve_right


@njit(error_model="numpy", cache=True, inline="always")
def no_lowest_pressure(y, offset, p, at):
    """No line: no pressure of its own that could fall to vacuum."""
    return np.inf


class Line(Component):
    """Base of the lines: none by default (the ports open into the chambers)."""

    SLOT: ClassVar[Slot] = LINE
    valve_pressures = direct_valve_pressures
    chamber_inflows = direct_chamber_inflows
    derivatives = None
    lowest_pressure = no_lowest_pressure

    @classmethod
    def from_packed(cls, block: np.ndarray) -> Line:
        """The line whose packed parameters (``parameters()``) are ``block``."""
        return cls(**{name: float(value) for name, value in zip(cls.PACKED, block, strict=True)})

    def initial_state_at(self, pressure_left: float, pressure_right: float) -> np.ndarray:
        """Its states at t = 0 with the chambers at ``pressure_left`` and ``pressure_right``
        Pa: at rest, each line at its chamber's pressure."""
        return np.zeros(self.N_STATES)

    def fastest_rate(self, gas_constant: float, temperature: float,
                     lowest_pressure: float, largest_flow: float) -> float:
        """The fastest rate of its states, 1/s, for a gas of ``gas_constant`` J/(kg K) at
        ``temperature`` K, its pressure down to ``lowest_pressure`` Pa and its flow up to
        ``largest_flow`` kg/s (0: it has no states)."""
        return 0.0

    def linear_part(self, gas_constant: float, temperature: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
        """The linear, lossless part of each of its two lines' rates, which the integrator
        propagates exactly where RK4 would not: (b_j rad/s by |b_j|, modes, inverse,
        resolved) with the operator ``modes @ Omega @ inverse`` on one line's states (Omega
        block-diagonal, [[0, b_j], [-b_j, 0]]), the left line's states first, the right's
        after them, of which the first ``resolved`` modes are the line's own resonances (the
        rest the lumping's, which need only stay stable); None: none (plain RK4)."""
        return None

    def step_limit(self, gas_constant: float, temperature: float,
                   lowest_pressure: float, largest_flow: float) -> float:
        """The longest integration step its states allow besides ``fastest_rate``'s time
        scales, s (arguments as ``fastest_rate``'s): infinite unless it has a
        ``linear_part``."""
        return math.inf

    def valve_end(self) -> tuple[float, float]:
        """(volume m^3, polytropic exponent) of the gas the valve's openings feed directly,
        the line's first segment; (0, 0) where they feed the chamber itself (no line)."""
        return 0.0, 0.0

    @property
    def is_thesis(self) -> bool:
        """Whether this is the thesis's (no line), the only one its linear model describes."""
        return False
