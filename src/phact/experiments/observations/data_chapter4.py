"""Chapter 4's observations of the hardware measured on a set: the sine tests and the loops.

Section 4.3's frequency responses (Table 4-I, the bandwidth and friction's halting, the
amplitude dependence, the phase), Section 4.4.1's position loop (its limit, velocity feedback,
the damper) and Section 4.4.2's force loop (the high-frequency oscillation, a lower supply, the
backdrivable actuator at about 10 psig).
"""

from __future__ import annotations

import math

import numpy as np

from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.small_signal import (
    rest_current_response,
    stability_limit,
)
from phact.control import ImpedanceController, OpenLoop
from phact.experiments import chapter4_frequency as frequency
from phact.experiments import rig_calibration as rc
from phact.experiments.base import Reproduction
from phact.experiments.observations.base import (
    Values,
    data_metric,
    data_names,
    fmt,
    grade,
    judges,
    rising,
    within,
)
from phact.experiments.observations.data_chapter3 import position_step, rest_of
from phact.experiments.rig import high_frequency_force, sine_test_amplitude
from phact.experiments.rig_position import position_limit
from phact.loads import RigidPayload, ShakenPayload
from phact.model.linear import loop_transfer_function
from phact.parameters import ActuatorParameters, load_linear_parameters, load_parameter_set
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = ["chapter4_data", "force_loop_limit", "pushed_run"]

TABLE = "4_3.table4_1"
FALL = "4_3.flow_gain_falls_with_damping"
HALT = "4_3.friction_halts_20hz"
BAND = "4_3.bandwidth_8hz"
BAND_TREND = "4_3.bandwidth_falls_with_load_and_supply"
AMPLITUDE = "4_3.amplitude_dependent"
PHASE = "4_3.phase_short_of_minus_270"
LIMIT = "4_4_1.position_limit_predicted"
VELOCITY = "4_4_1.velocity_feedback_marginal"
DAMPER = "4_4_1.damper_stabilizes"
HIGH = "4_4_2.high_frequency_oscillation"
LOW = "4_4_2.low_supply_higher_gain"
BACKDRIVE = "4_4_2.backdrivable_at_low_supply"

PAYLOAD = convert(0.32, "slug", "kg")
"""Table 4-I's payload (10.3 lb_m)."""
LOW_SUPPLY = convert(24.7, "psi", "Pa")
"""About 10 psig (Sec. 4.4.2)."""
REDUCED_SUPPLY = convert(75.0, "psi", "Pa")
"""The lower supply of the bandwidth's trend (Fig. 4-4's variable pressure)."""
SOFT = convert(30.0, "lbf/ft", "N/m")
"""The compliant end's K_x: pure force feedback in all but name."""
FORCE_GAINS = (convert(1e-3, "mA/lbf", "A/N"), convert(10.0, "mA/lbf", "A/N"))
"""The force gains K_aK_F searched for the force loop's limit: the criterion's 10 mA/lbf."""
PUSH = convert(5.0, "lbf", "N")
PUSH_FREQUENCY = 2.0
VELOCITY_GAINS = (1.5, 3.0, 6.0)
"""Fig. 4-9's velocity gains k_v at k_x = 1.7 (the thesis's are lost): past the k_v = 1.0 that
first moves Table 4-I's poles back to the left (fig4_9.stabilizing_velocity_gain), as the
thesis's increasing gains did."""
BACKDRIVE_PAYLOAD = convert(10.0, "lb", "kg")


def _sine(actuator: ActuatorParameters, payload: float, amplitude: float,
          frequencies=frequency.FREQUENCIES):
    return frequency_response(actuator, payload, amplitude, frequencies)


def frequency_response(actuator, payload, amplitude, frequencies):
    """The thesis's sine test (open loop, current amplitude ``amplitude`` A) at ``payload``."""
    from phact.analysis.testbench.frequency_test import simulate_frequency_response

    return simulate_frequency_response(actuator, RigidPayload(payload, 0.0), frequencies,
                                       amplitude)


