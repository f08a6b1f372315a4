"""What the pole figures of chapters 4 and 5 draw: open-loop pole maps and root loci.

Table 4-I's map and Fig. 4-6's come from two experiments modules (the linear analysis and the
fits of the frequency responses), the loci of Figs. 4-8 to 4-11 and 5-5, 6-1 from two more:
each kind has its one home here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from phact.analysis.linear.stability import StabilityLimit
from phact.experiments.base import FigureData

__all__ = ["PoleMap", "RootLocus"]


@dataclass(frozen=True)
class PoleMap(FigureData):
    """Open-loop poles as markers in the s-plane (Table 4-I, Fig. 4-6)."""

    poles: dict[str, dict[str, np.ndarray]]
    """Per case (the legend's first words, e.g. ``no_damper``), the poles [complex, 1/s] of
    each model of it by name ("without spool", "with spool"; "Table 4-I"), drawn as x then +
    in the case's colour."""
    fitted: dict[str, np.ndarray] = field(default_factory=dict)
    """Poles [complex, 1/s] of each model fitted to a response, by legend label, drawn as
    hollow circles (Fig. 4-6); empty where nothing was fitted."""


@dataclass(frozen=True)
class RootLocus:
    """One root locus: the closed-loop poles of 1 + K L(s) = 0 as the gain K grows from 0."""

    gains: np.ndarray
    """The gains K along the locus, ascending from 0, in the loop's SI gain unit (A/m for a
    position loop, A s/m for a velocity loop, A/N for a force loop)."""
    poles: np.ndarray
    """Closed-loop poles [complex, 1/s] at each gain, shape (gains, branches)."""
    zeros: np.ndarray
    """Open-loop zeros [complex, 1/s], where branches end (drawn as hollow circles)."""
    open_loop_poles: np.ndarray
    """Open-loop poles [complex, 1/s], where the branches start at K = 0 (drawn as x)."""
    limit: StabilityLimit | None = None
    """The loop's critical gain and crossing frequency [rad/s], drawn as diamonds on the
    imaginary axis where finite; None where the figure marks no crossing."""
