"""The feedback loops of eq. B.1 (position, velocity, force): their gains and how each is written.

The controller I = K_aK_x (x_cmd - x) - K_aK_v v - K_aK_F F_td closes one loop per measurement;
:class:`Gains` holds the three products K_a K_* in SI, :data:`LOOP_INFO` the symbols, units
and reference variable of each, and :func:`unit_gain` the SI gain of a dimensionless gain of
one (eqs. 3.32, B.3).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from phact.parameters.reference import ReferenceVariables

__all__ = ["LOOPS", "LOOP_INFO", "Gains", "LoopInfo", "unit_gain"]

LOOPS = ("position", "velocity", "force")
"""The loops of eq. B.1, in the order of :class:`Gains` and of ``Controller.loop_gains``."""


@dataclass(frozen=True)
class LoopInfo:
    """How one feedback loop's gain is written: symbols, units, dimension and an example."""

    symbol: str
    """The thesis's product of gains, e.g. ``K_aK_x``."""
    dimensionless: str
    """The dimensionless gain of Appendix B, e.g. ``k_x``."""
    si_unit: str
    thesis_unit: str
    dimension: str
    """pint dimensionality of the gain, e.g. ``[current]/[length]``."""
    reference: str
    """The reference variable (Table 3-II) of the loop's measurement: ``position`` x*,
    ``velocity`` v* or ``force`` A_p P*."""
    example: str
    reference_text: str
    """The reference variable's symbol and SI unit, for messages."""


LOOP_INFO = {
    "position": LoopInfo("K_aK_x", "k_x", "A/m", "mA/ft", "[current]/[length]", "position",
                         "37 mA/ft", "x* [m]"),
    "velocity": LoopInfo("K_aK_v", "k_v", "A/(m/s)", "mA/(ft/s)", "[current]*[time]/[length]",
                         "velocity", "0.5 mA/(ft/s)", "v* [m/s]"),
    "force": LoopInfo("K_aK_F", "k_f", "A/N", "mA/lbf", "[current]/[force]", "force",
                      "0.1 mA/lbf", "A_p P* [N]"),
}


@dataclass(frozen=True)
class Gains:
    """The feedback gains of eq. B.1, SI: K_aK_x [A/m], K_aK_v [A/(m/s)], K_aK_F [A/N]."""

    position: float = 0.0
    velocity: float = 0.0
    force: float = 0.0

    def of(self, loop: str) -> float:
        """The gain of ``loop`` ("position", "velocity" or "force")."""
        return float(getattr(self, loop))

    def as_dict(self) -> dict[str, float]:
        """``position_gain`` [A/m], ``velocity_gain`` [A/(m/s)], ``force_gain`` [A/N]."""
        return {f"{loop}_gain": self.of(loop) for loop in LOOPS}


def unit_gain(references: ReferenceVariables, loop: str) -> float:
    """I*/m*: the SI gain of ``loop`` whose dimensionless gain is 1 (eqs. 3.32, B.3), in A per
    unit of the loop's measurement (m, m/s or N)."""
    return references.current / getattr(references, LOOP_INFO[loop].reference)