def force_loop_limit(actuator: ActuatorParameters, payload: float, *, stiffness: float = SOFT,
                     damping: float = 0.0, position: float = 0.0):
    """The small-signal limit of the impedance law (K_x = ``stiffness``, K_v = ``damping``)
    at rest at ``position``: the force gain K_aK_F (A/N) and the crossing frequency."""
    initial = InitialState.at_null(actuator, position=position)

    def build(gain: float) -> Simulation:
        return Simulation(actuator, RigidPayload(payload, 0.0),
                          ImpedanceController(Step(position), stiffness, gain, damping),
                          initial)

    return stability_limit(build, *FORCE_GAINS)


def pushed_run(actuator: ActuatorParameters, payload: float, gain: float, *,
               duration: float = 2.0, push: float = PUSH,
               push_frequency: float = PUSH_FREQUENCY) -> SimulationResult:
    """The payload pushed back and forth by hand (a 2 Hz push) under pure force feedback."""
    load = ShakenPayload(mass=payload, force_amplitude=push, frequency=push_frequency)
    return Simulation(actuator, load, ImpedanceController(Step(0.0), SOFT, gain),
                      InitialState.at_null(actuator)).run(duration)


def _push_and_let_go(actuator: ActuatorParameters, gain: float) -> SimulationResult:
    load = ShakenPayload(mass=BACKDRIVE_PAYLOAD, force_offset=PUSH, force_duration=0.2)
    controller = (ImpedanceController(Step(0.0), 0.0, gain) if gain > 0.0
                  else OpenLoop(Step(0.0)))
    return Simulation(actuator, load, controller, InitialState.at_null(actuator)).run(1.5)


def _coast(run: SimulationResult) -> tuple[float, float]:
    """(seconds the payload keeps moving above 10 % of its peak speed after the push ends,
    distance it coasts after the push ends, m)."""
    time, v, x = run.time, run["velocity"], run["position"]
    after = time >= 0.2
    peak = float(np.max(np.abs(v)))
    if peak == 0.0:
        return 0.0, 0.0
    moving = after & (np.abs(v) > 0.1 * peak)
    still = np.flatnonzero(after & ~moving)
    end = time[still[0]] if still.size else time[-1]
    start = int(np.flatnonzero(after)[0])
    return float(end - 0.2), float(abs(x[-1] - x[start]))


def _step_times(run: SimulationResult) -> tuple[float, float]:
    """(10-90 % rise time, 5 % settling time) of a position step, s (NaN if never)."""
    time, x = run.time, run["position"]
    command = run.simulation.controller.signal.amplitude
    share = x / command
    t10 = time[np.argmax(share >= 0.1)] if np.any(share >= 0.1) else math.nan
    t90 = time[np.argmax(share >= 0.9)] if np.any(share >= 0.9) else math.nan
    outside = np.flatnonzero(np.abs(share - 1.0) > 0.05)
    settle = math.nan if outside.size and outside[-1] == time.size - 1 else (
        time[outside[-1] + 1] - 0.01 if outside.size else 0.0)
    return float(t90 - t10), float(settle)


def _case(actuator: ActuatorParameters, opening: float | None) -> ActuatorParameters:
    if opening is None:
        return actuator.with_overrides(damper_installed=False)
    return actuator.with_overrides(damper_installed=True, damper_opening=opening)


