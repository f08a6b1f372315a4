"""The rig set's position loop: its small-signal critical gain beside Table 4-I's (Sec. 4.4.1).

Fig. 3-14's position loop (k_x = 1.3 and 1.7, eq. 3.32) run on ``thesis1983_rig`` oscillates
at about 5 Hz whatever the friction law (docs/chapter6-friction.md). This reproduction,
``rig_position_loop``, says why: the rest state under pure position feedback, linearized
numerically from the compiled equations (``phact.analysis.testbench.small_signal``: the ram
free, the chambers at 0.8 P_s), goes unstable at a position gain K_aK_x of its own, set here
against the critical gains of Table 4-I's linear model (Fig. 4-7, fourth order, the hardware's
fitted G_o and B_o), which the thesis says predicted the hardware's limit "quite good" (Sec.
4.4.1). Two ratios split the cause between the jet-pipe valve and the lines: the gain enters
the characteristic polynomial only as G_o K_aK_x (Fig. 4-7), so the limit scales as 1/G_o and
the linear valve's limit over the rig's is the null gain; and the limit with the lines over
the limit without them. Past the limit, Fig. 3-14's runs on the set are set against the
amplitude at which the non-linearities' describing functions lift the critical gain to the
loop's (docs/rig.md, "The position loop").
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.response import limit_cycle
from phact.analysis.testbench.small_signal import StabilityLimit, stability_limit
from phact.control import PositionFeedback
from phact.control.base import dimensional_gain
from phact.elements.damper import (
    coulomb_describing_function_damping,
    damper_force_coefficient,
    damper_opening,
    describing_function_damping,
)
from phact.errors import ParameterError
from phact.experiments.base import Metric, Reproduction, thesis_metric
from phact.experiments.chapter6.friction import fig3_14_run
from phact.experiments.chapter6.merit import LIMIT_CYCLE_SETTLE
from phact.experiments.rig_calibration import RIG_SET
from phact.lines import NoLine
from phact.loads import RigidPayload
from phact.model.linear import loop_transfer_function
from phact.parameters import (
    ActuatorParameters,
    LinearParameters,
    Payload,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import dimensionless_position_gain, reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert
from phact.valves.jet_pipe import JetPipeValve, shape_constant

__all__ = [
    "at_rest",
    "describing_function_amplitude",
    "describing_function_model",
    "position_limit",
    "rig_position_loop",
]

LINEAR_SET = "thesis1983_linear"
"""Table 4-I's linear model, whose critical position gains the rig's are set against."""
CASES = {"no_damper": None, "damper_1.0": 1.0, "damper_0.63": 0.63}
"""Table 4-I's damping cases: the damper's opening a_d (None: the damper removed)."""
SEARCH_GAINS_MA_PER_FT = (0.1, 1e4)
"""The position gains K_aK_x searched for the small-signal limit, mA/ft."""
FIG3_14_KX = (1.3, 1.7)
"""Fig. 3-14's gains (Sec. 3.3.5.4: 28 and 37 mA/ft)."""
EXPLAINED = "docs/rig.md#the-position-loop"
"""Where the rig's position limit, below Table 4-I's, is explained."""


def _builder(actuator: ActuatorParameters, payload: float):
    """A Simulation at rest about 0.8 P_s under pure position feedback, as a function of the
    position gain K_aK_x (A/m)."""
    rest = 0.8 * actuator.supply_pressure
    initial = InitialState(pressure_left=rest, pressure_right=rest)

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


def at_rest(actuator: ActuatorParameters, payload: float,
            chamber_pressure: float | None = None) -> LinearParameters:
    """Eqs. 4.3-4.5 by hand for a jet-pipe set: the thesis's linearization of the same set with
    the linear valve (``linearize``, both chambers at ``chamber_pressure``, default 0.8 P_s,
    the damper removed), its flow gain G_o times the jet-pipe's null gain (the opening's slope
    at null, ``phact.valves.jet_pipe``). The lines are left out (eqs. 4.3-4.5 have none)."""
    plain = actuator.with_thesis_parts().with_overrides(damper_installed=False)
    point = OperatingPoint.at_rest(plain, chamber_pressure)
    linear = linearize(plain, Payload(payload, 0.0), point)
    return replace(linear, flow_gain=linear.flow_gain * _null_gain(actuator))


def _null_gain(actuator: ActuatorParameters) -> float:
    return getattr(actuator.valve, "null_gain", 1.0)


# ----- the limit cycle's amplitude, by describing functions ----------------------------------


