"""The actuator's parts (valve, orifice law, chamber law) against closed forms and `fluids`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fluids.compressible import P_critical_flow
from fluids.flow_meter import flow_meter_discharge, nozzle_expansibility

from phact.chambers import HeatTransferChamber, MeanPressureChamber, PolytropicChamber
from phact.control import OpenLoop
from phact.engine import RK4
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.loads import Immobilized
from phact.orifices import IncompressibleOrifice, IsentropicNozzle
from phact.orifices.isentropic import isentropic_mass_flow
from phact.orifices.iso6358 import iso6358_flow
from phact.parameters import load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.valves import SpoolValve
from phact.valves.spool import SecondOrderSpoolValve, spool_openings

AIR_R = 287.0
AIR_K = 1.4


def _held(params, current: float, duration: float, step: float, start: float):
    """An immobilized ram driven open loop at ``current`` (A), chambers from ``start`` Pa."""
    sim = Simulation(params, Immobilized(), OpenLoop(Step(current)),
                     InitialState.at_pressure(start))
    return sim.run(duration, RK4(step=step))


# --- the defaults are the thesis's parts, to the last bit ------------------------------------

def test_default_parts_are_the_thesis_and_run_bit_identically(thesis) -> None:
    assert thesis.thesis_parts
    explicit = thesis.with_parts(SpoolValve(), IncompressibleOrifice(), MeanPressureChamber())
    assert explicit == thesis
    a = _held(thesis, 0.004, 0.05, 1e-4, 0.8 * thesis.supply_pressure)
    b = _held(explicit, 0.004, 0.05, 1e-4, 0.8 * thesis.supply_pressure)
    assert np.array_equal(a["pressure_left"], b["pressure_left"])
    assert not thesis.with_parts(valve=SpoolValve(underlap=1e-5)).thesis_parts


# --- valves ----------------------------------------------------------------------------------

def test_underlapped_valve_opens_all_four_edges_at_null() -> None:
    openings = plain_python(spool_openings)
    w, u = 0.01, 2e-5
    assert openings(0.0, w, 5e-4, (), (u, 0.0)) == pytest.approx((w * u,) * 4, rel=1e-15)
    assert openings(0.0, w, 5e-4, (), (0.0, 0.0)) == (0.0, 0.0, 0.0, 0.0)
    # Past the underlap one pair shuts, as the critically lapped valve's does at once.
    assert openings(3e-5, w, 5e-4, (), (u, 0.0)) == pytest.approx((5e-7, 0.0, 0.0, 5e-7))


def test_underlap_holds_a_blocked_ram_at_the_mean_of_supply_and_exhaust(thesis) -> None:
    """At null an underlapped valve feeds and vents each chamber through equal openings:
    C_d w u sqrt(P_s - P) = C_d w u sqrt(P - P_atm) at steady state, so P = (P_s + P_atm)/2,
    from any start; a critically lapped valve keeps whatever pressure it starts with."""
    underlapped = thesis.with_parts(valve=SpoolValve(underlap=2e-4))
    result = _held(underlapped, 0.0, 2.0, 1e-4, thesis.atmospheric_pressure)
    mean = 0.5 * (thesis.supply_pressure + thesis.atmospheric_pressure)
    assert result["pressure_left"][-1] == pytest.approx(mean, rel=1e-6)
    assert result["pressure_right"][-1] == pytest.approx(mean, rel=1e-6)
    lapped = _held(thesis, 0.0, 0.05, 1e-4, 2e5)
    assert lapped["pressure_left"][-1] == pytest.approx(2e5, rel=1e-12)


def test_underlap_doubles_the_flow_gain_at_null(thesis) -> None:
    """dQ_L/dz at z = 0 and P_L = (P_s + P_atm)/2: one metering edge for a critically lapped
    valve, C_d w sqrt(2 (P_s - P)/rho); both edges, twice that, for an underlapped one."""
    p = 0.5 * (thesis.supply_pressure + thesis.atmospheric_pressure)
    cd, w, rho = thesis.discharge_coefficient, thesis.port_width, thesis.average_density
    edge = cd * w * math.sqrt(2.0 * (thesis.supply_pressure - p) / rho)

    def inflow(z: float, underlap: float) -> float:
        openings = plain_python(spool_openings)(z, w, 5e-4, (), (underlap, 0))
        supply_left, left_exhaust, _, _ = openings
        return (cd * supply_left * math.sqrt(2.0 * (thesis.supply_pressure - p) / rho)
                - cd * left_exhaust * math.sqrt(2.0 * (p - thesis.atmospheric_pressure) / rho))

    dz = 1e-7
    assert (inflow(dz, 0.0) - inflow(0.0, 0.0)) / dz == pytest.approx(edge, rel=1e-9)
    assert (inflow(dz, 1e-5) - inflow(-dz, 1e-5)) / (2 * dz) == pytest.approx(2 * edge,
                                                                              rel=1e-9)


def test_second_order_spool_steps_as_its_closed_form(thesis) -> None:
    """z(t) = z_inf (1 - e^(-zeta w t) (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t))."""
    bandwidth, zeta = 60.0, 0.5
    valve = SecondOrderSpoolValve(bandwidth=bandwidth, damping_ratio=zeta)
    current = 0.3 * thesis.max_spool_position / thesis.spool_gain
    result = _held(thesis.with_parts(valve=valve), current, 0.04, 2e-5,
                   0.5 * thesis.supply_pressure)
    t = result.time
    omega = 2.0 * math.pi * bandwidth
    damped = omega * math.sqrt(1.0 - zeta * zeta)
    final = thesis.spool_gain * current
    expected = final * (1.0 - np.exp(-zeta * omega * t) * (
        np.cos(damped * t) + zeta / math.sqrt(1.0 - zeta * zeta) * np.sin(damped * t)))
    assert np.max(np.abs(result["spool_position"] - expected)) < 1e-6 * final
    overshoot = np.max(result["spool_position"]) / final - 1.0
    assert overshoot == pytest.approx(math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)),
                                      rel=1e-3)
    assert "spool_velocity" in result.channels


def test_supply_fed_pilot_slows_the_spool_at_low_supply(thesis) -> None:
    """Rated at twice the supply, the pilot passes 1/sqrt(2) of its rated flow: T sqrt(2)."""
    valve = SpoolValve(pilot_pressure=2.0 * thesis.supply_pressure)
    current = 0.5 * thesis.max_spool_position / thesis.spool_gain
    result = _held(thesis.with_parts(valve=valve), current, 0.05, 1e-5,
                   0.5 * thesis.supply_pressure)
    lag = thesis.spool_time_constant * math.sqrt(2.0)
    expected = thesis.spool_gain * current * (1.0 - np.exp(-result.time / lag))
    assert np.max(np.abs(result["spool_position"] - expected)) < 1e-8


# --- orifice laws ----------------------------------------------------------------------------

@pytest.mark.parametrize("ratio", [0.6, 0.75, 0.9, 0.99])
def test_isentropic_nozzle_matches_fluids_iso5167_nozzle_below_choking(ratio) -> None:
    """fluids' ISO 5167 nozzle discharge with its expansibility, for a throat far smaller than
    the pipe (beta -> 0), is the isentropic nozzle's mass flow."""
    upstream, temperature, cd, diameter = 6e5, 293.15, 0.8, 1e-3
    area = math.pi / 4 * diameter**2
    density = upstream / (AIR_R * temperature)
    pipe = 1.0  # m: beta = 1e-3
    epsilon = nozzle_expansibility(pipe, diameter, upstream, ratio * upstream, AIR_K)
    expected = flow_meter_discharge(pipe, diameter, upstream, ratio * upstream, density, cd,
                                    epsilon, "ISA 1932 nozzle")
    ours = plain_python(isentropic_mass_flow)(cd, area, upstream, ratio * upstream,
                                              temperature, AIR_R, AIR_K)
    assert ours == pytest.approx(expected, rel=1e-6)


