"""Item 1 of chapter 6 (Sec. 6.3.2.2): full-state feedback with a position observer as an
impedance controller, measured on the non-linear model.

The law is ``phact.control.state_feedback.ObserverStateFeedback``: I = -K x_hat, the four
states [x, v, P_L - P_R, z] estimated from the position alone, its gain by pole placement on
the linear model of eqs. 4.3-4.5 (``phact.analysis.linear.state_feedback``). As an impedance
controller it is asked for a target stiffness K_t and damping B_t at the port:

- the pair of the ram and payload M at w and damping ratio zeta = B_t / (2 sqrt(K_t M))
  (0.7 where no damping is asked), the load pressure's pole at -3 w and the spool's at
  -(1/T + 3 w); the observer's poles 4 times the controller's;
- w is found (bisection in log w) so that the design model's static port stiffness, the
  external force over the deflection it holds, is K_t (pole placement alone fixes the free
  response, not the port's static stiffness).

The design model is the set's own linearization where the linear model describes it
(``thesis1983``), else Table 4-I's identified model (``thesis1983_linear``, damper at a_d =
1, the model the thesis says makes the system 'both controllable and observable'): so on the
rig set the law meets dynamics (lines, a leaking valve) it was not designed for. What the port
then renders is measured on the compiled system (``merit.port_impedance``): its static
stiffness and Re Z at the target's natural frequency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.state_feedback import ackermann, impedance_design
from phact.control.state_feedback import ObserverStateFeedback
from phact.errors import ParameterError
from phact.experiments.base import Metric, Reproduction
from phact.experiments.chapter6 import merit
from phact.experiments.chapter6.baseline import SETS, figure_values, measure
from phact.experiments.chapter6.design import Curve, Sweeps
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters, load_linear_parameters, load_parameter_set
from phact.parameters.linear import LinearParameters
from phact.signals import Step
from phact.units import convert

__all__ = ["STATE_FEEDBACK", "StateFeedbackLoop", "ackermann", "loop_for",
           "rendered_impedance", "state_feedback_impedance"]

STATE_FEEDBACK = merit.Recommendation(
    "state_feedback", "Full-state feedback with an observer (position measured)", "6.3.2.2",
    "'a strong possibility that the system can be stabilized over a wider range of "
    "impedances using full state feedback' (p. 117)")

DESIGN_SET, DESIGN_CASE = "thesis1983_linear", "damper_1.0"
TARGETS_LBF_PER_FT = (30.0, 100.0, 300.0, 1000.0, 3000.0)
TARGET_DAMPING_LBF_S_PER_FT = 5.0
"""The targets measured: K_t from the compliant end to beyond Table 5-I's 2050 lbf/ft, each
with B_t = 5 lbf s/ft (Fig. 5-6's damping)."""


@dataclass(frozen=True)
class StateFeedbackLoop:
    """A :class:`merit.Loop`: the observer state feedback designed for each (K_t, B_t) on
    ``design_model`` (None: the actuator's own linearization with ``payload`` [kg])."""

    design_model: LinearParameters | None = None
    payload: float = merit.PAYLOAD

    def model(self, actuator: ActuatorParameters) -> LinearParameters:
        """The linear model the gains are designed on."""
        if self.design_model is not None:
            return self.design_model
        if not actuator.thesis_parts:
            raise ParameterError("design_model", None,
                                 f"{actuator.name} has parts the linear model does not "
                                 "describe: pass a design model (e.g. Table 4-I's)")
        return linearize(actuator, RigidPayload(mass=self.payload))

    def design(self, actuator: ActuatorParameters, stiffness: float, damping: float):
        """(the StateFeedbackDesign, its observer gain L) for K_t = ``stiffness`` [N/m] and
        B_t = ``damping`` [N s/m] (``state_feedback.impedance_design``)."""
        return impedance_design(self.model(actuator), stiffness, damping)

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> ObserverStateFeedback:
        """The observer state feedback rendering ``stiffness`` and ``damping``, set-point 0."""
        design, gain = self.design(actuator, stiffness, damping)
        return ObserverStateFeedback.from_design(Step(0.0), design, gain)


def loop_for(set_name: str) -> StateFeedbackLoop:
    """The set's own linearization for thesis1983; Table 4-I's model for the rig set."""
    if set_name == merit.RIG_SET:
        return StateFeedbackLoop(load_linear_parameters(DESIGN_SET, DESIGN_CASE))
    return StateFeedbackLoop()


def rendered_impedance(actuator: ActuatorParameters, loop: StateFeedbackLoop, stiffness: float,
                       damping: float) -> tuple[float, float]:
    """(static stiffness [N/m], Re Z at sqrt(K_t/M) [N s/m]) the port renders, from the
    compiled system at rest; (0, nan) where the loop does not decay."""
    controller = loop.controller(actuator, stiffness, damping)
    port = merit.closed_port(actuator, controller, loop.payload)
    if np.max(np.linalg.eigvals(port.A).real) >= 0.0:
        return 0.0, math.nan
    mass = actuator.actuator_mass + loop.payload
    omega_n = math.sqrt(stiffness / mass)
    low = 1e-3 * omega_n
    impedance = port.responses(np.array([low, omega_n]))[0]
    return float(-low * impedance[0].imag + mass * low**2), float(impedance[1].real)


SIMULATED_TARGET_LBF_PER_FT = 300.0
SIMULATED_PUSH_LBF = 10.0
SIMULATED_DURATION = 3.5
"""The large-signal check: a 10 lbf push held on the port of a 300 lbf/ft target (0.4 in of
deflection), friction removed so that the deflection is the spring's alone, over 3.5 s (the
push sets off a slow swing of about 0.8 s that has died out by 3 s); the mean of the last
0.5 s."""


def simulated_stiffness(actuator: ActuatorParameters, loop: StateFeedbackLoop,
                        stiffness: float, damping: float, push: float,
                        duration: float = SIMULATED_DURATION) -> float:
    """``push`` [N] over the deflection [m] it holds at the end of a run of the non-linear
    model (friction removed) under the law for ``stiffness`` and ``damping``; 0 where the
    run fails, the ram is pushed the wrong way or it has not settled (its last 0.5 s span
    more than a tenth of the deflection)."""
    from phact.errors import PhysicalRangeError
    from phact.loads import ShakenPayload
    from phact.simulation import InitialState, Simulation

    smooth = actuator.without_friction()
    simulation = Simulation(smooth, ShakenPayload(mass=loop.payload, force_offset=push),
                            loop.controller(smooth, stiffness, damping),
                            InitialState.at_null(smooth))
    try:
        result = simulation.run(duration)
    except PhysicalRangeError:
        return 0.0
    late = np.asarray(result.time) >= duration - 0.5
    held = np.asarray(result["position"])[late]
    deflection = float(np.mean(held))
    if deflection <= 0.0 or np.ptp(held) > 0.1 * deflection:  # pushed back, or not settled
        return 0.0
    return push / deflection


def _z_width_stiffness(actuator: ActuatorParameters, loop: StateFeedbackLoop) -> float:
    best = 0.0
    for k in np.geomspace(convert(10.0, "lbf/ft", "N/m"), convert(1e5, "lbf/ft", "N/m"), 9):
        for b in (convert(v, "lbf*s/ft", "N*s/m") for v in (10.0, 100.0)):
            if merit.port_margin(actuator, loop.controller(actuator, float(k), b),
                                 loop.payload) >= 0.0:
                best = float(k)
                break
    return best


def state_feedback_impedance() -> Reproduction:
    """Item 1: the state feedback's rendered impedance against its targets, and its figures."""
    metrics: list[Metric] = []
    targets = np.array([convert(k, "lbf/ft", "N/m") for k in TARGETS_LBF_PER_FT])
    target_damping = convert(TARGET_DAMPING_LBF_S_PER_FT, "lbf*s/ft", "N*s/m")
    stiffness_curves, damping_curves = {}, {}
    names = ("max_stable_stiffness", "min_damping", "catch_force_spike")
    for set_name in SETS:
        actuator, loop = load_parameter_set(set_name), loop_for(set_name)
        rendered = [rendered_impedance(actuator, loop, float(k), target_damping)
                    for k in targets]
        stiffness_curves[set_name] = np.array([convert(r[0], "N/m", "lbf/ft") for r in rendered])
        damping_curves[set_name] = np.array([convert(r[1], "N*s/m", "lbf*s/ft")
                                             for r in rendered])
        for k, (kr, br) in zip(TARGETS_LBF_PER_FT, rendered, strict=True):
            point = f"k{k:g}"
            metrics.append(merit.merit_metric(
                "state_feedback", f"rendered_stiffness.{point}", kr, unit="N/m",
                parameter_set=set_name, source="Sec. 6.3.2.2, p. 117",
                baseline=convert(k, "lbf/ft", "N/m"),
                note=f"target {k:g} lbf/ft, {TARGET_DAMPING_LBF_S_PER_FT:g} lbf s/ft: the port's "
                "static stiffness on the compiled system (0: the loop does not decay); the "
                "expected value here is the target"))
            metrics.append(merit.merit_metric(
                "state_feedback", f"rendered_damping.{point}", br, unit="N*s/m",
                parameter_set=set_name, source="Sec. 6.3.2.2, p. 117", baseline=target_damping,
                note=f"target {k:g} lbf/ft: Re Z at sqrt(K_t/M) on the compiled system; the "
                "expected value is the target damping"))
        pushed = convert(SIMULATED_TARGET_LBF_PER_FT, "lbf/ft", "N/m")
        metrics.append(merit.merit_metric(
            "state_feedback", f"simulated_stiffness.k{SIMULATED_TARGET_LBF_PER_FT:g}",
            simulated_stiffness(actuator, loop, pushed, target_damping,
                                convert(SIMULATED_PUSH_LBF, "lbf", "N")),
            unit="N/m", parameter_set=set_name, source="Sec. 6.3.2.2, p. 117", baseline=pushed,
            note=f"a {SIMULATED_PUSH_LBF:g} lbf push held on the port of the "
            f"{SIMULATED_TARGET_LBF_PER_FT:g} lbf/ft target, the non-linear model run "
            f"{SIMULATED_DURATION:g} s without friction: push over the deflection held (0: "
            "not settled); the expected value is the target"))
        base = figure_values(actuator, names=names)
        metrics += measure("state_feedback", actuator, set_name, loop=loop, names=names,
                           note="observer state feedback designed per target (item 1)",
                           baseline=base)
        metrics.append(merit.merit_metric(
            "state_feedback", "z_width_stiffness", _z_width_stiffness(actuator, loop),
            parameter_set=set_name, source="Colgate and Brown (1994); not in the thesis",
            baseline=figure_values(actuator, names=("z_width_stiffness",))["z_width_stiffness"],
            note="largest K of a log grid (10 to 1e5 lbf/ft, 9 points) the state feedback "
            "renders passively at a B_t of 10 or 100 lbf s/ft (continuous)"))
    x = np.array(TARGETS_LBF_PER_FT)
    curves = {
        "stiffness": Curve("Rendered static stiffness against the target", x,
                           "target K_t (lbf/ft)", "rendered (lbf/ft)",
                           {**stiffness_curves, "target": x}, logx=True, logy=True),
        "damping": Curve(f"Rendered damping (target {TARGET_DAMPING_LBF_S_PER_FT:g} lbf s/ft)",
                         x, "target K_t (lbf/ft)", "Re Z(j w_n) (lbf s/ft)", damping_curves,
                         logx=True),
    }
    return Reproduction(
        "ch6_state_feedback", "Full-state feedback with an observer as an impedance controller",
        "Item 1 (Sec. 6.3.2.2): full-state feedback and an observer",
        "The observer state feedback designed by pole placement for each target stiffness "
        "(its pair's frequency set so that the design model's static stiffness is the "
        "target) and run on the compiled system of each set: what the port renders, and the "
        "figures of merit. On the rig set the design model is Table 4-I's, which knows "
        "neither the lines nor the leaking valve.",
        metrics=metrics, data=Sweeps(curves),
        settings={"sets": ", ".join(SETS), "observer": "position only, poles 4x",
                  "design model": f"thesis1983: its linearization; rig: {DESIGN_SET} "
                  f"({DESIGN_CASE})", "payload": "0.32 slug"},
    )