_PHASES = np.linspace(0.0, 2.0 * math.pi, 2001)[:-1]
"""One cycle's phases, for the describing functions' averages."""


def _share(actuator: ActuatorParameters, spool_amplitude: float) -> np.ndarray:
    """The opening over w z_max along one cycle of z = Z sin(theta) (``jet_pipe``'s law)."""
    relative = spool_amplitude / actuator.max_spool_position * np.sin(_PHASES)
    shape = shape_constant(_null_gain(actuator))
    return relative if shape == 0.0 else np.tanh(shape * relative) / math.tanh(shape)


def describing_function_model(actuator: ActuatorParameters, payload: float,
                              position_amplitude: float, gain: float,
                              frequency: float) -> LinearParameters:
    """Eqs. 4.3-4.5 with each non-linearity replaced by its describing function for a position
    oscillation of ``position_amplitude`` m at ``frequency`` Hz under K_aK_x = ``gain`` A/m,
    the chambers at the thesis's mean pressure P_av (Table 3-IV: where the open valve's inflow
    and outflow balance over a cycle):

    - G_o: the jet-pipe opening's first harmonic over z = Z sin, Z = K_s K_aK_x X /
      sqrt(1 + (w T)^2) (the spool's lag, eq. 3.22);
    - B_o: b + 8 c V/(3 pi) (the damper, eq. 5.6) + 4 F_slip/(pi V) (sliding friction),
      V = w X;
    - C_1: R_al + C_P/2 (Sec. 4.2), C_P the cycle's mean of C_d A(z)/sqrt(2 rho_av dP) over
      the two open edges (eq. 4.1): the valve's flow-pressure slope, zero at null, grows with
      the opening."""
    omega = 2.0 * math.pi * frequency
    linear = at_rest(actuator, payload, actuator.average_pressure)
    spool = (actuator.spool_gain * gain * position_amplitude
             / math.hypot(1.0, omega * actuator.spool_time_constant))
    share = _share(actuator, spool)
    relative = spool / actuator.max_spool_position
    flow_ratio = 2.0 * float(np.mean(share * np.sin(_PHASES))) / (relative
                                                                    * _null_gain(actuator))
    velocity = omega * position_amplitude
    damping = actuator.viscous_damping + coulomb_describing_function_damping(actuator.slip,
                                                                             velocity)
    if actuator.damper_installed:
        coefficient = damper_force_coefficient(
            actuator.hydraulic_piston_area, actuator.oil_density,
            actuator.damper_discharge_coefficient,
            damper_opening(actuator.damper_opening) * actuator.damper_max_orifice_area)
        damping += describing_function_damping(coefficient, velocity)
    pressure = actuator.average_pressure
    opening = actuator.port_width * actuator.max_spool_position * float(np.mean(np.abs(share)))
    slopes = (1.0 / math.sqrt(actuator.supply_pressure - pressure)
              + 1.0 / math.sqrt(pressure - actuator.atmospheric_pressure))
    sensitivity = (actuator.discharge_coefficient * opening
                   / math.sqrt(2.0 * actuator.average_density) * 0.5 * slopes)
    return replace(linear, flow_gain=linear.flow_gain * flow_ratio, damping=damping,
                   leakage=linear.leakage + 0.5 * sensitivity)


def describing_function_amplitude(actuator: ActuatorParameters, payload: float,
                                  gain: float) -> tuple[float, float]:
    """The limit cycle's position amplitude (m, half the peak to peak) and frequency (Hz)
    where the describing-function model (``describing_function_model``) is on the edge of
    stability at K_aK_x = ``gain`` A/m: its critical gain, rising with the amplitude, equals
    ``gain``. ParameterError if the rest state is stable at ``gain`` (no cycle) or no amplitude
    up to the half stroke brings the critical gain up to it."""

    def excess(amplitude: float, frequency: float) -> tuple[float, float]:
        model = describing_function_model(actuator, payload, amplitude, gain, frequency)
        limit = critical_gain(loop_transfer_function(model, "position", spool_dynamics=True))
        return limit.gain / gain - 1.0, limit.frequency / (2.0 * math.pi)

    def solve(frequency: float) -> float:
        # Sliding friction's 4 F/(pi V) makes the smallest cycles stable (the ram sticks): the
        # stable cycle is the widest amplitude where the critical gain climbs back past
        # ``gain``, the edge of the unstable band scanned for first.
        amplitudes = np.geomspace(1e-4, actuator.half_stroke, 48)
        signs = np.array([excess(x, frequency)[0] for x in amplitudes])
        rising = np.flatnonzero((signs[:-1] < 0.0) & (signs[1:] >= 0.0))
        if not np.any(signs < 0.0):
            raise ParameterError("gain", gain, "is below the loop's limit at every amplitude: "
                                 "the loop is stable, there is no limit cycle")
        if rising.size == 0:
            raise ParameterError("gain", gain, "needs a cycle wider than the stroke to limit "
                                 "it: lower the gain")
        edge = rising[-1]
        return brentq(lambda x: excess(x, frequency)[0], amplitudes[edge],
                      amplitudes[edge + 1], xtol=1e-6)

    # The frequency is the crossing's, which moves with the amplitude: a few fixed-point passes.
    frequency = position_limit(actuator, payload).frequency
    for _ in range(4):
        amplitude = solve(frequency)
        frequency = excess(amplitude, frequency)[1]
    return amplitude, frequency


