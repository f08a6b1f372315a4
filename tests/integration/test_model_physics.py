"""The model's physics against closed forms: steady immobilized force, stick, stops, mirror."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from phact.control import OpenLoop
from phact.elements.damper import damper_force, damper_force_coefficient
from phact.elements.orifice import orifice_volume_flow, servovalve_flows
from phact.engine import RK4
from phact.errors import PhysicalRangeError
from phact.loads import Immobilized, RigidPayload
from phact.parameters.reference import reference_variables
from phact.signals import Pulse, Step
from phact.simulation import InitialState, Simulation


def steady_held_pressure_difference(p) -> float:
    """P_L - P_R of an immobilized ram at full rated current, from the flow balance.

    Steady state of eqs. 3.20-3.21 with v = 0 and z = z_max: the supply orifice feeds the left
    chamber with exactly the leakage R_al (P_L - P_R), which the exhaust orifice vents from
    the right one, so P_s - P_L = P_R - P_atm and, with d = P_L - P_R,
    C_d w z_max sqrt((P_s - P_atm - d)/rho_av) = R_al d, a quadratic in d.
    """
    g = (p.discharge_coefficient * p.port_width * p.max_spool_position) ** 2 / (
        p.average_density
    )
    r = p.leakage_coefficient
    span = p.supply_pressure - p.atmospheric_pressure
    # r^2 d^2 + g d - g span = 0
    return (-g + math.sqrt(g * g + 4.0 * r * r * g * span)) / (2.0 * r * r)


def test_orifice_flow_is_eq_3_26() -> None:
    flow = orifice_volume_flow(0.65, 2e-6, 8.4, 8e5, 6e5)
    assert flow == pytest.approx(0.65 * 2e-6 * math.sqrt(2.0 / 8.4 * 2e5), rel=1e-12)
    assert orifice_volume_flow(0.65, 2e-6, 8.4, 6e5, 8e5) == pytest.approx(-flow, rel=1e-12)


def test_spool_sign_switches_supply_and_exhaust() -> None:
    args = (6e5, 6e5, 8.6e5, 1.0e5, 0.01, 0.65, 8.4)
    left, right = servovalve_flows(1e-4, *args)
    assert left > 0.0 > right
    left_neg, right_neg = servovalve_flows(-1e-4, *args)
    assert left_neg < 0.0 < right_neg
    assert servovalve_flows(0.0, *args) == (0.0, 0.0)


def test_damper_force_is_eq_3_25(thesis) -> None:
    coefficient = damper_force_coefficient(
        thesis.hydraulic_piston_area, thesis.oil_density,
        thesis.damper_discharge_coefficient, thesis.damper_max_orifice_area,
    )
    ref = reference_variables(thesis)
    # At v = v*, a_d = 1: A_h P_hl = A_h P_hl* / C_do^2 (eq. A.8 made dimensional).
    expected = thesis.hydraulic_piston_area * ref.hydraulic_load_pressure / (
        thesis.damper_discharge_coefficient**2
    )
    assert damper_force(coefficient, ref.velocity) == pytest.approx(-expected, rel=1e-12)
    assert coefficient == pytest.approx(thesis.damper_force_coefficient, rel=1e-12)


def test_steady_immobilized_force_matches_flow_and_leakage_balance(thesis) -> None:
    ref = reference_variables(thesis)
    sim = Simulation(
        thesis, Immobilized(), OpenLoop(Step(ref.current)),
        InitialState.at_pressure(0.8 * thesis.supply_pressure),
    )
    result = sim.run(1.5, RK4(step=1e-4))
    difference = steady_held_pressure_difference(thesis)
    held = result["pressure_left"][-1] - result["pressure_right"][-1]
    assert held == pytest.approx(difference, rel=2e-4)
    # The seals carry their breakaway level; the fixture reads the rest (eq. 3.31).
    expected_force = thesis.piston_area * difference - thesis.stiction
    assert result["sensor_force"][-1] == pytest.approx(expected_force, rel=2e-4)
    # Thesis, p. 56: about 0.82 of A_p P*, against 0.88 without leakage and friction.
    f_out = result["sensor_force"][-1] / (thesis.piston_area * ref.pressure)
    assert f_out == pytest.approx(0.82, abs=0.01)


def test_stuck_ram_stays_exactly_stuck_below_stiction(thesis, payload) -> None:
    below = 0.9 * thesis.stiction / thesis.piston_area
    base = 0.8 * thesis.supply_pressure
    sim = Simulation(
        thesis, payload, OpenLoop(Step(0.0)),
        InitialState(pressure_left=base + below / 2, pressure_right=base - below / 2),
    )
    result = sim.run(0.5, RK4(step=2e-4))
    assert np.all(result["position"] == 0.0)
    assert np.all(result["velocity"] == 0.0)
    # The friction carries the whole applied force.
    assert np.allclose(result["friction_force"], -result["piston_force"], rtol=1e-12)


def test_ram_breaks_away_above_stiction(thesis, payload) -> None:
    above = 1.2 * thesis.stiction / thesis.piston_area
    base = 0.8 * thesis.supply_pressure
    sim = Simulation(
        thesis, payload, OpenLoop(Step(0.0)),
        InitialState(pressure_left=base + above / 2, pressure_right=base - above / 2),
    )
    result = sim.run(0.05, RK4(step=2e-4))
    assert result["position"][-1] > 0.0
    # While sliding, the friction is the slip level, opposing the motion.
    sliding = result["velocity"] > 0.0
    assert np.allclose(result["friction_force"][sliding], -thesis.slip, rtol=1e-12)


def test_external_force_below_stiction_does_not_move_ram(thesis) -> None:
    load = RigidPayload(mass=1.0, external_force=0.9 * thesis.stiction)
    sim = Simulation(thesis, load, OpenLoop(Step(0.0)), InitialState.at_pressure(5e5))
    result = sim.run(0.2, RK4(step=2e-4))
    assert np.all(result["velocity"] == 0.0)
    # The sensor reads what holds the payload against the external force (eq. 4.9).
    assert np.allclose(result["sensor_force"], -load.external_force, rtol=1e-12)


def test_end_stop_holds_and_chambers_never_vanish(thesis, payload) -> None:
    ref = reference_variables(thesis)
    sim = Simulation(
        thesis, payload, OpenLoop(Step(ref.current)),
        InitialState.at_pressure(0.8 * thesis.supply_pressure),
    )
    result = sim.run(1.0, RK4(step=2e-4))
    x = result["position"]
    assert x.max() == thesis.half_stroke
    assert np.all(x <= thesis.half_stroke)
    # Once against the stop with the valve still open, it stays there, at rest.
    at_stop = np.argmax(x == thesis.half_stroke)
    assert np.all(x[at_stop:] == thesis.half_stroke)
    assert np.all(result["velocity"][at_stop:] == 0.0)
    assert thesis.centre_chamber_volume - thesis.piston_area * x.max() > 0.0


def test_spool_travel_is_limited(thesis) -> None:
    ref = reference_variables(thesis)
    sim = Simulation(
        thesis, Immobilized(), OpenLoop(Step(3.0 * ref.current)),
        InitialState.at_pressure(0.8 * thesis.supply_pressure),
    )
    result = sim.run(0.1, RK4(step=1e-4))
    assert result["spool_position"].max() == pytest.approx(thesis.max_spool_position, rel=1e-12)
    assert np.all(np.abs(result["spool_position"]) <= thesis.max_spool_position)


def test_emptied_chamber_raises_clear_error(thesis, payload) -> None:
    # Sealed chambers and a ram flung at 30 m/s: the linear compliance of eq. 3.20 drives the
    # expanding chamber's pressure through zero, which must stop the run with a named state.
    sim = Simulation(
        thesis, payload, OpenLoop(Step(0.0)),
        InitialState(pressure_left=2e5, pressure_right=2e5, velocity=-30.0),
    )
    with pytest.raises(PhysicalRangeError, match="pressure_right"):
        sim.run(0.05, RK4(step=1e-5))


def _mirror_pair(params, payload, current, position, pressure_left, pressure_right):
    signal = Pulse(amplitude=current, start=0.005, width=0.05)
    mirrored = Pulse(amplitude=-current, start=0.005, width=0.05)
    forward = Simulation(
        params, payload, OpenLoop(signal),
        InitialState(pressure_left=pressure_left, pressure_right=pressure_right,
                     position=position),
    )
    backward = Simulation(
        params, payload, OpenLoop(mirrored),
        InitialState(pressure_left=pressure_right, pressure_right=pressure_left,
                     position=-position),
    )
    solver = RK4(step=1e-4)
    return forward.run(0.2, solver), backward.run(0.2, solver)


@settings(max_examples=12, deadline=None)
@given(
    current_fraction=st.floats(0.1, 1.0),
    position_fraction=st.floats(-0.5, 0.5),
    supply_scale=st.floats(0.6, 1.2),
    unbalance=st.floats(-0.05, 0.05),
    damper=st.booleans(),
)
def test_mirror_symmetry(
    thesis, payload, current_fraction, position_fraction, supply_scale, unbalance, damper
) -> None:
    """Negating position and current (and swapping the chambers) mirrors the response."""
    params = thesis.with_overrides(
        supply_pressure=thesis.supply_pressure * supply_scale,
        average_pressure=thesis.average_pressure * supply_scale,
        damper_installed=damper,
    )
    base = 0.8 * params.supply_pressure
    forward, backward = _mirror_pair(
        params, payload, current_fraction * params.rated_current,
        position_fraction * params.half_stroke,
        base * (1.0 + unbalance), base * (1.0 - unbalance),
    )
    scale = params.half_stroke
    assert np.allclose(forward["position"], -backward["position"], atol=1e-9 * scale)
    assert np.allclose(forward["velocity"], -backward["velocity"], atol=1e-9)
    assert np.allclose(
        forward["pressure_left"], backward["pressure_right"], rtol=1e-9
    )
    assert np.allclose(forward["sensor_force"], -backward["sensor_force"], atol=1e-6)


@settings(max_examples=15, deadline=None)
@given(
    supply_scale=st.floats(0.5, 1.5),
    leakage_scale=st.floats(0.3, 3.0),
    discharge=st.floats(0.4, 1.0),
    position_fraction=st.floats(-0.8, 0.8),
)
def test_steady_held_force_over_random_actuators(
    thesis, supply_scale, leakage_scale, discharge, position_fraction
) -> None:
    """For any valid actuator, the held ram settles on the flow/leakage balance."""
    params = thesis.with_overrides(
        supply_pressure=thesis.supply_pressure * supply_scale,
        average_pressure=thesis.average_pressure * supply_scale,
        leakage_coefficient=thesis.leakage_coefficient * leakage_scale,
        discharge_coefficient=discharge,
    )
    sim = Simulation(
        params, Immobilized(), OpenLoop(Step(params.rated_current)),
        InitialState.at_pressure(
            0.8 * params.supply_pressure, position=position_fraction * params.half_stroke
        ),
    )
    result = sim.run(2.5, RK4(step=2e-4))
    held = result["pressure_left"][-1] - result["pressure_right"][-1]
    assert held == pytest.approx(steady_held_pressure_difference(params), rel=1e-3)


@settings(max_examples=15, deadline=None)
@given(fraction=st.floats(-0.99, 0.99), mass=st.floats(0.0, 20.0))
def test_any_force_within_stiction_leaves_ram_stuck(thesis, fraction, mass) -> None:
    load = RigidPayload(mass=mass, external_force=fraction * thesis.stiction)
    sim = Simulation(thesis, load, OpenLoop(Step(0.0)), InitialState.at_pressure(6e5))
    result = sim.run(0.1, RK4(step=2e-4))
    assert np.all(result["position"] == 0.0)
    assert np.all(result["velocity"] == 0.0)
