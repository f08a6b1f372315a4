"""Chapter 6, items 2-4: chamber pressure sensors and transient-pressure feedback (6.3.1,
6.4.2-2), the semi-active damper with its two-input law (6.2.3, 6.3.2.2, 6.4.1-4) and the
damper beyond the force sensor (5.5.1, 6.2.3.1, 6.4.1-5)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.source import linear_source
from phact.analysis.linear.state_feedback import observer_gain, place_design
from phact.analysis.testbench.small_signal import rest_poles
from phact.control import (
    FeedbackWithPressureSensors,
    ImpedanceController,
    ImpedanceWithPressureSensors,
    ObserverStateFeedback,
    PositionVelocityForceFeedback,
    SemiActiveImpedance,
)
from phact.control.pressure import measured_pressures, pressure_rates
from phact.control.semi_active import full_open_damper_coefficient, two_input_opening
from phact.control.state_feedback import ObserverWithPressures
from phact.dampers import EnvironmentSideDamper, SemiActiveDamper
from phact.dampers.semi_active import drive_rate
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.loads import RigidPayload
from phact.model import actuator as model
from phact.model.linear import open_loop
from phact.parameters import Payload, load_parameter_set
from phact.parameters.reference import reference_variables
from phact.scenario import load_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

ROOT = Path(__file__).resolve().parents[2]
PAYLOAD_MASS = 4.67  # kg, Table 4-I's 0.32 slug


# ----- item 2: the pressure sensors ------------------------------------------------------

def _sensors(gain=1e-8, corner=1.0, bandwidth=math.inf, noise=0.0, noise_bandwidth=0.0):
    return (gain, corner, bandwidth, noise, noise_bandwidth)


def test_pressure_sensor_is_3_db_down_and_45_degrees_behind_at_its_bandwidth() -> None:
    """A first-order sensor of bandwidth f_p read at f_p: |H| = 1/sqrt(2), phase -45 deg."""
    rates = plain_python(pressure_rates)
    f_p = 50.0
    sensors = _sensors(bandwidth=f_p)
    dt, periods = 1e-5, 12
    steps = int(periods / f_p / dt)
    mean, amplitude = 6.0e5, 1.0e4
    state = [0.0, 0.0, 0.0, mean, mean, 0.0]
    times = np.arange(steps) * dt
    out = np.empty(steps)

    def f(t, s):
        left = mean + amplitude * math.sin(2 * math.pi * f_p * t)
        return np.array([0, 0, 0, *rates(t, left, mean, tuple(s), sensors, 0.0)])

    s = np.array(state)
    for i, t in enumerate(times):  # RK4
        k1 = f(t, s)
        k2 = f(t + dt / 2, s + dt / 2 * k1)
        k3 = f(t + dt / 2, s + dt / 2 * k2)
        k4 = f(t + dt, s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i] = s[3]
    last = times >= (periods - 4) / f_p  # after the start's transient (e^-2pi per period)
    t, y = times[last] + dt, out[last] - mean
    design = np.column_stack([np.sin(2 * math.pi * f_p * t), np.cos(2 * math.pi * f_p * t)])
    a, b = np.linalg.lstsq(design, y, rcond=None)[0]
    assert math.hypot(a, b) / amplitude == pytest.approx(1 / math.sqrt(2), rel=2e-3)
    assert math.degrees(math.atan2(b, a)) == pytest.approx(-45.0, abs=0.2)


def test_pressure_noise_has_its_rms_on_two_independent_streams() -> None:
    """Each ideal sensor reads P plus noise of the RMS asked (linear interpolation of samples
    scaled by sqrt(3/2), signal_path's construction), the left and right streams uncorrelated."""
    read = plain_python(measured_pressures)
    rms = convert(0.05, "psi", "Pa")
    sensors = _sensors(noise=rms, noise_bandwidth=500.0)
    t = np.random.default_rng(1).uniform(0.0, 20.0, 20000)
    pairs = np.array([read(ti, 0.0, 0.0, (), sensors, 7.0) for ti in t])
    assert np.sqrt(np.mean(pairs[:, 0] ** 2)) == pytest.approx(rms, rel=0.04)
    assert np.sqrt(np.mean(pairs[:, 1] ** 2)) == pytest.approx(rms, rel=0.04)
    assert abs(np.corrcoef(pairs[:, 0], pairs[:, 1])[0, 1]) < 0.03


def _position_loop_poles(actuator, kx, kp, corner):
    """The thesis linear model (eqs. 4.3-4.5, spool lag) under I = -K_aK_x x - K_aK_p (dP - w),
    w' = w_c (dP - w): the augmented state [x, v, dP, z, w]."""
    lp = linearize(actuator, Payload(mass=PAYLOAD_MASS, damping=0.0))
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    A, B = plant.A, plant.B[:, [0]]
    wc = 2 * math.pi * corner
    K = np.zeros((1, 4))
    K[0, 0], K[0, 2] = kx, kp
    top = np.hstack([A - B @ K, B * kp])
    bottom = np.zeros((1, 5))
    bottom[0, 2], bottom[0, 4] = wc, -wc
    return np.linalg.eigvals(np.vstack([top, bottom]))


def _dominant_damping_ratio(poles) -> float:
    pair = min((p for p in poles if p.imag > 1e-3), key=abs)
    return -pair.real / abs(pair)


@pytest.mark.parametrize(("k_p", "zeta"), [(0.0, 0.068), (0.3, 0.140), (1.0, 0.326)])
def test_transient_pressure_feedback_damps_fig_3_14s_loop_as_the_linear_model_says(
        thesis, k_p, zeta) -> None:
    """Fig. 3-14's position loop (k_x = 1.3) is lightly damped, zeta = 0.068 on eqs. 4.3-4.5;
    the high-passed load pressure fed back (corner 1 Hz, k_p = K_aK_p P*/I*) damps it: zeta
    0.14 at k_p = 0.3 and 0.33 at k_p = 1 on the augmented linear model, and the compiled
    system's Jacobian at rest has the same poles (sign and kernel checked together)."""
    actuator = thesis.without_friction()
    ref = reference_variables(actuator)
    kx = 1.3 * ref.current / ref.position
    kp = k_p * ref.current / (ref.force / actuator.piston_area)
    linear = _position_loop_poles(actuator, kx, kp, 1.0)
    assert _dominant_damping_ratio(linear) == pytest.approx(zeta, abs=1e-3)
    controller = PositionVelocityForceFeedback(Step(0.0), kx, pressure_feedback_gain=kp,
                                               pressure_feedback_corner=1.0)
    assert isinstance(controller, FeedbackWithPressureSensors) == (k_p > 0)
    rest = 0.8 * actuator.supply_pressure
    numerical = rest_poles(Simulation(actuator, RigidPayload(mass=PAYLOAD_MASS), controller,
                                      InitialState(pressure_left=rest, pressure_right=rest)))
    for pole in linear:
        if k_p == 0.0 and pole.real == pytest.approx(-2 * math.pi):
            continue  # no filter state without the feedback
        assert np.min(np.abs(numerical - pole)) < 1e-4 * abs(pole) + 1e-6


def test_pressure_options_choose_the_variant_and_start_the_sensors_settled(thesis) -> None:
    controller = ImpedanceController(Step(0.0), 1000.0, 1e-4, pressure_feedback_gain=1e-8,
                                     pressure_sensor_bandwidth=500.0)
    assert isinstance(controller, ImpedanceWithPressureSensors)
    assert dataclasses.replace(controller, pressure_feedback_gain=0.0).__class__ is \
        ImpedanceController
    initial = InitialState(pressure_left=7.0e5, pressure_right=5.0e5)
    simulation = Simulation(thesis, RigidPayload(mass=PAYLOAD_MASS), controller, initial)
    own = simulation.state_vector()[model.N_STATES:]
    np.testing.assert_array_equal(own, [0.0, 0.0, 0.0, 7.0e5, 5.0e5, 2.0e5])
    assert simulation.output_names()[-3:] == (
        "measured_pressure_left", "measured_pressure_right", "pressure_baseline")


@pytest.mark.parametrize(("options", "field"), [
    ({"pressure_feedback_gain": -1e-8}, "control.pressure_feedback_gain"),
    ({"pressure_feedback_gain": 1e-8, "pressure_noise": 100.0},
     "control.pressure_noise_bandwidth"),
    ({"pressure_feedback_gain": 1e-8, "pressure_sensor_bandwidth": 0.0},
     "control.pressure_sensor_bandwidth"),
    ({"pressure_feedback_gain": 1e-8, "pressure_feedback_corner": -1.0},
     "control.pressure_feedback_corner"),
])
def test_bad_pressure_options_name_the_field(options, field) -> None:
    with pytest.raises(ParameterError) as caught:
        ImpedanceController(Step(0.0), 1000.0, 1e-4, **options)
    assert caught.value.field == field


def test_observer_with_the_pressures_places_its_poles_and_settles_as_designed() -> None:
    """With the load pressure measured too, L is 4 x 2 and eig(A - L C) is where asked; on the
    non-linear model (friction off, the ram 1 mm off) the position follows the linear plant +
    observer loop within 2 % of the offset and settles (the slowest pole, -15 rad/s)."""
    lp = linear_source("thesis1983").parameters
    poles = [-15.0, -25.0 + 25.0j, -25.0 - 25.0j, -300.0]
    design = place_design(lp, poles)
    wanted = [-60.0, -100.0 + 100.0j, -100.0 - 100.0j, -1200.0]
    L = observer_gain(design, wanted, measure_pressure=True)
    C = np.zeros((2, 4))
    C[0, 0] = C[1, 2] = 1.0
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(design.A - L @ C)),
                               np.sort_complex(wanted), rtol=1e-6)
    controller = ObserverStateFeedback.from_design(Step(0.0), design, L)
    assert isinstance(controller, ObserverWithPressures)
    params = load_parameter_set("thesis1983").without_friction()
    offset = 1e-3
    simulation = Simulation(params, RigidPayload(mass=lp.payload_mass, damping=lp.payload_damping),
                            controller, InitialState.at_null(params, position=offset))
    result = simulation.run(0.6)
    t, x = np.asarray(result.time), np.asarray(result["position"])
    A, B, K = design.A, design.B, design.gain[None, :]
    loop = np.block([[A, -B @ K], [L @ C, A - B @ K - L @ C]])
    start = np.array([offset, 0, 0, 0, 0, 0, 0, 0], float)
    linear = np.array([(expm(loop * ti) @ start)[0] for ti in t[::20]])
    assert np.max(np.abs(x[::20] - linear)) < 0.02 * offset
    assert abs(x[-1]) < 0.01 * offset