def _case(actuator: ActuatorParameters, opening: float | None) -> ActuatorParameters:
    if opening is None:
        return actuator.with_overrides(damper_installed=False)
    return actuator.with_overrides(damper_installed=True, damper_opening=opening)


def _cycle_metrics(rig: ActuatorParameters, payload: float, kx: float, run) -> list[Metric]:
    """Fig. 3-14's run at ``kx`` on the rig set: its cycle's peak to peak and frequency against
    the describing functions' (``describing_function_amplitude``)."""
    gain = dimensional_gain(kx, reference_variables(rig).position, rig.rated_current)
    amplitude, frequency = describing_function_amplitude(rig, payload, gain)
    cycle = limit_cycle(np.asarray(run.time), np.asarray(run["position"]),
                        after=LIMIT_CYCLE_SETTLE)
    key = f"rig.position_loop_4_4_1.kx_{kx:g}"
    source = ("Sec. 3.3.5.4, p. 61: Fig. 3-14's loop; 'the real actuator comes to rest near "
              "the command position'")
    how = ("eqs. 4.3-4.5 with describing functions (the jet-pipe opening's first harmonic, "
           "8 c V/(3 pi) of the damper, 4 F_slip/(pi V), the open valve's mean flow-pressure "
           "slope; chambers at P_av): the amplitude where its critical gain equals K_aK_x")
    return [
        thesis_metric(
            f"{key}.limit_cycle_amplitude", cycle.amplitude, "m", "in", source,
            parameter_set=RIG_SET, expected=2.0 * amplitude, expected_formula=how,
            explained_by=EXPLAINED,
            note=f"peak to peak of Fig. 3-14's run on the rig set (damper fitted, a step of "
            f"0.1 x*) after {LIMIT_CYCLE_SETTLE:g} s, {cycle.cycles} cycles; the hardware "
            "settled: the rig set's jet-pipe has no flow-pressure slope at null, so at rest "
            "nothing damps the loop past its limit",
        ),
        Metric(
            f"{key}.limit_cycle_frequency", 1.0 / cycle.period if cycle.period else 0.0, "Hz",
            source, parameter_set=RIG_SET, expected=frequency,
            expected_formula="the describing-function model's crossing frequency at that "
            "amplitude",
            note="the simulated cycle's mean frequency",
        ),
    ]


_SOURCE = ("Sec. 4.4.1, p. 75: with position feedback only, 'the model's prediction of the "
           "stability limit for this simple case is quite good' (Fig. 4-8, damper removed); "
           "Fig. 4-10: the damper raises it")


