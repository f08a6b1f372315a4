"""A root locus in a table: the gains worth listing, the gains a drawing passes through, verdicts.

The gains come from the loop's :class:`~phact.analysis.linear.stability.StabilityLimit`:
fractions of its critical gain (or, for a loop no finite gain destabilizes, of the gain whose
dimensionless value is one), where its stable range begins, and the design gain. The verdict
of each gain's closed-loop poles is :func:`phact.analysis.linear.stability.is_stable`'s, with
its tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from phact.analysis.linear.stability import (
    STABILITY_TOLERANCE,
    StabilityLimit,
    critical_gain,
    gain_locus,
    is_stable,
    marginal_poles,
)

if TYPE_CHECKING:
    import control

__all__ = [
    "BOUNDED_FRACTIONS",
    "UNBOUNDED_FRACTIONS",
    "LocusTable",
    "drawn_gains",
    "listed_gains",
    "locus_table",
    "verdict",
]

BOUNDED_FRACTIONS = (0.0, 0.25, 0.5, 1.0, 2.0)
"""Gains listed for a loop with a critical gain, as fractions of it."""

UNBOUNDED_FRACTIONS = (0.0, 0.5, 1.0, 2.0, 5.0)
"""Gains listed for a loop no finite gain destabilizes, as multiples of the unit gain."""


def listed_gains(limit: StabilityLimit, design: float, unit_gain: float) -> np.ndarray:
    """The gains a locus table lists, sorted and unique, in the loop's SI unit.

    Fractions of the critical gain (else of ``unit_gain``, the SI gain of a dimensionless 1),
    where the stable range begins (if above 0) and the ``design`` gain (if above 0).
    """
    base = limit.gain if limit.finite else unit_gain
    fractions = BOUNDED_FRACTIONS if limit.finite else UNBOUNDED_FRACTIONS
    gains = [f * base for f in fractions]
    if 0.0 < limit.stable_from < math.inf:
        gains.append(limit.stable_from)
    if design > 0.0:
        gains.append(design)
    return np.unique(np.asarray(gains, float))


def drawn_gains(
    limit: StabilityLimit, listed: np.ndarray, unit_gain: float, points: int
) -> np.ndarray:
    """Gains a drawing of the locus passes through: 0, ``points`` log-spaced up to three times
    the critical gain (else the largest of ``listed`` and ``unit_gain``), the listed gains and
    the critical gain itself, sorted and unique."""
    top = 3.0 * (limit.gain if limit.finite else max(float(listed.max()), unit_gain))
    extra = [limit.gain] if limit.finite else []
    return np.unique(np.concatenate([[0.0], np.geomspace(top * 1e-4, top, points),
                                     listed, extra]))


def verdict(poles: Sequence[complex] | np.ndarray, ignore_origin: int = 0) -> str:
    """"stable", "marginal" (on the imaginary axis, within the tolerance) or "unstable".

    ``ignore_origin`` poles nearest 0 are left out: poles at the origin no gain moves
    (:func:`phact.analysis.linear.stability.marginal_poles`).
    """
    poles = np.asarray(poles, complex)
    if ignore_origin:
        poles = poles[np.argsort(np.abs(poles))][ignore_origin:]
    if is_stable(poles):
        return "stable"
    # The same test mirrored: no pole beyond the tolerance into the right half plane.
    return "marginal" if is_stable(poles, tolerance=-STABILITY_TOLERANCE) else "unstable"


@dataclass(frozen=True)
class LocusTable:
    """A loop's root locus at the gains worth listing.

    ``limit`` is the exact stability limit, ``marginal`` the poles at the origin no gain moves
    (left out of the verdicts), ``gains`` the listed gains [SI, ascending], ``poles`` the
    closed-loop poles [rad/s] at each (one row per gain) and ``verdicts`` each row's verdict.
    """

    limit: StabilityLimit
    marginal: int
    gains: np.ndarray
    poles: np.ndarray
    verdicts: tuple[str, ...]


def locus_table(
    loop: control.TransferFunction, design: float, unit_gain: float
) -> LocusTable:
    """The root locus of 1 + K L(s) = 0 for the loop gain ``loop`` at :func:`listed_gains`
    (``design`` and ``unit_gain`` in the inverse unit of L, e.g. A/m for a position loop)."""
    limit = critical_gain(loop)
    marginal = marginal_poles(loop)
    gains = listed_gains(limit, design, unit_gain)
    poles = gain_locus(loop, gains)
    return LocusTable(limit, marginal, gains, poles,
                      tuple(verdict(row, marginal) for row in poles))
