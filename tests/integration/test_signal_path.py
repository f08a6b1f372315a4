"""The rig's signal path (Sections 2.5, 6.3): differentiator, load-cell noise and filter,
amplifier."""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
import tomllib

import numpy as np
import pytest
from numba import njit
from scipy.signal import find_peaks, welch

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.simulation_stability import predicted_instability
from phact.analysis.linear.source import linear_source
from phact.components import kinds, public_kinds
from phact.control import (
    FeedbackWithSignalPath,
    ImpedanceController,
    ImpedanceWithSignalPath,
    PositionVelocityForceFeedback,
)
from phact.control.signal_path import force_noise
from phact.engine import RK4, Recording
from phact.errors import ParameterError, ScenarioError
from phact.loads import Immobilized
from phact.model.linear import closed_loop
from phact.parameters import ActuatorParameters, load_payload, reference_variables
from phact.scenario import parse_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.system import OUTPUT_NAMES

TWO_PI = 2.0 * math.pi


@pytest.fixture(scope="module")
def no_damper(thesis: ActuatorParameters) -> ActuatorParameters:
    """The rig of Figs. 4-8/4-9 (damper removed) without Coulomb friction, as the linear
    model assumes (Section 4.2, assumption 2)."""
    return thesis.with_overrides(damper_installed=False).without_friction()


def _feedback(thesis: ActuatorParameters, **options: float) -> PositionVelocityForceFeedback:
    ref = reference_variables(thesis)
    return PositionVelocityForceFeedback.from_dimensionless(
        Step(0.1 * ref.position, 0.01), 1.7, kv=0.5, kf=0.5, reference=ref, **options
    )


def _run(actuator, load, controller, duration=0.5, step=None, interval=1e-3):
    simulation = Simulation(actuator, load, controller, InitialState.at_null(actuator))
    return simulation.run(duration, RK4(step), Recording(interval=interval))


def _fingerprint(result) -> str:
    data = np.stack([np.asarray(result[name], dtype=float) for name in OUTPUT_NAMES])
    return hashlib.sha256(data.tobytes()).hexdigest()


# --- defaults: today's results, bit for bit ----------------------------------------------------

# sha256 of the 11 base channels of each run below, recorded with the code before the signal
# path existed (commit 6f3c041), RK4 at the default step, recorded every 1 ms for 0.5 s.
BEFORE = {
    "feedback": "3042b5c520aa08be086093e9125f9b72bcabc243727c31987df9522d189a0b8f",
    "impedance": "e02499052b421bd4a26ec8121f7e1b857199306973407f284d52109ff9a33822",
}


def _impedance(thesis: ActuatorParameters, **options: float) -> ImpedanceController:
    ref = reference_variables(thesis)
    return ImpedanceController.from_dimensionless(
        Step(0.1 * ref.position, 0.01), 2.0, 1.0, 0.5, reference=ref, **options
    )


@pytest.mark.parametrize("build", [_feedback, _impedance], ids=["feedback", "impedance"])
def test_every_option_at_its_default_is_todays_controller_bit_for_bit(thesis, payload, build):
    """Defaults leave the law as it was: same class, kernels, parameters, step and output."""
    controller = build(thesis)
    assert type(controller) in (PositionVelocityForceFeedback, ImpedanceController)
    assert controller.N_STATES == 0 and controller.fastest_rate() is None
    explicit = build(thesis, velocity_filter=math.inf, force_filter=math.inf, force_noise=0.0,
                     amplifier_bandwidth=math.inf, current_limit=math.inf)
    assert type(explicit) is type(controller) and explicit == controller
    simulation = Simulation(thesis, payload, controller, InitialState.at_null(thesis))
    assert simulation.default_step() == float.fromhex("0x1.548676224b558p-10")  # as before
    assert simulation.output_names() == OUTPUT_NAMES
    result = _run(thesis, payload, controller)
    assert _fingerprint(result) == BEFORE[build.__name__.lstrip("_")]


