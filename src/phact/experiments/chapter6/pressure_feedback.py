"""Chapter 6, item 2 (6.3.1, 6.4.2-2): chamber pressure sensors and transient-pressure feedback.

The actuator instrumented with a dynamic pressure transducer in each chamber (500 Hz, 0.05 psi
of noise) and the measured load pressure high-passed (corner 1 Hz) fed back to the valve
(``phact.control.pressure``), on the impedance law and on Fig. 3-14's position loop, measured on
the figures of merit (``merit``) against the unchanged actuator of the same set. Metrics
``ch6.pressure_feedback.*`` (``rig.`` first on the rig set).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.testbench.response import limit_cycle
from phact.analysis.testbench.small_signal import rest_poles, stability_limit
from phact.control import Controller, ImpedanceController, PositionVelocityForceFeedback
from phact.errors import ParameterError
from phact.experiments.base import Reproduction
from phact.experiments.chapter6 import merit
from phact.loads import RigidPayload, ShakenPayload
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = [
    "CORNER",
    "PRESSURE_GAIN",
    "RECOMMENDATION",
    "SENSORS",
    "PressureFeedbackLoop",
    "largest_stable_gain",
    "position_loop_damping_ratio",
    "pressure_feedback",
    "pressure_gain",
]

KEY = "pressure_feedback"
PRESSURE_GAIN = 0.3
"""k_p = K_aK_p P*/I*, the dimensionless transient-pressure gain measured: on eqs. 4.3-4.5 it
lifts Fig. 3-14's dominant damping ratio from 0.07 to 0.14 (0.33 at k_p = 1,
tests/integration/test_chapter6_sensors.py); on the rig set it is just below the gain at which
the rig's high-frequency mode (its lines, the force loop's limit of Sec. 4.4.2) goes unstable."""
GAIN_SEARCH = (0.01, 30.0)
"""The k_p searched for the largest stable transient-pressure gain at the compliant end."""
CORNER = 1.0
"""Hz, the high-pass's corner: below the 6 Hz air spring, so that the spring's transients are
fed back and the static load pressure (what holds a load) is not."""
SENSORS = {"pressure_sensor_bandwidth": 500.0,
           "pressure_noise": convert(0.05, "psi", "Pa"), "pressure_noise_bandwidth": 500.0}
"""The chamber sensors: 500 Hz and 0.05 psi RMS, a strain-gauge transducer's (assumed)."""

RECOMMENDATION = merit.Recommendation(
    KEY, "Chamber pressure sensors and transient-pressure feedback", "6.3.1, 6.4.2-2",
    '"instrument the air cylinder with dynamic pressure transducers (one for each chamber) as '
    "transient pressure feedback (the negative derivative of pressure) has been shown to be an "
    'effective method of increasing closed-loop stability in pneumatic servo-systems" (6.3.1, '
    'p. 117)',
)


def pressure_gain(actuator: ActuatorParameters, k_p: float = PRESSURE_GAIN) -> float:
    """K_aK_p = k_p I*/P*, A/Pa."""
    ref = reference_variables(actuator)
    return k_p * ref.current * actuator.piston_area / ref.force


def _options(actuator: ActuatorParameters, k_p: float) -> dict[str, float]:
    return {"pressure_feedback_gain": pressure_gain(actuator, k_p),
            "pressure_feedback_corner": CORNER, **SENSORS}


@dataclass(frozen=True)
class PressureFeedbackLoop:
    """The impedance law (eq. 5.11, ``merit.FORCE_GAIN``) with transient-pressure feedback of
    dimensionless gain ``k_p``."""

    k_p: float = PRESSURE_GAIN
    force_gain: float = merit.FORCE_GAIN

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> Controller:
        """``ImpedanceController`` with the pressure sensors and their feedback."""
        return ImpedanceController(Step(0.0), stiffness, self.force_gain, damping,
                                   **_options(actuator, self.k_p))


def _position_loop(actuator: ActuatorParameters, k_p: float, command: float = 0.0):
    ref = reference_variables(actuator)
    kx = merit.LIMIT_CYCLE_GAIN * ref.current / ref.position
    options = _options(actuator, k_p) if k_p else {}
    signal = Step(amplitude=command, start=0.01)
    return PositionVelocityForceFeedback(signal, kx, **options)


def position_loop_damping_ratio(actuator: ActuatorParameters, k_p: float) -> float:
    """The damping ratio of the dominant pair of Fig. 3-14's loop (k_x = 1.3) at rest, the
    ram free (``small_signal``), with transient-pressure feedback of gain ``k_p``."""
    poles = rest_poles(Simulation(actuator.without_friction(), RigidPayload(mass=merit.PAYLOAD),
                                  _position_loop(actuator, k_p),
                                  InitialState.at_null(actuator)))
    pair = min((p for p in poles if p.imag > 1e-3), key=abs)
    return float(-pair.real / abs(pair))


