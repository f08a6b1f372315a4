"""Chapter 6, item 4 (5.5.1, 6.2.3.1, 6.4.1-5): the damper beyond the force sensor.

The same passive damper (the set's, at its opening) moved from the ram, inside the force loop,
to the port beyond the force sensor (``phact.dampers.EnvironmentSideDamper``), measured on the
figures of merit against the unchanged actuator of the same set, under the impedance law at
``merit.FORCE_GAIN``. The damper's square law (eq. 5.6) has no slope at rest, so the
small-signal figures take it as its describing-function damping at 1 ft/s (``merit``'s
``DAMPING_VELOCITY``): inside the loop as viscous damping on the ram
(``merit.with_equivalent_damper``), beyond it as damping on the payload, in parallel with the
port. The runs (the catch, the backdriving push) keep the square law itself. Metrics
``ch6.damper_outside.*``.
"""

from __future__ import annotations

import math

from phact.analysis.testbench.small_signal import stability_limit
from phact.dampers import EnvironmentSideDamper
from phact.elements.damper import describing_function_damping
from phact.errors import ParameterError
from phact.experiments.base import Reproduction
from phact.experiments.chapter6 import merit
from phact.loads import ShakenPayload
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.simulation import InitialState, Simulation

__all__ = ["RECOMMENDATION", "SMALL_OPENING", "damper_outside", "equivalent_stiffness_limit",
           "outside"]

KEY = "damper_outside"
SMALL_OPENING = 0.2
"""The smaller opening also measured: "especially as the damper flow area is reduced"."""

RECOMMENDATION = merit.Recommendation(
    KEY, "The damper on the environment side of the force sensor", "5.5.1, 6.2.3.1, 6.4.1-5",
    '"placing the passive hydraulic damper on the environment side of the force transducer ... '
    "should allow very high pneumatic stiffness with improved stability, especially as the "
    "damper flow area is reduced. However, backdrivability at the other impedance extreme "
    'will correspondingly suffer unless careful attention is given to damper design" (5.5.1, '
    "pp. 95-96)",
)


def outside(actuator: ActuatorParameters) -> ActuatorParameters:
    """``actuator`` with its damper beyond the force sensor."""
    return actuator.with_parts(damper=EnvironmentSideDamper())


def equivalent_stiffness_limit(actuator: ActuatorParameters, beyond: bool,
                               loop=None) -> float:
    """The largest stable commanded stiffness, N/m, with the damper as its describing-function
    damping b_eq at 1 ft/s: on the ram (``beyond`` False) or on the payload (True); 0 where
    the loop is unstable already at the softest stiffness searched."""
    loop = merit.ImpedanceLoop() if loop is None else loop
    if not beyond:
        try:
            return merit.max_stable_stiffness(merit.with_equivalent_damper(actuator), loop).gain
        except ParameterError:
            return 0.0
    extra = describing_function_damping(actuator.damper_force_coefficient,
                                        merit.DAMPING_VELOCITY)
    bare = actuator.with_overrides(damper_installed=False)

    def build(stiffness: float) -> Simulation:
        return Simulation(bare, ShakenPayload(mass=merit.PAYLOAD, damping=extra),
                          loop.controller(bare, stiffness, 0.0), InitialState.at_null(bare))
    try:
        return stability_limit(build, *merit.STIFFNESS_SEARCH, rtol=0.02).gain
    except ParameterError:
        return 0.0


def _min_damping(actuator: ActuatorParameters, beyond: bool) -> float:
    if not beyond:
        return merit.min_damping(actuator)
    # Beyond the sensor the damper is in parallel with the port: Re Z adds b_eq.
    bare = actuator.with_overrides(damper_installed=False)
    return merit.min_damping(bare) + describing_function_damping(
        actuator.damper_force_coefficient, merit.DAMPING_VELOCITY)


def _figures(actuator: ActuatorParameters, beyond: bool) -> dict[str, float]:
    placed = outside(actuator) if beyond else actuator
    narrow = actuator.with_overrides(damper_opening=SMALL_OPENING)
    return {
        # As the baseline measures it: the square law has no slope at rest, so this small
        # signal sees no damper on either side of the sensor.
        "max_stable_stiffness": merit.max_stable_stiffness(placed).gain,
        "max_stable_stiffness.equivalent_damper": equivalent_stiffness_limit(actuator, beyond),
        "max_stable_stiffness.equivalent_damper_20pct": equivalent_stiffness_limit(narrow,
                                                                                   beyond),
        "min_damping": _min_damping(actuator, beyond),
        "backdrive_force_force_feedback": merit.backdrive_force(placed, merit.ImpedanceLoop()),
        "catch_force_spike": merit.catch_force_spike(placed),
    }


_SOURCE = ("Secs. 5.5.1, 6.2.3.1, 6.4.1-5; phact.experiments.chapter6.damper_outside: the "
           "set's damper beyond the force sensor, impedance law at 0.1 mA/lbf")


def damper_outside() -> Reproduction:
    """Item 4 measured on ``thesis1983`` and ``thesis1983_rig``."""
    metrics = []
    for name in (THESIS_SET, merit.RIG_SET):
        actuator = load_parameter_set(name)
        base, ours = _figures(actuator, False), _figures(actuator, True)
        metrics += merit.compared_metrics(
            KEY, ours, base, parameter_set=name, source=_SOURCE,
            note=lambda figure, value: (
                "the same actuator with the damper on the ram ('expected')" if
                math.isfinite(value) else "the push never moved the ram"),
            unit=lambda figure: "N/m" if figure.startswith("max_stable_stiffness") else None,
            formula=lambda figure: (
                "the same limit with the damper's b_eq at 1 ft/s on the ram, inside the force "
                "loop (this reproduction)" if "equivalent_damper" in figure else None))
    return Reproduction(
        f"ch6_{KEY}", RECOMMENDATION.title,
        "Secs. 5.5.1, 6.2.3.1: the damper beyond the force transducer (not built on the rig).",
        "Each figure with the set's damper beyond the force sensor; 'expected' is the same "
        "actuator with the damper on the ram, inside the force loop (the rig). The stiffness "
        "limit as the baseline measures it sees no damper (no slope at rest); its "
        "'equivalent_damper' variants and the minimum damping take the damper as its "
        "describing-function damping at 1 ft/s (at the set's opening and at 20 %); the catch "
        "and the backdriving push run the square law.",
        metrics=metrics,
        settings={"damper": "environment_side", "small opening": f"{SMALL_OPENING}"},
    )
