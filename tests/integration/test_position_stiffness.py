"""Section 5.3: position feedback as a stiffness, eq. 5.10 and the non-linear leakage balance,
and the two experiments (a steady force; a held displacement) on the non-linear model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import metric

from phact.analysis.linear.impedance import port_static_stiffness
from phact.errors import ParameterError
from phact.experiments import chapter5_position as c5
from phact.model.linear import closed_loop
from phact.parameters import load_linear_parameters
from phact.units import convert


@pytest.fixture(scope="module")
def reproduction():
    return c5.position_feedback_stiffness()


LOADS = {"kx_0.7_10lbf": (0.7, 10.0), "kx_1.3_10lbf": (1.3, 10.0),
         "kx_0.7_50lbf": (0.7, 50.0), "kx_1.3_50lbf": (1.3, 50.0)}
"""Experiment (a)'s metric tag of each (k_x, F_ext lbf) case."""
HOLDS = {"kx_1.3_1in": (1.3, 1.0), "kx_1.3_2in": (1.3, 2.0), "kx_0.7_2in": (0.7, 2.0),
         "kx_1.7_4in": (1.7, 4.0)}
"""Experiment (b)'s metric tag of each (k_x, displacement in) case."""


def _load(reproduction, tag: str, quantity: str):
    return metric(reproduction, "position_stiffness_5_3", "load", tag, quantity)


def _hold(reproduction, tag: str, quantity: str):
    return metric(reproduction, "position_stiffness_5_3", "hold", tag, quantity)


def test_the_tags_name_every_case():
    assert sorted(LOADS.values()) == sorted(c5.LOAD_CASES)
    assert sorted(HOLDS.values()) == sorted(c5.HOLD_CASES)


def _gain(actuator, kx: float) -> float:
    return kx * actuator.rated_current * actuator.piston_area / actuator.centre_chamber_volume


# ----- the static relations ---------------------------------------------------------------------


def test_eq_5_10_is_the_linear_loops_static_stiffness(frictionless):
    linear = c5.balance_linearization(frictionless)
    assert linear.leakage == pytest.approx(frictionless.leakage_coefficient, rel=1e-12)
    gain = _gain(frictionless, 1.3)
    expected = linear.flow_gain * gain / linear.leakage
    assert c5.position_feedback_static_stiffness(linear, gain) == pytest.approx(expected)
    for spool in (False, True):
        system = closed_loop(linear, gain, spool_dynamics=spool)
        assert port_static_stiffness(system) == pytest.approx(expected, rel=1e-9)
    # Table 4-I's C_1 = 0: no steady error at all
    table = load_linear_parameters("thesis1983_linear", "no_damper")
    assert math.isinf(c5.position_feedback_static_stiffness(table, gain))
    assert math.isinf(port_static_stiffness(closed_loop(table, gain, spool_dynamics=False)))


def test_leakage_balance_pressure_and_opening_are_inverse(thesis):
    span = thesis.supply_pressure - thesis.atmospheric_pressure
    for fraction in (0.01, 0.2, 1.0):
        opening = fraction * thesis.max_spool_position
        held = c5.leakage_balance_load_pressure(thesis, opening)
        assert 0.0 < held < span
        assert c5.leakage_balance_spool_opening(thesis, held) == pytest.approx(opening, rel=1e-9)
        # R_al u = c |z| sqrt((D - u)/2): the leak equals each orifice's flow
        orifice = (thesis.discharge_coefficient * thesis.port_width * opening
                   * math.sqrt(2.0 / thesis.average_density * 0.5 * (span - held)))
        assert thesis.leakage_coefficient * held == pytest.approx(orifice, rel=1e-9)
    assert c5.leakage_balance_load_pressure(thesis, 0.0) == 0.0
    sealed = thesis.with_overrides(leakage_coefficient=0.0)
    assert c5.leakage_balance_load_pressure(sealed, 1e-5) == span


def test_static_relations_refuse_impossible_input(thesis):
    span = thesis.supply_pressure - thesis.atmospheric_pressure
    with pytest.raises(ParameterError, match="load_pressure"):
        c5.leakage_balance_spool_opening(thesis, 1.01 * span)
    with pytest.raises(ParameterError, match="spool_opening"):
        c5.leakage_balance_load_pressure(thesis, 2.0 * thesis.max_spool_position)
    with pytest.raises(ParameterError, match="position_gain"):
        c5.steady_displacement(thesis, -1.0, 10.0)


# ----- (a) a steady external force --------------------------------------------------------------


