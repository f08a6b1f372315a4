"""The rig set's position loop: its small-signal limit, the same by hand from eqs. 4.3-4.5 of its
valve, against Table 4-I's, and Fig. 3-14's loop coming to rest (Sec. 4.4.1, 3.3.5.4).

Pure position feedback on ``thesis1983_rig``, the 0.32 slug payload. The rest state (the
chambers at the valve's own null balance, the ram free, friction removed) is linearized
numerically from the compiled equations (``phact.analysis.testbench.small_signal``) and the
position gain K_aK_x at which it goes unstable found for each of Table 4-I's damping cases.
The same limit by hand: eqs. 4.3-4.5 with the valve linearized as eqs. 4.1-4.2 say (its flow
gain C_z and load-pressure sensitivity C_P at null, ``phact.model.null.valve_coefficients``),
the chambers' compliance at their own pressure, B_o = b (the damper's c|v|v has no slope at
rest) and the first stage's lag at the set's supply; the exact crossing of its fourth-order
characteristic polynomial (Fig. 4-7). Both are set against Table 4-I's model, which the thesis
says predicted the hardware's limit "quite good" (Sec. 4.4.1), and the lines' share is the
limit with them over the limit without. Fig. 3-14's runs (k_x = 1.3 and 1.7, the damper
fitted) show whether the set comes to rest where the hardware did, "through static friction and
servovalve leakage past the spool near the null position" (Sec. 3.3.5.4).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.small_signal import StabilityLimit, stability_limit
from phact.chambers import MeanPressureChamber, PolytropicChamber
from phact.control import PositionFeedback
from phact.errors import ParameterError
from phact.experiments.base import Metric, Reproduction, thesis_metric
from phact.experiments.chapter6.friction import fig3_14_run
from phact.experiments.rig_calibration import RIG_SET
from phact.lines import NoLine
from phact.loads import RigidPayload
from phact.model.linear import loop_transfer_function
from phact.model.null import null_equilibrium_pressure, valve_coefficients
from phact.parameters import (
    ActuatorParameters,
    LinearParameters,
    Payload,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import dimensionless_position_gain
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = ["by_hand", "position_limit", "rig_position_loop"]

LINEAR_SET = "thesis1983_linear"
"""Table 4-I's linear model, whose critical position gains the rig's are set against."""
CASES = {"no_damper": None, "damper_1.0": 1.0, "damper_0.63": 0.63}
"""Table 4-I's damping cases: the damper's opening a_d (None: the damper removed)."""
SEARCH_GAINS_MA_PER_FT = (0.1, 1e4)
"""The position gains K_aK_x searched for the small-signal limit, mA/ft."""
FIG3_14_KX = (1.3, 1.7)
"""Fig. 3-14's gains (Sec. 3.3.5.4: 28 and 37 mA/ft)."""
REST_WINDOW = 1.0
"""The last seconds of Fig. 3-14's 4 s run over which the ram must be at rest."""
EXPLAINED = "docs/rig.md#the-position-loop"


def _builder(actuator: ActuatorParameters, payload: float):
    """A Simulation at the null rest state under pure position feedback, as a function of the
    position gain K_aK_x (A/m)."""
    initial = InitialState.at_null(actuator)

    def build(gain: float) -> Simulation:
        return Simulation(actuator, RigidPayload(payload, 0.0),
                          PositionFeedback(Step(0.0), gain), initial)

    return build


def position_limit(actuator: ActuatorParameters, payload: float) -> StabilityLimit:
    """The position gain K_aK_x (A/m) at which ``actuator``'s rest state under pure position
    feedback, carrying ``payload`` kg, goes unstable, and the crossing pair's frequency (Hz);
    from the numerical small-signal Jacobian (friction removed, the damper's c|v|v without
    slope at rest)."""
    low, high = (convert(g, "mA/ft", "A/m") for g in SEARCH_GAINS_MA_PER_FT)
    return stability_limit(_builder(actuator, payload), low, high)


def _chamber_scale(actuator: ActuatorParameters, pressure: float) -> tuple[float, float]:
    """(C_air, the factor turning a volume flow at rho_av into one at the chamber's state):
    V*/(2 k P_av), 1 for the thesis's law (eq. 3.20); V*/(2 n P_0), R T* rho_av/P_0 for the
    polytropic chamber at its own pressure P_0, whose inflow is the mass rho_av Q."""
    law = actuator.chamber
    volume = actuator.centre_chamber_volume
    if isinstance(law, MeanPressureChamber):
        return volume / (2.0 * actuator.heat_capacity_ratio * actuator.average_pressure), 1.0
    if isinstance(law, PolytropicChamber):
        enthalpy = actuator.gas_constant * actuator.supply_temperature * actuator.average_density
        return ((volume + law.dead_volume) / (2.0 * law.exponent * pressure),
                enthalpy / pressure)
    raise ParameterError("chamber.kind", law.KIND, "has no hand model of eq. 4.4 here: use "
                         "the mean-pressure or the polytropic chamber")


def by_hand(actuator: ActuatorParameters, payload: float) -> LinearParameters:
    """Eqs. 4.3-4.5 of ``actuator`` at its null rest state, its valve as eqs. 4.1-4.2 linearize
    it (the lines left out: eqs. 4.3-4.5 have none): C_air and the flow scale of its chamber
    law, G_o = C_z K_s A_p, C_1 = C_P/2 + R_al, B_o = b, T at the set's supply."""
    pressure = null_equilibrium_pressure(actuator)
    flow_gain, sensitivity = valve_coefficients(actuator, pressure)
    compliance, scale = _chamber_scale(actuator, pressure)
    plain = actuator.with_thesis_parts().with_overrides(damper_installed=False)
    base = linearize(plain, Payload(payload, 0.0), OperatingPoint.at_rest(plain, pressure))
    lag = 1.0 / actuator.valve.fastest_rate(actuator.spool_time_constant,
                                            actuator.supply_pressure)
    return replace(base, air_compliance=compliance, spool_time_constant=lag,
                   flow_gain=scale * flow_gain * actuator.spool_gain * actuator.piston_area,
                   leakage=scale * (0.5 * sensitivity + actuator.leakage_coefficient),
                   damping=actuator.viscous_damping,
                   operating_point=f"null rest, both chambers at {pressure:.6g} Pa")