def test_isentropic_nozzle_chokes_at_fluids_critical_pressure() -> None:
    upstream, temperature, cd, area = 6e5, 293.15, 0.8, 1e-6
    critical = P_critical_flow(upstream, AIR_K)
    assert critical / upstream == pytest.approx(0.5283, abs=1e-4)
    flow = plain_python(isentropic_mass_flow)
    at_critical = flow(cd, area, upstream, critical, temperature, AIR_R, AIR_K)
    for downstream in (0.1 * upstream, 0.3 * upstream, 0.5 * upstream):
        assert flow(cd, area, upstream, downstream, temperature, AIR_R, AIR_K) == at_critical
    # The choked flow's closed form: C_d A P_u sqrt(k / (R T)) (2 / (k + 1))^((k+1)/(2(k-1)))
    choked = cd * area * upstream * math.sqrt(AIR_K / (AIR_R * temperature)) * (
        2 / (AIR_K + 1)) ** ((AIR_K + 1) / (2 * (AIR_K - 1)))
    assert at_critical == pytest.approx(choked, rel=1e-12)


def test_iso6358_hand_value_choked() -> None:
    """C = 1 dm^3/(s bar) at 6 bar absolute, choked: C rho_0 P_1 = 1e-8 x 1.185 x 6e5 =
    7.11 g/s (ISO 8778 reference density, supply at T_0)."""
    density = 8.4
    volume = plain_python(iso6358_flow)(1.0, 1.0, 6e5, 1e5, 0.0, density, 293.15, AIR_R,
                                        AIR_K, (1e-8, 0.528, 0.5))
    assert volume * density == pytest.approx(7.11e-3, rel=1e-12)
    half = plain_python(iso6358_flow)(0.5, 1.0, 6e5, 1e5, 0.0, density, 293.15, AIR_R,
                                      AIR_K, (1e-8, 0.528, 0.5))
    assert half == pytest.approx(volume / 2, rel=1e-12)
    # Subsonic: r = 0.764, halfway from b to 1, passes sqrt(1 - 0.5^2) of the choked flow.
    sub = plain_python(iso6358_flow)(1.0, 1.0, 6e5, 0.764 * 6e5, 0.0, density, 293.15,
                                     AIR_R, AIR_K, (1e-8, 0.528, 0.5))
    assert sub == pytest.approx(volume * math.sqrt(0.75), rel=1e-12)