# ----- items 3 and 4: the damper's opening and side ---------------------------------------

def _moving(actuator, controller, velocity):
    """rhs at the centre, equal chamber pressures, the ram sliding at ``velocity`` m/s."""
    rest = 0.8 * actuator.supply_pressure
    simulation = Simulation(actuator, RigidPayload(mass=PAYLOAD_MASS), controller,
                            InitialState(pressure_left=rest, pressure_right=rest,
                                         velocity=velocity))
    y, p = simulation.state_vector(), simulation.parameter_vector()
    modes = simulation.mode_vector()
    dy = np.empty_like(y)
    _, _, sensor_force, _ = simulation.kernels.rhs(0.0, y, modes, p, dy)
    return dy[model.VELOCITY], sensor_force, simulation.moving_mass()


def test_the_dampers_force_at_half_opening_is_four_times_full_open(frictionless) -> None:
    """Eq. 5.6: c goes as 1/a_d^2, so held at a_d = 0.5 the damper pushes 4 c_1 v^2 against a
    ram at v, 3 c_1 v^2 more than full open (the ram's deceleration says so)."""
    v = 0.3
    c1 = full_open_damper_coefficient(frictionless)
    law = ImpedanceController(Step(0.0), 0.0, 1e-12)  # no current to speak of
    full, _, mass = _moving(frictionless, law, v)
    half = frictionless.with_parts(damper=SemiActiveDamper(min_opening=0.5, max_opening=0.5,
                                                           environment_side=0.0))
    held, _, _ = _moving(half, law, v)
    assert (full - held) * mass == pytest.approx(3.0 * c1 * v * v, rel=1e-9)