def _sine_tests(parameter_set: str, actuator: ActuatorParameters, add) -> None:
    amplitude = sine_test_amplitude(parameter_set)
    for case in rc.DAMPER_CASES:
        variant = frequency.Variant(case, rc.case_actuator(actuator, case), PAYLOAD, amplitude,
                                    table_case=case)
        response = _sine(variant.actuator, PAYLOAD, amplitude)
        try:
            fit = rc.smooth_fit(variant, response)
            gain, damping = fit.flow_gain, fit.damping
        except Exception:  # friction left nothing to fit
            gain = damping = math.nan
        add(TABLE, f"{case}.flow_gain", gain, "m**5/(s*A)", "eq. 4.7 fitted up to 20 Hz")
        add(TABLE, f"{case}.damping", damping, "N*s/m", "eq. 4.7 fitted up to 20 Hz")
        if case == "no_damper":
            add(BAND_TREND, "payload", rc.bandwidth(response), "Hz",
                "-3 dB bandwidth, 0.32 slug, 125 psia, no damper")
            moving = np.flatnonzero(response.stuck_fraction < 0.9)
            phase = np.degrees(np.unwrap(np.angle(response.response)))
            add(PHASE, "last_moving_phase", phase[moving[-1]] if moving.size else math.nan,
                "deg", "phase of v/I at the last frequency the ram still moves")
    bare = rc.case_actuator(actuator, "no_damper")
    unloaded = _sine(bare, 0.0, amplitude)
    add(HALT, "frequency", rc.halting_frequency(unloaded), "Hz",
        "stuck 90 % of the time from here; no payload, 125 psia, no damper")
    add(BAND, "bandwidth", rc.bandwidth(unloaded), "Hz", "-3 dB; no payload, 125 psia")
    add(BAND_TREND, "no_payload", rc.bandwidth(unloaded), "Hz", "-3 dB; no payload, 125 psia")
    reduced = bare.with_supply_pressure(REDUCED_SUPPLY)
    add(BAND_TREND, "payload_75_psia", rc.bandwidth(_sine(reduced, PAYLOAD, amplitude)), "Hz",
        "-3 dB; 0.32 slug, 75 psia")
    linear_phase = np.degrees(np.unwrap(np.angle(rest_current_response(
        bare, RigidPayload(PAYLOAD, 0.0), np.geomspace(1.0, 100.0, 60)))))
    add(PHASE, "linear_phase_100hz", linear_phase[-1], "deg",
        "the set's own small-signal v/I at 100 Hz (rest Jacobian, spool lag included)")
    for scale in (0.5, 2.0):
        response = _sine(bare.with_overrides(), PAYLOAD, scale * amplitude, (1.0, 2.0))
        add(AMPLITUDE, f"x{scale:g}.magnitude_2hz", abs(response.response[1]), "m/(s*A)",
            f"|v/I| at 2 Hz, {scale:g} x the amplitude")
        add(AMPLITUDE, f"x{scale:g}.stuck_1hz", response.stuck_fraction[0], "1",
            f"stuck fraction at 1 Hz, {scale:g} x the amplitude")


def _position_loops(parameter_set: str, actuator: ActuatorParameters, add) -> dict:
    runs = {}
    for label, opening in (("no_damper", None), ("damper_0.63", 0.63)):
        case = _case(actuator, opening)
        limit = position_limit(case, PAYLOAD)
        add(DAMPER, f"{label}.limit", limit.gain if limit.found else math.inf, "A/m",
            "small-signal K_aK_x at rest, position feedback, 0.32 slug")
        run = position_step(case, parameter_set, 1.7)
        runs[f"k_x = 1.7, {label}"] = run
        swing, _ = rest_of(run)
        add(DAMPER, f"{label}.kx_1.7.peak_to_peak", swing, "m", "last second of 4 s")
        rise, settle = _step_times(run)
        if label == "damper_0.63":
            add(VELOCITY, "damper_settling", settle, "s", "5 % settling, k_x = 1.7, a_d = 0.63")
    table = load_linear_parameters("thesis1983_linear", "no_damper")
    predicted = critical_gain(loop_transfer_function(table, "position", spool_dynamics=True))
    add(LIMIT, "table4_1_limit", predicted.gain, "A/m", "Table 4-I's model (eq. 4.6 with T)")
    bare = _case(actuator, None)
    for kv in VELOCITY_GAINS:
        run = position_step(bare, parameter_set, 1.7, kv)
        rise, settle = _step_times(run)
        add(VELOCITY, f"kv_{kv:g}.rise", rise, "s", f"10-90 % rise, k_x = 1.7, k_v = {kv:g}")
        add(VELOCITY, f"kv_{kv:g}.settling", settle, "s", f"5 % settling, k_v = {kv:g}")
    return runs


