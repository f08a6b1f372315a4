"""Linearizing an actuator parameter set at an operating point (Section 4.2, eq. 5.7)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.control import OpenLoop
from phact.elements.orifice import servovalve_flows
from phact.errors import ParameterError
from phact.loads import RigidPayload
from phact.model.linear import open_loop
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

FT_S = convert(1.0, "ft/s", "m/s")


def _load_flow(a, spool, p_left, p_right):
    q_left, q_right = servovalve_flows.py_func(
        spool, p_left, p_right, a.supply_pressure, a.atmospheric_pressure, a.port_width,
        a.discharge_coefficient, a.average_density,
    )
    return 0.5 * (q_left - q_right)


def test_flow_gain_at_rest_is_the_load_flow_slope(thesis, payload):
    # At equal chamber pressures the load flow is differentiable at null (both one-sided
    # slopes agree); C_z must equal its slope, taken here by a central difference of the
    # model's own orifice law (exact: the flow is linear in z on each side).
    point = OperatingPoint.at_rest(thesis)
    lp = linearize(thesis, payload, point)
    dz = 1e-7
    p = point.pressure_left
    slope = (_load_flow(thesis, dz, p, p) - _load_flow(thesis, -dz, p, p)) / (2 * dz)
    assert lp.flow_coefficient == pytest.approx(slope, rel=1e-9)
    # and the closed form (C_d w/2)[sqrt(2(P_s-P_0)/rho) + sqrt(2(P_0-P_atm)/rho)]
    a = thesis
    closed = 0.5 * a.discharge_coefficient * a.port_width * (
        math.sqrt(2 * (a.supply_pressure - p) / a.average_density)
        + math.sqrt(2 * (p - a.atmospheric_pressure) / a.average_density)
    )
    assert lp.flow_coefficient == pytest.approx(closed, rel=1e-12)


def test_at_rest_coefficients(thesis, payload):
    lp = linearize(thesis, payload)
    # critically lapped spool at null: no orifice pressure sensitivity, C_1 = R_al
    assert lp.leakage == pytest.approx(thesis.leakage_coefficient, rel=1e-12)
    # at rest the damper's derivative is zero: B_o = b + b_L
    assert lp.damping == pytest.approx(thesis.viscous_damping + payload.damping, rel=1e-12)
    # eq. 4.4 with the ram centred
    expected = thesis.centre_chamber_volume / (
        2 * thesis.heat_capacity_ratio * thesis.average_pressure
    )
    assert lp.air_compliance == pytest.approx(expected, rel=1e-12)
    assert "100 psia" in lp.operating_point


def test_velocity_based_damping_is_eq_5_7(thesis, payload):
    # eq. 5.7: b_h = rho A_h^3 v_ss / (C_do A_d)^2; at v_ss = 0.88 ft/s the thesis1983 damper
    # gives the 4.8 lbf s/ft that Table 4-I's B_o(a_d = 1) - B_o(no damper) shows (errata 8).
    v_ss = 0.88 * FT_S
    lp = linearize(thesis, payload, damping_velocity=v_ss)
    a = thesis
    eq_5_7 = a.oil_density * a.hydraulic_piston_area**3 * v_ss / (
        a.damper_discharge_coefficient * a.damper_orifice_area
    ) ** 2
    b_h = lp.damping - a.viscous_damping - payload.damping
    assert b_h == pytest.approx(eq_5_7, rel=1e-12)
    assert convert(b_h, "N*s/m", "lbf*s/ft") == pytest.approx(4.8, rel=0.01)
    assert "eq. 5.7" in lp.operating_point


def test_steady_velocity_point_is_held_by_the_non_linear_model(thesis, payload):
    # The static point must be an equilibrium of the friction-free non-linear model: started
    # there with the matching current, the ram keeps its velocity and pressures.
    actuator = thesis.without_friction()
    v_ss = 0.3
    point = OperatingPoint.steady_velocity(actuator, payload, v_ss)
    current = point.spool_position / actuator.spool_gain
    sim = Simulation(
        actuator, RigidPayload(payload.mass, payload.damping), OpenLoop(Step(0.0, 0.0, current)),
        InitialState(point.pressure_left, point.pressure_right, 0.0, v_ss, point.spool_position),
    )
    result = sim.run(0.1)
    assert np.max(np.abs(result["velocity"] - v_ss)) < 1e-6 * v_ss
    assert np.max(np.abs(result["pressure_left"] - point.pressure_left)) < 1e-6 * 1e5


def test_linear_step_matches_non_linear_small_signal(thesis, payload):
    # About the static point, a small current step moves the friction-free non-linear model
    # as the linear one predicts. What the reduction leaves out: the mean-pressure mode
    # (assumptions 4-5) and second-order terms of a 2 % spool change; they stay below 3 % of
    # the velocity change at 40 ms.
    actuator = thesis.without_friction()
    point = OperatingPoint.steady_velocity(actuator, payload, 0.3)
    current = point.spool_position / actuator.spool_gain
    step = 0.02 * current
    sim = Simulation(
        actuator, RigidPayload(payload.mass, payload.damping),
        OpenLoop(Step(step, 0.0, current)),
        InitialState(point.pressure_left, point.pressure_right, 0.0, 0.3, point.spool_position),
    )
    result = sim.run(0.06)
    lp = linearize(actuator, payload, point)
    plant = open_loop(lp, spool_dynamics=True, with_position=False)
    times = np.asarray(result.time)
    linear = control.forced_response(
        plant[["velocity"], ["current"]], times, np.full_like(times, step)
    ).outputs
    change = np.asarray(result["velocity"]) - 0.3
    at = np.searchsorted(times, 0.04)
    assert change[at] == pytest.approx(linear[at], rel=0.03)


def test_non_equilibrium_fails_loudly_and_names_the_way_out(thesis, payload):
    moving = OperatingPoint(0.8 * thesis.supply_pressure, 0.8 * thesis.supply_pressure,
                            velocity=0.2)
    with pytest.raises(ParameterError, match=r"not an equilibrium.*damping_velocity"):
        linearize(thesis, payload, moving)
    point = OperatingPoint.steady_velocity(thesis, payload, 0.2)
    with pytest.raises(ParameterError, match="damping_velocity"):
        linearize(thesis, payload, point, damping_velocity=0.2)


@pytest.mark.parametrize("field, point", [
    ("pressure_left", lambda a: OperatingPoint(a.supply_pressure, a.supply_pressure)),
    ("pressure_right", lambda a: OperatingPoint(0.5e6, a.atmospheric_pressure)),
    ("spool_position", lambda a: OperatingPoint(5e5, 5e5, spool_position=1.0)),
    ("position", lambda a: OperatingPoint(5e5, 5e5, position=a.half_stroke)),
])
def test_bad_operating_points(thesis, field, point):
    with pytest.raises(ParameterError, match=field):
        linearize(thesis, None, point(thesis))


def test_unreachable_velocity(thesis, payload):
    with pytest.raises(ParameterError, match="velocity"):
        OperatingPoint.steady_velocity(thesis, payload, 1e3)


def test_simulate_warns_of_a_loop_the_linear_model_calls_unstable(thesis, payload):
    # Damper removed, k_x = 2.5: the thesis1983 linearization at rest puts the limit near
    # k_x = 1.8 (its flow gain is 0.37 of Table 4-I's), so 2.5 is predicted unstable and 1.3
    # stable; the warning quotes the same critical gain as critical_gain itself.
    from phact.analysis.linear.simulation_stability import predicted_instability
    from phact.analysis.linear.stability import critical_gain
    from phact.control import PositionFeedback
    from phact.model.linear import loop_transfer_function
    from phact.parameters import reference_variables

    actuator = thesis.with_overrides(damper_installed=False)
    ref = reference_variables(actuator)

    def simulation(kx):
        controller = PositionFeedback.from_dimensionless(Step(0.01), kx, ref.position,
                                                         ref.current)
        return Simulation(actuator, payload, controller, InitialState.at_null(actuator))

    assert predicted_instability(simulation(1.3)) is None
    warning = predicted_instability(simulation(2.5))
    limit = critical_gain(loop_transfer_function(linearize(actuator, payload), "position"))
    assert f"{limit.gain:.4g} A/m" in warning
    assert 1.6 < limit.gain * ref.position / ref.current < 2.0
