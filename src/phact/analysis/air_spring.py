"""The sealed cylinder's air spring over its stroke: eq. 5.2's force curve and a test force.

:func:`static_force_curve` samples eq. 5.2's force across the free stroke about an equilibrium
position; :func:`sliding_force_amplitude` picks the force amplitude with which the non-linear
model's air stiffness is measured (Section 5.2.1) when none is given: large enough against
stiction that the ram slides most of each cycle, small enough to stay clear of the stops.
"""

from __future__ import annotations

import numpy as np

from phact.analysis.air_stiffness import DEFAULT_CLEARANCE_FRACTION, natural_stiffness, static_force
from phact.parameters import ActuatorParameters

__all__ = [
    "CURVE_POINTS",
    "MAX_CLEARANCE_FRACTION",
    "STICTION_MULTIPLE",
    "STROKE_FRACTION",
    "sliding_force_amplitude",
    "static_force_curve",
]

STROKE_FRACTION = 0.98
"""Share of the free travel to either end stop that the curve spans."""

CURVE_POINTS = 201
"""Displacements the curve is sampled at."""

STICTION_MULTIPLE = 5.0
"""Five times stiction makes the ram slide most of each cycle (as chapter 5's Fig. 5-2 test)."""

MAX_CLEARANCE_FRACTION = 0.3
"""The test force stays below the spring force of this share of the clearance to a stop."""


def static_force_curve(
    actuator: ActuatorParameters, position: float, pressure: float, exponent: float,
    points: int = CURVE_POINTS,
) -> tuple[np.ndarray, np.ndarray]:
    """Displacements [m] from the equilibrium ``position`` [m] across the free stroke, and eq.
    5.2's external force [N] there, for chambers charged to ``pressure`` [Pa, absolute] and
    polytropic ``exponent`` n."""
    lower, upper = -actuator.half_stroke - position, actuator.half_stroke - position
    displacement = np.linspace(STROKE_FRACTION * lower, STROKE_FRACTION * upper, points)
    force = static_force(actuator, displacement, position=position, chamber_pressure=pressure,
                         exponent=exponent)
    return displacement, force


def sliding_force_amplitude(
    actuator: ActuatorParameters, position: float, pressure: float
) -> float:
    """Force amplitude [N] for measuring the air stiffness at ``position`` [m] and ``pressure``
    [Pa, absolute]: :data:`STICTION_MULTIPLE` times stiction, but at least the spring force of
    ``DEFAULT_CLEARANCE_FRACTION`` of the clearance to the nearer stop and at most that of
    :data:`MAX_CLEARANCE_FRACTION` of it (eq. 5.3's stiffness)."""
    clearance = actuator.half_stroke - abs(position)
    linear = natural_stiffness(actuator, position=position, chamber_pressure=pressure)
    return min(max(DEFAULT_CLEARANCE_FRACTION * clearance * linear,
                   STICTION_MULTIPLE * actuator.stiction),
               MAX_CLEARANCE_FRACTION * clearance * linear)