def _force_loops(actuator: ActuatorParameters, add) -> dict:
    runs = {}
    nominal = force_loop_limit(actuator, PAYLOAD)
    low = force_loop_limit(actuator.with_supply_pressure(LOW_SUPPLY), PAYLOAD)
    for name, limit in (("nominal", nominal), ("low_supply", low)):
        add(HIGH if name == "nominal" else LOW, f"{name}.limit",
            limit.gain if limit.found else math.inf, "A/N",
            "small-signal K_aK_F at rest, K_x = 30 lbf/ft, 0.32 slug")
        add(HIGH if name == "nominal" else LOW, f"{name}.frequency",
            limit.frequency if limit.found else math.nan, "Hz", "the crossing pair's")
    if nominal.found:
        for scale in (0.5, 1.5):
            run = pushed_run(actuator, PAYLOAD, scale * nominal.gain)
            runs[f"pushed at {scale:g} x the limit"] = run
            add(HIGH, f"x{scale:g}.band_force", high_frequency_force(run, nominal.frequency),
                "N", "sensor force rms within 30 % of the crossing frequency")
    # "The highest stable gain": the limit, or the top of the search where none is found.
    gain = 0.8 * low.gain
    if gain > 0.0:
        low_supply = actuator.with_supply_pressure(LOW_SUPPLY)
        for name, g in (("closed", gain), ("open", 0.0)):
            run = _push_and_let_go(low_supply, g)
            runs[f"10 psig, pushed and let go ({name} loop)"] = run
            moving, distance = _coast(run)
            add(BACKDRIVE, f"{name}.moving_time", moving, "s", "after the push ends")
            add(BACKDRIVE, f"{name}.coast", distance, "m", "after the push ends")
    return runs


def chapter4_data(parameter_set: str) -> Reproduction:
    """Chapter 4's observations measured on ``parameter_set``."""
    actuator = load_parameter_set(parameter_set)
    metrics = []

    def add(slug: str, quantity: str, value: float, unit: str, note: str) -> None:
        metrics.append(data_metric(parameter_set, slug, quantity, value, unit, note))

    _sine_tests(parameter_set, actuator, add)
    runs = _position_loops(parameter_set, actuator, add)
    runs.update(_force_loops(actuator, add))
    return Reproduction(
        f"observations4_{parameter_set}", f"Chapter 4's observations of the hardware "
        f"({parameter_set})", "Sections 4.3-4.4.2 (Figs. 4-3 to 4-11, Table 4-I)",
        "What the observations of chapter 4 need, measured on the set: the sine tests, the "
        "position loop's limit and steps (shown), the force loop's limit, runs pushed by hand "
        "(shown) and the push let go at about 10 psig (shown). The verdicts are in the "
        "scoreboard.", runs, metrics, {"parameter set": parameter_set})


# ----- the verdicts ---------------------------------------------------------------------------

@judges("observation.4_3.table4_1",
        data_names(TABLE, *(f"{c}.{q}" for c in rc.DAMPER_CASES for q in ("flow_gain", "damping"))))
def _table(v: Values) -> tuple[str, str]:
    inside, parts = 0, []
    for case in rc.DAMPER_CASES:
        table = load_linear_parameters("thesis1983_linear", case)
        for q, printed, unit, shown in (("flow_gain", table.flow_gain, "m**5/(s*A)",
                                         "ft**5/(s*mA)"),
                                        ("damping", table.damping, "N*s/m", "lbf*s/ft")):
            value = v.data(TABLE, f"{case}.{q}")
            inside += within(value / printed, 0.85, 1.15)
            parts.append(f"{case} {'G_o' if q == 'flow_gain' else 'B_o'} "
                         f"{fmt(convert(value, unit, shown))} "
                         f"({fmt(100 * (value / printed - 1), '%', 2)})")
    return grade(inside == 6, inside >= 4), "; ".join(parts)


@judges("observation.4_3.flow_gain_falls_with_damping",
        data_names(TABLE, *(f"{c}.flow_gain" for c in rc.DAMPER_CASES)))
def _fall(v: Values) -> tuple[str, str]:
    gains = [v.data(TABLE, f"{c}.flow_gain") for c in rc.DAMPER_CASES]
    monotonic = gains[0] > gains[1] > gains[2]
    fall = 1.0 - gains[2] / gains[0]
    return (grade(monotonic and within(fall, 0.16, 0.36), monotonic and fall >= 0.05),
            f"G_o falls by {fmt(100 * fall, '%', 2)} from the damper removed to a_d = 0.63 "
            f"({'monotonically' if monotonic else 'not monotonically'})")


@judges("observation.4_3.friction_halts_20hz", data_names(HALT, "frequency"))
def _halt(v: Values) -> tuple[str, str]:
    f = v.data(HALT, "frequency")
    return grade(within(f, 15.0, 25.0), within(f, 10.0, 30.0)), f"halted from {fmt(f, 'Hz')}"