def test_the_variant_with_every_element_ideal_computes_the_law_exactly(thesis, payload):
    """The signal path's kernels, all elements packed ideal, give the law's trajectory."""
    law = _feedback(thesis)
    variant = object.__new__(FeedbackWithSignalPath)  # past the constructor's choice
    variant.__init__(**{f.name: getattr(law, f.name) for f in dataclasses.fields(law)})
    inf = math.inf
    assert np.array_equal(variant.parameters()[3:], [inf, inf, 0.0, 0.0, 0.0, inf, inf])
    old, new = _run(thesis, payload, law), _run(thesis, payload, variant)
    for name in OUTPUT_NAMES:
        assert np.array_equal(old[name], new[name]), name
    assert not np.any(new["measured_velocity"]) and not np.any(new["amplifier_current"])


# --- the options: construction, validation, scenario files ------------------------------------

def test_an_option_makes_the_variant_and_replace_goes_back(thesis):
    sensed = _feedback(thesis, velocity_filter=20.0)
    assert type(sensed) is FeedbackWithSignalPath
    assert isinstance(sensed, PositionVelocityForceFeedback)
    assert sensed.STATE_NAMES == ("measured_velocity", "measured_force", "amplifier_current")
    assert sensed.fastest_rate() == pytest.approx(TWO_PI * 20.0)
    back = dataclasses.replace(sensed, velocity_filter=math.inf)
    assert type(back) is PositionVelocityForceFeedback and back == _feedback(thesis)
    assert pickle.loads(pickle.dumps(sensed)) == sensed
    assert type(dataclasses.replace(_impedance(thesis), current_limit=0.02)) is (
        ImpedanceWithSignalPath
    )
    # The variants have kind codes of their own but are no kinds a scenario names.
    assert "feedback+signal_path" in kinds("control")
    assert "feedback+signal_path" not in public_kinds("control")


@pytest.mark.parametrize(("option", "value"), [
    ("velocity_filter", -5.0), ("velocity_filter", 0.0), ("force_filter", -1.0),
    ("amplifier_bandwidth", -200.0), ("force_noise", -0.1), ("force_noise_bandwidth", -10.0),
    ("current_limit", 0.0), ("current_limit", -0.01), ("noise_seed", 1.5),
    ("noise_seed", -1.0), ("velocity_filter", math.nan),
])
def test_an_impossible_option_is_a_parameter_error_naming_it(thesis, option, value):
    with pytest.raises(ParameterError) as caught:
        _feedback(thesis, **{option: value})
    assert caught.value.field == f"control.{option}"
    with pytest.raises(ParameterError) as caught:
        _impedance(thesis, **{option: value})
    assert caught.value.field == f"control.{option}"


def test_noise_needs_its_bandwidth(thesis):
    with pytest.raises(ParameterError) as caught:
        _feedback(thesis, force_noise=0.5)
    assert caught.value.field == "control.force_noise_bandwidth"
    assert "force_noise" in caught.value.allowed


SCENARIO = """
duration = "0.1 s"
[actuator]
parameters = "thesis1983"
[load]
kind = "mass"
mass = "thesis"
[control]
kind = "feedback"
command = "0.5 in"
kx = 1.7
kv = 0.5
{extra}
"""


def _parsed(extra: str, kind: str = "feedback"):
    text = SCENARIO.format(extra=extra).replace('"feedback"', f'"{kind}"')
    return parse_scenario(tomllib.loads(text)).simulation.controller


def test_scenario_keys_with_units():
    extra = ('velocity_filter = "20 Hz"\nforce_noise = "0.2 lbf"\n'
             'force_noise_bandwidth = "0.5 kHz"\nnoise_seed = 7\n'
             'amplifier_bandwidth = "200 Hz"\ncurrent_limit = "20 mA"')
    controller = _parsed(extra)
    assert type(controller) is FeedbackWithSignalPath
    assert controller.velocity_filter == pytest.approx(20.0)
    assert controller.force_noise == pytest.approx(0.2 * 4.4482216152605)
    assert controller.force_noise_bandwidth == pytest.approx(500.0)
    assert controller.noise_seed == 7.0
    assert controller.amplifier_bandwidth == pytest.approx(200.0)
    assert controller.current_limit == pytest.approx(0.020)
    assert type(_parsed("")) is PositionVelocityForceFeedback
    with pytest.raises(ScenarioError) as caught:
        _parsed('amplifier_bandwidth = "-3 Hz"')
    assert caught.value.field == "control.amplifier_bandwidth"
    with pytest.raises(ScenarioError) as caught:
        _parsed("noise_seed = 2.5")
    assert caught.value.field == "control.noise_seed"
    with pytest.raises(ScenarioError) as caught:
        _parsed("", kind="feedback+signal_path")
    assert caught.value.field == "control.kind"