def _limit_cycle(actuator: ActuatorParameters, k_p: float) -> float:
    """Fig. 3-14's limit cycle (as ``merit.limit_cycle_amplitude``) with the feedback."""
    ref = reference_variables(actuator)
    controller = _position_loop(actuator, k_p, 0.1 * ref.position)
    result = Simulation(actuator, ShakenPayload(mass=merit.PAYLOAD), controller,
                        InitialState.at_null(actuator)).run(merit.LIMIT_CYCLE_DURATION)
    cycle = limit_cycle(np.asarray(result.time), np.asarray(result["position"]),
                        after=merit.LIMIT_CYCLE_SETTLE)
    return cycle.amplitude if cycle.cycles >= 2 else 0.0


def largest_stable_gain(actuator: ActuatorParameters) -> tuple[float, bool]:
    """The k_p at which the impedance law at the compliant end (K = 30 lbf/ft, B = 0) stops
    decaying at rest, and whether one was found in ``GAIN_SEARCH`` (else its top)."""
    def build(k_p: float) -> Simulation:
        return merit.rest_simulation(
            actuator, PressureFeedbackLoop(k_p).controller(actuator, merit.SOFT_STIFFNESS, 0.0))
    limit = stability_limit(build, *GAIN_SEARCH, rtol=0.02)
    return limit.gain, limit.found


def _stiffness_limit(actuator: ActuatorParameters, loop) -> float:
    try:
        return merit.max_stable_stiffness(actuator, loop).gain
    except ParameterError:
        return 0.0  # unstable already at the softest stiffness searched


def _figures(actuator: ActuatorParameters, k_p: float) -> dict[str, float]:
    loop = PressureFeedbackLoop(k_p) if k_p else merit.ImpedanceLoop()
    return {
        "max_stable_stiffness": _stiffness_limit(actuator, loop),
        "min_damping": merit.min_damping(actuator, loop),
        "catch_force_spike": merit.catch_force_spike(actuator, loop),
        "limit_cycle_amplitude": _limit_cycle(actuator, k_p),
        "position_loop_damping_ratio": position_loop_damping_ratio(actuator, k_p),
    }


_SOURCE = ("Secs. 6.3.1, 6.4.2-2; phact.experiments.chapter6.pressure_feedback: k_p = 0.3, "
           "corner 1 Hz, sensors 500 Hz and 0.05 psi RMS")


_DAMPING_RATIO = "position_loop_damping_ratio"
"""The one figure not of merit: dimensionless, its expected value the loop's without feedback."""


def pressure_feedback() -> Reproduction:
    """Item 2 measured on ``thesis1983`` and ``thesis1983_rig``."""
    metrics = []
    for name in (THESIS_SET, merit.RIG_SET):
        actuator = load_parameter_set(name)
        base, ours = _figures(actuator, 0.0), _figures(actuator, PRESSURE_GAIN)
        metrics += merit.compared_metrics(
            KEY, ours, base, parameter_set=name, source=_SOURCE,
            note=lambda figure, value: (
                "" if math.isfinite(value) else "not reached within the search"),
            unit=lambda figure: "1" if figure == _DAMPING_RATIO else None,
            formula=lambda figure: (
                "the same loop without the pressure feedback (this reproduction)"
                if figure == _DAMPING_RATIO else None))
        gain, found = largest_stable_gain(actuator)
        metrics.append(merit.merit_metric(
            KEY, "largest_stable_pressure_gain", gain, parameter_set=name, source=_SOURCE,
            unit="1", note=("k_p = K_aK_p P*/I* at which the compliant impedance loop (30 "
                            "lbf/ft) goes unstable" if found else
                            f"stable to the top of the search, k_p = {GAIN_SEARCH[1]:g}")))
    return Reproduction(
        f"ch6_{KEY}", RECOMMENDATION.title,
        "Secs. 6.3.1, 6.4.2-2: dynamic pressure transducers in both chambers and transient "
        "pressure feedback (not built on the rig).",
        "Each figure with the feedback (k_p = K_aK_p P*/I* = 0.3, HP corner 1 Hz, 500 Hz sensors "
        "with 0.05 psi of noise) on the impedance law at K_aK_F = 0.1 mA/lbf and on Fig. "
        "3-14's position loop (limit cycle, damping ratio of its dominant pair); 'expected' "
        "is the unchanged actuator's value.",
        metrics=metrics,
        settings={"k_p": f"{PRESSURE_GAIN}", "corner": f"{CORNER} Hz",
                  "sensors": "500 Hz, 0.05 psi RMS"},
    )