def test_beyond_the_sensor_the_damper_leaves_the_motion_and_adds_its_force_to_the_reading(
        frictionless) -> None:
    """The damper beyond the force sensor: the ram moves as before, and the sensor reads the
    force into damper and payload, c |v| v more (Sec. 5.5.1's third way)."""
    v = 0.3
    law = ImpedanceController(Step(0.0), 0.0, 1e-12)
    inside_rate, inside_force, _ = _moving(frictionless, law, v)
    beyond = frictionless.with_parts(damper=EnvironmentSideDamper())
    beyond_rate, beyond_force, _ = _moving(beyond, law, v)
    assert beyond_rate == pytest.approx(inside_rate, rel=1e-12)
    c = frictionless.damper_force_coefficient
    assert beyond_force - inside_force == pytest.approx(c * v * v, rel=1e-9)


def test_the_orifice_drive_lags_within_its_travel_and_rate() -> None:
    rate = plain_python(drive_rate)
    drive = (20.0, 0.05, 0.8, 5.0, 1.0)  # f, a_min, a_max, r_max, side
    # The lag: 2 pi f (a_cmd - a_d), within the rate limit.
    assert rate(0.52, 1.0, (0.5,), drive)[0] == pytest.approx(2 * math.pi * 20.0 * 0.02)
    assert rate(0.7, 1.0, (0.5,), drive)[0] == 5.0
    # The travel: a command past a_max (or below a_min) aims at the end.
    assert rate(1.0, 1.0, (0.8,), drive)[0] == 0.0
    assert rate(0.0, 1.0, (0.05,), drive)[0] == 0.0
    # No command (negative): the set's opening, within the travel (1.0 -> 0.8).
    assert rate(-1.0, 1.0, (0.79,), drive)[0] == pytest.approx(2 * math.pi * 20.0 * 0.01)