# --- the differentiator ------------------------------------------------------------------------

def test_the_differentiator_follows_a_ramp_with_its_time_constant(thesis):
    """x = a t: v_m(t) = a (1 - exp(-t/tau)), tau = 1/(2 pi f_d) (s/(tau s + 1) on x)."""
    f_d, ramp = 8.0, 0.05  # Hz, m/s
    controller = _feedback(thesis, velocity_filter=f_d)
    parameters = controller.kernel_parameters()
    tau = 1.0 / (TWO_PI * f_d)
    h = tau / 200.0

    def rate(t, state):
        rates = FeedbackWithSignalPath.derivatives(
            t, 0.0, ramp * t, ramp, 0.0, 6e5, 6e5, (state, 0.0, 0.0), parameters
        )
        return rates[0]

    measured, t = 0.0, 0.0
    for _ in range(1000):  # 5 tau of RK4 on the compiled rate
        k1 = rate(t, measured)
        k2 = rate(t + h / 2, measured + h / 2 * k1)
        k3 = rate(t + h / 2, measured + h / 2 * k2)
        k4 = rate(t + h, measured + h * k3)
        measured += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        t += h
    assert measured == pytest.approx(ramp * (1.0 - math.exp(-t / tau)), rel=1e-6)


def test_the_law_sees_the_filtered_velocity_in_a_run(no_damper, payload):
    """In a run, the recorded v_m is the first-order filter of the recorded v, and the current
    is eq. B.1 on v_m (the position loop unchanged)."""
    f_d = 10.0
    ref = reference_variables(no_damper)
    controller = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.05 * ref.position, 0.01), 1.7, 0.5, reference=ref, velocity_filter=f_d
    )
    result = _run(no_damper, payload, controller, 0.6, interval=2e-4)
    law = (controller.position_gain * (result["command"] - result["position"])
           - controller.velocity_gain * result["measured_velocity"])
    scale = np.max(np.abs(result["current"]))
    assert np.max(np.abs(result["current"] - law)) <= 1e-12 * scale
    # dv_m/dt = 2 pi f_d (v - v_m), checked by the trapezoid rule between samples.
    t, v, vm = result.time, result["velocity"], result["measured_velocity"]
    predicted = vm[:-1] + np.diff(t) * TWO_PI * f_d * 0.5 * ((v - vm)[:-1] + (v - vm)[1:])
    assert np.max(np.abs(predicted - vm[1:])) <= 1e-3 * np.max(np.abs(vm))
    assert np.max(np.abs(vm)) > 0.2 * np.max(np.abs(v))  # it moved


# --- the amplifier -----------------------------------------------------------------------------

def _held_step(thesis, **options):
    """A locked ram and a position step: the law asks for a constant current at once."""
    ref = reference_variables(thesis)
    controller = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.2 * ref.position, 0.0), 1.0, reference=ref, **options
    )
    return controller, 0.2 * ref.current  # I_d = K_aK_x (x_set - 0) = 0.2 I*


def test_the_amplifier_answers_a_step_with_its_first_order_lag(thesis):
    """I(t) = I_inf (1 - exp(-2 pi f_a t)) after a step of the demanded current."""
    f_a = 40.0
    controller, demand = _held_step(thesis, amplifier_bandwidth=f_a)
    result = _run(thesis, Immobilized(), controller, 0.1, interval=1e-4)
    expected = demand * (1.0 - np.exp(-TWO_PI * f_a * result.time))
    # RK4 at the default step, h 2 pi f_a = 0.2 or less: the local error (0.2)^5/120 of each
    # step's decay adds up to ~3e-6 of I_inf.
    assert np.max(np.abs(result["current"] - expected)) <= 1e-5 * demand
    assert result["current"][-1] == pytest.approx(demand, rel=1e-9)


