"""Catching a free mass (Figs. 5-7, 5-8): energy bookkeeping, dissipation, separation, spike."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from phact.analysis.laws.air_spring import model_stiffness
from phact.analysis.testbench.energy import air_energy, mechanical_energy
from phact.control import OpenLoop
from phact.control.impedance import ImpedanceController
from phact.engine import RK4, Recording
from phact.errors import ParameterError
from phact.experiments.chapter5_catch import (
    APPROACH_SPEED,
    CATCH_MASS,
    CONTACT_STIFFNESS,
    catch_simulation,
    summarize_catch,
)
from phact.loads import RigidPayload
from phact.parameters.reference import air_compliance
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

DURATION = 0.3
"""Long enough for the mass to be stopped, thrown back and gone (it leaves at ~0.1 s)."""


@pytest.fixture(scope="module")
def lossless(frictionless):
    """No friction, no damper, no viscous damping, no leakage: nothing on the ram dissipates."""
    return frictionless.with_overrides(
        damper_installed=False, viscous_damping=0.0, leakage_coefficient=0.0
    )


@pytest.fixture(scope="module")
def lossless_catch(lossless):
    """Zero current keeps the critically lapped spool at null: the chambers are sealed."""
    sim = catch_simulation(lossless, OpenLoop(Step(0.0)), contact_damping=0.0)
    return sim.run(DURATION, RK4(), Recording(interval=2e-5))


@pytest.fixture(scope="module")
def lossy_catch(thesis):
    """The thesis rig (friction, viscous damping, leakage; damper removed), damped contact."""
    actuator = thesis.with_overrides(damper_installed=False)
    return catch_simulation(actuator, OpenLoop(Step(0.0))).run(
        DURATION, RK4(), Recording(interval=2e-5))


def test_energy_is_conserved_without_dissipation(lossless_catch):
    # Tolerance 1e-3 of the incoming energy: RK4's smooth-step error at h omega_c ~ 0.03 is
    # ~1e-9 per step, but the contact force max(0, k delta) has a kink inside the step at
    # each touch and release, where the local error is O(k (v h)^2) ~ 2e-5 J per event,
    # 6e-5 of the 0.36 J; the undamped contact touches and leaves seven times in 0.3 s.
    energy = mechanical_energy(lossless_catch)
    total = energy.total
    assert np.max(np.abs(total - total[0])) < 1e-3 * total[0]
    assert lossless_catch["spool_position"].max() == 0.0  # the ports stayed sealed


def test_the_air_column_takes_the_energy_at_the_turn(lossless_catch):
    # The mass is stopped by the air spring: at the deepest point nearly all the incoming
    # kinetic energy sits in the air (the rest is in the ram and mass still moving and the
    # load cell's contact spring, <1 %).
    energy = mechanical_energy(lossless_catch)
    incoming = 0.5 * CATCH_MASS * APPROACH_SPEED**2
    assert energy.total[0] == pytest.approx(incoming, rel=1e-9)
    assert np.max(energy.air) == pytest.approx(incoming, rel=0.02)


def test_air_energy_is_the_closed_form_of_the_chamber_law(lossless, lossless_catch):
    # Sealed chambers follow P = P_0 - k P_av ln(V/V_0); integrating P dV gives
    # E = -P_0 (V - V_0) + k P_av [V ln(V/V_0) - (V - V_0)] from the position alone. The
    # pressure form the module uses must agree with it along the run (to the integrator's
    # error, 1e-4 of the peak).
    x = lossless_catch["position"]
    k_pav = lossless.heat_capacity_ratio * lossless.average_pressure
    p0, v0 = lossless_catch.simulation.initial.pressure_left, lossless.centre_chamber_volume
    from_position = 0.0
    for volume in (v0 + lossless.piston_area * x, v0 - lossless.piston_area * x):
        from_position = from_position + (
            -p0 * (volume - v0) + k_pav * (volume * np.log(volume / v0) - (volume - v0))
        )
    from_pressure = mechanical_energy(lossless_catch).air
    assert np.max(np.abs(from_pressure - from_position)) < 1e-4 * np.max(from_position)


def test_air_energy_is_half_k_x_squared_for_small_motions(lossless):
    # eq. 5.3 with n P_i = k P_av: E = (1/2) k_air x^2 to second order; at x = 1 mm the next
    # term is ~ x/x* ~ 1 % smaller than that, so 2 % covers it.
    x = 1e-3
    p0, v0 = 0.8 * lossless.supply_pressure, lossless.centre_chamber_volume
    k_pav = lossless.heat_capacity_ratio * lossless.average_pressure
    pressures = [p0 - k_pav * math.log((v0 + s * lossless.piston_area * x) / v0)
                 for s in (1.0, -1.0)]
    stored = air_energy(lossless, np.array(x), *pressures, 0.0, p0, p0)
    assert float(stored) == pytest.approx(0.5 * model_stiffness(lossless) * x**2,
                                          rel=0.02)


def test_the_rigs_losses_dissipate_the_energy(lossy_catch):
    # A passive catch (zero current) can only lose energy: never more than the incoming
    # (to the integrator's 1e-3), and friction, the ram's viscous damping and the contact's
    # damping take most of it: the thesis rig keeps well under half.
    total = mechanical_energy(lossy_catch).total
    assert np.max(total) < total[0] * (1.0 + 1e-3)
    assert total[-1] < 0.5 * total[0]


def test_the_mass_separates_and_leaves(lossy_catch):
    summary = summarize_catch(lossy_catch)
    compression = lossy_catch["position"] - lossy_catch["mass_position"]
    assert math.isfinite(summary.separation_time)
    assert summary.separation_time < 0.8 * DURATION
    assert compression[-1] < 0.0  # a gap at the end ...
    assert lossy_catch["sensor_force"][-1] == pytest.approx(0.0, abs=1e-9)  # ... no force
    assert summary.departure_velocity > 0.0  # moving away from the ram
    assert 0.0 < summary.energy_returned < 1.0


def test_the_impact_spike_is_the_ram_mass_on_the_load_cell(lossless_catch, lossless):
    # During the 0.65 ms contact the air spring barely moves: the ram (m) and mass (M) meet
    # through the load cell alone, whose peak force for an undamped spring is
    # v0 sqrt(k_c m M/(m + M)). The air's force over that travel is < 1 % of it.
    reduced = lossless.actuator_mass * CATCH_MASS / (lossless.actuator_mass + CATCH_MASS)
    expected = APPROACH_SPEED * math.sqrt(CONTACT_STIFFNESS * reduced)
    summary = summarize_catch(lossless_catch)
    # Only the first contact: the undamped ram bounces off ahead of the mass and the later
    # touches meet it at other relative speeds.
    first = lossless_catch.time < summary.impact_times[1]
    assert np.max(lossless_catch["sensor_force"][first]) == pytest.approx(expected, rel=0.02)
    # The summary's first spike is the same contact's peak.
    assert summary.impact_peaks[0] == pytest.approx(expected, rel=0.02)


def test_force_feedback_cannot_lower_the_spike(thesis):
    # The spike lasts ~0.65 ms; the spool's time constant is 8 ms, so the valve cannot act
    # during it, whatever the force gain (sec. 5.5.2 reports "slightly" lower spikes).
    actuator = thesis.with_overrides(damper_installed=False)
    stiffness = model_stiffness(actuator)
    spikes = []
    for controller in (OpenLoop(Step(0.0)),
                       ImpedanceController(Step(0.0), stiffness=stiffness,
                                           force_gain=convert(1.0, "mA/lbf", "A/N"))):
        run = catch_simulation(actuator, controller).run(0.01, RK4(), Recording(interval=2e-5))
        spikes.append(summarize_catch(run).peak_force)
    assert spikes[1] == pytest.approx(spikes[0], rel=0.01)


def test_natural_stiffness_is_eq_5_3_with_k_p_av(thesis):
    # The sealed, centred air column the mass meets is 2 k P_av A_p^2/V* = 2 k p_av K* with
    # Table 3-II's K* = A_p^2 P*/V* = 290 lbf/ft and Table 3-IV's k = 1.4, p_av = 0.64: K*
    # is printed to two figures (285 to 295 lbf/ft), which bounds the stiffness.
    ours = convert(model_stiffness(thesis), "N/m", "lbf/ft")
    assert 2 * 1.4 * 0.64 * 285.0 <= ours <= 2 * 1.4 * 0.64 * 295.0
    # Table 4-I's air compliance C_air = 1.1e-7 ft^5/lbf (two figures) is the same spring
    # in the linear model: A_p^2/C_air with A_p = 7.5e-3 ft^2.
    area = convert(thesis.piston_area, "m**2", "ft**2")
    assert area**2 / 1.15e-7 <= ours <= area**2 / 1.05e-7
    # ... and phact's linear model (eq. 4.4) agrees with its chamber law to rounding.
    assert model_stiffness(thesis) == pytest.approx(
        thesis.piston_area**2 / air_compliance(thesis), rel=1e-12)


def test_bad_catches_are_refused(thesis, payload):
    with pytest.raises(ParameterError, match="approach_speed"):
        catch_simulation(thesis, OpenLoop(Step(0.0)), approach_speed=-1.0)
    rigid = Simulation(thesis, RigidPayload(payload.mass), OpenLoop(Step(0.0)),
                       InitialState.at_null(thesis)).run(0.002)
    with pytest.raises(ParameterError, match="FreeMass"):
        summarize_catch(rigid)


def test_the_contact_closing_is_located_as_an_event() -> None:
    """The contact's damper force (c_c times the closing speed, 613 N here) steps on as the
    contact closes, and the stuck ram breaks away at that instant. Stepped across, the jump
    would weigh in a whole RK4 stage, an error of the order of the step (the spike came out
    1.2 % high at a 5 us step, 2.6 % at 10 us); located, RK4 at the default step gives the
    reference's spike to within its own small error (1.3e-4 measured; 1e-3 allowed) and the
    ram's travel to 1e-6 of the stroke."""
    from phact.engine import ScipyReference
    from phact.scenario import load_scenario

    example = Path(__file__).resolve().parents[2] / "examples" / "impedance_catch.toml"
    sim = load_scenario(example).simulation
    recording = Recording(interval=20e-6)
    reference = sim.run(0.02, ScipyReference(rtol=1e-10), recording)
    result = sim.run(0.02, RK4(), recording)
    assert np.max(result["sensor_force"]) == pytest.approx(
        np.max(reference["sensor_force"]), rel=1e-3
    )
    stroke = 2.0 * sim.actuator.half_stroke
    assert np.max(np.abs(result["position"] - reference["position"])) < 1e-6 * stroke
