"""Chapter 6's figures of merit (phact.experiments.chapter6.merit): each checked against the
analysis it must agree with (the linear model of eqs. 4.3-4.5, Figs. 3-14 and 5-7) or a law."""

import math

import numpy as np
import pytest

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.passivity import actuator_port
from phact.elements.damper import DESCRIBING_FUNCTION_FACTOR
from phact.errors import ParameterError
from phact.experiments import chapter3
from phact.experiments.chapter5_catch import catch_open_loop
from phact.experiments.chapter5_dynamics import stand_in_actuator
from phact.experiments.chapter6 import merit
from phact.loads import RigidPayload
from phact.parameters import THESIS_SET, load_parameter_set


@pytest.fixture(scope="module")
def thesis():
    return load_parameter_set(THESIS_SET)


@pytest.fixture(scope="module")
def linear_port(thesis):
    return actuator_port(linearize(thesis, RigidPayload(mass=merit.PAYLOAD)), merit.FORCE_GAIN)


def test_numerical_port_is_the_linear_models_port_on_the_thesis_set(thesis, linear_port):
    # The compiled system linearized by differences and eqs. 4.3-4.5 linearized in closed form
    # are the same equations at the same rest state: Z_p and G agree to the differences'
    # truncation (relative step 1e-6), and the common chamber pressure (unreached) is dropped.
    port = merit.numerical_port(thesis)
    assert port.A.shape == linear_port.A.shape == (4, 4)
    omega = np.logspace(-1, 4, 11)
    for ours, theirs in zip(port.responses(omega), linear_port.responses(omega), strict=True):
        np.testing.assert_allclose(ours, theirs, rtol=1e-4)


def test_max_stable_stiffness_is_where_the_linear_loop_goes_unstable(thesis, linear_port):
    limit = merit.max_stable_stiffness(thesis)
    assert limit.found
    # The linear port closed by K (B = 0): stable 3 % below the limit, unstable 3 % above
    # (the search bisects to 2 %).
    assert np.max(linear_port.loop_poles(0.97 * limit.gain, 0.0).real) < 0.0
    assert np.max(linear_port.loop_poles(1.03 * limit.gain, 0.0).real) > 0.0


def test_equivalent_damper_adds_the_describing_function_damping(thesis):
    # b_eq = 8 c V / (3 pi) at V = 1 ft/s, added to b; the damper itself removed.
    linear = merit.with_equivalent_damper(thesis)
    expected = (thesis.viscous_damping + DESCRIBING_FUNCTION_FACTOR
                * thesis.damper_force_coefficient * merit.DAMPING_VELOCITY)
    assert not linear.damper_installed
    assert linear.viscous_damping == pytest.approx(expected, rel=1e-12)


def test_min_damping_of_the_bare_ram_is_its_viscous_damping_at_high_frequency(thesis):
    # Damper removed, open loop, the spool at null: far above the air spring's corner the
    # port is m s + b + (air spring)/s, so Re Z = b, the set's viscous damping.
    bare = thesis.with_overrides(damper_installed=False)
    stiff = 1e9  # w_n = sqrt(K/M) of about 1.4e4 rad/s
    assert merit.min_damping(bare, merit.OpenLoopLoop(), stiffness=stiff) == pytest.approx(
        bare.viscous_damping, rel=0.02)


def test_limit_cycle_amplitude_is_fig3_14s(thesis):
    # The same run as Fig. 3-14's k_x = 1.3 with the damper (the set's configuration).
    reproduction = chapter3.position_closed_loop(gains=(1.3,))
    printed = next(m.ours for m in reproduction.metrics
                   if m.name == "fig3_14.limit_cycle_amplitude.kx_1.3.damper")
    assert merit.limit_cycle_amplitude(thesis) == pytest.approx(printed, rel=1e-6)


def test_catch_force_spike_is_fig5_7s_first_spike():
    # The open loop's spike over the first 30 ms is Fig. 5-7's first impact.
    summary = catch_open_loop().data.summaries["open loop (zero current)"]
    spike = merit.catch_force_spike(stand_in_actuator(), merit.OpenLoopLoop())
    assert spike == pytest.approx(summary.impact_peaks[0], rel=1e-6)


def test_backdrive_force_open_loop_is_above_the_breakaway_friction(thesis):
    # The sealed ram moves only once the push exceeds its stiction; 0.1 mm more takes the
    # air spring's k x = ~1 N beyond it (518 lbf/ft x 0.1 mm), less than 10 % of stiction.
    force = merit.backdrive_force(thesis)
    assert thesis.stiction < force < 1.1 * thesis.stiction


def test_metric_names_round_trip_and_keep_the_baseline_out_of_thesis():
    metric = merit.merit_metric("zwidth", "max_stable_stiffness", 1.0e4,
                                parameter_set=merit.RIG_SET, source="Sec. 6.2.2",
                                baseline=5.0e3)
    assert metric.name == "rig.ch6.zwidth.max_stable_stiffness"
    assert metric.thesis is None and metric.expected == 5.0e3
    assert metric.unit == "N/m" and metric.ours_in_thesis_unit == pytest.approx(685.2, rel=1e-3)
    parsed = merit.parse_metric_name(metric.name)
    assert (parsed.item, parsed.figure, parsed.rig) == ("zwidth", "max_stable_stiffness", True)
    assert merit.parse_metric_name("fig3_14.overshoot.kx_1.3.damper") is None
    assert merit.metric_name("baseline", "min_damping") == "ch6.baseline.min_damping"


def test_bad_inputs_name_their_field(thesis):
    with pytest.raises(ParameterError, match="force_gain"):
        merit.ImpedanceLoop(force_gain=0.0)
    with pytest.raises(ParameterError, match="stiffness"):
        merit.min_damping(thesis, stiffness=-1.0)
    with pytest.raises(ParameterError, match="key"):
        merit.Recommendation("baseline", "x", "6.2", "y")
    with pytest.raises(ParameterError, match="unit"):
        merit.merit_metric("x", "not_a_figure", 1.0, parameter_set=THESIS_SET, source="s")
    assert math.isfinite(merit.backdrive_force(thesis, merit.ImpedanceLoop()))