def test_saturation_holds_the_current_within_its_limit_exactly(thesis, payload):
    limit = 0.004  # A: the 0.3 x* step at k_x = 1.7 asks for 0.51 I* = 5.1 mA at once
    ref = reference_variables(thesis)
    for options in ({"current_limit": limit}, {"current_limit": limit,
                                                "amplifier_bandwidth": 100.0}):
        controller = PositionVelocityForceFeedback.from_dimensionless(
            Step(0.3 * ref.position, 0.01), 1.7, 0.5, reference=ref, **options
        )
        result = _run(thesis, payload, controller, 0.5, interval=2e-4)
        current = np.abs(result["current"])
        assert np.max(current) <= limit
        # It did saturate: held at the limit itself, or (behind the lag, which approaches
        # its clipped input exponentially) within 1 % of it.
        held = current == limit if len(options) == 1 else current > 0.99 * limit
        assert np.count_nonzero(held) > 50
        assert np.max(np.abs(result["amplifier_current"])) <= limit


# --- the force noise ---------------------------------------------------------------------------

@njit(cache=False)
def _noise_samples(times, rms, bandwidth, seed):
    out = np.empty(times.size)
    for i in range(times.size):
        out[i] = force_noise(times[i], rms, bandwidth, seed)
    return out


def _noise(rms, bandwidth, seed, times):
    return _noise_samples(times, rms, bandwidth, float(seed))


def test_the_force_noise_has_its_rms_and_bandwidth(thesis):
    """Over 60 000 noise samples the RMS is n_rms within 5 % (its sampling error is ~0.5 %),
    and the spectrum is (n_rms^2/B) sinc^4(f/3B) one-sided, whose equivalent bandwidth is B.

    Seen: RMS 0.9945 n_rms; the spectrum's ratio to that, averaged over the 204 Welch bins
    below B, 0.984 (seeds 0-5: 0.984 to 1.004, each +-0.005)."""
    rms, bandwidth = 0.9, 200.0  # N, Hz
    rate = 20.0 * bandwidth
    times = np.arange(0.0, 100.0, 1.0 / rate)
    noise = _noise(rms, bandwidth, 3, times)
    assert np.sqrt(np.mean(noise**2)) == pytest.approx(rms, rel=0.05)
    assert abs(np.mean(noise)) < 0.01 * rms
    frequency, density = welch(noise, fs=rate, nperseg=4096, detrend=False)
    band = (frequency > 0) & (frequency < bandwidth)
    theory = rms**2 / bandwidth * np.sinc(frequency[band] / (3.0 * bandwidth)) ** 4
    assert np.mean(density[band] / theory) == pytest.approx(1.0, abs=0.04)
    assert np.max(np.abs(noise)) < 6.0 * rms
    # Another seed, another sequence; the same seed, the same one.
    assert not np.array_equal(noise[:1000], _noise(rms, bandwidth, 4, times[:1000]))
    assert np.array_equal(noise[:1000], _noise(rms, bandwidth, 3, times[:1000]))


def test_the_same_seed_gives_the_same_run_alone_and_in_a_batch(thesis, payload):
    noisy = {"force_noise": 2.0, "force_noise_bandwidth": 100.0}
    a, b = (Simulation(thesis, payload, _feedback(thesis, noise_seed=s, **noisy),
                       InitialState.at_null(thesis)) for s in (11, 12))
    alone = a.run(0.3, RK4(), Recording(interval=1e-3))
    batch = run_batch([a, b, a], 0.3, RK4(), recording=Recording(interval=1e-3))
    for name in alone.channels:
        assert np.array_equal(alone[name], batch[0][name]), name
        assert np.array_equal(alone[name], batch[2][name]), name
    assert not np.array_equal(alone["current"], batch[1]["current"])


