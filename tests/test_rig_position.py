"""The rig set's position loop: its small-signal limit by hand, and what sets it."""

from __future__ import annotations

import math

import pytest

from phact.control.base import dimensional_gain
from phact.experiments import rig_position
from phact.experiments.rig_calibration import RIG_SET
from phact.lines import NoLine
from phact.parameters import load_parameter_set, load_payload
from phact.parameters.reference import dimensionless_position_gain, reference_variables
from phact.units import convert
from phact.valves.jet_pipe import JetPipeValve


@pytest.fixture(scope="module")
def rig_set():
    return load_parameter_set(RIG_SET).with_overrides(damper_installed=False)


@pytest.fixture(scope="module")
def payload() -> float:
    return load_payload(RIG_SET).mass


def _routh_fourth_order(lp) -> tuple[float, float]:
    """Fig. 4-7's fourth-order position loop by hand: (K_aK_x in A/m, crossing in Hz).

    (T s + 1)(s^3 + a s^2 + b s) + g K = 0 with a = C_1/C_air + B_o/M_T,
    b = (C_1 B_o + A_p^2)/(C_air M_T), g = G_o/(C_air M_T); divided by T it is
    s^4 + c3 s^3 + c2 s^2 + c1 s + c0, c3 = 1/T + a, c2 = a/T + b, c1 = b/T, c0 = g K/T,
    on the imaginary axis (Routh) where c3 c2 c1 = c1^2 + c3^2 c0, at w^2 = c1/c3."""
    mass, t = lp.actuator_mass + lp.payload_mass, lp.spool_time_constant
    a = lp.leakage / lp.air_compliance + lp.damping / mass
    b = (lp.leakage * lp.damping + lp.piston_area**2) / (lp.air_compliance * mass)
    g = lp.flow_gain / (lp.air_compliance * mass)
    c3, c2, c1 = 1.0 / t + a, a / t + b, b / t
    gain = t * (c3 * c2 * c1 - c1**2) / (c3**2 * g)
    return gain, math.sqrt(c1 / c3) / (2.0 * math.pi)


def test_rig_position_limit_is_the_linearization_by_hand(rig_set, payload) -> None:
    """Without its lines the rig set is the thesis's eqs. 4.3-4.5 with G_o times the null
    gain: the Jacobian's limit is the Routh gain of that fourth-order loop. The search stops
    within 1 % above the crossing; the hand model's C_1 and C_air are the Jacobian's own."""
    bare = rig_set.with_parts(line=NoLine())
    by_hand, crossing = _routh_fourth_order(rig_position.at_rest(bare, payload))
    # Table 4-I's numbers with G_o = 3.19 x 2.43e-5 ft^5/(s mA): about 11.6 mA/ft, 5.7 Hz.
    assert by_hand == pytest.approx(0.0379, rel=0.02)
    limit = rig_position.position_limit(bare, payload)
    assert limit.gain == pytest.approx(by_hand, rel=0.015)
    assert limit.frequency == pytest.approx(crossing, rel=0.02)


def test_the_jet_pipe_null_gain_sets_the_limit_and_the_lines_barely_move_it(
        rig_set, payload) -> None:
    """K_aK_x enters the loop only as G_o K_aK_x (Fig. 4-7), so the linear valve's limit over
    the rig's is the null gain (both searched to 1 %); the lines' first resonance (85 Hz) is
    16 times the 5.4 Hz crossing, so they take only their small phase lag off it."""
    rig = rig_position.position_limit(rig_set, payload)
    linear = rig_position.position_limit(rig_set.with_parts(valve=JetPipeValve(null_gain=1.0)),
                                         payload)
    assert linear.gain / rig.gain == pytest.approx(rig_set.valve.null_gain, rel=0.02)
    no_line = rig_position.position_limit(rig_set.with_parts(line=NoLine()), payload)
    assert 0.95 < rig.gain / no_line.gain < 1.0
    assert rig.frequency == pytest.approx(5.4, rel=0.05)


def test_fig3_14_gains_lie_past_the_rig_limit_and_inside_the_thesis_model(
        rig_set, payload) -> None:
    """Why Fig. 3-14's loop oscillates on the rig set and not on thesis1983: k_x = 1.3 and 1.7
    are above the rig's limit (k_x about 0.53) and below the thesis model's (about 1.8, whose
    linear valve has a third of the flow gain at null); at rest the damper adds nothing
    (c|v|v has no slope), so the rig's limit is the same with it fitted."""
    rig = rig_position.position_limit(rig_set, payload)
    damped = rig_position.position_limit(
        rig_set.with_overrides(damper_installed=True, damper_opening=1.0), payload)
    assert damped.gain == pytest.approx(rig.gain, rel=1e-6)
    thesis = load_parameter_set("thesis1983").with_overrides(damper_installed=False)
    model = rig_position.position_limit(thesis, load_payload("thesis1983").mass)
    rig_kx = dimensionless_position_gain(rig_set, rig.gain)
    model_kx = dimensionless_position_gain(thesis, model.gain)
    assert rig_kx == pytest.approx(0.53, rel=0.03)
    assert rig_kx < 1.3 < 1.7 < model_kx


