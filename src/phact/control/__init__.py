"""Controllers: the law that sets the servo current from the command and the measurements.

Each is one module with a frozen dataclass that subclasses
:class:`~phact.control.base.Controller` and registers its ``KIND`` (see
:mod:`phact.components`). New controllers are new modules; the integrator never changes. A
law seen through the rig's signal path and pressure sensors is its variant, composed from it
(:mod:`phact.control.variants`).
"""

from phact.control.base import Controller
from phact.control.feedback import (
    FeedbackWithPressureSensors,
    FeedbackWithSignalPath,
    PositionVelocityForceFeedback,
)
from phact.control.impedance import (
    ImpedanceController,
    ImpedanceWithPressureSensors,
    ImpedanceWithSignalPath,
)
from phact.control.lead_lag import ImpedanceLeadLag
from phact.control.open_loop import OpenLoop
from phact.control.position import PositionFeedback
from phact.control.semi_active import SemiActiveImpedance
from phact.control.state_feedback import ObserverStateFeedback
from phact.control.state_feedback_impedance import StateFeedbackImpedance

__all__ = [
    "Controller",
    "FeedbackWithPressureSensors",
    "FeedbackWithSignalPath",
    "ImpedanceController",
    "ImpedanceLeadLag",
    "ImpedanceWithPressureSensors",
    "ImpedanceWithSignalPath",
    "ObserverStateFeedback",
    "OpenLoop",
    "PositionFeedback",
    "PositionVelocityForceFeedback",
    "SemiActiveImpedance",
    "StateFeedbackImpedance",
]