def _case(actuator: ActuatorParameters, opening: float | None) -> ActuatorParameters:
    if opening is None:
        return actuator.with_overrides(damper_installed=False)
    return actuator.with_overrides(damper_installed=True, damper_opening=opening)


_SOURCE = ("Sec. 4.4.1, p. 75: with position feedback only, 'the model's prediction of the "
           "stability limit for this simple case is quite good' (Fig. 4-8, damper removed); "
           "Fig. 4-10: the damper raises it")


def _limit_metrics(rig: ActuatorParameters, payload: float) -> list[Metric]:
    metrics = []
    hand = critical_gain(loop_transfer_function(by_hand(rig, payload), "position",
                                                spool_dynamics=True))
    for case, opening in CASES.items():
        limit = position_limit(_case(rig, opening), payload)
        table = critical_gain(loop_transfer_function(load_linear_parameters(LINEAR_SET, case),
                                                     "position", spool_dynamics=True))
        metrics.append(thesis_metric(
            f"rig.position_loop_4_4_1.{case}.critical_position_gain", limit.gain, "A/m",
            "mA/ft", _SOURCE, parameter_set=RIG_SET, expected=table.gain,
            expected_formula=f"Table 4-I ({case}), Fig. 4-7 fourth order (T = 8 ms): the exact "
            "crossing of its characteristic polynomial; the thesis prints no critical gain",
            note=f"the rig set's null rest state (ram free, friction removed) under K_aK_x "
            f"alone goes unstable here (k_x = {dimensionless_position_gain(rig, limit.gain):.3g}"
            f"), a pair at {limit.frequency:.3g} Hz crossing; Table 4-I's model at k_x = "
            f"{dimensionless_position_gain(rig, table.gain):.3g}; by hand (eqs. 4.3-4.5 of the "
            f"set's valve, no lines, any damper: c|v|v has no slope at rest) "
            f"{convert(hand.gain, 'A/m', 'mA/ft'):.4g} mA/ft",
        ))
    bare = _case(rig, None)
    with_lines = position_limit(bare, payload)
    without = position_limit(bare.with_parts(line=NoLine()), payload)
    metrics += [
        Metric("rig.position_loop_4_4_1.by_hand_over_jacobian", hand.gain / without.gain, "1",
               "eqs. 4.1-4.5 against the compiled equations", parameter_set=RIG_SET,
               expected=1.0, expected_formula="the same linearization, by hand and numerically",
               note="the hand model's critical K_aK_x over the Jacobian's without the lines, "
               "damper removed: the linearized valve of eqs. 4.1-4.2 checked"),
        Metric("rig.position_loop_4_4_1.line_gain_ratio", with_lines.gain / without.gain, "1",
               "Sec. 4.4.2, p. 80: 'transport delay in the air supply lines'",
               parameter_set=RIG_SET,
               note=f"the limit with the set's lines over that without them, damper removed "
               f"({convert(without.gain, 'A/m', 'mA/ft'):.3g} mA/ft without, "
               f"{without.frequency:.3g} Hz)"),
    ]
    return metrics


def rig_position_loop() -> Reproduction:
    """Sec. 4.4.1 on the rig set: the small-signal critical position gain of each Table 4-I
    case, by hand and numerically, against Table 4-I's; Fig. 3-14's loop at rest or not."""
    rig = load_parameter_set(RIG_SET)
    payload = load_payload(RIG_SET).mass
    metrics = _limit_metrics(rig, payload)
    runs = {}
    for kx in FIG3_14_KX:
        run = fig3_14_run(rig, kx)
        runs[f"k_x = {kx:g}"] = run
        late = run.time >= run.time[-1] - REST_WINDOW
        metrics.append(thesis_metric(
            f"rig.fig3_14_rest.kx_{kx:g}.peak_to_peak", float(np.ptp(run["position"][late])),
            "m", "in", "Sec. 3.3.5.4, p. 61: 'the real actuator comes to rest near the command "
            "position'", parameter_set=RIG_SET,
            note=f"peak to peak of Fig. 3-14's run on the rig set (damper fitted, a step of "
            f"0.1 x*) over its last {REST_WINDOW:g} s; one of the targets the set was fitted "
            "to (at most 1 mm)"))
    return Reproduction(
        "rig_position_loop", "The rig set's position loop against Table 4-I's limits",
        "Section 4.4.1, Figures 4-8 and 4-10, and Fig. 3-14 on the identified rig set",
        "Pure position feedback on the rig set, the 0.32 slug payload: the position gain at "
        "which its null rest state goes unstable (compiled equations linearized numerically, "
        "ram free), for each Table 4-I damping case, beside the critical gain of Table 4-I's "
        "own linear model and the same limit by hand from eqs. 4.3-4.5 of the set's valve; "
        "the lines' share; and Fig. 3-14's runs on the set (damper fitted), shown.",
        runs=runs, metrics=metrics,
        settings={"parameter set": RIG_SET, "linear set": LINEAR_SET,
                  "search": f"K_aK_x {SEARCH_GAINS_MA_PER_FT[0]:g} to "
                  f"{SEARCH_GAINS_MA_PER_FT[1]:g} mA/ft, to 1 %"},
    )
