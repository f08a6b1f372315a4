"""The linear model of chapter 4: Table 4-I set, state space against the printed transfer
functions (eqs. 4.6, 4.7, Fig. 4-7), and the exact stability limits."""

from __future__ import annotations

import math
from importlib import resources

import control
import numpy as np
import pytest

from phact.analysis.linear.stability import (
    critical_gain,
    gain_locus,
    marginal_poles,
    parameter_locus,
)
from phact.errors import ParameterError
from phact.model.linear import (
    closed_loop,
    loop_transfer_function,
    open_loop,
    to_transfer_function,
    velocity_transfer_function,
)
from phact.parameters import linear_cases, load_linear_parameters, load_parameter_set
from phact.units import convert

CASES = ("no_damper", "damper_1.0", "damper_0.63")


@pytest.fixture(params=CASES)
def table4_1(request):
    return load_linear_parameters("thesis1983_linear", request.param)


@pytest.fixture
def leaky(table4_1):
    # C_1 = 0 in Table 4-I hides every C_1 term of the printed polynomials; a C_1 with
    # C_1 B_o about 10 % of A_p^2 makes each of them count in the comparisons below.
    return table4_1.with_overrides(
        leakage=0.1 * table4_1.piston_area**2 / table4_1.damping,
        payload_damping=0.3 * table4_1.damping,
    )


def _coefficients(tf: control.TransferFunction, output: int = 0, inp: int = 0):
    num = np.trim_zeros(np.asarray(tf.num[output][inp], float), "f")
    den = np.asarray(tf.den[output][inp], float)
    return num / den[0], den / den[0]


# ----- the named set ----------------------------------------------------------------------------


def test_table4_1_set_has_the_three_cases_with_printed_values():
    assert linear_cases("thesis1983_linear") == list(CASES)
    lp = load_linear_parameters("thesis1983_linear", "damper_0.63")
    # Table 4-I prints these; the file holds them in ft units, the record in SI.
    assert convert(lp.total_mass, "kg", "slug") == pytest.approx(0.37, rel=1e-12)
    assert convert(lp.flow_gain, "m**5/(s*A)", "ft**5/(s*mA)") == pytest.approx(4.9e-5)
    assert convert(lp.damping, "N*s/m", "lbf*s/ft") == pytest.approx(16.7)
    assert lp.leakage == 0.0


def test_table4_1_air_compliance_agrees_with_eq_4_4_from_the_actuator_set():
    # C_air = V*/(2 k P_av) from Table 3-II/3-IV is 1.085e-7 ft^5/lbf; Table 4-I prints 1.1e-7,
    # the same to its two figures (1.4 % apart).
    actuator = load_parameter_set("thesis1983")
    computed = actuator.centre_chamber_volume / (
        2 * actuator.heat_capacity_ratio * actuator.average_pressure
    )
    lp = load_linear_parameters("thesis1983_linear")
    assert lp.air_compliance == pytest.approx(computed, rel=0.015)


def test_unknown_case_and_actuator_loader_give_clear_errors():
    with pytest.raises(ParameterError, match="cases: no_damper"):
        load_linear_parameters("thesis1983_linear", "damper_2")
    with pytest.raises(ParameterError, match="linear-model parameter set"):
        load_parameter_set("thesis1983_linear")
    with pytest.raises(ParameterError, match='kind = "linear"'):
        load_linear_parameters("thesis1983")


def test_bad_linear_file_names_the_field(tmp_path):
    text = (
        resources.files("phact.parameters").joinpath("sets", "thesis1983_linear.toml").read_text()
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('"7.0 lbf*s/ft"', '"7.0 lbf"'))
    with pytest.raises(ParameterError, match="damping"):
        load_linear_parameters(bad, "no_damper")
    bad.write_text(text.replace('"1.1e-7 ft**5/lbf"', '"-1.1e-7 ft**5/lbf"'))
    with pytest.raises(ParameterError, match="air_compliance"):
        load_linear_parameters(bad)
    bad.write_text(text.replace('kind = "linear"', 'kind = "actuator"'))
    with pytest.raises(ParameterError, match="kind"):
        load_linear_parameters(bad)


# ----- eqs. 4.6 and 4.7, term by term -----------------------------------------------------------


def test_eq_4_7_second_order_coefficients(leaky):
    lp = leaky
    G, C1, B, M, C, A = (lp.flow_gain, lp.leakage, lp.damping, lp.total_mass,
                         lp.air_compliance, lp.piston_area)
    tf = velocity_transfer_function(lp, spool_dynamics=False)
    num_i, den = _coefficients(tf, 0, 0)
    num_f, den_f = _coefficients(tf, 0, 1)
    printed_den = [1.0, C1 / C + B / M, (C1 * B + A**2) / (C * M)]
    np.testing.assert_allclose(den, printed_den, rtol=1e-9)
    np.testing.assert_allclose(den_f, printed_den, rtol=1e-9)
    np.testing.assert_allclose(num_i, [G / (C * M)], rtol=1e-9)
    np.testing.assert_allclose(num_f, [1 / M, C1 / (C * M)], rtol=1e-9)