@pytest.mark.parametrize("v", [0.01, 0.1, 0.5])
def test_the_two_input_law_opens_the_orifice_to_render_its_damping(v) -> None:
    """a_cmd = sqrt(c_1 |v| / K_v): eq. 5.6 at that opening gives exactly K_v |v|."""
    c1, damping = 130.5, 300.0
    opening = plain_python(two_input_opening)(
        0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, (), (1000.0, damping, 1e-4, c1, 0.0))
    assert c1 / opening**2 * v * v == pytest.approx(damping * v, rel=1e-12)
    full = plain_python(two_input_opening)(
        0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, (), (1000.0, 0.0, 1e-4, c1, 0.0))
    assert full == 1.0


def test_the_two_input_law_needs_a_fitted_damper(thesis) -> None:
    """Without the damper (c_1 = 0) the orifice renders nothing: the law refuses, naming c_1."""
    bare = thesis.with_overrides(damper_installed=False).with_parts(damper=SemiActiveDamper())
    with pytest.raises(ParameterError) as caught:
        SemiActiveImpedance.for_actuator(Step(0.0), bare, 1000.0, 300.0, 1e-4)
    assert caught.value.field == "control.damper_coefficient"


@pytest.mark.parametrize(("options", "field"), [
    ({"min_opening": 0.0}, "damper.min_opening"),
    ({"min_opening": 0.5, "max_opening": 0.4}, "damper.max_opening"),
    ({"bandwidth": math.inf}, "damper.bandwidth"),
    ({"rate_limit": 0.0}, "damper.rate_limit"),
    ({"environment_side": 0.5}, "damper.environment_side"),
])
def test_bad_drives_name_the_field(options, field) -> None:
    with pytest.raises(ParameterError) as caught:
        SemiActiveDamper(**options)
    assert caught.value.field == field


def test_the_example_holds_a_pushed_payload_at_force_over_stiffness() -> None:
    """examples/semi_active_damper.toml: 10 lbf on a 300 lbf/ft spring rendered by the valve
    settles where the force loop's current balances, K_x x = F - I/K_aK_F (the leak across the
    piston needs the current I to hold the load pressure: 0.5 lbf of force error, so 0.42 in
    rather than F/K_x = 0.40 in), the orifice within its drive's travel."""
    scenario = load_scenario(ROOT / "examples" / "semi_active_damper.toml")
    assert isinstance(scenario.simulation.actuator.damper, SemiActiveDamper)
    assert isinstance(scenario.simulation.controller, SemiActiveImpedance)
    result = scenario.run()
    x = np.asarray(result["position"])
    law = scenario.simulation.controller
    push = convert(10.0, "lbf", "N")
    held = (push - float(result["current"][-1]) / law.force_gain) / law.stiffness
    assert x[-1] == pytest.approx(held, rel=0.005)
    assert x[-1] == pytest.approx(convert(10.0 / 300.0, "ft", "m"), rel=0.06)
    opening = np.asarray(result["damper_opening"])
    drive = scenario.simulation.actuator.damper
    assert opening.min() >= drive.min_opening - 1e-9
    assert opening.max() <= drive.max_opening + 1e-9
    # It moved: closed to its least opening at rest, opened in the push.
    assert opening.min() == pytest.approx(drive.min_opening, abs=1e-6)
    assert opening.max() > 2.0 * drive.min_opening


