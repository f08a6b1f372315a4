"""Sec. 5.5.2: the second-order fit, Fig. 5-6's released payload, bungee tracking, examples."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from phact.analysis.linear.impedance import critical_force_gain, static_stiffness
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.second_order_fit import fit_free_response, free_response
from phact.engine import RK4, Recording
from phact.errors import ParameterError
from phact.experiments.chapter5_dynamics import (
    BUNGEE_REST_POSITION,
    BUNGEE_STIFFNESS,
    RESPONSE_FORCE_GAIN,
    dominant_equivalent,
    environment_loop_transfer_function,
    held_state,
    release_simulation,
    summarize_tracking,
    tracking_simulation,
)
from phact.loads import FreeMass, RigidPayload, TetheredPayload
from phact.scenario import load_scenario
from phact.units import convert

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _lbf_ft(value: float) -> float:
    return convert(value, "lbf/ft", "N/m")


def _lbf_s_ft(value: float) -> float:
    return convert(value, "lbf*s/ft", "N*s/m")


# ----- the fit itself -------------------------------------------------------------------------


@pytest.mark.parametrize("zeta", [0.0, 0.15, 1.0, 2.5])
def test_free_response_solves_the_second_order_equation(zeta):
    # x'' + 2 zeta w x' + w^2 (x - x_rest) = 0 integrated numerically, every damping regime
    # (critical damping is the limit the sinh/mu form must get right).
    w, rest, x0, v0 = 12.0, 0.01, 0.05, -0.2
    t = np.linspace(0.0, 1.5, 301)
    solution = solve_ivp(lambda _, y: [y[1], -w * w * (y[0] - rest) - 2 * zeta * w * y[1]],
                         (0.0, 1.5), [rest + x0, v0], t_eval=t, rtol=1e-11, atol=1e-13)
    assert np.max(np.abs(free_response(t, w, zeta, x0, v0, rest) - solution.y[0])) < 1e-9


def test_fit_recovers_stiffness_and_damping_with_the_mass_known():
    mass, stiffness, damping = 4.7, 4378.0, 73.0
    w = math.sqrt(stiffness / mass)
    t = np.linspace(0.0, 1.0, 1001)
    x = free_response(t, w, damping / (2 * math.sqrt(stiffness * mass)), 0.0254, 0.0, 0.001)
    fit = fit_free_response(t, x, mass=mass)
    assert fit.stiffness == pytest.approx(stiffness, rel=1e-6)
    assert fit.damping == pytest.approx(damping, rel=1e-6)
    assert fit.rest_position == pytest.approx(0.001, abs=1e-9)
    assert fit.relative_rms_error < 1e-8
    # With the stiffness known instead the same data give the mass back.
    assert fit_free_response(t, x, stiffness=stiffness).mass == pytest.approx(mass, rel=1e-6)


def test_fit_needs_exactly_one_of_mass_and_stiffness():
    t = np.linspace(0.0, 1.0, 100)
    x = np.cos(10 * t)
    with pytest.raises(ParameterError, match="exactly one"):
        fit_free_response(t, x)
    with pytest.raises(ParameterError, match="exactly one"):
        fit_free_response(t, x, mass=1.0, stiffness=100.0)
    with pytest.raises(ParameterError, match="mass"):
        fit_free_response(t, x, mass=-1.0)
    with pytest.raises(ParameterError, match="does not move"):
        fit_free_response(t, np.zeros_like(t), mass=1.0)


# ----- Fig. 5-6 -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def smooth_rig(frictionless):
    """The rig of the reproductions (damper removed) without Coulomb friction."""
    return frictionless.with_overrides(damper_installed=False)


def test_released_payload_looks_like_the_commanded_spring(smooth_rig, payload):
    # K_x = 300 lbf/ft, K_v = 5 lbf s/ft at K_aK_F = 1 mA/lbf: the fitted K (with M = M_L)
    # must be within 5 % of K_x (eq. 5.13 at a finite force gain) and within 2 % of the
    # linear model's dominant pair, B within 1 lbf s/ft of that pair's, and the response
    # second order to 1 % RMS ("very nearly like a simple ... spring-mass-damper").
    stiffness, damping = _lbf_ft(300.0), _lbf_s_ft(5.0)
    rigid = RigidPayload(payload.mass)
    run = release_simulation(smooth_rig, rigid, stiffness, damping, RESPONSE_FORCE_GAIN).run(
        1.5, RK4(), Recording(interval=1e-3))
    fit = fit_free_response(run.time, run["position"], mass=payload.mass)
    linear_k, linear_b = dominant_equivalent(linearize(smooth_rig, rigid), stiffness, damping,
                                              RESPONSE_FORCE_GAIN)
    assert fit.stiffness == pytest.approx(stiffness, rel=0.05)
    assert fit.stiffness == pytest.approx(linear_k, rel=0.02)
    assert abs(fit.damping - linear_b) < _lbf_s_ft(1.0)
    assert fit.relative_rms_error < 0.01


def test_the_release_starts_from_the_held_state(thesis, payload):
    # Held 1 in out at 300 lbf/ft the controller pushes 25 lbf back: P_L - P_R = -25 lbf /
    # 7.5e-3 ft^2 = -23.15 psid, and I = -K_aK_F [K_x x + F_td] = 0 with F_td = -K_x x.
    sim = release_simulation(thesis, RigidPayload(payload.mass), _lbf_ft(300.0), 0.0,
                             RESPONSE_FORCE_GAIN)
    difference = sim.initial.pressure_left - sim.initial.pressure_right
    assert convert(difference, "Pa", "psi") == pytest.approx(-23.148, rel=1e-4)
    assert sim.initial.spool_position == 0.0
    with pytest.raises(ParameterError, match="piston_force"):
        held_state(thesis, 0.0, 200.0 * thesis.piston_area * thesis.supply_pressure)


# ----- bungee tracking ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def rig(thesis):
    return thesis.with_overrides(damper_installed=False)


def test_error_times_stiffness_is_the_interaction_force(rig):
    # Compliant setting (K_x = 50 lbf/ft, K_v = 5, K_aK_F = 1 mA/lbf): the leakage term
    # C_1/(G_o K_aK_F) is 1 %, so quasi-statically (x_set - x) = F_td/K_x: the slope of
    # error against force must be 1/K_x within 3 % (Coulomb friction scatters the points).
    stiffness = _lbf_ft(50.0)
    run = tracking_simulation(rig, stiffness, _lbf_s_ft(5.0), convert(1.0, "mA/lbf", "A/N")
                              ).run(20.0, RK4(), Recording(interval=1e-2))
    summary = summarize_tracking(run)
    assert summary.stiffness_from_slope == pytest.approx(stiffness, rel=0.03)
    # The ram sits between set-point and cord: x = (K_x x_set + K_e x_e)/(K_x + K_e), so the
    # largest error is K_e/(K_x + K_e) of the 2 in - (-1 in) reach: 2 in.
    assert convert(summary.peak_error, "m", "in") == pytest.approx(2.0, rel=0.03)


def test_stiff_setting_is_softened_by_leakage_as_eq_5_12_says(rig, payload):
    # K_x = 2050 lbf/ft needs a small force gain to be stable; there the piston leakage C_1
    # is comparable with G_o K_aK_F and the port's static stiffness is
    # K_x G_o K_aK_F/(C_1 + G_o K_aK_F) (eq. 5.12 at s = 0), which the slope must follow
    # within 5 %, and which is well below K_x.
    lp = linearize(rig, RigidPayload(payload.mass))
    stiffness, damping = _lbf_ft(2050.0), _lbf_s_ft(10.0)
    limit = critical_force_gain(lp, stiffness, damping, spool_dynamics=True)
    with_bungee = environment_loop_transfer_function(lp, stiffness, damping, BUNGEE_STIFFNESS)
    gain = 0.5 * critical_gain(with_bungee).gain
    assert gain < limit.gain  # the cord makes it no less stable
    run = tracking_simulation(rig, stiffness, damping, gain).run(
        20.0, RK4(), Recording(interval=1e-2))
    predicted = static_stiffness(lp, stiffness, damping, gain)
    assert summarize_tracking(run).stiffness_from_slope == pytest.approx(predicted, rel=0.05)
    assert predicted < 0.8 * stiffness


def test_tracking_starts_where_controller_and_cord_balance(rig):
    stiffness = _lbf_ft(2050.0)
    sim = tracking_simulation(rig, stiffness, 0.0, 1e-6)
    x = sim.initial.position
    assert stiffness * (0.0 - x) == pytest.approx(
        BUNGEE_STIFFNESS * (x - BUNGEE_REST_POSITION), rel=1e-12)


# ----- the example scenarios ------------------------------------------------------------------


@pytest.mark.parametrize("name, load_type", [
    ("impedance_catch.toml", FreeMass),
    ("impedance_hold_mass.toml", RigidPayload),
    ("impedance_bungee_tracking.toml", TetheredPayload),
])
def test_example_parses_and_runs(name, load_type):
    scenario = load_scenario(EXAMPLES / name)
    assert isinstance(scenario.simulation.load, load_type)
    result = scenario.simulation.run(0.02, scenario.solver)
    assert np.all(np.isfinite(result["position"]))
    assert result.time[-1] == pytest.approx(0.02)


def test_hold_mass_example_holds_what_its_comment_says():
    # P_L - P_R = -K_x x/A_p: the payload is released from the controller's own hold.
    sim = load_scenario(EXAMPLES / "impedance_hold_mass.toml").simulation
    held = -sim.controller.stiffness * sim.initial.position / sim.actuator.piston_area
    assert sim.initial.pressure_left - sim.initial.pressure_right == pytest.approx(held,
                                                                                    rel=1e-3)


def test_bungee_example_starts_balanced_at_half_the_critical_gain(payload):
    sim = load_scenario(EXAMPLES / "impedance_bungee_tracking.toml").simulation
    load, controller = sim.load, sim.controller
    cord = load.stiffness * (sim.initial.position - load.rest_position)
    piston = (sim.initial.pressure_left - sim.initial.pressure_right) * sim.actuator.piston_area
    assert piston == pytest.approx(cord, rel=2e-3)
    lp = linearize(sim.actuator, RigidPayload(payload.mass))
    loop = environment_loop_transfer_function(lp, controller.stiffness, controller.damping,
                                              load.stiffness)
    limit = critical_gain(loop)
    assert controller.force_gain == pytest.approx(0.5 * limit.gain, rel=0.01)
