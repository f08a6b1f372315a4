"""Section 5.2.1's air stiffness: eqs. 5.1-5.5, the shaken-ram measurement, leakage relaxation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import metric

from phact.analysis.laws.air_spring import (
    chamber_volumes_at,
    leakage_time_constant,
    linear_stiffness,
    model_static_force,
    natural_stiffness,
    static_force,
)
from phact.analysis.testbench.leakage_test import (
    creep_under_constant_force,
    held_displacement_decay,
)
from phact.analysis.testbench.stiffness_test import at_chamber_pressure, measure_stiffness
from phact.elements.air_spring import dimensionless_linear_force, dimensionless_static_force
from phact.errors import ParameterError
from phact.experiments import chapter5_stiffness
from phact.loads.shaker import ShakenPayload
from phact.parameters import air_compliance, reference_variables
from phact.report.figures_stiffness import plot_fig5_1, plot_fig5_2, plot_fig5_3
from phact.units import convert

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def leak_free(frictionless):
    """No friction, no piston leakage: the sealed air spring alone."""
    return frictionless.with_overrides(leakage_coefficient=0.0)


# ----- the laws -------------------------------------------------------------------------------


def test_natural_stiffness_of_the_thesis_rig_is_648_lbf_per_ft(thesis):
    # 1.4 x 14400 lbf/ft^2 x (7.5e-3 ft^2)^2 x 2/3.5e-3 ft^3 = 648.0 lbf/ft (eq. 5.3).
    stiffness = natural_stiffness(thesis)
    assert convert(stiffness, "N/m", "lbf/ft") == pytest.approx(648.0, rel=1e-4)
    # Section 5.5.1: 2050 lbf/ft controlled is "more than three times" the natural one.
    assert convert(2050.0, "lbf/ft", "N/m") / stiffness > 3.0
    isothermal = natural_stiffness(thesis, exponent=1.0)
    assert isothermal == pytest.approx(stiffness / 1.4, rel=1e-12)


@pytest.mark.parametrize("exponent", [1.0, 1.2, 1.4])
@pytest.mark.parametrize("fraction", [-0.7, 0.0, 0.4])
def test_linear_stiffness_is_the_slope_of_the_polytropic_law(thesis, exponent, fraction):
    # eq. 5.3 is dF/dx of eq. 5.2 at x = 0; a central difference over 1 um is exact to 1e-9.
    position = fraction * thesis.half_stroke
    pressure = convert(90.0, "psi", "Pa")
    h = 1e-6
    forces = static_force(
        thesis, np.array([-h, h]), position=position, chamber_pressure=pressure,
        exponent=exponent,
    )
    slope = (forces[1] - forces[0]) / (2.0 * h)
    expected = linear_stiffness(thesis, position, pressure, exponent)
    assert slope == pytest.approx(expected, rel=1e-6)


def test_static_force_is_zero_at_equilibrium_and_restores(thesis):
    forces = static_force(thesis, np.array([-0.02, 0.0, 0.02]), position=0.03)
    assert forces[1] == 0.0
    # A push along +x must be held against the squeezed right chamber: F/x > 0 both ways.
    assert forces[0] < 0.0 < forces[2]
    # Off centre the smaller (right) chamber stiffens faster: asymmetric about x_eq.
    assert abs(forces[2]) > abs(forces[0])


@pytest.mark.parametrize("exponent", [1.0, 1.4])
def test_eq_5_4_is_eq_5_2_made_dimensionless(thesis, exponent):
    # With V_Li = V_Ri = V* (centred) and P_i = P*, F/(A_p P*) at x = s_x x* is eq. 5.4.
    ref = reference_variables(thesis)
    s_x = np.linspace(-0.85, 0.85, 35)
    force = static_force(
        thesis, s_x * ref.position, chamber_pressure=ref.pressure, exponent=exponent
    )
    f = force / (thesis.piston_area * ref.pressure)
    np.testing.assert_allclose(f, dimensionless_static_force(s_x, exponent), rtol=1e-12,
                               atol=1e-15)
    # ... and eq. 5.5 is eq. 5.3 made dimensionless: K x/(A_p P*) = 2 n s_x.
    stiffness = linear_stiffness(thesis, 0.0, ref.pressure, exponent)
    np.testing.assert_allclose(
        stiffness * s_x * ref.position / (thesis.piston_area * ref.pressure),
        dimensionless_linear_force(s_x, exponent), rtol=1e-12, atol=1e-15,
    )


def test_eq_5_4_stiffens_beyond_the_linear_law():
    # (1 - s)^-n - (1 + s)^-n = 2 n s + n (n + 1)(n + 2)/3 s^3 + ...: above 2 n s for s > 0.
    s_x = 0.01
    excess = dimensionless_static_force(s_x, 1.4) - dimensionless_linear_force(s_x, 1.4)
    assert excess == pytest.approx(1.4 * 2.4 * 3.4 / 3.0 * s_x**3, rel=1e-3)


def test_stiffness_is_lowest_centred_and_rises_toward_the_stops(thesis):
    # eq. 5.3 with equal pressures: 1/V_L + 1/V_R = 2 V*/(V*^2 - (A_p x)^2), least at x = 0.
    positions = np.linspace(-0.98, 0.98, 99) * thesis.half_stroke
    stiffness = np.array([natural_stiffness(thesis, position=x) for x in positions])
    centre = len(positions) // 2
    assert np.argmin(stiffness) == centre
    assert np.all(np.diff(stiffness[centre:]) > 0.0)
    assert np.all(np.diff(stiffness[:centre + 1]) < 0.0)
    np.testing.assert_allclose(stiffness, stiffness[::-1], rtol=1e-12)
    # At the stop 11 % of V* is left: K/K_centre = (1/0.107 + 1/1.893)/2 = 4.93.
    at_stop = natural_stiffness(thesis, position=thesis.half_stroke)
    volume_left = thesis.chamber_volume_at_stop / thesis.centre_chamber_volume
    ratio = 0.5 * (1.0 / volume_left + 1.0 / (2.0 - volume_left))
    assert at_stop / stiffness[centre] == pytest.approx(ratio, rel=1e-12)
    assert ratio == pytest.approx(4.93, abs=0.01)


def test_the_models_chamber_law_has_eq_5_3s_slope_with_p_av(thesis):
    # dP = -k P_av dV/V (eqs. 3.20-3.21) linearizes to eq. 5.3 with n = k and P_i = P_av.
    h = 1e-6
    position = 0.05
    forces = model_static_force(thesis, np.array([-h, h]), position=position)
    expected = linear_stiffness(
        thesis, position, thesis.average_pressure, thesis.heat_capacity_ratio
    )
    assert (forces[1] - forces[0]) / (2.0 * h) == pytest.approx(expected, rel=1e-6)


def test_at_chamber_pressure_keeps_the_density_to_pressure_ratio(thesis):
    pressure = convert(100.0, "psi", "Pa")
    moved = at_chamber_pressure(thesis, pressure)
    assert moved.average_pressure == pressure
    assert moved.average_density / moved.average_pressure == pytest.approx(
        thesis.average_density / thesis.average_pressure, rel=1e-12
    )


# ----- leakage --------------------------------------------------------------------------------


def test_leakage_time_constant_is_c_air_over_r_al(thesis):
    # Centred, with the model's compliance: A_p^2/(R_al K) = V*/(2 k P_av R_al) = C_air/R_al.
    tau = leakage_time_constant(
        thesis, chamber_pressure=thesis.average_pressure, exponent=thesis.heat_capacity_ratio
    )
    assert tau == pytest.approx(air_compliance(thesis) / thesis.leakage_coefficient, rel=1e-12)
    # Table 4-I's C_air = 1.1e-7 ft^5/lbf over Table 3-IV's R_al = 1.956e-7 ft^5/(lbf s).
    assert tau == pytest.approx(1.1e-7 / 1.956e-7, rel=0.02)
    leak_free = thesis.with_overrides(leakage_coefficient=0.0)
    assert math.isinf(leakage_time_constant(leak_free))


def test_held_ram_loses_its_restoring_force_with_tau(thesis):
    ref = reference_variables(thesis)
    decay = held_displacement_decay(thesis, displacement=0.05 * ref.position)
    # The initial force is eq. 5.2's (isentropic) for the same displacement.
    expected_force = static_force(thesis, 0.05 * ref.position)
    assert -decay.initial_force == pytest.approx(expected_force, rel=1e-9)
    # Exponential relaxation with C_air/R_al; 0.25 % off centre changes C_air by 0.25 %.
    centred = air_compliance(thesis) / thesis.leakage_coefficient
    assert decay.time_constant == pytest.approx(centred, rel=0.01)
    force = decay.result["piston_force"]
    after_tau = np.interp(centred, decay.result.time, force)
    assert after_tau / force[0] == pytest.approx(math.exp(-1.0), rel=0.01)


def test_pushed_ram_creeps_at_r_al_f_over_a_p_squared(frictionless):
    # Steady creep under F: P_pl = -F/A_p, so A_p v = R_al F/A_p, less what viscous friction
    # takes (F = (b + A_p^2/R_al) v); x(t) = (F/K)(1 + t/tau) with tau = C_air/R_al.
    force = 40.0
    creep = creep_under_constant_force(frictionless, force=force, duration=0.6)
    leak_damping = frictionless.piston_area**2 / frictionless.leakage_coefficient
    expected = force / (frictionless.viscous_damping + leak_damping)
    assert creep.creep_velocity == pytest.approx(expected, rel=0.01)
    tau = air_compliance(frictionless) / frictionless.leakage_coefficient
    assert creep.time_constant == pytest.approx(tau, rel=0.05)
    assert creep.time_constant == pytest.approx(creep.derived_time_constant, rel=0.02)


# ----- the measurement ------------------------------------------------------------------------


@pytest.mark.parametrize("fraction", [0.0, 0.6])
def test_measured_stiffness_of_sealed_leak_free_model_is_k_p_av_a_squared(leak_free, fraction):
    # With the set's own P_av the model's small-signal stiffness is k P_av A_p^2 (1/V_L+1/V_R)
    # whatever the chambers hold; the amplitude ratio with M omega^2 added back finds it.
    position = fraction * leak_free.half_stroke
    volume_left, volume_right = chamber_volumes_at(leak_free, position)
    expected = (leak_free.heat_capacity_ratio * leak_free.average_pressure
                * leak_free.piston_area**2 * (1.0 / volume_left + 1.0 / volume_right))
    measured = measure_stiffness(leak_free, position=position, own_average_pressure=True)
    assert measured.stiffness == pytest.approx(expected, rel=0.02)
    assert not measured.end_stop
    assert measured.stuck_fraction == 0.0


def test_measurement_linearized_at_chamber_pressure_follows_eq_5_3(leak_free):
    pressure = convert(60.0, "psi", "Pa")
    measured = measure_stiffness(leak_free, chamber_pressure=pressure)
    assert measured.average_pressure == pressure
    expected = natural_stiffness(leak_free, chamber_pressure=pressure)
    assert measured.stiffness == pytest.approx(expected, rel=0.02)
    # The in-phase force is the spring less the inertia of the ram: Re(F/X) = K - M omega^2.
    assert measured.dynamic_stiffness.real == pytest.approx(
        measured.stiffness - measured.inertia_correction, rel=1e-12
    )


def test_leakage_softens_the_measured_stiffness_as_a_maxwell_element(frictionless):
    # Air spring K in series with the leak dashpot K tau: Re = K (w tau)^2/(1 + (w tau)^2).
    position = 0.8 * frictionless.half_stroke
    measured = measure_stiffness(frictionless, position=position, frequency=2.0)
    stiffness = natural_stiffness(frictionless, position=position)
    tau = leakage_time_constant(frictionless, position=position)
    wt = 2.0 * math.pi * 2.0 * tau
    maxwell = stiffness * wt**2 / (1.0 + wt**2)
    assert maxwell < 0.95 * stiffness  # the effect is large enough to see here
    assert measured.expected == pytest.approx(maxwell, rel=1e-3)
    assert measured.stiffness == pytest.approx(maxwell, rel=0.02)


def test_shaken_payload_pushes_with_its_sine():
    load = ShakenPayload(mass=1.0, damping=3.0, force_offset=2.0, force_amplitude=5.0,
                         frequency=4.0)
    t, v = 0.0625, 0.5  # a quarter period: sin = 1
    force = ShakenPayload.force.py_func(t, 0.0, v, (), load.kernel_parameters())
    assert force == pytest.approx(-3.0 * v + 2.0 + 5.0, rel=1e-12)
    assert load.applied_force(np.array([0.0, t]))[1] == pytest.approx(7.0, rel=1e-12)


# ----- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda p: natural_stiffness(p, position=0.2), "position"),
        (lambda p: natural_stiffness(p, chamber_pressure=0.0), "chamber_pressure"),
        (lambda p: natural_stiffness(p, chamber_pressure=-1e5), "chamber_pressure"),
        (lambda p: natural_stiffness(p, exponent=0.9), "exponent"),
        (lambda p: natural_stiffness(p, exponent=1.6), "exponent"),
        (lambda p: static_force(p, 0.01, position=0.12), "displacement"),
        (lambda p: linear_stiffness(p, 0.0, math.nan, 1.4), "chamber_pressure"),
        (lambda p: dimensionless_static_force(1.0, 1.4), "s_x"),
        (lambda p: dimensionless_linear_force(0.5, 0.5), "exponent"),
        (lambda p: measure_stiffness(p, frequency=0.0), "frequency"),
        (lambda p: measure_stiffness(p, force_amplitude=-1.0), "force_amplitude"),
        (lambda p: measure_stiffness(p, position=p.half_stroke), "position"),
        (lambda p: measure_stiffness(p, chamber_pressure=1.1 * p.supply_pressure),
         "chamber_pressure"),
        (lambda p: measure_stiffness(p, settle_cycles=0), "settle_cycles"),
        (lambda p: held_displacement_decay(p, displacement=0.0), "displacement"),
        (lambda p: creep_under_constant_force(p, force=10.0, duration=-1.0), "duration"),
        (lambda p: ShakenPayload(mass=-1.0), "load.mass"),
        (lambda p: ShakenPayload(frequency=0.0), "load.frequency"),
        (lambda p: ShakenPayload(force_amplitude=math.inf), "load.force_amplitude"),
    ],
)
def test_bad_input_names_the_field(thesis, call, field):
    with pytest.raises(ParameterError) as caught:
        call(thesis)
    assert caught.value.field == field


# ----- the reproductions ----------------------------------------------------------------------


@pytest.fixture(scope="module")
def fig5_2():
    return chapter5_stiffness.stiffness_vs_pressure()


@pytest.fixture(scope="module")
def fig5_3():
    return chapter5_stiffness.stiffness_vs_position()


def test_fig5_1_metrics_and_plot(tmp_path):
    rep = chapter5_stiffness.stiffness_curves()
    for n, tag in ((1.0, "n_1.0"), (1.4, "n_1.4")):
        assert metric(rep, "fig5_1.slope_at_zero", tag).ours == pytest.approx(2.0 * n, rel=1e-6)
    # The isentropic curve leaves the linear one sooner: its cubic coefficient is larger.
    assert (metric(rep, "fig5_1.linear_within_10pct.n_1.4").ours
            < metric(rep, "fig5_1.linear_within_10pct.n_1.0").ours)
    # f/(2 n s) - 1 = (n + 1)(n + 2)/6 s^2 + ... = 0.10: s = sqrt(0.1) = 0.32 for n = 1.
    assert metric(rep, "fig5_1.linear_within_10pct.n_1.0").ours == pytest.approx(0.316, rel=0.1)
    assert plot_fig5_1(rep, tmp_path / "fig5_1.png").read_bytes()[:8] == PNG


@pytest.mark.slow
def test_fig5_2_against_eq_5_3_and_the_thesis(fig5_2, tmp_path):
    natural = metric(fig5_2, "stiffness.natural_centred")
    assert natural.ours_in_thesis_unit == pytest.approx(648.0, rel=1e-4)
    assert metric(fig5_2, "stiffness.controlled_over_natural").ours > 3.0
    # Compliance about P_i: eq. 5.3 less the leak's 1/(1 + 1/(omega tau)^2), under 1 %.
    assert metric(fig5_2, "fig5_2.measured_over_eq5_3.centred_100psia").ours == pytest.approx(
        1.0, abs=0.015)
    # The set's P_av is 0.64 of supply = 0.8 P_i: the model is then 0.8 times as stiff.
    own = metric(fig5_2, "fig5_2.measured_own_average_pressure_over_eq5_3.centred_100psia")
    assert own.ours == pytest.approx(0.8, rel=0.015)
    per_pressure = metric(fig5_2, "fig5_2.stiffness_per_pressure.measured_over_eq5_3")
    assert per_pressure.ours == pytest.approx(1.0, abs=0.015)
    assert metric(fig5_2, "fig5_2.leakage.held_over_derived").ours == pytest.approx(1.0, rel=0.01)
    assert plot_fig5_2(fig5_2, tmp_path / "fig5_2.png").read_bytes()[:8] == PNG


def test_fig5_3_lowest_centred_and_follows_the_linear_model(fig5_3, tmp_path):
    assert metric(fig5_3, "fig5_3.lowest_at_centre").ours == 1.0
    assert metric(fig5_3, "fig5_3.measured_over_linear_model.largest_deviation").ours < 0.02
    # At 0.9 of the half stroke eq. 5.3 is 2.8 x the centred value; leakage takes some off.
    ratio = metric(fig5_3, "fig5_3.end_over_centre.measured").ours
    assert 2.4 < ratio < 2.9
    assert plot_fig5_3(fig5_3, tmp_path / "fig5_3.png").read_bytes()[:8] == PNG
