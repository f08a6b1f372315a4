"""Passive hydraulic damping (sec. 5.2.2): the damper's laws and its damping measured on the
non-linear model with a sine current, as the thesis measured its hardware."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import metric

from phact.analysis.laws.damper import damper_coefficient, damper_seal_friction
from phact.analysis.testbench.damping_test import (
    damper_input_force,
    measure_damping,
    measure_dampings,
)
from phact.analysis.testbench.frequency_test import fourier_coefficient, fundamental
from phact.elements.damper import (
    DESCRIBING_FUNCTION_FACTOR,
    coulomb_describing_function_damping,
    damper_driving_force,
    describing_function_damping,
    dimensionless_damper_force,
    dimensionless_linearized_damper_force,
    linearized_damping,
    velocity_for_damping,
)
from phact.errors import ParameterError
from phact.experiments.chapter5_damping import passive_damping
from phact.parameters.reference import reference_variables
from phact.units import convert

CURRENT = 5e-3
"""A, half the rated current: the ram moves +-3 cm at 3 Hz with any damper setting."""
FREQUENCY = 3.0
OPENINGS = (1.0, 0.5, 0.25)


@pytest.fixture(scope="module")
def frictionless_runs(frictionless):
    """The smooth actuator at three openings and with the damper removed, one batch."""
    cases = [frictionless.with_overrides(damper_opening=a) for a in OPENINGS]
    cases.append(frictionless.with_overrides(damper_installed=False))
    return measure_dampings(cases, [CURRENT] * len(cases), frequency=FREQUENCY)


# ----- the laws ------------------------------------------------------------------------------


def test_thesis_damper_coefficient_in_lbf_ft(thesis):
    # rho A_h^3 / (2 (C_do A_d*)^2) = 1.836 x (1.4e-3)^3 / (2 x (0.16 x 1.9e-4)^2), by hand.
    by_hand = 1.836 * (1.4e-3) ** 3 / (2.0 * (0.16 * 1.9e-4) ** 2)
    ours = convert(damper_coefficient(thesis, 1.0), "N*s**2/m**2", "lbf*s**2/ft**2")
    assert ours == pytest.approx(by_hand, rel=1e-3)
    # Reuses the actuator's own coefficient at its own opening.
    assert damper_coefficient(thesis) == thesis.damper_force_coefficient


def test_linearization_is_the_slope_of_the_damper_law(thesis):
    c = damper_coefficient(thesis, 0.63)
    for v_ss in (0.05, 0.3, -0.8):
        h = 1e-6 * abs(v_ss)
        slope = (damper_driving_force(c, v_ss + h) - damper_driving_force(c, v_ss - h)) / (2.0 * h)
        assert linearized_damping(c, v_ss) == pytest.approx(slope, rel=1e-8)
    # Eq. 5.7 as printed: rho A_h^3 v_ss / (C_do A_d)^2 at a_d = 0.63.
    area = 0.63 * thesis.damper_max_orifice_area
    printed = thesis.oil_density * thesis.hydraulic_piston_area**3 * 0.3 / (
        thesis.damper_discharge_coefficient * area) ** 2
    assert linearized_damping(c, 0.3) == pytest.approx(printed, rel=1e-12)


def test_dimensionless_forms_match_the_dimensional_laws(thesis):
    ref = reference_variables(thesis)
    scale = thesis.hydraulic_piston_area * ref.hydraulic_load_pressure  # A_h P_hl*
    c_do, opening = thesis.damper_discharge_coefficient, 0.4
    c = damper_coefficient(thesis, opening)
    velocity, steady = -0.7, 0.45
    s_v, s_ss = velocity / ref.velocity, steady / ref.velocity
    # Eq. 5.8 times A_h P_hl* is eq. 5.6; the corrected 5.9 times it is eq. 5.7.
    assert scale * dimensionless_damper_force(s_v, opening, c_do) == pytest.approx(
        damper_driving_force(c, velocity), rel=1e-12)
    assert scale * dimensionless_linearized_damper_force(s_v, s_ss, opening, c_do) == (
        pytest.approx(linearized_damping(c, steady) * velocity, rel=1e-12))


def test_describing_function_is_the_first_harmonic_of_the_law():
    c, amplitude, cycles, count = 130.0, 0.6, 3, 3000
    phase = 2.0 * np.pi * cycles * np.arange(count) / count
    velocity = amplitude * np.sin(phase)
    first = fourier_coefficient(damper_driving_force(c, velocity), cycles)
    assert abs(first) / amplitude == pytest.approx(
        describing_function_damping(c, amplitude), rel=1e-6)
    # What an amplitude-ratio test sees is 4/(3 pi) of eq. 5.7 at v_ss = V.
    assert describing_function_damping(c, amplitude) / linearized_damping(c, amplitude) == (
        pytest.approx(4.0 / (3.0 * math.pi), rel=1e-12))
    friction = 8.0
    coulomb = fourier_coefficient(friction * np.sign(velocity), cycles)
    assert abs(coulomb) / amplitude == pytest.approx(
        coulomb_describing_function_damping(friction, amplitude), rel=1e-3)


def test_velocity_for_damping_inverts_the_describing_functions(thesis):
    c = damper_coefficient(thesis, 1.0)
    seal = damper_seal_friction(thesis)
    assert convert(seal, "N", "lbf") == pytest.approx(4.05 - 2.16, rel=1e-3)  # Table 3-IV
    target = convert(7.0, "lbf*s/ft", "N*s/m")
    speed = velocity_for_damping(c, target, seal)
    assert (describing_function_damping(c, speed)
            + coulomb_describing_function_damping(seal, speed)) == pytest.approx(target, 1e-9)
    assert velocity_for_damping(c, target) == pytest.approx(
        target / (DESCRIBING_FUNCTION_FACTOR * c), rel=1e-12)
    with pytest.raises(ParameterError, match="least"):
        velocity_for_damping(c, 0.5 * 2.0 * math.sqrt(DESCRIBING_FUNCTION_FACTOR * c * 4.0
                                                      * seal / math.pi), seal)


# ----- measured on the non-linear model -----------------------------------------------------


def test_measured_damping_matches_the_describing_function(frictionless_runs):
    # The pneumatic side is a force generator, not a velocity source: against the quadratic
    # damper the velocity is flattened (~8-15 % off a sine), which leaves the first-harmonic
    # damping a few per cent under the describing function of a pure sine.
    for m in frictionless_runs[:-1]:
        assert m.damping == pytest.approx(m.describing_function, rel=0.05)
        assert m.load_cell_damping == pytest.approx(m.damping, rel=1e-9)  # no seals: no share
        assert m.stuck_fraction == 0.0
    assert frictionless_runs[0].damping == pytest.approx(
        frictionless_runs[0].describing_function, rel=0.03)


def test_force_balance_rebuilds_the_damper_law(frictionless_runs):
    # The force into the damper from piston force, inertia and viscous friction is eq. 5.6's
    # c |v| v: their first harmonics agree to the resampling error.
    m = frictionless_runs[0]
    result, cycles = m.result, 8
    start = result.time[-1] - cycles / m.frequency
    law = fundamental(result.time, damper_driving_force(m.force_coefficient, result["velocity"]),
                      m.frequency, start, cycles)
    assert m.damper_force_amplitude == pytest.approx(abs(law), rel=2e-3)
    rebuilt = fundamental(result.time, damper_input_force(result), m.frequency, start, cycles)
    assert abs(rebuilt) == pytest.approx(abs(law), rel=5e-3)


def test_damping_falls_as_the_valve_opens_as_one_over_opening_squared(frictionless_runs):
    fitted = frictionless_runs[:-1]
    dampings = [m.damping for m in fitted]
    assert dampings[0] < dampings[1] < dampings[2]  # openings 1.0, 0.5, 0.25
    # At equal velocity b ∝ 1/a_d^2, i.e. b a_d^2 / V is the same for every opening.
    per_velocity = [m.damping * m.opening**2 / m.velocity_amplitude for m in fitted]
    assert per_velocity[1] == pytest.approx(per_velocity[0], rel=0.03)
    assert per_velocity[2] == pytest.approx(per_velocity[0], rel=0.03)


def test_damper_removed_leaves_the_viscous_damping(frictionless_runs, frictionless):
    removed = frictionless_runs[-1]
    assert removed.opening is None and removed.force_coefficient == 0.0
    assert removed.total_damping == pytest.approx(frictionless.viscous_damping, rel=0.01)
    assert removed.damping < 1e-3 * removed.total_damping


def test_load_cell_sees_the_damper_seals(thesis):
    # With friction the load cell carries orifice plus the damper's seals: describing function
    # 8cV/(3 pi) + 4 F_seal/(pi V), within the stick-slip distortion.
    m = measure_damping(thesis, opening=1.0, current_amplitude=CURRENT, frequency=FREQUENCY)
    assert m.seal_friction == pytest.approx(damper_seal_friction(thesis))
    assert m.load_cell_damping == pytest.approx(m.predicted_load_cell_damping, rel=0.03)
    assert m.load_cell_damping > m.damping


def test_bad_inputs_name_the_field(thesis):
    for opening in (0.0, -0.1, 1.2, math.nan):
        with pytest.raises(ParameterError) as error:
            measure_damping(thesis, opening=opening, current_amplitude=CURRENT,
                            frequency=FREQUENCY)
        assert error.value.field == "opening"
    for current in (0.0, -1e-3, 2.0 * thesis.rated_current):
        with pytest.raises(ParameterError) as error:
            measure_damping(thesis, current_amplitude=current, frequency=FREQUENCY)
        assert error.value.field == "current_amplitude"
    with pytest.raises(ParameterError) as error:
        measure_damping(thesis, current_amplitude=CURRENT, frequency=0.0)
    assert error.value.field == "frequency"
    with pytest.raises(ParameterError) as error:
        measure_dampings([thesis, thesis], [CURRENT], frequency=FREQUENCY)
    assert error.value.field == "current_amplitudes"
    with pytest.raises(ParameterError) as error:
        describing_function_damping(-1.0, 0.5)
    assert error.value.field == "coefficient"
    with pytest.raises(ParameterError) as error:
        coulomb_describing_function_damping(1.0, 0.0)
    assert error.value.field == "velocity_amplitude"


def test_a_stroke_past_the_stops_is_refused(thesis):
    # Rated current at 0.3 Hz with the damper removed: ~1 m/s over 0.5 s is far past 12.7 cm.
    removed = thesis.with_overrides(damper_installed=False)
    with pytest.raises(ParameterError, match="end stop") as error:
        measure_damping(removed, current_amplitude=thesis.rated_current, frequency=0.3,
                        settle_cycles=1, measure_cycles=1)
    assert error.value.field == "current_amplitude"


def test_passive_damping_reproduction_metrics():
    rep = passive_damping(openings=(1.0, 0.25), sweep_currents=(3e-3, 10e-3))
    headline = metric(rep, "damping.passive_minimum")
    assert headline.thesis == pytest.approx(convert(7.0, "lbf*s/ft", "N*s/m"))
    assert headline.thesis_unit == "lbf*s/ft"
    # Orifice plus seals at 0.56 m/s: 8cV/(3 pi) + 4 F_seal/(pi V) = 62 + 19 = 81 N s/m.
    assert headline.ours == pytest.approx(81.0, rel=0.05)
    assert metric(rep, "damping.falls_as_the_valve_opens").ours == 1.0
    # The actuator's total damping with the damper removed against Table 4-I's 7.0 lbf s/ft.
    removed = metric(rep, "damping.total.damper_removed")
    assert removed.ours_in_thesis_unit == pytest.approx(7.0, rel=0.1)
    assert set(rep.runs) == {"a_d = 1.00", "a_d = 0.25", "damper removed"}
    # The thesis gives no drive: the sweep shows the full-open damping at each current, and
    # the headline is explained by it only where the sweep brackets 7 lbf s/ft.
    swept = [metric(rep, f"damping.passive_minimum.at_{ma}mA") for ma in (3, 10)]
    assert all(m.thesis is None and "3 Hz" in m.note for m in swept)
    assert "3 mA at 3 Hz" in swept[0].note and "10 mA at 3 Hz" in swept[1].note
    values = [m.ours for m in swept]
    brackets = min(values) <= headline.thesis <= max(values)
    assert bool(headline.explained_by) == brackets
    assert "5 mA at 3 Hz, no payload, P_s = 110 psig" in headline.note