def test_eq_4_6_third_order_coefficients(leaky):
    lp = leaky
    G, C1, B, M, C, A, T = (lp.flow_gain, lp.leakage, lp.damping, lp.total_mass,
                            lp.air_compliance, lp.piston_area, lp.spool_time_constant)
    tf = velocity_transfer_function(lp, spool_dynamics=True)
    num_i, den = _coefficients(tf, 0, 0)
    num_f, _ = _coefficients(tf, 0, 1)
    printed_den = [
        1.0,
        1 / T + C1 / C + B / M,
        (1 / T) * (C1 / C + B / M) + (C1 * B + A**2) / (C * M),
        (C1 * B + A**2) / (T * C * M),
    ]
    np.testing.assert_allclose(den, printed_den, rtol=1e-9)
    np.testing.assert_allclose(num_i, [G / (T * C * M)], rtol=1e-9)
    # (1/M_T)(s + 1/T)(s + C_1/C_air)
    np.testing.assert_allclose(
        num_f, np.polymul([1, 1 / T], [1, C1 / C]) / M, rtol=1e-9
    )


def _feedback_gains(lp):
    # Gains of the size the thesis used: k_x = 1.7 is 0.12 A/m with x* = 0.142 m, I* = 10 mA.
    return 0.12, 0.01, 2e-4


def test_fig_4_7_third_order_with_feedback(leaky):
    lp = leaky
    Kx, Kv, KF = _feedback_gains(lp)
    G, C1, B, M, C, A, ML, bL = (lp.flow_gain, lp.leakage, lp.damping, lp.total_mass,
                                 lp.air_compliance, lp.piston_area, lp.payload_mass,
                                 lp.payload_damping)
    system = closed_loop(lp, Kx, Kv, KF, spool_dynamics=False)
    tf = to_transfer_function(system[["position"], ["position_command", "external_force"]])
    num_cmd, den = _coefficients(tf, 0, 0)
    num_f, _ = _coefficients(tf, 0, 1)
    printed_den = [
        1.0,
        C1 / C + B / M + G * KF * ML / (C * M),
        (C1 * B + A**2 + G * (Kv + KF * bL)) / (C * M),
        G * Kx / (C * M),
    ]
    np.testing.assert_allclose(den, printed_den, rtol=1e-8)
    # x(s) = v(s)/s, with the command current K_x x_cmd in place of I(s)
    np.testing.assert_allclose(num_cmd[-1], G * Kx / (C * M), rtol=1e-8)
    np.testing.assert_allclose(num_f[-2:], [1 / M, (C1 + G * KF) / (C * M)], rtol=1e-8)


def test_fig_4_7_fourth_order_with_feedback(leaky):
    lp = leaky
    Kx, Kv, KF = _feedback_gains(lp)
    G, C1, B, M, C, A, ML, bL, T = (lp.flow_gain, lp.leakage, lp.damping, lp.total_mass,
                                    lp.air_compliance, lp.piston_area, lp.payload_mass,
                                    lp.payload_damping, lp.spool_time_constant)
    system = closed_loop(lp, Kx, Kv, KF, spool_dynamics=True)
    tf = to_transfer_function(system[["position"], ["position_command", "external_force"]])
    _, den = _coefficients(tf, 0, 0)
    num_f, _ = _coefficients(tf, 0, 1)
    printed_den = [
        1.0,
        1 / T + C1 / C + B / M,
        (1 / T) * (C1 / C + B / M) + (C1 * B + A**2) / (C * M) + G * KF * ML / (T * C * M),
        (C1 * B + A**2 + G * (Kv + KF * bL)) / (T * C * M),
        G * Kx / (T * C * M),
    ]
    np.testing.assert_allclose(den, printed_den, rtol=1e-8)
    # F_ext numerator (1/M_T)[s^2 + (1/T + C_1/C_air) s + (C_1 + G_o K_F)/(T C_air)]
    np.testing.assert_allclose(
        num_f[-3:], np.array([1, 1 / T + C1 / C, (C1 + G * KF) / (T * C)]) / M, rtol=1e-8
    )


def test_sensor_force_eq_4_8_equals_eq_4_9(leaky):
    # F_td from the actuator side (4.8) must equal M_L dv/dt + b_L v - F_ext (4.9).
    lp = leaky
    plant = open_loop(lp, spool_dynamics=True)
    rng = np.random.default_rng(1)
    state = rng.normal(size=plant.nstates) * [1e-3, 0.1, 1e4, 1e-5]
    inputs = np.array([2e-3, 15.0])
    derivative = plant.A @ state + plant.B @ inputs
    outputs = plant.C @ state + plant.D @ inputs
    velocity, acceleration = state[1], derivative[1]
    expected = lp.payload_mass * acceleration + lp.payload_damping * velocity - inputs[1]
    assert outputs[2] == pytest.approx(expected, rel=1e-12)


