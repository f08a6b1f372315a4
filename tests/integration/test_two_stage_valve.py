"""The two-stage servovalve (Sec. 2.2) against its closed forms: edges, null balance, gains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from phact.control import OpenLoop
from phact.engine import RK4
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.loads import Immobilized
from phact.orifices import Iso6358Orifice
from phact.orifices.iso6358 import REFERENCE_DENSITY, REFERENCE_TEMPERATURE
from phact.parameters import load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.valves import TwoStageValve
from phact.valves.two_stage import edge_opening, pilot_speed, two_stage_openings


def _blocked_ratio(b: float) -> float:
    """r = P/P_s of a blocked chamber fed and vented through equal ISO 6358 edges, the exhaust
    choked: sqrt(1 - ((r - b)/(1 - b))^2) = r, i.e. (1 + (1-b)^2) r^2 - 2 b r + 2 b - 1 = 0."""
    a, half_b, c = 1.0 + (1.0 - b) ** 2, -b, 2.0 * b - 1.0
    return (-half_b + math.sqrt(half_b * half_b - a * c)) / a


def _phi_slope(r: float, b: float) -> float:
    """d phi/dr of ISO 6358's subsonic branch phi = sqrt(1 - ((r - b)/(1 - b))^2)."""
    s = (r - b) / (1.0 - b)
    return -s / (math.sqrt(1.0 - s * s) * (1.0 - b))


@pytest.fixture(scope="module")
def leaking():
    """thesis1983 with ISO 6358 edges (b = 0.5) and a spool of 50 um radial clearance."""
    base = load_parameter_set("thesis1983")
    conductance = 6.3e-9  # m^3/(s Pa) at w z*: 0.63 dm^3/(s bar), C_d w z* as a nozzle's
    return base.with_parts(valve=TwoStageValve(null_opening=5e-5, edge="clearance"),
                           orifice=Iso6358Orifice(conductance, critical_pressure_ratio=0.5))


def _blocked(params, current: float, start: float, duration: float = 5.0):
    sim = Simulation(params, Immobilized(), OpenLoop(Step(current)),
                     InitialState.at_pressure(start))
    return sim.run(duration, RK4(step=2e-4))


# --- the edges ------------------------------------------------------------------------------

def test_clearance_edge_is_c_at_null_the_travel_open_and_c2_over_overlap_shut() -> None:
    a = plain_python(edge_opening)
    c = 1e-5
    assert a(0.0, c, 0.0) == pytest.approx(c, rel=1e-15)
    assert a(100 * c, c, 0.0) == pytest.approx(100 * c, rel=1e-3)
    assert a(-100 * c, c, 0.0) == pytest.approx(c * c / (100 * c), rel=1e-3)
    slope = (a(1e-9, c, 0.0) - a(-1e-9, c, 0.0)) / 2e-9
    assert slope == pytest.approx(0.5, rel=1e-6)  # each edge's gain at null: half the open one


@pytest.mark.parametrize("shape", [0.0, 1.0])
def test_no_null_opening_is_the_critically_lapped_valve(shape) -> None:
    a = plain_python(edge_opening)
    for x in (-3e-4, -1e-7, 0.0, 2e-6, 4e-4):
        assert a(x, 0.0, shape) == max(0.0, x)


def test_underlap_edge_and_the_four_openings() -> None:
    openings = plain_python(two_stage_openings)
    w, u = 0.01, 2e-5
    assert openings(0.0, w, 5e-4, (), (u, 1.0, 0.0, 0.0)) == pytest.approx((w * u,) * 4)
    assert openings(3e-5, w, 5e-4, (), (u, 1.0, 0.0, 0.0)) == pytest.approx(
        (w * 5e-5, 0.0, 0.0, w * 5e-5))


# --- blocked at null: the chambers settle where the valve's leakage balances ----------------

def test_closed_form_of_the_blocked_ratio() -> None:
    assert _blocked_ratio(0.5) == pytest.approx(0.8, rel=1e-12)
    r = _blocked_ratio(0.528)
    s = (r - 0.528) / (1 - 0.528)
    assert math.sqrt(1 - s * s) == pytest.approx(r, rel=1e-12)


@pytest.mark.parametrize("start", ["atmosphere", "supply"])
def test_blocked_unpowered_chambers_settle_at_eighty_percent_from_any_start(leaking,
                                                                             start) -> None:
    """Section 3.3.5.2: 'These pressures equalize at a value dependent upon the valve's
    leakage in the null position (approximately 80% of the supply pressure)'."""
    p0 = leaking.atmospheric_pressure * 1.001 if start == "atmosphere" else (
        leaking.supply_pressure * 0.999)
    result = _blocked(leaking, 0.0, p0)
    expected = _blocked_ratio(0.5) * leaking.supply_pressure
    # 5 s is five of the fill's time constants (about 1 s): within 0.1 % of the closed form.
    assert result["pressure_left"][-1] == pytest.approx(expected, rel=1e-3)
    assert result["pressure_right"][-1] == pytest.approx(expected, rel=1e-3)


def test_null_pressure_gain_of_the_blocked_valve(leaking) -> None:
    """From a(z) g_in(P) = a(-z) g_out(P): dP_L/dz = (a'/a) 2 r P_s / (1 - phi'(r)) at null,
    with a'/a = 1/(2c) for a clearance c: 0.32 P_s / c for b = 0.5; P_R moves the other way.
    (The piston's leakage, which would pass some of the difference across, is taken out.)"""
    leaking = leaking.with_overrides(leakage_coefficient=0.0)
    c, b = 5e-5, 0.5
    r = _blocked_ratio(b)
    gain = (1.0 / (2.0 * c)) * 2.0 * r * leaking.supply_pressure / (1.0 - _phi_slope(r, b))
    assert gain == pytest.approx(0.32 * leaking.supply_pressure / c, rel=1e-12)
    z = 0.01 * c
    result = _blocked(leaking, z / leaking.spool_gain, r * leaking.supply_pressure, 4.0)
    rise = result["pressure_left"][-1] - r * leaking.supply_pressure
    fall = result["pressure_right"][-1] - r * leaking.supply_pressure
    assert rise / z == pytest.approx(gain, rel=0.02)
    assert fall / z == pytest.approx(-gain, rel=0.02)


