"""The datasheet's VSA fields (Grioli et al. 2015) and its limits that do not exist, each held to
a closed form or an independent computation: eq. 5.2 integrated and inverted, the continuous
force and the rest consumption of a leaking piston, an underlapped valve's null flow and its
stiffness change, the air's units, the force loop that has no limit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from phact.analysis.datasheet import (
    datasheet,
    force_deflection_curves,
    force_loop_transfer,
    lowest_supply,
    presets,
)
from phact.analysis.laws.air_consumption import (
    air_power,
    normal_litres_per_minute,
    standard_cubic_feet_per_minute,
)
from phact.analysis.laws.air_spring import (
    natural_stiffness,
    passive_deflection,
    static_force,
    stored_energy,
)
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.consumption import held_at_rest, supply_flow
from phact.analysis.testbench.supply_change import stiffness_change
from phact.control import OpenLoop
from phact.loads import Immobilized
from phact.parameters import load_parameter_set, load_payload
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.valves.spool import SpoolValve


@pytest.fixture(scope="module")
def thesis():
    return load_parameter_set("thesis1983")


@pytest.fixture(scope="module")
def underlapped(thesis):
    """thesis1983 with an open-centre spool: each edge open 2 % of z_max at null."""
    return thesis.with_parts(valve=SpoolValve(underlap=0.02 * thesis.max_spool_position))


def test_the_force_loop_of_the_thesis_model_has_no_limit(thesis):
    # F_td/I with the payload free has relative degree two (the spool and the air's lag
    # over the mass, the sensor reading M_L s v): its root locus's asymptotes are vertical
    # at the poles' centroid, in the left half plane, so no gain destabilizes it (Sec.
    # 4.4.2). The round-off terms of the state-space conversion are gone with the limit.
    loop = force_loop_transfer(linearize(thesis, load_payload("thesis1983")))
    numerator, denominator = np.squeeze(loop.num[0][0]), np.squeeze(loop.den[0][0])
    assert len(denominator) - len(numerator) == 2
    assert math.isinf(critical_gain(loop).gain)


def test_stored_energy_is_eq_5_2_integrated(thesis):
    # Against a quadrature of eq. 5.2 itself (to 1e-12), isentropic and isothermal, and for a
    # small push against (1/2) K x^2 of eq. 5.3 (the cubic term is (x/x*)^2 smaller).
    for n in (1.4, 1.0):
        for x in (0.02, -0.05, 0.1):
            by_quadrature = quad(lambda u, n=n: static_force(thesis, u, exponent=n), 0.0, x,
                                 epsabs=0.0, epsrel=1e-13)[0]
            assert stored_energy(thesis, x, exponent=n) == pytest.approx(by_quadrature,
                                                                         rel=1e-10)
        small = 1e-4
        assert stored_energy(thesis, small, exponent=n) == pytest.approx(
            0.5 * natural_stiffness(thesis, exponent=n) * small**2, rel=1e-5)


def test_the_passive_deflection_range_holds_the_peak_force(thesis):
    # The sealed spring pushed by the stall force A_p (P_s - P_atm) = 529.9 N: eq. 5.2 there
    # returns it, and the spring stiffens (eq. 5.4's cubic term), so the deflection is less
    # than the linear F/K = 529.9/9457 = 56 mm.
    peak = thesis.piston_area * (thesis.supply_pressure - thesis.atmospheric_pressure)
    reach = passive_deflection(thesis, peak)
    assert static_force(thesis, reach) == pytest.approx(peak, rel=1e-10)
    assert reach < peak / natural_stiffness(thesis)
    # A force past what the end stop holds is held by the stop: the half stroke.
    assert passive_deflection(thesis, 1e9) == thesis.half_stroke


def test_force_deflection_curves_at_the_presets(thesis):
    curves = force_deflection_curves(thesis)
    assert [c.supply_pressure for c in curves] == pytest.approx(list(presets(thesis)))
    assert curves[0].supply_pressure > lowest_supply(thesis)
    assert curves[-1].supply_pressure == pytest.approx(thesis.supply_pressure)
    for curve in curves:
        at = thesis.with_supply_pressure(curve.supply_pressure)
        peak = at.piston_area * (at.supply_pressure - at.atmospheric_pressure)
        # Each ends at its preset's peak force, and its slope at the centre is eq. 5.3.
        assert curve.force[-1] == pytest.approx(peak, rel=1e-9)
        assert curve.force[0] == pytest.approx(-peak, rel=1e-9)
        middle = curve.deflection.size // 2
        slope = (curve.force[middle + 1] - curve.force[middle - 1]) / (
            curve.deflection[middle + 1] - curve.deflection[middle - 1])
        assert slope == pytest.approx(curve.stiffness, rel=1e-3)
    assert np.all(np.diff([c.stiffness for c in curves]) > 0.0)


def test_continuous_force_and_rest_consumption_are_the_leak_fed(thesis):
    # Held still with the spool at z_max (the rated current), the supply orifice feeds the
    # leakage q = R_al (P_1 - P_2) into one chamber and the exhaust orifice lets it out of
    # the other (eq. 3.26 both): sqrt(P_s - P_1) = sqrt(P_2 - P_atm) = q/a, a = C_d w z_max
    # sqrt(2/rho_av), so P_1 - P_2 = dP_0 - 2 q^2/a^2 and 2 R q^2/a^2 + q - R dP_0 = 0.
    r, rho = thesis.leakage_coefficient, thesis.average_density
    a = thesis.discharge_coefficient * thesis.port_width * thesis.max_spool_position * (
        math.sqrt(2.0 / rho))
    drop = thesis.supply_pressure - thesis.atmospheric_pressure
    q = (-1.0 + math.sqrt(1.0 + 8.0 * r * r * drop / a**2)) * a**2 / (4.0 * r)
    held = held_at_rest(thesis)
    assert held.solved
    assert held.force == pytest.approx(thesis.piston_area * q / r, rel=1e-9)
    assert held.supply_mass_flow == pytest.approx(rho * q, rel=1e-9)
    # 525.5 N, 0.8 % below the stall force: the leakage costs what it passes.
    assert held.force < thesis.piston_area * drop


def test_an_open_centre_valve_draws_its_null_flow_at_rest(underlapped):
    # At null each chamber is open w u to supply and w u to exhaust: with the incompressible
    # law the flows balance at P_0 = (P_s + P_atm)/2, and the valve draws 2 C_d w u
    # sqrt(rho_av (P_s - P_atm)) from the supply (and the equal chambers leak nothing).
    a = underlapped
    held = held_at_rest(a, current=0.0)
    assert held.pressure_left == pytest.approx(0.5 * (a.supply_pressure
                                                      + a.atmospheric_pressure), rel=1e-9)
    u = a.valve.underlap
    assert held.supply_mass_flow == pytest.approx(
        2.0 * a.discharge_coefficient * a.port_width * u * math.sqrt(
            a.average_density * (a.supply_pressure - a.atmospheric_pressure)), rel=1e-9)
    # The flow read off a state is eq. 3.26 through the opening the spool gives: at z > 0,
    # C_d w (u + z) sqrt(2 (P_s - P_L)/rho_av) into the left chamber, w (u - z) to the right.
    z, left, right = 0.005 * a.max_spool_position, 6.0e5, 5.0e5
    simulation = Simulation(a, Immobilized(), OpenLoop(Step(0.0)), InitialState(
        pressure_left=left, pressure_right=right, spool_position=z))
    by_hand = a.average_density * a.discharge_coefficient * a.port_width * (
        (u + z) * math.sqrt(2.0 * (a.supply_pressure - left) / a.average_density)
        + (u - z) * math.sqrt(2.0 * (a.supply_pressure - right) / a.average_density))
    assert supply_flow(simulation)(simulation.state_vector()) == pytest.approx(by_hand,
                                                                                rel=1e-12)


def test_the_stiffness_change_of_an_open_centre_valve(thesis, underlapped):
    # The supply stepped from the lowest preset, the ram held, the valve at null: each
    # chamber obeys V*/(k P_av) dP/dt = C_d w u [sqrt(2 (P_s - P)/rho) - sqrt(2 (P - P_atm)
    # /rho)] (eqs. 3.20, 3.26), integrated here by quadrature of dt = dP/rate from the old
    # rest pressure to 95 % of the way to the new one (eq. 5.3 is linear in P).
    a = underlapped
    low = float(presets(a)[0])
    change = stiffness_change(a, low)
    rho, cd, w, u = a.average_density, a.discharge_coefficient, a.port_width, a.valve.underlap
    compliance = a.centre_chamber_volume / (a.heat_capacity_ratio * a.average_pressure)

    def rate(p):
        return cd * w * u * (math.sqrt(2.0 * (a.supply_pressure - p) / rho)
                             - math.sqrt(2.0 * (p - a.atmospheric_pressure) / rho)) / compliance

    start = 0.5 * (low + a.atmospheric_pressure)
    end = 0.5 * (a.supply_pressure + a.atmospheric_pressure)
    goal = start + 0.95 * (end - start)
    by_quadrature = quad(lambda p: 1.0 / rate(p), start, goal, epsrel=1e-12)[0]
    # The run is RK4 at its default step, recorded every 2.5 ms and read between rows.
    assert change.reached and change.time == pytest.approx(by_quadrature, rel=1e-4)
    # A critically lapped spool at null seals the chambers: the change never comes.
    sealed = stiffness_change(thesis, low)
    assert sealed.sealed and sealed.time is None


def test_the_airs_units_and_power():
    # 1 g/s of air, R = 287.05 J/(kg K): at 0 degC and 101.325 kPa that is 0.7737 L/s =
    # 46.42 NL/min; at 60 degF and 14.696 psia (101.325 kPa, 288.71 K) 0.8178 L/s = 1.733
    # SCFM. Its air power into 6 bar abs: 1e-3 x 287.05 x 293.15 x ln(6) = 150.8 W.
    assert normal_litres_per_minute(1e-3, 287.05) == pytest.approx(
        60e3 * 1e-3 * 287.05 * 273.15 / 101325.0, rel=1e-12)
    assert normal_litres_per_minute(1e-3, 287.05) == pytest.approx(46.42, rel=1e-3)
    assert standard_cubic_feet_per_minute(1e-3, 287.05) == pytest.approx(1.733, rel=1e-3)
    assert air_power(1e-3, 6e5, 1e5, 287.05, 293.15) == pytest.approx(150.8, rel=1e-3)


@pytest.mark.slow
def test_the_sheet_carries_the_vsa_fields(thesis):
    sheet = datasheet(thesis, load_payload("thesis1983"), measure=False)
    vsa = {q.name: q for q in sheet.quantities if q.group == "vsa"}
    for name in ("force_peak", "force_continuous", "passive_deflection_range", "stored_energy",
                 "reflected_mass", "air_consumption_at_rest", "air_power_at_rest",
                 "air_consumption_per_cycle", "air_mass_per_cycle", "air_power_per_cycle",
                 "stiffness_change_time"):
        assert name in vsa, name
    assert vsa["reflected_mass"].value == thesis.actuator_mass
    assert vsa["stored_energy"].value == pytest.approx(
        stored_energy(thesis, vsa["passive_deflection_range"].value), rel=1e-12)
    rest = vsa["air_consumption_at_rest"]
    assert rest.unit == "kg/s" and "piston leakage" in rest.method
    assert dict((u, v) for _, v, u in rest.also)["NL/min"] == pytest.approx(
        normal_litres_per_minute(rest.value, thesis.gas_constant), rel=1e-12)
    cycle = vsa["air_consumption_per_cycle"]
    # The cycle draws more than holding still does, and its mass is its mean flow over 1 s.
    assert cycle.value > rest.value
    assert vsa["air_mass_per_cycle"].value == pytest.approx(cycle.value * 1.0, rel=1e-9)
    assert "sin(2 pi 1 Hz t)" in cycle.method
    assert vsa["stiffness_change_time"].value is None
    assert vsa["stiffness_change_time"].method.startswith("none")
    document = sheet.as_json()
    assert document["quantities"]["air_consumption_at_rest"]["also"]["SCFM"] > 0.0
    assert len(document["curves"]["force_deflection"]) == len(presets(thesis))
