"""Chapter 6 built: the thesis's recommendations, each measured on the same figures of merit.

``merit`` holds the figures and the naming every item uses; ``RECOMMENDATIONS`` lists the
items present (each item's module appends its :class:`~merit.Recommendation` here), which the
report's summary (``phact.report.chapter6``) reads with the metrics named ``ch6.<key>.*``.
"""

from __future__ import annotations

# Each item's module holds its Recommendation(s); imported after merit, which they all use.
from phact.experiments.chapter6 import damper_outside, pressure_feedback, semi_active_damper
from phact.experiments.chapter6.design import DESIGN_RECOMMENDATIONS
from phact.experiments.chapter6.friction import FRICTION
from phact.experiments.chapter6.lead_lag import LEAD_LAG
from phact.experiments.chapter6.merit import Recommendation
from phact.experiments.chapter6.state_feedback import STATE_FEEDBACK
from phact.experiments.chapter6.valves import VALVES

__all__ = ["RECOMMENDATIONS", "Recommendation"]

RECOMMENDATIONS: tuple[Recommendation, ...] = (
    STATE_FEEDBACK,
    pressure_feedback.RECOMMENDATION,
    semi_active_damper.RECOMMENDATION,
    damper_outside.RECOMMENDATION,
    VALVES,
    FRICTION,
    LEAD_LAG,
    *DESIGN_RECOMMENDATIONS,
)
"""Every chapter 6 recommendation built, in the thesis's order; an item adds its entry here
(the summary, ``phact.report.chapter6``, shows those whose ``ch6.<key>.*`` metrics exist)."""