def test_flow_pressure_slope_and_flow_gain_at_null(leaking) -> None:
    """K_c = -dQ_L/dP_L = w c K (1 - phi'(r)) / rho_av and C_z = dQ_L/dz = (w/2) K 2 r P_s /
    rho_av at the null equilibrium, K = C rho_0 sqrt(T_0/T)/(w z*) the conductance per area."""
    from phact.orifices.iso6358 import iso6358_flow

    valve, law, a = leaking.valve, leaking.orifice, leaking
    full = a.port_width * a.max_spool_position
    flow = plain_python(iso6358_flow)
    openings = plain_python(two_stage_openings)
    packed = law.kernel_parameters()

    def inflow(z: float, p: float) -> float:
        supply_left, left_exhaust, _, _ = openings(z, a.port_width, a.max_spool_position, (),
                                                   valve.kernel_parameters())
        common = (a.discharge_coefficient, a.average_density, a.supply_temperature,
                  a.gas_constant, a.heat_capacity_ratio, packed)
        return (flow(supply_left, full, a.supply_pressure, p, *common)
                - flow(left_exhaust, full, p, a.atmospheric_pressure, *common))

    r = _blocked_ratio(0.5)
    p0 = r * a.supply_pressure
    per_area = (law.sonic_conductance * REFERENCE_DENSITY
                * math.sqrt(REFERENCE_TEMPERATURE / a.supply_temperature) / full)
    c = valve.null_opening
    assert inflow(0.0, p0) == pytest.approx(0.0, abs=1e-12)
    dp, dz = 1.0, 1e-9
    slope = -(inflow(0.0, p0 + dp) - inflow(0.0, p0 - dp)) / (2 * dp)
    expected = a.port_width * c * per_area * (1.0 - _phi_slope(r, 0.5)) / a.average_density
    assert slope == pytest.approx(expected, rel=1e-5)
    gain = (inflow(dz, p0) - inflow(-dz, p0)) / (2 * dz)
    assert gain == pytest.approx(0.5 * a.port_width * per_area * 2 * p0 / a.average_density,
                                 rel=1e-5)


# --- the first stage -------------------------------------------------------------------------

def test_supply_fed_pilot_slows_the_spool_as_the_root_of_its_pressure_drop(leaking) -> None:
    """Section 6.2.1: rated at 124.7 psia and venting at 14.7 psia, at 24.7 psia the jet's
    flow, and the spool's speed, is sqrt(10/110) of the rated: T sqrt(11)."""
    psi = 6894.757
    speed = plain_python(pilot_speed)
    assert speed(124.7 * psi, 124.7 * psi, 14.7 * psi) == pytest.approx(1.0)
    assert speed(24.7 * psi, 124.7 * psi, 14.7 * psi) == pytest.approx(math.sqrt(10 / 110))
    assert speed(50 * psi, 0.0, 14.7 * psi) == 1.0  # a pilot fed through a fifth port
    valve = TwoStageValve(pilot_rated_supply=124.7 * psi, pilot_vent_pressure=14.7 * psi)
    low = leaking.with_overrides(supply_pressure=24.7 * psi,
                                 average_pressure=0.64 * 24.7 * psi).with_parts(valve=valve)
    current = 0.3 * low.max_spool_position / low.spool_gain
    result = _blocked(low, current, 20 * psi, 0.1)
    lag = low.spool_time_constant * math.sqrt(11.0)
    expected = low.spool_gain * current * (1.0 - np.exp(-result.time / lag))
    assert np.max(np.abs(result["spool_position"] - expected)) < 1e-3 * low.spool_gain * current
    assert valve.fastest_rate(low.spool_time_constant, 24.7 * psi) == pytest.approx(1 / lag)


def test_bad_valve_values_name_the_field() -> None:
    with pytest.raises(ParameterError, match=r"valve\.edge"):
        TwoStageValve(edge="round")
    with pytest.raises(ParameterError, match=r"valve\.null_opening"):
        TwoStageValve(null_opening=-1e-6)
    with pytest.raises(ParameterError, match=r"valve\.pilot_rated_supply"):
        TwoStageValve(pilot_rated_supply=5e4)


def test_a_parameter_file_chooses_the_two_stage_valve(tmp_path) -> None:
    from importlib.resources import files

    text = files("phact.parameters").joinpath("sets/thesis1983.toml").read_text()
    text += ('\n[valve]\nkind = "two_stage"\n'
             'null_opening = { value = "0.0008 in", source = "test" }\n'
             'edge = { value = "underlap", source = "test" }\n'
             'pilot_rated_supply = { value = "124.7 psi", source = "test" }\n')
    path = tmp_path / "mine.toml"
    path.write_text(text)
    valve = load_parameter_set(path).valve
    assert isinstance(valve, TwoStageValve) and valve.edge == "underlap"
    assert valve.null_opening == pytest.approx(0.0008 * 0.0254)
    path.write_text(text.replace('"underlap"', '"round"'))
    with pytest.raises(ParameterError, match=r"valve\.edge"):
        load_parameter_set(path)