def test_rig_position_loop_metrics_set_the_limit_against_table4_1() -> None:
    rep = rig_position.rig_position_loop()
    metrics = {m.name: m for m in rep.metrics}
    for case in rig_position.CASES:
        metric = metrics[f"rig.position_loop_4_4_1.{case}.critical_position_gain"]
        # The thesis prints no critical gain: Table 4-I's model's is phact's, in expected.
        assert metric.thesis is None and metric.parameter_set == RIG_SET
        assert metric.ours < metric.expected
        assert metric.explained_by == rig_position.EXPLAINED
    # Table 4-I's fourth-order limits (15.1, 28.9, 40.5 mA/ft: table4_1.*_with_spool).
    assert metrics["rig.position_loop_4_4_1.no_damper.critical_position_gain"].expected == (
        pytest.approx(0.04948, rel=0.01))
    assert metrics["rig.position_loop_4_4_1.damper_0.63.critical_position_gain"].expected == (
        pytest.approx(0.1330, rel=0.01))
    assert metrics["rig.position_loop_4_4_1.linear_valve_gain_ratio"].ours == pytest.approx(
        metrics["rig.position_loop_4_4_1.linear_valve_gain_ratio"].expected, rel=0.02)


def test_describing_functions_reduce_to_the_linear_valve_and_to_rest(rig_set, payload) -> None:
    """The linear valve's first harmonic is its slope at any amplitude; the jet-pipe's tends to
    its null slope for a small cycle and falls below it as the jet covers a receiver (tanh:
    first harmonic 1 - (k a)^2/4 for small k a, k = 3.18)."""
    gain, frequency = 0.0914, 5.4  # k_x = 1.3 (28 mA/ft), the cycle's 5.4 Hz
    linear = rig_set.with_parts(valve=JetPipeValve(null_gain=1.0))
    plain = rig_position.at_rest(linear, payload, linear.average_pressure)
    for amplitude in (1e-3, 0.02, 0.05):
        model = rig_position.describing_function_model(linear, payload, amplitude, gain,
                                                       frequency)
        assert model.flow_gain == pytest.approx(plain.flow_gain, rel=1e-6)
    null = rig_position.at_rest(rig_set, payload, rig_set.average_pressure).flow_gain
    small = rig_position.describing_function_model(rig_set, payload, 1e-4, gain, frequency)
    assert small.flow_gain == pytest.approx(null, rel=1e-3)
    # 20 mm at 5.4 Hz: Z = K_s K X / sqrt(1 + (w T)^2) = 0.0518 * 0.0914 * 0.02 / 1.12.
    spool = 0.0518 * gain * 0.02 / math.hypot(1.0, 2 * math.pi * frequency * 8e-3)
    ka = 3.183 * spool / rig_set.max_spool_position
    model = rig_position.describing_function_model(rig_set, payload, 0.02, gain, frequency)
    assert model.flow_gain / null == pytest.approx(1.0 - ka**2 / 4.0, abs=0.01)
    # The open valve's flow-pressure slope adds to the leakage, none at a vanishing cycle.
    assert small.leakage == pytest.approx(plain.leakage, rel=1e-2)
    assert model.leakage > 1.5 * plain.leakage


def test_describing_function_amplitude_is_fig3_14_cycle_on_the_rig(rig_set, payload) -> None:
    """Fig. 3-14's k_x = 1.3 on the rig set as shipped (damper fitted): the cycle sits where
    the damper's 8 c V/(3 pi), the jet-pipe's falling first harmonic and the open valve's
    pressure slope lift the critical gain to 28 mA/ft. First-harmonic balance on a nearly
    sinusoidal cycle: amplitude within 10 %, frequency within 10 % (38 mm, 5.5 Hz by the
    describing functions; 37 mm, 5.2 Hz simulated)."""
    from phact.analysis.testbench.response import limit_cycle
    from phact.experiments.chapter6.friction import fig3_14_run

    shipped = load_parameter_set(RIG_SET)
    ref = reference_variables(shipped)
    gain = dimensional_gain(1.3, ref.position, ref.current)  # 28 mA/ft (Sec. 3.3.5.4)
    assert gain == pytest.approx(convert(28.0, "mA/ft", "A/m"), rel=0.01)
    amplitude, frequency = rig_position.describing_function_amplitude(shipped, payload, gain)
    run = fig3_14_run(shipped, 1.3)
    cycle = limit_cycle(run.time, run["position"], after=1.0)
    assert 2.0 * amplitude == pytest.approx(cycle.amplitude, rel=0.1)
    assert frequency == pytest.approx(1.0 / cycle.period, rel=0.1)
    assert 0.03 < cycle.amplitude < 0.045