def rig_position_loop() -> Reproduction:
    """Sec. 4.4.1 on the rig set: the small-signal critical position gain of each Table 4-I
    case against Table 4-I's, and how much of it the jet-pipe valve and the lines set."""
    rig = load_parameter_set(RIG_SET)
    payload = load_payload(RIG_SET).mass
    rest = at_rest(rig, payload)
    metrics: list[Metric] = []
    limits = {}
    for case, opening in CASES.items():
        limit = position_limit(_case(rig, opening), payload)
        limits[case] = limit
        lp = load_linear_parameters(LINEAR_SET, case)
        table = critical_gain(loop_transfer_function(lp, "position", spool_dynamics=True))
        kx = dimensionless_position_gain(rig, limit.gain)
        metrics.append(thesis_metric(
            f"rig.position_loop_4_4_1.{case}.critical_position_gain", limit.gain, "A/m", "mA/ft",
            _SOURCE, parameter_set=RIG_SET, expected=table.gain,
            expected_formula=f"Table 4-I ({case}), Fig. 4-7 fourth order (T = 8 ms): the exact "
            "crossing of its characteristic polynomial (table4_1.*.critical_position_gain_"
            "with_spool); the thesis prints no critical gain",
            explained_by=EXPLAINED,
            note=f"the rig set's rest state (chambers at 0.8 P_s, ram free, friction "
            f"removed) under K_aK_x alone goes unstable here (k_x = {kx:.3g}), a pair at "
            f"{limit.frequency:.3g} Hz crossing; Table 4-I's k_x = "
            f"{dimensionless_position_gain(rig, table.gain):.3g}. Below it: the jet-pipe's "
            f"flow gain at null is {rest.flow_gain / lp.flow_gain:.2g} times Table 4-I's G_o "
            f"and at rest only the viscous b damps ({rest.damping / lp.damping:.2g} times "
            "Table 4-I's B_o, which holds friction's and the damper's describing functions "
            "at the sine test's amplitude; c|v|v has no slope at rest). Fig. 3-14's "
            f"k_x = {FIG3_14_KX[0]:g} and {FIG3_14_KX[1]:g} are "
            f"{FIG3_14_KX[0] / kx:.2g} and {FIG3_14_KX[1] / kx:.2g} times it",
        ))
    nominal = limits["no_damper"]
    metrics.append(Metric(
        "rig.position_loop_4_4_1.crossing_frequency", nominal.frequency, "Hz", _SOURCE,
        parameter_set=RIG_SET,
        note="the frequency of the pair that crosses at the rig's limit, damper removed: the "
        "oscillation Fig. 3-14's loop shows on the rig set (about 5 Hz)",
    ))
    bare = _case(rig, None)
    linear_valve = position_limit(bare.with_parts(valve=JetPipeValve(null_gain=1.0)), payload)
    null_gain = rig.valve.null_gain
    metrics.append(Metric(
        "rig.position_loop_4_4_1.linear_valve_gain_ratio", linear_valve.gain / nominal.gain, "1",
        "Fig. 4-7: K_aK_x enters the characteristic polynomial only as G_o K_aK_x",
        parameter_set=RIG_SET, expected=null_gain,
        expected_formula="the jet-pipe's null gain (valve.null_gain): its flow gain at null "
        "over the linear valve's, by which the critical K_aK_x falls",
        note="the limit with the linear valve (null_gain = 1, the thesis's) over the rig's, "
        f"lines kept, damper removed: {convert(linear_valve.gain, 'A/m', 'mA/ft'):.3g} mA/ft "
        f"against {convert(nominal.gain, 'A/m', 'mA/ft'):.3g}: the jet-pipe's steep null "
        "sets the rig's limit",
    ))
    no_line = position_limit(bare.with_parts(line=NoLine()), payload)
    metrics.append(Metric(
        "rig.position_loop_4_4_1.line_gain_ratio", nominal.gain / no_line.gain, "1",
        "Sec. 4.4.2, p. 80: 'transport delay in the air supply lines'",
        parameter_set=RIG_SET,
        note="the rig's limit with its 1 m x 4 mm lines over that without them, damper "
        f"removed ({convert(no_line.gain, 'A/m', 'mA/ft'):.3g} mA/ft, "
        f"{no_line.frequency:.3g} Hz): their quarter wave (85 Hz) is far above the 5 Hz "
        "crossing, so they take only a few per cent off the limit",
    ))
    runs = {}
    for kx in FIG3_14_KX:
        run = fig3_14_run(rig, kx)
        runs[f"k_x = {kx:g}"] = run
        metrics += _cycle_metrics(rig, payload, kx, run)
    return Reproduction(
        "rig_position_loop", "The rig set's position loop against Table 4-I's limits",
        "Section 4.4.1, Figures 4-8 and 4-10, on the calibrated rig set",
        "Pure position feedback on the rig set, the 0.32 slug payload: the position gain at "
        "which its rest state goes unstable (compiled equations linearized numerically, ram "
        "free, chambers at 0.8 P_s), for each Table 4-I damping case, beside the critical "
        "gain of Table 4-I's own linear model; and the same limit with the linear valve and "
        "without the lines, to say which part sets it; and Fig. 3-14's runs on the set as it "
        "is (damper fitted), their limit cycle set against the describing functions' "
        "amplitude; the figure shows those runs.",
        runs=runs, metrics=metrics,
        settings={"parameter set": RIG_SET, "linear set": LINEAR_SET,
                  "search": f"K_aK_x {SEARCH_GAINS_MA_PER_FT[0]:g} to "
                  f"{SEARCH_GAINS_MA_PER_FT[1]:g} mA/ft, to 1 %"},
    )

