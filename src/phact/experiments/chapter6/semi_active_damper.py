"""Chapter 6, item 3 (6.2.3, 6.3.2.2, 6.4.1-4): the semi-active damper and its two-input law.

The damper's orifice driven online (``phact.dampers.SemiActiveDamper``: a 20 Hz drive, 5 % to
100 % of A_d*, 20 openings per second, beyond the force sensor) under the two-input law
(``phact.control.SemiActiveImpedance``): the servovalve's force loop renders the stiffness, the
orifice the damping. What it takes off the servovalve is measured on the impedance test of Sec.
5.5.1 (``phact.analysis.testbench.impedance_test``: the 10 lb payload pushed by a 10 lbf step),
asked for 300 lbf/ft and 20 lbf s/ft: the rendered K and B fitted to the response, and the peak
servo current and spool travel it took, against the impedance law rendering both with the
servovalve on the unchanged actuator (its damper on the ram, at the set's opening). The
catch (Fig. 5-8) and the figures of merit under the two-input law complete it. Metrics
``ch6.semi_active_damper.*``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from phact.analysis.testbench.impedance_test import measure_impedance
from phact.control import Controller, ImpedanceController, SemiActiveImpedance
from phact.dampers import SemiActiveDamper
from phact.experiments.base import Reproduction
from phact.experiments.chapter6 import merit
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.signals import Step
from phact.units import convert

__all__ = ["DRIVE", "RECOMMENDATION", "TwoInputLoop", "semi_active", "semi_active_damper",
           "servo_effort"]

KEY = "semi_active_damper"
DRIVE = SemiActiveDamper(bandwidth=20.0, min_opening=0.2, max_opening=1.0, rate_limit=20.0,
                         environment_side=1.0)
"""The orifice's drive (assumed: a proportional valve's, well above the 6 Hz air spring), its
least opening 20 % of A_d* (c up to 25 c_1: the default step resolves that damper's rate)."""
STIFFNESS = convert(300.0, "lbf/ft", "N/m")
DAMPING = convert(20.0, "lbf*s/ft", "N*s/m")
PUSH = convert(10.0, "lbf", "N")
"""The step push on the payload (Coulomb friction is taken out of this test: it would hold the
ram within its stiction band and blur the fitted K and B that both laws are compared at)."""
DURATION = 1.0

RECOMMENDATION = merit.Recommendation(
    KEY, "A semi-active damper: the orifice as a second input", "6.2.3, 6.3.2.2, 6.4.1-4",
    '"Add a second control input in the form of dynamic modulation of the hydraulic damper '
    'flow area" (6.4.1-4, p. 119); "Adding a second control input in the form of dynamic '
    "modulation of the damper flow area, though complicating the computation of controller "
    'parameters, will further enhance the system\'s controllability" (6.3.2.2, p. 118)',
)


def semi_active(actuator: ActuatorParameters) -> ActuatorParameters:
    """``actuator`` with its damper driven by :data:`DRIVE`."""
    return actuator.with_parts(damper=DRIVE)


@dataclass(frozen=True)
class TwoInputLoop:
    """The two-input law at inner force gain ``force_gain``: K from the valve, B from the
    orifice (c_1 from the set)."""

    force_gain: float = merit.FORCE_GAIN

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> Controller:
        """``SemiActiveImpedance.for_actuator``."""
        return SemiActiveImpedance.for_actuator(Step(0.0), actuator, stiffness, damping,
                                                self.force_gain)


def servo_effort(actuator: ActuatorParameters, controller: Controller) -> dict[str, float]:
    """The impedance test's fitted K (N/m) and B (N s/m), and the peak |current| (A) and
    |spool position| (m) the servovalve needed."""
    found = measure_impedance(actuator.without_friction(), controller,
                              payload_mass=merit.PAYLOAD, disturbance_force=PUSH,
                              duration=DURATION)
    run = found.run
    return {"rendered_stiffness": found.dynamic_stiffness,
            "rendered_damping": found.damping,
            "peak_current": float(np.max(np.abs(np.asarray(run["current"])))),
            "peak_spool_position": float(np.max(np.abs(np.asarray(run["spool_position"])))),
            "peak_piston_force": float(np.max(np.abs(np.asarray(run["piston_force"]))))}


_UNITS = {"rendered_stiffness": "N/m", "rendered_damping": "N*s/m", "peak_current": "A",
          "peak_spool_position": "m", "peak_piston_force": "N"}
_SOURCE = ("Secs. 6.2.3, 6.3.2.2, 6.4.1-4; phact.experiments.chapter6.semi_active_damper: "
           "300 lbf/ft and 20 lbf s/ft asked, a 10 lbf step on the 10 lb payload, friction off")


def semi_active_damper() -> Reproduction:
    """Item 3 measured on ``thesis1983`` and ``thesis1983_rig``."""
    metrics = []
    for name in (THESIS_SET, merit.RIG_SET):
        actuator = load_parameter_set(name)
        driven = semi_active(actuator)
        base = servo_effort(actuator, ImpedanceController(Step(0.0), STIFFNESS,
                                                          merit.FORCE_GAIN, DAMPING))
        ours = servo_effort(driven, TwoInputLoop().controller(driven, STIFFNESS, DAMPING))
        base["catch_force_spike"] = merit.catch_force_spike(actuator)
        ours["catch_force_spike"] = merit.catch_force_spike(driven, TwoInputLoop())
        metrics += merit.compared_metrics(
            KEY, ours, base, parameter_set=name, source=_SOURCE,
            note=lambda figure, value: (
                "'expected': the impedance law rendering K and B with the servovalve, the "
                "damper on the ram at the set's opening"),
            unit=_UNITS.get,
            # Not a figure of merit: its expected value is this test's.
            formula=lambda figure: (
                "the impedance law rendering K and B with the servovalve on the unchanged "
                "actuator, the same test (this reproduction)" if figure in _UNITS else None))
    return Reproduction(
        f"ch6_{KEY}", RECOMMENDATION.title,
        "Secs. 6.2.3, 6.3.2.2: the damper's flow area as a second input (not built on the rig).",
        "The two-input law (stiffness from the servovalve, damping from the driven orifice "
        "beyond the force sensor) against the impedance law rendering both with the "
        "servovalve: the K and B fitted to the response to a 10 lbf step (friction off), the "
        "peak servo current, spool travel and piston force they took; and Fig. 5-8's catch "
        "spike.",
        metrics=metrics,
        settings={"drive": "20 Hz, 0.05..1 of A_d*, 20 /s, beyond the sensor",
                  "asked": "300 lbf/ft, 20 lbf s/ft"},
    )
