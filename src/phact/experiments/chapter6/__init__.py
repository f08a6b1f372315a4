"""Chapter 6 built: the thesis's recommendations, each measured on the same figures of merit.

``merit`` holds the figures and the naming every item uses; ``RECOMMENDATIONS`` lists the
items present (each item's module appends its :class:`~merit.Recommendation` here), which the
report's summary (``phact.report.chapter6``) reads with the metrics named ``ch6.<key>.*``.
"""

from __future__ import annotations

from phact.experiments.chapter6 import (
    damper_outside,
    pressure_feedback,
    semi_active_damper,
)
from phact.experiments.chapter6.merit import Recommendation

__all__ = ["RECOMMENDATIONS", "Recommendation"]

RECOMMENDATIONS: tuple[Recommendation, ...] = (
    pressure_feedback.RECOMMENDATION,
    semi_active_damper.RECOMMENDATION,
    damper_outside.RECOMMENDATION,
)
"""Every chapter 6 recommendation built, in the thesis's order; an item adds its entry here."""
