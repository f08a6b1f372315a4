"""The library behind the linear commands: sources, loops, verdicts, responses, option names."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from phact.analysis.laws.air_spring import natural_stiffness, static_force_curve
from phact.analysis.linear.frequency_response import (
    compare_with_data,
    frequency_response,
    response_table,
    response_units,
)
from phact.analysis.linear.root_locus import listed_gains, locus_table, verdict
from phact.analysis.linear.source import AtRest, SteadyVelocity, linear_source, source_references
from phact.analysis.linear.stability import StabilityLimit
from phact.analysis.testbench.stiffness_test import sliding_force_amplitude
from phact.cli.common import options_named
from phact.errors import ParameterError
from phact.model.feedback_loops import LOOPS, Gains, unit_gain
from phact.parameters import load_linear_parameters
from phact.units import convert

# ----- sources --------------------------------------------------------------------------------


def test_a_linear_set_is_given_as_it_stands():
    found = linear_source("thesis1983_linear", "no_damper")
    expected = load_linear_parameters("thesis1983_linear", "no_damper")
    assert found.parameters.flow_gain == expected.flow_gain
    assert found.gains is None and found.actuator is None
    assert found.description == "linear set thesis1983_linear, case no_damper"
    references, note = source_references(found)
    assert "thesis1983" in note and references.current > 0.0


def test_an_actuator_set_is_linearized_at_the_point_given():
    at_rest = linear_source("thesis1983", point=AtRest(convert(100.0, "psi", "Pa")))
    assert "P_L = 100 psia" in at_rest.parameters.operating_point
    assert at_rest.actuator is not None
    moving = linear_source("thesis1983", point=SteadyVelocity(convert(0.5, "ft/s", "m/s")))
    assert "0.1524 m/s" in moving.parameters.operating_point


@pytest.mark.parametrize(
    ("source", "case", "point", "field"),
    [
        ("nosuch", None, None, "source"),
        ("thesis1983_linear", "nosuch", None, "case"),
        ("thesis1983_linear", None, AtRest(7e5), "point"),
        ("thesis1983", "no_damper", None, "case"),
        ("thesis1983", None, SteadyVelocity(1e3), "velocity"),
    ],
)
def test_source_errors_name_the_argument(source, case, point, field):
    with pytest.raises(ParameterError) as caught:
        linear_source(source, case, point)
    assert caught.value.field == field


# ----- loops and loci -------------------------------------------------------------------------


def test_gains_and_unit_gain_follow_the_loops(thesis):
    from phact.parameters.reference import reference_variables

    gains = Gains(1.0, 2.0, 3.0)
    assert [gains.of(loop) for loop in LOOPS] == [1.0, 2.0, 3.0]
    assert gains.as_dict() == {"position_gain": 1.0, "velocity_gain": 2.0, "force_gain": 3.0}
    ref = reference_variables(thesis)
    assert unit_gain(ref, "position") == pytest.approx(ref.current / ref.position)


def test_verdict_uses_the_stability_tolerance():
    assert verdict([-1.0, -2.0 + 3.0j, -2.0 - 3.0j]) == "stable"
    assert verdict([-1.0, 1e-12 + 5.0j, 1e-12 - 5.0j]) == "marginal"
    assert verdict([-1.0, 1e-3 + 5.0j, 1e-3 - 5.0j]) == "unstable"
    # A pole at the origin no gain moves is left out when asked.
    assert verdict([0.0, -1.0]) == "marginal"
    assert verdict([0.0, -1.0], ignore_origin=1) == "stable"


def test_listed_gains_span_the_critical_gain_and_the_design():
    limit = StabilityLimit(gain=4.0, frequency=2.0, loop="position", stable_from=1.0)
    gains = listed_gains(limit, design=3.0, unit_gain=10.0)
    np.testing.assert_allclose(gains, [0.0, 1.0, 2.0, 3.0, 4.0, 8.0])
    unbounded = StabilityLimit(math.inf, math.inf, "force")
    np.testing.assert_allclose(listed_gains(unbounded, 0.0, 2.0), [0.0, 1.0, 2.0, 4.0, 10.0])


def test_locus_table_is_routh_for_a_third_order_loop():
    # L = 1/(s (s + 1)(s + 2)): K_c = 6 at w = sqrt(2).
    loop = control.tf([1.0], [1.0, 3.0, 2.0, 0.0], inputs="current", outputs="position")
    table = locus_table(loop, design=0.0, unit_gain=1.0)
    assert table.limit.gain == pytest.approx(6.0)
    np.testing.assert_allclose(table.gains, [0.0, 1.5, 3.0, 6.0, 12.0])
    # K = 0 leaves the free integrator at the origin: marginal, as at the crossing.
    assert table.verdicts == ("marginal", "stable", "stable", "marginal", "unstable")
    assert table.marginal == 0 and table.poles.shape == (5, 3)


# ----- frequency responses --------------------------------------------------------------------


def test_response_table_unwraps_the_phase_of_a_sparse_table():
    # A third-order lag: the phase falls continuously towards -270 deg.
    system = control.ss(control.tf([1.0], [1.0, 3.0, 3.0, 1.0]))
    frequency, magnitude, phase = response_table(system, 0.01, 100.0, 3)
    np.testing.assert_allclose(frequency, [0.01, 1.0, 100.0])
    np.testing.assert_allclose(magnitude, np.abs(1.0 / (2j * np.pi * frequency + 1.0) ** 3))
    assert phase[-1] == pytest.approx(-270.0, abs=1.0)
    assert response_units("velocity", "current") == ("(m/s)/A", "(ft/s)/mA")
    assert response_units("position", "external_force") == ("m/N", "ft/lbf")


def test_compare_with_data_is_zero_for_the_model_itself():
    from phact.analysis.linear.frf_data import FrequencyResponseData

    system = control.ss(control.tf([2.0], [1.0, 1.0]))
    frequency = np.geomspace(0.1, 10.0, 6)
    data = FrequencyResponseData(frequency, frequency_response(system, frequency), "model")
    comparison = compare_with_data(system, data)
    assert comparison.rms_relative_difference < 1e-12


# ----- the air spring -------------------------------------------------------------------------


def test_air_spring_curve_and_test_force(thesis):
    pressure = 0.8 * thesis.supply_pressure
    displacement, force = static_force_curve(thesis, 0.0, pressure, thesis.heat_capacity_ratio)
    assert displacement[0] == pytest.approx(-0.98 * thesis.half_stroke)
    # Holding the ram off its equilibrium takes a force along the displacement.
    assert force[0] < 0.0 < force[-1]
    amplitude = sliding_force_amplitude(thesis, 0.0, pressure)
    spring = natural_stiffness(thesis, position=0.0, chamber_pressure=pressure)
    assert 0.05 * thesis.half_stroke * spring <= amplitude <= 0.3 * thesis.half_stroke * spring


# ----- option names ---------------------------------------------------------------------------


def test_options_named_relabels_only_the_fields_it_names():
    with (pytest.raises(ParameterError, match=r"^--pressure = '-5 psi': must be > 0$"),
          options_named({"chamber_pressure": ("--pressure", "-5 psi")})):
        raise ParameterError("chamber_pressure", -34473.8, "must be > 0")
    with (pytest.raises(ParameterError, match=r"^--position = 0.5: beyond"),
          options_named({"position": "--position"})):
        raise ParameterError("position", 0.5, "beyond")
    with (pytest.raises(ParameterError, match=r"^exponent = 2"),
          options_named({"position": "--position"})):
        raise ParameterError("exponent", 2, "too large")