# ----- the reproductions ------------------------------------------------------------------

@pytest.fixture(scope="module")
def measured():
    from phact.experiments.chapter6 import damper_outside, pressure_feedback, semi_active_damper
    return {r.key: {m.name: m for m in r.metrics} for r in (
        pressure_feedback.pressure_feedback(), semi_active_damper.semi_active_damper(),
        damper_outside.damper_outside())}


@pytest.mark.slow
def test_each_item_reports_on_both_sets_with_the_unchanged_actuator_as_expected(measured):
    from phact.experiments.chapter6 import RECOMMENDATIONS, merit
    keys = [r.key for r in RECOMMENDATIONS]
    assert {"pressure_feedback", "semi_active_damper", "damper_outside"} <= set(keys)
    for metrics in measured.values():
        for name, metric in metrics.items():
            parsed = merit.parse_metric_name(name)
            assert parsed is not None and parsed.rig == (metric.parameter_set == merit.RIG_SET)
            assert metric.thesis is None  # no number the thesis prints


@pytest.mark.slow
def test_the_thesis_expectations_hold_where_it_states_them(measured):
    """6.3.1: transient-pressure feedback "increasing closed-loop stability"; 5.5.1: the damper
    beyond the sensor allows "very high pneumatic stiffness with improved stability,
    especially as the damper flow area is reduced", while "backdrivability ... will
    correspondingly suffer" (the port's least damping rises by the damper's b_eq, no less);
    and the driven orifice takes current off the servovalve for the same K and B asked."""
    pressure = measured["ch6_pressure_feedback"]
    for prefix in ("", "rig."):
        m = pressure[f"{prefix}ch6.pressure_feedback.max_stable_stiffness"]
        assert m.ours > 1.1 * m.expected
    ratio = pressure["ch6.pressure_feedback.position_loop_damping_ratio"]
    assert ratio.expected == pytest.approx(0.068, abs=1e-3)
    assert ratio.ours == pytest.approx(0.140, abs=1e-3)
    outside = measured["ch6_damper_outside"]
    for prefix in ("", "rig."):
        # The square law has no slope at rest: as the baseline measures it, nothing changes.
        rest = outside[f"{prefix}ch6.damper_outside.max_stable_stiffness"]
        assert rest.ours == pytest.approx(rest.expected, rel=1e-9)
        full = outside[f"{prefix}ch6.damper_outside.max_stable_stiffness.equivalent_damper"]
        narrow = outside[
            f"{prefix}ch6.damper_outside.max_stable_stiffness.equivalent_damper_20pct"]
        assert full.ours > full.expected
        assert narrow.ours > 2.0 * narrow.expected
        assert narrow.ours > 5.0 * full.ours
        damping = outside[f"{prefix}ch6.damper_outside.min_damping"]
        assert damping.ours > damping.expected
    semi = measured["ch6_semi_active_damper"]
    for prefix in ("", "rig."):
        for figure in ("peak_current", "peak_spool_position", "peak_piston_force"):
            m = semi[f"{prefix}ch6.semi_active_damper.{figure}"]
            assert m.ours < 0.9 * m.expected


def test_the_linear_commands_refuse_a_scenario_with_pressure_feedback() -> None:
    """Eq. B.1's loops have no pressure term: `phact linearize` of such a scenario is refused,
    naming what to do, rather than analysing another loop."""
    with pytest.raises(ParameterError) as caught:
        linear_source(str(ROOT / "examples" / "transient_pressure_feedback.toml"))
    assert "pressure_feedback_gain" in str(caught.value)
