"""Chapter 6's items 0, 1, 8 and the summary (phact.experiments.chapter6, phact.report.chapter6):
each checked against a law, the linear model, or the analysis it must reproduce."""

import math

import numpy as np
import pytest

from phact.analysis.laws.air_spring import model_stiffness
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.passivity import (
    actuator_port,
    continuous_margin,
    port_impedance,
)
from phact.analysis.linear.passivity import z_width as linear_z_width
from phact.analysis.linear.state_feedback import place_design
from phact.experiments.base import Metric
from phact.experiments.chapter6 import RECOMMENDATIONS, design, merit, state_feedback, zwidth
from phact.loads import RigidPayload
from phact.model.linear import open_loop
from phact.parameters import THESIS_SET, load_parameter_set
from phact.report.chapter6 import summary_html, summary_rows
from phact.units import convert
from phact.valves import TwoStageValve


@pytest.fixture(scope="module")
def thesis():
    return load_parameter_set(THESIS_SET)


@pytest.fixture(scope="module")
def rig():
    return load_parameter_set(merit.RIG_SET)


# ----- item 0 ------------------------------------------------------------------------------


def test_numerical_z_width_is_the_linear_models_on_the_thesis_set(thesis):
    # The same port (test_chapter6_merit), so the same passive maps, continuous and at 1 kHz.
    stiffness = np.geomspace(100.0, 1e5, 7)
    damping = np.array([0.0, 50.0, 500.0])
    linear = actuator_port(linearize(thesis, RigidPayload(mass=merit.PAYLOAD)), merit.FORCE_GAIN)
    for period in (None, 1e-3):
        ours = merit.z_width(thesis, stiffness, damping, period=period)
        theirs = linear_z_width(linear, stiffness, damping, period=period)
        np.testing.assert_array_equal(ours.passive, theirs.passive)


def test_the_rigs_line_resonance_is_damped_by_its_valves_null_leakage(rig):
    """With the outer law off, the port dips at the lines' resonance near 202 Hz (a band a
    few Hz wide): with the spool closed at null Re Z_p falls below -50 N s/m there (a
    600-point log grid steps over it, the check about every pole's frequency does not); the
    shipped valve's flow-pressure slope at null (C_P, docs/rig.md) damps the mode to within
    a few N s/m of zero."""
    stiffness = convert(30.0, "lbf/ft", "N/m")
    dense = np.linspace(2 * math.pi * 180.0, 2 * math.pi * 230.0, 20001)
    closed = merit.numerical_port(rig.with_parts(valve=TwoStageValve(null_opening=0.0)))
    assert np.min(port_impedance(closed, stiffness, 0.0, np.logspace(-2, 5, 600)).real) > 0.0
    real = port_impedance(closed, stiffness, 0.0, dense).real
    lowest = float(np.min(real))
    assert lowest < -50.0
    assert dense[int(np.argmin(real))] / (2 * math.pi) == pytest.approx(202.0, rel=0.02)
    assert continuous_margin(closed, stiffness, 0.0) == pytest.approx(lowest, rel=0.02)
    leaking = port_impedance(merit.numerical_port(rig), stiffness, 0.0, dense).real
    assert float(np.min(leaking)) > -5.0


def test_colgate_schenkel_limit_is_2b_over_t():
    # b > K T/2 + |B| with B = 0 and no delay: K < 2 b/T = 2 x 10 / 1e-3 = 2e4 N/m; the alias
    # sums truncated at 100 each side leave it within 1 %.
    assert zwidth.colgate_schenkel_limit() == pytest.approx(2e4, rel=0.01)


# ----- item 1 ------------------------------------------------------------------------------


def test_ackermann_is_pythoncontrols_placement(thesis):
    lp = linearize(thesis, RigidPayload(mass=merit.PAYLOAD))
    poles = [-20.0 + 20.0j, -20.0 - 20.0j, -60.0, -185.0]
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    ours = state_feedback.ackermann(plant.A, plant.B[:, 0], poles)
    np.testing.assert_allclose(ours, place_design(lp, poles).gain, rtol=1e-6)


