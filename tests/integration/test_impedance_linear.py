"""The impedance controller on the linear model: eq. 5.12 against the state space, the port's
static stiffness and its K_F -> infinity limit (5.13), and the force-gain loci (Figs. 5-5, 6-1)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from conftest import metric

from phact.analysis.linear.impedance import (
    critical_force_gain,
    force_gain_locus,
    impedance_closed_loop,
    impedance_loop_transfer_function,
    limit_compliance,
    marginal_stiffness,
    port_compliance,
    port_static_stiffness,
    routh_critical_force_gain,
    static_stiffness,
    thesis_transfer_function_5_12,
)
from phact.errors import ParameterError
from phact.experiments import chapter5_loci
from phact.model.linear import closed_loop, to_transfer_function
from phact.parameters import load_linear_parameters
from phact.units import convert

STIFFNESSES = [convert(k, "lbf/ft", "N/m") for k in (300.0, 1000.0, 2050.0)]


@pytest.fixture(scope="module")
def table():
    return load_linear_parameters("thesis1983_linear", "no_damper")


@pytest.fixture(scope="module")
def leaky(table):
    # Table 4-I's C_1 = 0 and b_L = 0 hide terms of eq. 5.12; these values make each count.
    return table.with_overrides(leakage=0.1 * table.piston_area**2 / table.damping,
                                payload_damping=0.3 * table.damping)


def _normalized(tf, output: int, inp: int):
    num = np.trim_zeros(np.asarray(tf.num[output][inp], float), "f")
    den = np.asarray(tf.den[output][inp], float)
    return num / den[0], den / den[0]


def _assert_same_polynomial(actual, printed, rtol=1e-9):
    """Coefficients equal to ``rtol``; terms the printed form lacks must be zero to within
    ``rtol`` of its leading coefficient (the state-space conversion leaves ~1e-12 there)."""
    printed = np.asarray(printed, float)
    width = max(len(actual), len(printed))
    actual = np.pad(actual, (width - len(actual), 0))
    printed = np.pad(printed, (width - len(printed), 0))
    np.testing.assert_allclose(actual, printed, rtol=rtol,
                               atol=rtol * abs(np.trim_zeros(printed, "f")[0]))


# (K_x N/m, K_v N s/m, K_aK_F A/N): stiff and soft, with and without damping, gains from
# below the critical one to far above it.
GAINS = [(STIFFNESSES[0], 0.0, 2e-6), (STIFFNESSES[1], 150.0, 5e-6),
         (STIFFNESSES[2], 40.0, 1e-4), (2.0e3, 0.0, 3e-7)]


@pytest.mark.parametrize("stiffness, damping, force_gain", GAINS)
@pytest.mark.parametrize("which", ["table", "leaky"])
def test_eq_5_12_as_printed_is_x_of_s_from_the_state_space(request, which, stiffness, damping,
                                                          force_gain):
    lp = request.getfixturevalue(which)
    system = impedance_closed_loop(lp, stiffness, damping, force_gain)
    state_space = to_transfer_function(system[["position"], ["position_command",
                                                             "external_force"]])
    printed = thesis_transfer_function_5_12(lp, stiffness, damping, force_gain, "position")
    # The position command enters as the set-point current I = K_aK_F K_x x_set.
    setpoint_gain = force_gain * stiffness
    num_cmd, den = _normalized(state_space, 0, 0)
    num_force, den_force = _normalized(state_space, 0, 1)
    num_i, den_printed = _normalized(printed, 0, 0)
    num_f, _ = _normalized(printed, 0, 1)
    np.testing.assert_allclose(den, den_printed, rtol=1e-9)
    np.testing.assert_allclose(den_force, den_printed, rtol=1e-9)
    _assert_same_polynomial(num_cmd / setpoint_gain, num_i)
    _assert_same_polynomial(num_force, num_f)


def test_eq_5_12_velocity_is_s_times_the_printed_polynomials(leaky):
    stiffness, damping, force_gain = GAINS[1]
    system = impedance_closed_loop(leaky, stiffness, damping, force_gain)
    state_space = to_transfer_function(system[["velocity"], ["external_force"]])
    velocity = thesis_transfer_function_5_12(leaky, stiffness, damping, force_gain)
    num_ss, den_ss = _normalized(state_space, 0, 0)
    num_v, den_v = _normalized(velocity, 0, 1)
    np.testing.assert_allclose(den_ss, den_v, rtol=1e-9)
    # v/F_ext has a zero at the origin (a steady force gives a steady position, not a steady
    # velocity); the printed numerator (s + (C_1 + G_o K_F)/C_air)/M_T has none: the erratum.
    assert num_ss.size == 3 and num_ss[-1] == 0.0  # the constant term (tidied rounding)
    np.testing.assert_allclose(num_v, [1 / leaky.total_mass,
                                       (leaky.leakage + leaky.flow_gain * force_gain)
                                       / (leaky.air_compliance * leaky.total_mass), 0.0],
                               rtol=1e-9, atol=1e-12)


def test_impedance_law_is_b1_with_scaled_gains(table):
    stiffness, damping, force_gain = GAINS[1]
    for spool in (False, True):
        ours = impedance_closed_loop(table, stiffness, damping, force_gain, spool)
        b1 = closed_loop(table, force_gain * stiffness, force_gain * damping, force_gain, spool)
        for matrix in ("A", "B", "C", "D"):
            np.testing.assert_array_equal(getattr(ours, matrix), getattr(b1, matrix))


@pytest.mark.parametrize("spool", [False, True])
def test_static_stiffness_is_kx_scaled_by_the_leak(leaky, table, spool):
    # F_ext/x at s = 0 = K_x G_o K_F/(C_1 + G_o K_F): the damping and spool do not enter.
    stiffness = STIFFNESSES[1]
    for damping in (0.0, 300.0):
        for gain in (1e-7, 3e-6, 1e-4):
            system = impedance_closed_loop(leaky, stiffness, damping, gain, spool)
            expected = stiffness * leaky.flow_gain * gain / (leaky.leakage
                                                            + leaky.flow_gain * gain)
            assert port_static_stiffness(system) == pytest.approx(expected, rel=1e-9)
            assert static_stiffness(leaky, stiffness, damping, gain) == pytest.approx(
                expected, rel=1e-12)
            # Table 4-I, C_1 = 0: exactly K_x at any force gain
            exact = impedance_closed_loop(table, stiffness, damping, gain, spool)
            assert port_static_stiffness(exact) == pytest.approx(stiffness, rel=1e-9)


def test_static_stiffness_approaches_kx_as_the_force_gain_grows(leaky):
    stiffness = STIFFNESSES[2]
    knee = leaky.leakage / leaky.flow_gain  # the force gain where F/x = K_x / 2
    ratios = [static_stiffness(leaky, stiffness, 0.0, m * knee) / stiffness
              for m in (1.0, 99.0, 1e3)]
    assert ratios[0] == pytest.approx(0.5, rel=1e-12)
    assert ratios[1] == pytest.approx(0.99, rel=1e-12)  # within 1 % from 99 C_1/G_o up
    assert 1.0 - ratios[2] == pytest.approx(1.0 / 1001.0, rel=1e-9)


def test_port_compliance_tends_to_eq_5_13(leaky):
    # x/F_ext -> 1/(M_L s^2 + (b_L + K_v) s + K_x); the gap shrinks as 1/K_F.
    stiffness, damping = STIFFNESSES[0], 200.0
    omegas = np.array([3.0, 10.0, 60.0, 200.0])
    limit = limit_compliance(leaky, stiffness, damping)(1j * omegas)
    gaps = []
    for gain in (1e-3, 1e-2):
        ours = port_compliance(leaky, stiffness, damping, gain)(1j * omegas)
        gaps.append(np.max(np.abs(ours - limit) / np.abs(limit)))
    assert gaps[1] < 1e-2
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=0.2)


@pytest.mark.parametrize("spool", [False, True])
@pytest.mark.parametrize("stiffness", STIFFNESSES)
def test_dominant_poles_end_purely_imaginary_at_sqrt_kx_over_ml(table, stiffness, spool):
    limit = math.sqrt(stiffness / table.payload_mass)
    zeros = impedance_loop_transfer_function(table, stiffness, 0.0, spool).zeros()
    np.testing.assert_allclose(np.sort(zeros.imag), [-limit, limit], rtol=1e-9)
    assert np.max(np.abs(zeros.real)) < 1e-9 * limit
    rows = force_gain_locus(table, stiffness, 0.0, spool, [0.1, 1.0])
    dominant = [row[np.argsort(np.abs(row))[:2]] for row in rows]
    np.testing.assert_allclose(np.sort(dominant[1].imag), [-limit, limit], rtol=1e-5)
    assert np.max(np.abs(dominant[1].real)) < 1e-4 * limit
    # The real part dies as 1/K_F, from the left below the marginal stiffness, from the
    # right above it.
    assert dominant[0][0].real / dominant[1][0].real == pytest.approx(10.0, rel=0.01)
    above = stiffness > marginal_stiffness(table)
    assert (dominant[1][0].real > 0.0) == above


def test_marginal_stiffness_is_the_payload_share_of_the_air_column(table):
    marginal = marginal_stiffness(table)
    assert marginal == pytest.approx(
        table.payload_mass / table.total_mass * table.piston_area**2 / table.air_compliance,
        rel=1e-12)
    assert convert(marginal, "N/m", "lbf/ft") == pytest.approx(442.3, abs=0.1)
    assert not critical_force_gain(table, 0.99 * marginal).finite
    assert critical_force_gain(table, 1.01 * marginal).finite
    # velocity feedback raises it: the double root of the Routh quadratic
    damped = marginal_stiffness(table, damping=30.0)
    assert damped > marginal
    assert not critical_force_gain(table, 0.99 * damped, 30.0).finite
    assert critical_force_gain(table, 1.01 * damped, 30.0).finite


@pytest.mark.parametrize("stiffness, damping", [(STIFFNESSES[1], 0.0), (STIFFNESSES[2], 0.0),
                                                (STIFFNESSES[2], 30.0)])
def test_critical_force_gain_is_routh_and_puts_a_pole_pair_on_the_axis(table, stiffness,
                                                                      damping):
    limit = critical_force_gain(table, stiffness, damping)
    gain, frequency = routh_critical_force_gain(table, stiffness, damping)
    assert limit.gain == pytest.approx(gain, rel=1e-8)
    assert limit.frequency == pytest.approx(frequency, rel=1e-8)
    if damping == 0.0:  # the open-loop pair's frequency, whatever K_x
        assert frequency == pytest.approx(
            math.sqrt(table.piston_area**2 / (table.air_compliance * table.total_mass)),
            rel=1e-12)
    poles = impedance_closed_loop(table, stiffness, damping, limit.gain).poles()
    on_axis = poles[np.argmin(np.abs(poles.real))]
    assert abs(on_axis.real) < 1e-6 * abs(on_axis)
    assert abs(on_axis.imag) == pytest.approx(frequency, rel=1e-6)
    assert np.all(impedance_closed_loop(table, stiffness, damping, 0.9 * gain).poles().real < 0)
    assert np.any(impedance_closed_loop(table, stiffness, damping, 1.1 * gain).poles().real > 0)


@pytest.mark.parametrize("stiffness", STIFFNESSES[1:])
def test_spool_lag_lowers_the_critical_force_gain_and_its_pole_is_marginal(table, stiffness):
    without = critical_force_gain(table, stiffness, 0.0, spool_dynamics=False)
    limit = critical_force_gain(table, stiffness, 0.0, spool_dynamics=True)
    assert 0.8 * without.gain < limit.gain < without.gain
    poles = impedance_closed_loop(table, stiffness, 0.0, limit.gain, True).poles()
    on_axis = poles[np.argmin(np.abs(poles.real))]
    assert abs(on_axis.real) < 1e-6 * abs(on_axis)
    assert abs(on_axis.imag) == pytest.approx(limit.frequency, rel=1e-6)


def test_bad_inputs_name_the_field(table):
    with pytest.raises(ParameterError, match="stiffness"):
        impedance_closed_loop(table, -1.0, 0.0, 1e-6)
    with pytest.raises(ParameterError, match="force_gain"):
        static_stiffness(table, 1e3, 0.0, 0.0)
    with pytest.raises(ParameterError, match="damping"):
        impedance_loop_transfer_function(table, 1e3, math.nan)
    with pytest.raises(ParameterError, match="output"):
        thesis_transfer_function_5_12(table, 1e3, 0.0, 1e-6, output="force")


# ----- the reproductions ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def fig5_5():
    return chapter5_loci.impedance_loci()


@pytest.fixture(scope="module")
def fig6_1():
    return chapter5_loci.force_control_loci_with_spool()


def test_fig5_5_metrics(fig5_5, table):
    assert math.isinf(metric(fig5_5, "fig5_5.critical_force_gain.300").ours)
    # Routh: g_c = C_air B_o A_p^2 / (G_o (C_air M_T K_x - M_L A_p^2))
    for lbf in ("1000", "2050"):
        k = convert(float(lbf), "lbf/ft", "N/m")
        routh = (table.air_compliance * table.damping * table.piston_area**2
                 / (table.flow_gain * (table.air_compliance * table.total_mass * k
                                       - table.payload_mass * table.piston_area**2)))
        critical = metric(fig5_5, "fig5_5.critical_force_gain", lbf)
        assert critical.ours == pytest.approx(routh, rel=1e-8)
    for lbf in ("300", "1000", "2050"):
        limit = metric(fig5_5, "fig5_5.limit_pole_frequency", lbf)
        # sqrt(K_x/M_L) is eq. 5.13 for the K_x phact chose: expected, not a thesis number.
        assert limit.thesis is None
        k = convert(float(lbf), "lbf/ft", "N/m")
        assert limit.expected == pytest.approx(math.sqrt(k / table.payload_mass), rel=1e-12)
        assert abs(limit.expected_difference) < 1e-5
    one_percent = metric(fig5_5, "fig5_5.linearized.force_gain_for_1pct_stiffness")
    assert one_percent.ours_in_thesis_unit == pytest.approx(0.80, abs=0.01)


def test_fig6_1_metrics(fig6_1, table):
    assert math.isinf(metric(fig6_1, "fig6_1.critical_force_gain.0").ours)
    assert math.isinf(metric(fig6_1, "fig6_1.critical_force_gain.300").ours)
    for lbf in ("1000", "2050"):
        # the damper (a_d = 1.0) raises the linear model's limit: B_o 7.0 -> 11.8 lbf s/ft
        assert (metric(fig6_1, "fig6_1.damper_1.0.critical_force_gain", lbf).ours
                > metric(fig6_1, "fig6_1.critical_force_gain", lbf).ours)
    for lbf in ("300", "1000", "2050"):
        assert math.isfinite(metric(fig6_1, "fig6_1.breakaway_force_gain", lbf).ours)
    centroid = -(1 / table.spool_time_constant + table.damping / table.total_mass) / 2
    assert metric(fig6_1, "fig6_1.asymptote_real_part").ours == pytest.approx(centroid,
                                                                             rel=1e-12)


def test_transfer_functions_are_python_control_objects(table):
    tf = thesis_transfer_function_5_12(table, 1e3, 0.0, 1e-6)
    assert isinstance(tf, control.TransferFunction)
    assert tf.input_labels == ["setpoint_current", "external_force"]
    assert tf.output_labels == ["velocity"]
