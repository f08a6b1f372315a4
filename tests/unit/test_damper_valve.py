"""Damper valve selection (sec. 6.2.3.2, eqs. 6.1-6.3, Fig. 6-3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import metric

from phact.analysis.laws.damper import damper_coefficient
from phact.design import damper_valve as dv
from phact.elements.damper import linearized_damping as eq_5_7
from phact.errors import ParameterError
from phact.experiments.chapter5_damping import ValveChart, valve_selection_chart
from phact.units import convert

A_H = convert(0.0014, "ft**2", "m**2")
"""Fig. 6-3's oil cylinder, 0.0014 ft^2 (0.21 in^2)."""


def test_eq_6_2_with_6_1_is_eq_5_7_for_the_same_orifice(thesis):
    for opening in (1.0, 0.4):
        c_flow = dv.actuator_flow_coefficient(thesis, opening)
        by_hand = (thesis.damper_discharge_coefficient * opening
                   * thesis.damper_max_orifice_area * math.sqrt(2.0 / thesis.oil_density))
        assert c_flow == pytest.approx(by_hand, rel=1e-12)
        for v_ss in (0.1, 0.5):
            assert dv.linearized_damping(thesis.hydraulic_piston_area, v_ss, c_flow) == (
                pytest.approx(eq_5_7(damper_coefficient(thesis, opening), v_ss), rel=1e-12))


def test_flow_coefficient_per_gpm_is_the_thesis_factor():
    # 1 gpm = 2.228e-3 ft^3/s over sqrt(1000 psi = 144 000 lbf/ft^2) = 5.87e-6; printed 5.9e-6.
    assert dv.thesis_flow_coefficient_factor() == pytest.approx(2.228e-3 / math.sqrt(144000.0),
                                                                rel=1e-3)
    assert dv.thesis_flow_coefficient_factor() == pytest.approx(5.9e-6, rel=0.01)
    si = dv.flow_coefficient(dv.parse_rated_flow("1 gpm"))
    assert convert(si, "m**3/(s*Pa**0.5)", "ft**4/(lbf**0.5*s)") == pytest.approx(
        dv.thesis_flow_coefficient_factor(), rel=1e-9)


def test_corrected_eq_6_3_constant_against_eqs_6_1_and_6_2():
    # Errata item 24: b_h = 2.9e10 x 2 A_h^3 v_ss / Q_rated^2 in lbf s/ft, ft^2, ft/s, gpm.
    assert dv.thesis_selection_constant() == pytest.approx(2.9e10, rel=0.01)
    area_ft2, v_ft_s = 0.0014, 1.0
    for q_gpm in (1.0, 10.0, 60.0):
        ours = dv.valve_damping(dv.parse_rated_flow(f"{q_gpm} gpm"), A_H,
                                convert(v_ft_s, "ft/s", "m/s"))
        corrected = 2.9e10 * 2.0 * area_ft2**3 * v_ft_s / q_gpm**2
        assert convert(ours, "N*s/m", "lbf*s/ft") == pytest.approx(corrected, rel=0.01)
    # The printed form, 5.8e10 x 2 A_h^3 v_ss / Q_rated, is off by 2 Q_rated: 20x at 10 gpm.
    printed = 5.8e10 * 2.0 * area_ft2**3 * v_ft_s / 10.0
    ours = convert(dv.valve_damping(dv.parse_rated_flow("10 gpm"), A_H, 0.3048),
                   "N*s/m", "lbf*s/ft")
    assert printed / ours == pytest.approx(20.0, rel=0.02)


def test_chart_scalings():
    flow, v_ss = dv.parse_rated_flow("5 gpm"), 0.3
    base = dv.valve_damping(flow, A_H, v_ss)
    assert dv.valve_damping(flow, 2.0 * A_H, v_ss) == pytest.approx(
        base * dv.bore_scaling(2.0 * A_H, A_H), rel=1e-12)
    assert dv.bore_scaling(2.0 * A_H, A_H) == pytest.approx(8.0, rel=1e-12)
    assert dv.valve_damping(flow, A_H, 3.0 * v_ss) == pytest.approx(
        base * dv.velocity_scaling(3.0 * v_ss, v_ss), rel=1e-12)
    # The same flow number rated at 8 bar (120 psi): C^2 = Q^2/dP is 1000/120 larger, b_h
    # 120/1000 of the chart's; the text's dP_new/dP_old rule.
    drop = convert(120.0, "psi", "Pa")
    assert dv.valve_damping(flow, A_H, v_ss, drop) == pytest.approx(
        base * dv.pressure_drop_scaling(drop), rel=1e-12)
    assert dv.pressure_drop_scaling(drop) == pytest.approx(0.12, rel=1e-9)
    chart = dv.selection_chart(np.array([flow, 2.0 * flow]), np.array([v_ss, 2.0 * v_ss]), A_H)
    assert chart.shape == (2, 2)
    assert chart[0, 1] == pytest.approx(base / 4.0, rel=1e-12)  # inverse square in Q_rated
    assert chart[1, 0] == pytest.approx(2.0 * base, rel=1e-12)