def test_state_feedback_renders_its_target_stiffness_on_the_thesis_set(thesis):
    # The pair's frequency is found so that the design model's static stiffness (observer
    # included) is the target; the thesis set's compiled system is that model, so its port
    # holds 300 lbf/ft to the search's 1 %.
    target = convert(300.0, "lbf/ft", "N/m")
    loop = state_feedback.loop_for(THESIS_SET)
    stiffness, damping = state_feedback.rendered_impedance(
        thesis, loop, target, convert(5.0, "lbf*s/ft", "N*s/m"))
    assert stiffness == pytest.approx(target, rel=0.01)
    assert math.isfinite(damping)
    # Large signal: a 10 lbf push (7 % of A_p P*) held on the non-linear model departs from
    # the small-signal spring by the orifice law's curvature only, a few per cent.
    held = state_feedback.simulated_stiffness(thesis, loop, target,
                                              convert(5.0, "lbf*s/ft", "N*s/m"),
                                              convert(10.0, "lbf", "N"))
    assert held == pytest.approx(target, rel=0.05)


# ----- item 8 ------------------------------------------------------------------------------


def test_bore_and_stroke_scale_the_natural_stiffness(thesis):
    # K = 2 k P_av A_p^2 / V* (eq. 5.3) with V* scaled with the cylinder: K ~ bore / stroke.
    base = model_stiffness(thesis)
    assert model_stiffness(design.scaled_cylinder(thesis, bore=2.0)) == pytest.approx(2 * base)
    assert model_stiffness(design.scaled_cylinder(thesis, stroke=0.5)) == pytest.approx(2 * base)


def test_a_transmission_divides_the_port_stiffness_by_its_ratio_squared(thesis):
    # Sec. 6.2.2.1, p. 108: 'a reduction mechanism ... will decrease stiffness at the
    # interaction port by a factor of the reduction ratio squared'; a pancake of n times the
    # bore and 1/n the stroke behind a transmission n gets the air column's stiffness back.
    base = model_stiffness(thesis)
    assert model_stiffness(design.with_transmission(thesis, 3.0)) == pytest.approx(base / 9)
    pancake = design.with_transmission(design.scaled_cylinder(thesis, 3.0, 1.0 / 3.0), 3.0)
    assert model_stiffness(pancake) == pytest.approx(base)
    assert pancake.half_stroke == pytest.approx(thesis.half_stroke)


def test_cavitation_force_and_check_valves(thesis):
    # 2 A_h P_a at atmosphere: 2 x 1.4e-3 ft^2 x 14.7 psi x 144 = 5.93 lbf.
    atmosphere = convert(14.7, "psi", "Pa")
    force = design.cavitation_force(thesis, atmosphere)
    assert convert(force, "N", "lbf") == pytest.approx(2 * 1.4e-3 * 14.7 * 144, rel=1e-3)
    # Two check valves at 2 psi in the path: 2 A_h P_c = 0.81 lbf added to the friction.
    valved = design.with_check_valves(thesis, convert(2.0, "psi", "Pa"))
    added = convert(valved.stiction_with_damper - thesis.stiction_with_damper, "N", "lbf")
    assert added == pytest.approx(2 * 1.4e-3 * 2.0 * 144, rel=1e-3)


# ----- the summary -------------------------------------------------------------------------


def _metric(name, value, parameter_set=THESIS_SET):
    return Metric(name, value, "N/m", "s", parameter_set=parameter_set)