def test_choked_valve_fills_a_blocked_chamber_at_a_constant_rate(thesis) -> None:
    """With the right chamber at atmosphere and the left one far below P_s r*, the supply
    edge is choked: the left pressure rises at the constant rate k R T* m / V (no leakage)."""
    sealed = thesis.with_overrides(leakage_coefficient=0.0)
    nozzle = sealed.with_parts(orifice=IsentropicNozzle(),
                               chamber=PolytropicChamber(exponent=AIR_K))
    current = thesis.max_spool_position / thesis.spool_gain
    sim = Simulation(nozzle, Immobilized(), OpenLoop(Step(current)),
                     InitialState(pressure_left=1.2e5, pressure_right=1.2e5,
                                  spool_position=thesis.max_spool_position))
    result = sim.run(0.002, RK4(step=1e-6))
    rate = np.gradient(result["pressure_left"], result.time)[len(result.time) // 2]
    mass = plain_python(isentropic_mass_flow)(
        thesis.discharge_coefficient, thesis.port_width * thesis.max_spool_position,
        thesis.supply_pressure, 1.3e5, thesis.supply_temperature, thesis.gas_constant,
        thesis.heat_capacity_ratio)
    volume = thesis.centre_chamber_volume
    expected = thesis.heat_capacity_ratio * thesis.gas_constant * (
        thesis.supply_temperature) * mass / volume
    assert rate == pytest.approx(expected, rel=1e-4)


# --- chamber laws ----------------------------------------------------------------------------

def test_polytropic_chamber_holds_p_v_to_the_n_when_closed(thesis) -> None:
    """A blocked valve and no leakage: P V^n is constant as the ram moves (isothermal n = 1
    and adiabatic n = k), each chamber with its dead volume."""
    sealed = thesis.with_overrides(leakage_coefficient=0.0)
    for exponent in (1.0, 1.4):
        chamber = PolytropicChamber(exponent=exponent, dead_volume=2e-6)
        sim = Simulation(sealed.with_parts(chamber=chamber), Immobilized(),
                         OpenLoop(Step(0.0)),
                         InitialState(pressure_left=3e5, pressure_right=3e5, velocity=0.0))
        rates = plain_python(type(chamber).pressure_rates)
        v0 = sealed.centre_chamber_volume + 2e-6
        # dP/dt = -n P A v / V for a closed chamber: the differential form of P V^n = const
        rate = rates(0.0, 0.1, 3e5, 3e5, 0.0, 0.0, 0.0, sealed.piston_area,
                     sealed.centre_chamber_volume, 1.4, 0.0, 8.4, AIR_R, 293.15, (),
                     (exponent, 2e-6))
        assert rate[0] == pytest.approx(-exponent * 3e5 * sealed.piston_area * 0.1 / v0,
                                        rel=1e-12)
        assert rate[1] == pytest.approx(+exponent * 3e5 * sealed.piston_area * 0.1 / v0,
                                        rel=1e-12)
        assert sim.n_states == 5


def test_heat_transfer_chamber_relaxes_to_the_wall_temperature(thesis) -> None:
    """A closed chamber of fixed volume whose gas is hotter than the walls: dT/dt =
    (T* - T)/tau, so theta - 1 and P - P_final both decay as e^(-t/tau)."""
    tau = 0.05
    law = HeatTransferChamber(time_constant=tau)
    rates = plain_python(type(law).pressure_rates)
    temperature_rates = plain_python(type(law).derivatives)
    theta, pressure = 1.2, 3e5
    args = (0.0, 0.0, pressure, pressure, 0.0, 0.0, 0.0, thesis.piston_area,
            thesis.centre_chamber_volume, 1.4, 0.0, 8.4, AIR_R, 293.15, (theta, theta),
            (tau, 0.0))
    assert temperature_rates(*args)[0] == pytest.approx((1.0 - theta) / tau, rel=1e-12)
    assert rates(*args)[0] == pytest.approx(pressure * (1.0 / theta - 1.0) / tau, rel=1e-12)


def test_heat_transfer_chamber_is_adiabatic_on_fast_compression(thesis) -> None:
    """Closed, tau far longer than the motion: dP/dt = -k P A v / V, T rises with it."""
    law = HeatTransferChamber(time_constant=1e6)
    args = (0.0, 0.1, 3e5, 3e5, 0.0, 0.0, 0.0, thesis.piston_area,
            thesis.centre_chamber_volume, 1.4, 0.0, 8.4, AIR_R, 293.15, (1.0, 1.0),
            (1e6, 0.0))
    rate = plain_python(type(law).pressure_rates)(*args)[0]
    v0 = thesis.centre_chamber_volume
    assert rate == pytest.approx(-1.4 * 3e5 * thesis.piston_area * 0.1 / v0, rel=1e-9)
    # T P^((1-k)/k) constant: dtheta/dt = theta (k - 1)/k dP/dt / P
    theta_rate = plain_python(type(law).derivatives)(*args)[0]
    assert theta_rate == pytest.approx(0.4 / 1.4 * rate / 3e5, rel=1e-9)


def test_heat_transfer_chamber_fills_and_vents_adiabatically_in_a_run(thesis) -> None:
    """Sealed ram, blocked, valve opening: the left chamber only fills, the right only
    vents. With tau far longer than the run, energy and mass balance give closed forms:
    filling with gas at T*, P - P0 = k (P / theta - P0), so theta = k P / (P + (k-1) P0)
    (the filled gas heats); venting is an isentropic expansion, theta = (P/P0)^((k-1)/k)."""
    sealed = thesis.with_overrides(leakage_coefficient=0.0)
    law = HeatTransferChamber(time_constant=1e6)
    start = 3e5
    sim = Simulation(sealed.with_parts(chamber=law), Immobilized(),
                     OpenLoop(Step(0.5 * thesis.max_spool_position / thesis.spool_gain)),
                     InitialState.at_pressure(start))
    assert sim.state_vector()[-2:].tolist() == [1.0, 1.0]
    result = sim.run(0.05, RK4(step=2e-5))
    k = thesis.heat_capacity_ratio
    filled, vented = result["pressure_left"], result["pressure_right"]
    assert filled[-1] > 1.5 * start and vented[-1] < 0.7 * start
    np.testing.assert_allclose(result["temperature_ratio_left"],
                               k * filled / (filled + (k - 1.0) * start), rtol=1e-6)
    np.testing.assert_allclose(result["temperature_ratio_right"],
                               (vented / start) ** ((k - 1.0) / k), rtol=1e-6)


# --- parameter files -------------------------------------------------------------------------

def _set_with(tmp_path, table: str):
    from importlib.resources import files

    text = files("phact.parameters").joinpath("sets/thesis1983.toml").read_text()
    text += "\n" + table
    path = tmp_path / "parts.toml"
    path.write_text(text)
    return path


def test_parameter_file_chooses_parts(tmp_path) -> None:
    path = _set_with(tmp_path, '[valve]\nkind = "spool_second_order"\n'
                     'bandwidth = { value = "80 Hz", source = "data sheet" }\n'
                     '[orifice]\nkind = "iso6358"\n'
                     'sonic_conductance = { value = "1 dm**3/(s*bar)", source = "x" }\n')
    params = load_parameter_set(path)
    assert isinstance(params.valve, SecondOrderSpoolValve)
    assert params.valve.bandwidth == pytest.approx(80.0)
    assert params.orifice.sonic_conductance == pytest.approx(1e-8, rel=1e-12)
    assert not params.thesis_parts


@pytest.mark.parametrize(("table", "field", "words"), [
    ('[valve]\nkind = "jet"\n', "valve.kind", "known"),
    ('[valve]\nbandwidth = { value = "80 Hz", source = "x" }\n', "valve.kind", "must name"),
    ('[valve]\nkind = "spool"\nwidth = { value = "1 mm", source = "x" }\n', "valve.width",
     "not a key"),
    ('[valve]\nkind = "spool"\nunderlap = { value = "-1 mm", source = "x" }\n',
     "valve.underlap", ">= 0"),
    ('[valve]\nkind = "spool"\nunderlap = { value = "1 s", source = "x" }\n',
     "valve.underlap", ""),
    ('[orifice]\nkind = "iso6358"\n', "orifice.sonic_conductance", "required"),
    ('[chamber]\nkind = "polytropic"\nexponent = { value = 2.0, source = "x" }\n',
     "chamber.exponent", "isothermal"),
    ('[chamber]\nkind = "heat_transfer"\ntime_constant = { value = "0 s", source = "x" }\n',
     "chamber.time_constant", "> 0"),
])
def test_bad_part_tables_name_the_field(tmp_path, table, field, words) -> None:
    with pytest.raises(ParameterError) as caught:
        load_parameter_set(_set_with(tmp_path, table))
    assert field in str(caught.value)
    assert words in str(caught.value)


def test_linearize_refuses_parts_the_thesis_linear_model_lacks(thesis) -> None:
    from phact.analysis.linear.linearize import linearize

    with pytest.raises(ParameterError, match=r"valve = 'spool_second_order'"):
        linearize(thesis.with_parts(valve=SecondOrderSpoolValve()))
    assert linearize(thesis).flow_gain > 0.0


def test_identified_values_carry_their_uncertainty_through_load_and_export(tmp_path) -> None:
    from phact.parameters.export import parameter_set_toml

    text = _set_with(tmp_path, "").read_text().replace(
        'port_width = { value = "0.031 ft", source',
        'port_width = { value = "0.031 ft", uncertainty = "5 %", source').replace(
        'viscous_damping = { value = "5.753 lbf*s/ft", source',
        'viscous_damping = { value = "5.753 lbf*s/ft", uncertainty = "0.5 lbf*s/ft", source')
    path = tmp_path / "sigma.toml"
    path.write_text(text)
    params = load_parameter_set(path)
    assert params.uncertainties["port_width"] == pytest.approx(0.05 * params.port_width)
    assert params.uncertainties["viscous_damping"] == pytest.approx(0.5 * 14.593903, rel=1e-6)
    again = tmp_path / "again.toml"
    again.write_text(parameter_set_toml(params))
    assert load_parameter_set(again).uncertainties == pytest.approx(params.uncertainties)
    assert "port_width" not in params.with_overrides(port_width=0.01).uncertainties
    for bad, words in (('"-1 %"', "non-negative"), ('"1 s"', ""), ("3", "string")):
        path.write_text(text.replace('uncertainty = "5 %"', f"uncertainty = {bad}"))
        with pytest.raises(ParameterError, match=r"port_width\.uncertainty") as caught:
            load_parameter_set(path)
        assert words in str(caught.value)


