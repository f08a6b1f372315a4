"""The observer state feedback as an impedance controller: a target stiffness and damping (6.3.2.2).

Chapter 6's item 1 asked the full-state law for an impedance at the port, as the impedance
law of eq. 5.11 is asked for K_x and K_v. Given a target stiffness K_t [N/m] and damping
B_t [N s/m], :func:`phact.analysis.linear.state_feedback.impedance_design` places the pair of
the ram and payload at w with damping ratio B_t / (2 sqrt(K_t M)) (0.7 where B_t = 0), the
load pressure and spool beyond it and the observer 4 times faster, and finds w so that the
linear model's static port stiffness, observer in the loop, is K_t. The controller that runs
is :class:`~phact.control.state_feedback.ObserverStateFeedback` with that gain; this kind is
how a scenario file asks for it.
"""

from __future__ import annotations

from phact.components import Key
from phact.control.position import COMMAND_KEY
from phact.control.state_feedback import ObserverStateFeedback, scenario_design_model
from phact.errors import ScenarioError
from phact.units import DAMPING, STIFFNESS

__all__ = ["StateFeedbackImpedance"]


class StateFeedbackImpedance(ObserverStateFeedback):
    """The observer state feedback designed, when the scenario is read, to render
    ``stiffness`` K_t [N/m] and ``damping`` B_t [N s/m] about the set-point ``command`` x_set
    [m] on the linear model of the scenario's actuator and payload (eqs. 4.3-4.5).

    What runs is an ``ObserverStateFeedback``; in Python the same design is
    ``StateFeedbackImpedance.designed(signal, linear_model, stiffness, damping)``.
    """

    KIND = "state_feedback_impedance"
    KEYS = (
        COMMAND_KEY,
        Key("stiffness", STIFFNESS, "the target stiffness K_t at the port, > 0"),
        Key("damping", DAMPING, "the target damping B_t at the port (0: damping ratio 0.7)",
            default=0.0),
    )

    @classmethod
    def designed(cls, signal, linear_model, stiffness: float,
                 damping: float = 0.0) -> ObserverStateFeedback:
        """The law for K_t = ``stiffness`` [N/m] and B_t = ``damping`` [N s/m] on
        ``linear_model`` (a ``LinearParameters``), set-point ``signal`` [m]."""
        from phact.analysis.linear.state_feedback import impedance_design

        design, observer = impedance_design(linear_model, stiffness, damping)
        return ObserverStateFeedback.from_design(signal, design, observer)

    @classmethod
    def from_scenario(cls, values: dict, context) -> ObserverStateFeedback:
        """Designed on the scenario's linear model (``scenario_design_model``)."""
        stiffness, damping = values["stiffness"], values.get("damping", 0.0)
        if not stiffness > 0.0:
            raise ScenarioError("control.stiffness", stiffness,
                                'must be a positive target stiffness, e.g. "300 lbf/ft" '
                                "(state feedback renders a spring)")
        if not damping >= 0.0:
            raise ScenarioError("control.damping", damping,
                                'must be a target damping >= 0, e.g. "5 lbf*s/ft"')
        lp = scenario_design_model(context, cls.KIND)
        return cls.designed(values["signal"], lp, stiffness, damping)