def test_summary_sets_each_item_against_the_baseline_of_its_own_set():
    rec = merit.Recommendation("stiffer", "a stiffer cylinder", "6.2.2.1", "wider range")
    metrics = [
        _metric("ch6.baseline.max_stable_stiffness", 1000.0),
        _metric("ch6.baseline.min_damping", 100.0),
        _metric("ch6.stiffer.max_stable_stiffness", 1350.0),
        _metric("ch6.stiffer.min_damping", 102.0),  # +2 %: within the 5 % of no change
        _metric("rig.ch6.baseline.max_stable_stiffness", 500.0, merit.RIG_SET),
        _metric("rig.ch6.stiffer.max_stable_stiffness", 400.0, merit.RIG_SET),
    ]
    rows = summary_rows(metrics, [rec])
    assert [r.parameter_set for r in rows] == [THESIS_SET, merit.RIG_SET]
    assert rows[0].change("max_stable_stiffness") == pytest.approx(0.35)
    assert rows[0].verdict == "better"
    assert rows[1].change("max_stable_stiffness") == pytest.approx(-0.2)
    assert rows[1].verdict == "worse"
    # Lower minimum damping is the improvement: min_damping's better sign is -1.
    worse_damping = summary_rows([*metrics[:2], _metric("ch6.stiffer.min_damping", 150.0)], [rec])
    assert worse_damping[0].verdict == "worse"
    # A negative damping is an active port: worse, though lower.
    active = summary_rows([*metrics[:2], _metric("ch6.stiffer.min_damping", -3.0)], [rec])
    assert active[0].direction("min_damping") == -1


def test_an_item_figure_is_set_against_the_items_own_run_of_the_unchanged_actuator():
    """peak_current has no ch6.baseline: the semi-active damper's metric carries the current
    the servovalve alone needs for the same impedance as its ``expected``."""
    rec = merit.Recommendation("semi", "a semi-active damper", "6.2.3", "less valve work")
    current = Metric("ch6.semi.peak_current", 0.8e-3, "A", "s", expected=1.0e-3,
                     expected_formula="the servovalve alone, same K and B")
    rows = summary_rows([current], [rec])
    assert rows[0].change("peak_current") == pytest.approx(-0.2)
    assert rows[0].verdict == "better"  # less current is better
    # Without its own unchanged run the figure is not compared.
    assert summary_rows([_metric("ch6.semi.peak_current", 0.8e-3)], [rec]) == []


def test_summary_shows_every_registered_recommendation_with_metrics():
    keys = [r.key for r in RECOMMENDATIONS]
    assert "state_feedback" in keys and "stiffer_cylinder" in keys
    metrics = [_metric("ch6.baseline.max_stable_stiffness", 1.0),
               _metric("ch6.state_feedback.max_stable_stiffness", 3.0)]
    html = summary_html(metrics)
    assert "Full-state feedback" in html and "+200%" in html
    assert summary_html([_metric("fig3_14.x", 1.0)]) == ""


class _SameLaw:
    """The impedance law behind a loop that is not an ImpedanceLoop: judged as it is."""

    def controller(self, actuator, stiffness, damping):
        return merit.ImpedanceLoop().controller(actuator, stiffness, damping)


def test_a_loop_judged_as_it_is_has_the_split_laws_z_width(thesis):
    # Each (K, B) closed and its own port's Re Z checked (port_margin) against the outer law
    # split off as passivity takes it: the same system, the same reach (1000 lbf/ft).
    split = merit.largest_passive_stiffness(thesis)
    assert merit.largest_passive_stiffness(thesis, loop=_SameLaw()) == split
    assert convert(split, "N/m", "lbf/ft") == pytest.approx(1000.0, rel=1e-6)


def test_an_items_figure_shows_each_change_against_its_unchanged_run(tmp_path):
    from phact.experiments.base import Reproduction
    from phact.report.figures_chapter6_items import (
        changes_against_unchanged,
        plot_against_unchanged,
    )

    metrics = [
        Metric("ch6.semi.peak_current", 0.8e-3, "A", "s", expected=1.0e-3,
               expected_formula="the servovalve alone"),
        Metric("rig.ch6.semi.peak_current", 1.5e-3, "A", "s", expected=1.0e-3,
               expected_formula="the servovalve alone", parameter_set=merit.RIG_SET),
        Metric("ch6.semi.rendered_stiffness", 7000.0, "N/m", "s"),  # no unchanged run
    ]
    changes = changes_against_unchanged(metrics)
    assert changes[THESIS_SET] == [("peak_current", pytest.approx(-0.2))]
    assert changes[merit.RIG_SET] == [("peak_current", pytest.approx(0.5))]
    rep = Reproduction("ch6_semi", "a semi-active damper", "Section 6.2.3: x", "", metrics=metrics)
    path = plot_against_unchanged(rep, tmp_path / "semi.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