@pytest.mark.parametrize("tag", LOADS)
def test_steady_error_is_the_leakage_balance(reproduction, tag):
    ours = _load(reproduction, tag, "steady_displacement").ours
    # the run settles (30 s) onto the orifice law's balance, friction off
    balance = _load(reproduction, tag, "leakage_balance_displacement").ours
    assert ours == pytest.approx(balance, rel=2e-3)
    # many times the sealed air column's stiffness (518 lbf/ft): 'a very stiff actuator'
    stiffness = _load(reproduction, tag, "static_stiffness").ours_in_thesis_unit
    assert stiffness > 2.5 * 518.0


@pytest.mark.parametrize("tag", LOADS)
def test_steady_error_against_eq_5_10(reproduction, frictionless, tag):
    # Eq. 5.10 (linearized at (P_s + P_atm)/2) takes the orifice drop D/2; the loaded
    # chamber's is (D - |P_pl|)/2, so the true error is larger by sqrt(D/(D - |P_pl|)):
    # 4.5 % at 10 lbf, 31 % at 50 lbf.
    _, pounds = LOADS[tag]
    ours = _load(reproduction, tag, "steady_displacement").ours
    linear = _load(reproduction, tag, "eq_5_10_displacement").ours
    span = frictionless.supply_pressure - frictionless.atmospheric_pressure
    held = convert(pounds, "lbf", "N") / frictionless.piston_area
    assert ours / linear == pytest.approx(math.sqrt(span / (span - held)), rel=3e-3)
    if pounds == 10.0:
        assert ours == pytest.approx(linear, rel=0.05)


def test_steady_error_scales_with_load_over_gain(reproduction):
    # The small-load errors follow eq. 5.10's C_1 F/(G_o K): inverse in the gain.
    low = _load(reproduction, "kx_0.7_10lbf", "steady_displacement").ours
    high = _load(reproduction, "kx_1.3_10lbf", "steady_displacement").ours
    assert low / high == pytest.approx(1.3 / 0.7, rel=5e-3)


# ----- (b) a held displacement ------------------------------------------------------------------


@pytest.mark.parametrize("tag", HOLDS)
def test_restoring_force_winds_up_monotonically_and_saturates(reproduction, thesis, tag):
    kx, inches = HOLDS[tag]
    run = reproduction.runs[f"hold k_x = {kx:g}, {inches:g} in"]
    maximum = c5.maximum_force(thesis)
    for channel in ("piston_force", "sensor_force"):
        force = c5.restoring_force(run, channel)
        assert np.all(np.diff(force) >= -1e-9 * maximum)
        assert force[-1] < maximum
    opening = min(thesis.spool_gain * _gain(thesis, kx) * convert(inches, "in", "m"),
                  thesis.max_spool_position)
    balance = thesis.piston_area * c5.leakage_balance_load_pressure(thesis, opening)
    piston = _hold(reproduction, tag, "final_piston_force").ours
    assert piston == pytest.approx(balance, rel=1e-3)
    # the fixture feels the piston force less the seals' stiction (eq. 3.31)
    sensor = _hold(reproduction, tag, "final_sensor_force").ours
    assert piston - sensor == pytest.approx(thesis.stiction, rel=1e-6)
    bound = c5.initial_force_rate(thesis, _gain(thesis, kx), convert(inches, "in", "m"),
                                  0.8 * thesis.supply_pressure)
    assert _hold(reproduction, tag, "initial_force_rate").ours < bound


def test_gain_times_displacement_sets_the_rate(reproduction):
    # k_x = 0.7 at 2 in and 1.3 at 1 in ask nearly the same current (1.4 : 1.3)
    slow = _hold(reproduction, "kx_1.3_1in", "initial_force_rate").ours
    same = _hold(reproduction, "kx_0.7_2in", "initial_force_rate").ours
    double = _hold(reproduction, "kx_1.3_2in", "initial_force_rate").ours
    assert same / slow == pytest.approx(1.4 / 1.3, rel=0.05)
    assert double / slow == pytest.approx(2.0, rel=0.05)


def test_saturated_spool_holds_near_the_thesis_120_lbf(reproduction, thesis):
    held = metric(reproduction, "position_stiffness_5_3.max_restoring_force")
    assert held.ours == pytest.approx(c5.maximum_force(thesis), rel=0.015)
    assert held.ours < c5.maximum_force(thesis)
    assert abs(held.relative_difference) < 0.02  # 118 lbf against the thesis's 120