@judges("observation.4_3.bandwidth_8hz", data_names(BAND, "bandwidth"))
def _band(v: Values) -> tuple[str, str]:
    f = v.data(BAND, "bandwidth")
    return grade(within(f, 6.0, 10.0), within(f, 5.0, 12.0)), f"-3 dB at {fmt(f, 'Hz')}"


@judges("observation.4_3.bandwidth_falls_with_load_and_supply",
        data_names(BAND_TREND, "no_payload", "payload", "payload_75_psia"))
def _band_trend(v: Values) -> tuple[str, str]:
    bare, loaded, low = (v.data(BAND_TREND, q) for q in ("no_payload", "payload",
                                                          "payload_75_psia"))
    with_load, with_supply = loaded < bare, low < loaded
    return (grade(with_load and with_supply, with_load or with_supply),
            f"{fmt(bare, 'Hz')} without payload, {fmt(loaded, 'Hz')} with 0.32 slug, "
            f"{fmt(low, 'Hz')} with it at 75 psia")


@judges("observation.4_3.phase_short_of_minus_270",
        data_names(PHASE, "last_moving_phase", "linear_phase_100hz"))
def _phase(v: Values) -> tuple[str, str]:
    last, linear = v.data(PHASE, "last_moving_phase"), v.data(PHASE, "linear_phase_100hz")
    short = math.isfinite(last) and last > -240.0
    return (grade(short and linear < -240.0, short),
            f"{fmt(last, 'deg')} at the last moving frequency; the set's own linearization "
            f"{fmt(linear, 'deg')} at 100 Hz")


@judges("observation.4_3.amplitude_dependent",
        data_names(AMPLITUDE, "x0.5.magnitude_2hz", "x2.magnitude_2hz", "x0.5.stuck_1hz"))
def _amplitude(v: Values) -> tuple[str, str]:
    small, large = v.data(AMPLITUDE, "x0.5.magnitude_2hz"), v.data(AMPLITUDE, "x2.magnitude_2hz")
    stuck = v.data(AMPLITUDE, "x0.5.stuck_1hz")
    differs = abs(large / small - 1.0) > 0.10
    return (grade(differs and stuck > 0.05, differs),
            f"|v/I| at 2 Hz {fmt(100 * (large / small - 1.0), '%', 2)} from half to twice the "
            f"amplitude; stuck {fmt(100 * stuck, '%', 2)} of the time at 1 Hz at half")


@judges("observation.4_4_1.position_limit_predicted",
        (*data_names(DAMPER, "no_damper.limit", "no_damper.kx_1.7.peak_to_peak"),
         *data_names(LIMIT, "table4_1_limit")))
def _limit(v: Values) -> tuple[str, str]:
    ours, table = v.data(DAMPER, "no_damper.limit"), v.data(LIMIT, "table4_1_limit")
    swing = v.data(DAMPER, "no_damper.kx_1.7.peak_to_peak")
    ratio = ours / table
    predicted, unstable = within(ratio, 0.7, 1.4), swing > 1e-3
    return (grade(predicted and unstable, predicted or unstable),
            f"limit {fmt(convert(ours, 'A/m', 'mA/ft'), 'mA/ft')} = {fmt(ratio)} x Table 4-I's "
            f"model's {fmt(convert(table, 'A/m', 'mA/ft'), 'mA/ft')}; k_x = 1.7 swings "
            f"{fmt(swing * 1e3, 'mm')} peak to peak at the end")


@judges("observation.4_4_1.velocity_feedback_marginal",
        (*data_names(VELOCITY, "damper_settling"),
         *data_names(VELOCITY, *(f"kv_{kv:g}.{q}" for kv in VELOCITY_GAINS for q in ("rise",
                                                                            "settling")))))
def _velocity(v: Values) -> tuple[str, str]:
    rises = [v.data(VELOCITY, f"kv_{kv:g}.rise") for kv in VELOCITY_GAINS]
    settles = [v.data(VELOCITY, f"kv_{kv:g}.settling") for kv in VELOCITY_GAINS]
    damper = v.data(VELOCITY, "damper_settling")
    slower = rising(rises)
    finite = [s for s in settles if math.isfinite(s)]
    best = min(finite) if finite else math.inf
    poor = best >= 1.5 * damper if math.isfinite(damper) else False
    return (grade(slower and poor, slower or poor),
            f"rise {', '.join(fmt(r * 1e3, 'ms') for r in rises)} at k_v = "
            f"{', '.join(f'{kv:g}' for kv in VELOCITY_GAINS)}; best settling {fmt(best, 's')} "
            f"against {fmt(damper, 's')} with the damper")