def test_the_law_sees_the_noise_that_the_kernel_gives(thesis, payload):
    """current - eq. B.1 on the true F_td is -K_aK_F n(t), with n the noise function."""
    rms, bandwidth, seed = 2.0, 100.0, 5
    controller = _feedback(thesis, force_noise=rms, force_noise_bandwidth=bandwidth,
                           noise_seed=seed)
    result = _run(thesis, payload, controller, 0.5, interval=1e-3)
    law = (controller.position_gain * (result["command"] - result["position"])
           - controller.velocity_gain * result["velocity"]
           - controller.force_gain * result["sensor_force"])
    seen = -(result["current"] - law) / controller.force_gain
    expected = _noise(rms, bandwidth, seed, result.time)
    assert np.max(np.abs(seen - expected)) <= 1e-9 * np.max(np.abs(result["sensor_force"]))
    assert np.max(np.abs(expected)) > rms


def test_the_load_cell_filter_smooths_the_noise_the_law_sees(thesis, payload):
    """With the conditioning low-pass F_m' = 2 pi f_f (F_td + n - F_m) the law sees F_m."""
    controller = _feedback(thesis, force_noise=2.0, force_noise_bandwidth=100.0,
                           force_filter=30.0)
    result = _run(thesis, payload, controller, 0.5, interval=1e-3)
    law = (controller.position_gain * (result["command"] - result["position"])
           - controller.velocity_gain * result["velocity"]
           - controller.force_gain * result["measured_force"])
    assert np.max(np.abs(result["current"] - law)) <= 1e-12 * np.max(np.abs(result["current"]))


# --- the physics: a slow differentiator takes the damping away ---------------------------------

def _oscillation(actuator, payload, controller, command):
    """(frequency Hz, amplitude ratio per cycle) of the ringing after a small position step,
    cycles 2 to 5 (as in tests/integration/test_feedback_controller.py)."""
    result = Simulation(actuator, payload, controller, InitialState.at_null(actuator)).run(
        1.5, RK4(), Recording(interval=1e-3)
    )
    error = result["position"] - command
    peaks, _ = find_peaks(error)
    first, last = peaks[2], peaks[5]
    frequency = 3.0 / (result.time[last] - result.time[first])
    return frequency, (error[last] / error[first]) ** (1.0 / 3.0)


def _linear(lp, controller):
    poles = closed_loop(lp, *controller.loop_gains, **controller.linear_signal_path).poles()
    dominant = max(poles, key=lambda pole: pole.real)
    return abs(dominant.imag) / TWO_PI, math.exp(TWO_PI * dominant.real / abs(dominant.imag))


F_D = 3.0
"""A differentiator's cut-off (Hz) well below the loop's 6 Hz ringing."""


def test_a_slow_differentiator_destabilizes_the_velocity_loop_as_the_linear_model_says(
    no_damper, payload
):
    """k_x = 1.7, k_v = 0.5 rings down 0.86 per cycle with ideal velocity (Fig. 4-9); a
    differentiator filtered at f_d = 10 Hz or 3 Hz lags the velocity signal (31 and 64
    degrees at 6 Hz) until its feedback feeds the ringing instead of damping it: the same loop
    rings up, worse than with no velocity feedback at all (0.91 per cycle). The linear model
    with the filter's state (closed_loop(..., velocity_filter=f_d)) predicts each, and the
    simulation follows it as closely as it does for ideal velocity.

    Seen: ideal 6.237 Hz, 0.859 per cycle (linear 6.234, 0.857); 10 Hz: 6.098, 1.121 (6.096,
    1.124); 3 Hz: 5.792, 1.154 (5.799, 1.158)."""
    ref = reference_variables(no_damper)
    lp = linearize(no_damper, load_payload("thesis1983"))
    command = 0.01 * ref.position
    ratios = {}
    for f_d in (math.inf, 10.0, F_D):
        controller = PositionVelocityForceFeedback.from_dimensionless(
            Step(command, 0.01), 1.7, 0.5, reference=ref, velocity_filter=f_d
        )
        frequency, ratio = _oscillation(no_damper, payload, controller, command)
        linear_frequency, linear_ratio = _linear(lp, controller)
        assert frequency == pytest.approx(linear_frequency, rel=0.02), f_d
        assert ratio == pytest.approx(linear_ratio, abs=0.02), f_d
        ratios[f_d] = (ratio, linear_ratio)
    for which in (0, 1):  # the simulation, then the linear model
        assert ratios[math.inf][which] < 1.0 < ratios[10.0][which]
        assert ratios[math.inf][which] < 1.0 < ratios[F_D][which]