def test_named_signals():
    lp = load_linear_parameters()
    plant = open_loop(lp)
    assert plant.state_labels == ["position", "velocity", "load_pressure", "spool_position"]
    assert plant.input_labels == ["current", "external_force"]
    assert plant.output_labels == ["position", "velocity", "sensor_force"]
    loop = closed_loop(lp, 0.05)
    assert loop.input_labels == ["position_command", "external_force"]
    assert loop.output_labels[-1] == "current"


def test_negative_gain_is_refused():
    with pytest.raises(ParameterError, match="positive feedback"):
        closed_loop(load_linear_parameters(), -0.1)
    with pytest.raises(ParameterError, match="loop"):
        loop_transfer_function(load_linear_parameters(), "pressure")


# ----- stability limits -------------------------------------------------------------------------


def test_critical_position_gain_is_routh_limit(table4_1):
    # Routh on s^3 + (B_o/M_T) s^2 + A_p^2/(C_air M_T) s + G_o K/(C_air M_T) (C_1 = 0):
    # stable while K < B_o A_p^2 / (M_T G_o).
    lp = table4_1
    limit = critical_gain(loop_transfer_function(lp, "position", spool_dynamics=False))
    routh = lp.damping * lp.piston_area**2 / (lp.total_mass * lp.flow_gain)
    assert limit.gain == pytest.approx(routh, rel=1e-9)
    assert limit.frequency == pytest.approx(math.sqrt(lp.air_stiffness / lp.total_mass), rel=1e-9)
    poles = closed_loop(lp, limit.gain, spool_dynamics=False).poles()
    assert max(poles.real) == pytest.approx(0.0, abs=1e-9 * max(abs(poles)))


def test_critical_position_gain_with_spool_is_fourth_order_routh(table4_1):
    # s^4 + a3 s^3 + a2 s^2 + a1 s + a0 is stable while a3 a2 a1 > a1^2 + a3^2 a0.
    lp = table4_1
    G, B, M, C, A, T = (lp.flow_gain, lp.damping, lp.total_mass, lp.air_compliance,
                        lp.piston_area, lp.spool_time_constant)
    a3, a2, a1 = 1 / T + B / M, B / (T * M) + A**2 / (C * M), A**2 / (T * C * M)
    a0_limit = (a3 * a2 * a1 - a1**2) / a3**2
    routh = a0_limit * T * C * M / G
    limit = critical_gain(loop_transfer_function(lp, "position", spool_dynamics=True))
    assert limit.gain == pytest.approx(routh, rel=1e-9)
    # the spool lag lowers the limit (phase lag), never raises it
    no_spool = critical_gain(loop_transfer_function(lp, "position", spool_dynamics=False))
    assert limit.gain < no_spool.gain


def test_thesis_kx_1_7_without_damper_is_unstable_and_velocity_feedback_restores_it():
    # Sec. 4.4.1: at k_x = 1.7 the damper-less loop is unstable (Fig. 4-8d), velocity feedback
    # "moves the unstable poles back" (Fig. 4-9a). k_x = K_aK_x x*/I*.
    lp = load_linear_parameters("thesis1983_linear", "no_damper")
    x_star, i_star = 0.14224, 0.010  # x* = 0.4667 ft, I* = 10 mA
    gain = 1.7 * i_star / x_star
    assert max(closed_loop(lp, gain, spool_dynamics=False).poles().real) > 0
    limit = critical_gain(
        loop_transfer_function(lp, "velocity", position_gain=gain, spool_dynamics=False)
    )
    assert 0.0 < limit.stable_from < math.inf
    poles = closed_loop(lp, gain, 2 * limit.stable_from, spool_dynamics=False).poles()
    assert max(poles.real) < 0


def test_force_loop_keeps_a_pole_at_the_origin_and_is_never_destabilized():
    # Sec. 4.4.2, Fig. 4-11: with K_x = K_v = 0 one pole stays at the origin, one goes to
    # -infinity and one to the origin; the linear model predicts no instability.
    lp = load_linear_parameters("thesis1983_linear", "no_damper")
    loop = loop_transfer_function(lp, "force", spool_dynamics=False)
    assert marginal_poles(loop) == 1
    assert not critical_gain(loop).finite
    loci = gain_locus(loop, [0.0, 1e-3, 1.0])
    fastest = loci[-1][np.argmax(abs(loci[-1]))]
    assert fastest.real < -1e4 and abs(fastest.imag) < 1e-6 * abs(fastest)
    slow = sorted(abs(loci[-1]))[1]
    # eq. 4.10: as K_F grows the second pole approaches the origin (1/(M_L s^2) behaviour)
    assert slow < 0.05 * abs(loci[0][0])


def test_parameter_locus_traces_natural_frequency_with_payload_mass():
    lp = load_linear_parameters("thesis1983_linear", "no_damper")
    masses = np.linspace(0.0, 10.0, 6)

    def build(mass):
        return open_loop(lp.with_overrides(payload_mass=mass), spool_dynamics=False,
                         with_position=False)

    loci = parameter_locus(build, masses)
    omega = np.max(np.abs(loci), axis=1)
    expected = np.sqrt(lp.air_stiffness / (lp.actuator_mass + masses))
    np.testing.assert_allclose(omega, expected, rtol=1e-9)