@judges("observation.4_4_1.damper_stabilizes",
        data_names(DAMPER, "no_damper.limit", "damper_0.63.limit", "no_damper.kx_1.7.peak_to_peak",
           "damper_0.63.kx_1.7.peak_to_peak"))
def _damper(v: Values) -> tuple[str, str]:
    bare, damped = v.data(DAMPER, "no_damper.limit"), v.data(DAMPER, "damper_0.63.limit")
    swing_bare = v.data(DAMPER, "no_damper.kx_1.7.peak_to_peak")
    swing_damped = v.data(DAMPER, "damper_0.63.kx_1.7.peak_to_peak")
    steps = swing_damped < 1e-3 <= swing_bare
    rises = damped >= 1.25 * bare
    return (grade(rises and steps, steps),
            f"small-signal limit {fmt(convert(bare, 'A/m', 'mA/ft'), 'mA/ft')} without, "
            f"{fmt(convert(damped, 'A/m', 'mA/ft'), 'mA/ft')} with a_d = 0.63; k_x = 1.7 swings "
            f"{fmt(swing_bare * 1e3, 'mm')} without, {fmt(swing_damped * 1e3, 'mm')} with")


@judges("observation.4_4_2.high_frequency_oscillation",
        data_names(HIGH, "nominal.limit", "nominal.frequency"))
def _high(v: Values) -> tuple[str, str]:
    limit, f = v.data(HIGH, "nominal.limit"), v.data(HIGH, "nominal.frequency")
    crossing = math.isfinite(limit) and f > 20.0
    rings = False
    if crossing and "observation_data.4_4_2.high_frequency_oscillation.x1.5.band_force" in v:
        ratio = v.data(HIGH, "x1.5.band_force") / max(v.data(HIGH, "x0.5.band_force"), 1e-12)
        rings = ratio >= 3.0
        shown = f"; at 1.5 x it rings {fmt(ratio)} x the band force at 0.5 x"
    else:
        shown = ""
    return (grade(crossing and rings, crossing),
            f"limit {fmt(convert(limit, 'A/N', 'mA/lbf'), 'mA/lbf')}, pair at {fmt(f, 'Hz')}"
            + shown)


@judges("observation.4_4_2.low_supply_higher_gain", (*data_names(HIGH, "nominal.limit"),
                                                     *data_names(LOW, "low_supply.limit")))
def _low(v: Values) -> tuple[str, str]:
    nominal, low = v.data(HIGH, "nominal.limit"), v.data(LOW, "low_supply.limit")
    if not math.isfinite(nominal):
        return "not reproduced", ("no limit at 125 psia below 10 mA/lbf, so none to raise "
                                  f"(at 24.7 psia: {fmt(convert(low, 'A/N', 'mA/lbf'), 'mA/lbf')})")
    ratio = low / nominal
    return (grade(ratio >= 1.5, ratio > 1.0),
            f"limit at 24.7 psia {fmt(ratio)} x the 125 psia one")


@judges("observation.4_4_2.backdrivable_at_low_supply", data_names(LOW, "low_supply.limit"))
def _backdrive(v: Values) -> tuple[str, str]:
    if "observation_data.4_4_2.backdrivable_at_low_supply.closed.moving_time" not in v:
        return "not reproduced", "no force-loop limit at 24.7 psia to run at 0.8 x"
    moving = v.data(BACKDRIVE, "closed.moving_time")
    coast, open_coast = v.data(BACKDRIVE, "closed.coast"), v.data(BACKDRIVE, "open.coast")
    farther = coast > open_coast
    return (grade(moving >= 0.3 and coast >= 3.0 * open_coast, farther),
            f"keeps moving {fmt(moving, 's')} after the push; coasts {fmt(coast * 1e3, 'mm')} "
            f"against {fmt(open_coast * 1e3, 'mm')} open loop")