# --- the linear model's signal path -------------------------------------------------------------

def test_fast_elements_leave_the_linear_loop_as_it_was(no_damper):
    """At 100 kHz the filters and amplifier add only fast real poles near -2 pi f."""
    lp = linearize(no_damper, load_payload("thesis1983"))
    gains = _feedback(no_damper).loop_gains
    ideal = np.sort_complex(closed_loop(lp, *gains).poles())
    fast = closed_loop(lp, *gains, velocity_filter=1e5, force_filter=1e5,
                       amplifier_bandwidth=1e5)
    assert fast.nstates == ideal.size + 3
    poles = fast.poles()
    slow = np.sort_complex(poles[np.abs(poles) < 1e4])
    np.testing.assert_allclose(slow, ideal, rtol=1e-3)
    assert list(fast.state_labels[-3:]) == [
        "measured_velocity", "measured_force", "amplifier_current"
    ]


def test_the_amplifier_pole_in_the_linear_loop(no_damper):
    """Open position loop gain 0: the amplifier's state is a pole at -2 pi f_a, its output
    the current (DC gain K_aK_x from the command)."""
    lp = linearize(no_damper, load_payload("thesis1983"))
    loop = closed_loop(lp, 1e-9, amplifier_bandwidth=50.0)
    assert np.min(np.abs(loop.poles() + TWO_PI * 50.0)) < 1e-6 * TWO_PI * 50.0
    with pytest.raises(ParameterError) as caught:
        closed_loop(lp, 0.1, velocity_filter=-2.0)
    assert caught.value.field == "velocity_filter"


def test_the_linear_commands_refuse_a_scenario_with_signal_path_dynamics(tmp_path):
    path = tmp_path / "filtered.toml"
    path.write_text(SCENARIO.format(extra='velocity_filter = "5 Hz"'))
    with pytest.raises(ParameterError) as caught:
        linear_source(str(path))
    assert caught.value.field == "source" and "velocity_filter" in caught.value.allowed


def test_the_simulations_instability_warning_counts_the_filter(no_damper, payload):
    ref = reference_variables(no_damper)
    stable = PositionVelocityForceFeedback.from_dimensionless(Step(0.0), 1.7, 0.5,
                                                              reference=ref)
    initial = InitialState.at_null(no_damper)
    assert predicted_instability(Simulation(no_damper, payload, stable, initial)) is None
    slow = dataclasses.replace(stable, velocity_filter=F_D)
    assert predicted_instability(Simulation(no_damper, payload, slow, initial)) is not None


def test_the_impedance_law_sees_the_measured_signals_through_the_amplifier(thesis, payload):
    """Eq. 5.11 on v_m and F_m is the amplifier's input: I' = 2 pi f_a (I_d - I), checked by
    the trapezoid rule between samples, and the valve's current is the amplifier's state."""
    f_a = 60.0
    controller = _impedance(thesis, velocity_filter=15.0, force_filter=40.0,
                            amplifier_bandwidth=f_a)
    assert type(controller) is ImpedanceWithSignalPath
    result = _run(thesis, payload, controller, 0.4, interval=2e-4)
    demand = controller.force_gain * (
        -controller.stiffness * (result["position"] - result["command"])
        - controller.damping * result["measured_velocity"] - result["measured_force"]
    )
    current = result["amplifier_current"]
    assert np.array_equal(result["current"], current)
    rate = TWO_PI * f_a * (demand - current)
    predicted = current[:-1] + np.diff(result.time) * 0.5 * (rate[:-1] + rate[1:])
    smooth = np.diff(result["command"]) == 0.0  # the trapezoid cannot span the step's jump
    assert np.max(np.abs(predicted - current[1:])[smooth]) <= 1e-3 * np.max(np.abs(current))
    assert np.max(np.abs(current)) > 0.05 * reference_variables(thesis).current