def test_thesis_damper_valve_and_the_7_lbf_s_per_ft(thesis):
    # C_do A_d* sqrt(2/rho) sqrt(1000 psi) = 0.16 x 1.9e-4 x sqrt(2/1.836) x 379.5 ft^3/s.
    by_hand = 0.16 * 1.9e-4 * math.sqrt(2.0 / 1.836) * math.sqrt(144000.0)  # ft^3/s
    rated = dv.rated_flow(dv.actuator_flow_coefficient(thesis))
    assert convert(rated, "m**3/s", "ft**3/s") == pytest.approx(by_hand, rel=1e-3)
    assert convert(rated, "m**3/s", "gallon/minute") == pytest.approx(5.40, rel=0.01)
    target = convert(7.0, "lbf*s/ft", "N*s/m")
    flow = dv.rated_flow_for_damping(target, A_H, 0.3048)
    assert dv.valve_damping(flow, A_H, 0.3048) == pytest.approx(target, rel=1e-12)
    # sqrt(2 x 0.0014^3 x 1 x 144000 / 7) ft^3/s = 4.77 gpm.
    assert convert(flow, "m**3/s", "gallon/minute") == pytest.approx(4.77, rel=0.01)


def test_chart_reproduction():
    rep = valve_selection_chart()
    constant = metric(rep, "fig6_3.eq6_3_constant")
    assert constant.ours == pytest.approx(2.9e10, rel=0.01)
    # The thesis column holds the printed 5.8e10; the corrected 1/(5.9e-6)^2 = 2.873e10 is
    # phact's expected value, which ours (1 gpm/sqrt(1000 psi) = 5.87e-6 unrounded) meets
    # within the rounding of the printed 5.9e-6 (1 %).
    assert constant.thesis == 5.8e10
    assert constant.expected == pytest.approx(2.873e10, rel=1e-3)
    assert abs(constant.expected_difference) < 0.01
    scaling = metric(rep, "fig6_3.pressure_drop_scaling")
    assert scaling.thesis is None
    assert scaling.expected_difference == pytest.approx(0.0, abs=1e-9)
    chart = rep.figure_data(ValveChart)
    assert chart.damping.shape == (len(chart.steady_velocities), len(chart.rated_flows))


def test_bad_inputs_name_the_field(thesis):
    cases = [
        (lambda: dv.flow_coefficient(-1e-4), "rated_flow"),
        (lambda: dv.flow_coefficient(np.array([1e-4, 0.0])), "rated_flow[1]"),
        (lambda: dv.flow_coefficient(1e-4, 0.0), "rated_pressure_drop"),
        (lambda: dv.valve_damping(1e-4, -A_H, 0.3), "hydraulic_piston_area"),
        (lambda: dv.valve_damping(1e-4, A_H, math.nan), "steady_velocity"),
        (lambda: dv.rated_flow_for_damping(0.0, A_H, 0.3), "damping"),
        (lambda: dv.actuator_flow_coefficient(thesis, 1.5), "opening"),
        (lambda: dv.orifice_flow_coefficient(0.16, 1e-5, -900.0), "oil_density"),
        (lambda: dv.parse_rated_flow("10 psi"), "rated_flow"),
        (lambda: dv.parse_rated_flow("-3 gpm"), "rated_flow"),
    ]
    for call, field in cases:
        with pytest.raises(ParameterError) as error:
            call()
        assert error.value.field == field
    assert dv.parse_rated_flow("37.85 L/min") == pytest.approx(dv.parse_rated_flow("10 gpm"),
                                                               rel=1e-3)
