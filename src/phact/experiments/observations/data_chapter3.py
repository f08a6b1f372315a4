"""Chapter 3's observations of the hardware measured on a set: null balance, force, friction, loop.

Sections 3.3.3-3.3.5.4: the chambers' rest pressure with the spool at null, the immobilized
ram's steady force and how its response time follows the exhaust chamber, stiction growing with
rest, the deceleration after a pulse growing with damping, and the position loop coming to rest
near its command (Fig. 3-14).
"""

from __future__ import annotations

import numpy as np

from phact.analysis.testbench.response import deceleration_time, response_time, steady_value
from phact.control import OpenLoop, PositionFeedback
from phact.experiments.base import Reproduction
from phact.experiments.chapter3 import pressure_swings
from phact.experiments.observations.base import (
    Values,
    data_metric,
    falling,
    fmt,
    grade,
    judges,
    rising,
    within,
)
from phact.loads import Immobilized, RigidPayload
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set, load_payload
from phact.parameters.reference import reference_variables
from phact.result import SimulationResult
from phact.signals import Pulse, Step
from phact.simulation import InitialState, Simulation

__all__ = ["chapter3_data", "position_step", "rest_of"]

NULL = "3_3_5_2.null_equilibrium"
FORCE = "3_3_5_2.steady_force"
EXHAUST = "3_3_5_2.exhaust_dominates"
DECELERATION = "3_3_5_3.deceleration_with_damping"
REST = "3_3_5_4.rest_near_command"

NULL_DURATION = 10.0
"""Seconds the blocked, unpowered chambers are left to settle (the criterion's 10 s)."""
FIG3_12_POSITIONS = (-0.5, 0.0, 0.5)
"""Fig. 3-12's ram positions, s_x = x/x*, as chapter 3 reproduces it (+: smaller exhaust)."""
FIG3_13_OPENINGS = (1.0, 0.63, 0.4)
FIG3_14_GAINS = (1.3, 1.7)
STEP_FRACTION = 0.1
"""Fig. 3-14's command: a step of 0.1 x* from the centre."""
STEP_DURATION = 4.0
REST_WINDOW = 1.0
"""The last seconds of a step in which the ram must be at rest."""


def _payload(parameter_set: str) -> RigidPayload:
    payload = load_payload(parameter_set)
    return RigidPayload(mass=payload.mass, damping=payload.damping)


def position_step(actuator: ActuatorParameters, parameter_set: str, kx: float, kv: float = 0.0,
                  duration: float = STEP_DURATION) -> SimulationResult:
    """Fig. 3-14's run: k_x (and k_v, eq. B.3), a step of 0.1 x* at 10 ms from the centre, the
    set's payload, the chambers at the null state."""
    from phact.control import PositionVelocityForceFeedback

    ref = reference_variables(actuator)
    command = Step(amplitude=STEP_FRACTION * ref.position, start=0.01)
    if kv == 0.0:
        controller = PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    else:
        controller = PositionVelocityForceFeedback.from_dimensionless(command, kx, kv,
                                                                      reference=ref)
    return Simulation(actuator, _payload(parameter_set), controller,
                      InitialState.at_null(actuator)).run(duration)


def rest_of(result: SimulationResult, window: float = REST_WINDOW) -> tuple[float, float]:
    """(peak-to-peak position over the last ``window`` s, m; the final error over the step)."""
    time, x = result.time, result["position"]
    late = time >= time[-1] - window
    command = result.simulation.controller.signal.amplitude
    return float(np.ptp(x[late])), float(abs(x[-1] - command) / abs(command))


def _null_runs(actuator: ActuatorParameters) -> dict[str, SimulationResult]:
    span = actuator.supply_pressure - actuator.atmospheric_pressure
    starts = {"atmosphere": actuator.atmospheric_pressure + 1e-4 * span,
              "supply": actuator.supply_pressure - 1e-4 * span}
    return {f"null balance from {name}": Simulation(
        actuator, Immobilized(), OpenLoop(Step(0.0)), InitialState.at_pressure(pressure)
    ).run(NULL_DURATION) for name, pressure in starts.items()}


def _immobilized_step(actuator: ActuatorParameters, s_x: float) -> SimulationResult:
    ref = reference_variables(actuator)
    return Simulation(actuator, Immobilized(), OpenLoop(Step(ref.current)),
                      InitialState.at_null(actuator, position=s_x * ref.position)).run(0.3)


def _pulse_run(actuator: ActuatorParameters, parameter_set: str,
               opening: float) -> SimulationResult:
    ref = reference_variables(actuator)
    pulse = Pulse(amplitude=0.5 * ref.current, start=0.01, width=0.15)
    case = actuator.with_overrides(damper_installed=True, damper_opening=opening)
    return Simulation(case, _payload(parameter_set), OpenLoop(pulse),
                      InitialState.at_null(case, position=-0.5 * actuator.half_stroke)).run(0.6)


def chapter3_data(parameter_set: str) -> Reproduction:
    """Chapter 3's observations measured on ``parameter_set``."""
    actuator = load_parameter_set(parameter_set)
    metrics, runs = [], {}

    def add(slug: str, quantity: str, value: float, unit: str, note: str) -> None:
        metrics.append(data_metric(parameter_set, slug, quantity, value, unit, note))

    for label, run in _null_runs(actuator).items():
        start = label.rsplit(" ", 1)[1]
        runs[label] = run
        for side in ("left", "right"):
            add(NULL, f"{start}_{side}", run[f"pressure_{side}"][-1] / actuator.supply_pressure,
                "1", f"P_{side[0].upper()}/P_s after {NULL_DURATION:g} s, immobilized, "
                f"centred, no current, both chambers started at {start}")
    ref = reference_variables(actuator)
    scale = actuator.piston_area * ref.pressure
    for s_x in FIG3_12_POSITIONS:
        run = _immobilized_step(actuator, s_x)
        key = f"s_x_{s_x:+.2f}"
        add(EXHAUST, f"t90.{key}", response_time(run.time, run["sensor_force"], 0.9), "s",
            f"time to 90 % of the steady force, rated current from the null state, s_x = {s_x}")
        if s_x == 0.0:
            add(FORCE, "f_out", steady_value(run.time, run["sensor_force"]) / scale, "1",
                "steady F/(A_p P*) at rated current, immobilized, centred")
            if parameter_set != THESIS_SET:  # the thesis's set reports them in fig3_12
                metrics += pressure_swings(run, actuator, "rig.fig3_12", parameter_set)
            add(EXHAUST, "t90.supply_chamber",
                response_time(run.time, run["pressure_left"], 0.9), "s",
                "the supply (left) chamber's time to 90 % of its pressure change, centred")
            add(EXHAUST, "t90.exhaust_chamber",
                response_time(run.time, run["pressure_right"], 0.9), "s",
                "the exhaust (right) chamber's time to 90 % of its pressure change, centred")
    for opening in FIG3_13_OPENINGS:
        run = _pulse_run(actuator, parameter_set, opening)
        add(DECELERATION, f"a_d_{opening:g}", deceleration_time(run.time, run["velocity"], 0.16),
            "s", f"time from the pulse's end until the ram first stops, a_d = {opening:g}")
    for kx in FIG3_14_GAINS:
        run = position_step(actuator, parameter_set, kx)
        runs[f"Fig. 3-14, k_x = {kx:g}"] = run
        swing, error = rest_of(run)
        add(REST, f"kx_{kx:g}.peak_to_peak", swing, "m",
            f"peak-to-peak position over the last {REST_WINDOW:g} s of {STEP_DURATION:g} s")
        add(REST, f"kx_{kx:g}.final_error", error, "1",
            "|x - x_set| at the end over the step")
    return Reproduction(
        f"observations3_{parameter_set}", f"Chapter 3's observations of the hardware "
        f"({parameter_set})", "Sections 3.3.3-3.3.5.4 (Figs. 3-12 to 3-14)",
        "What the observations of chapter 3 need, measured on the set: the blocked, unpowered "
        "chambers started at atmosphere and at supply (shown), the immobilized ram's force, the "
        "pulse's deceleration and Fig. 3-14's position loop (shown). The verdicts are in the "
        "scoreboard.", runs, metrics, {"parameter set": parameter_set})


# ----- the verdicts ---------------------------------------------------------------------------

@judges("observation.3_3_5_2.null_equilibrium",
        tuple(f"observation_data.{NULL}.{s}_{side}" for s in ("atmosphere", "supply")
              for side in ("left", "right")))
def _null(v: Values) -> tuple[str, str]:
    ends = {(s, side): v.data(NULL, f"{s}_{side}") for s in ("atmosphere", "supply")
            for side in ("left", "right")}
    inside = {s: all(within(ends[(s, side)], 0.72, 0.88) for side in ("left", "right"))
              for s in ("atmosphere", "supply")}
    agree = all(abs(ends[("atmosphere", side)] - ends[("supply", side)]) <= 0.02
                for side in ("left", "right"))
    measured = (f"from atmosphere {fmt(ends[('atmosphere', 'left')])} / "
                f"{fmt(ends[('atmosphere', 'right')])} of supply, from supply "
                f"{fmt(ends[('supply', 'left')])} / {fmt(ends[('supply', 'right')])} (left / "
                "right)")
    return grade(all(inside.values()) and agree, any(inside.values())), measured


@judges("observation.3_3_5_2.steady_force", (f"observation_data.{FORCE}.f_out",))
def _force(v: Values) -> tuple[str, str]:
    f_out = v.data(FORCE, "f_out")
    return grade(within(f_out, 0.80, 0.84), within(f_out, 0.77, 0.87)), f"f_out = {fmt(f_out)}"


@judges("observation.3_3_5_2.exhaust_dominates",
        (*(f"observation_data.{EXHAUST}.t90.s_x_{s:+.2f}" for s in FIG3_12_POSITIONS),
         f"observation_data.{EXHAUST}.t90.supply_chamber",
         f"observation_data.{EXHAUST}.t90.exhaust_chamber"))
def _exhaust(v: Values) -> tuple[str, str]:
    times = [v.data(EXHAUST, f"t90.s_x_{s:+.2f}") for s in FIG3_12_POSITIONS]
    falls = falling(times)
    supply, exhaust = v.data(EXHAUST, "t90.supply_chamber"), v.data(EXHAUST, "t90.exhaust_chamber")
    slower = exhaust > supply
    measured = (f"t90 of the force {', '.join(fmt(t * 1e3, 'ms') for t in times)} at s_x = "
                f"{', '.join(f'{s:+g}' for s in FIG3_12_POSITIONS)} (exhaust shrinking); "
                f"centred, supply chamber {fmt(supply * 1e3, 'ms')}, exhaust "
                f"{fmt(exhaust * 1e3, 'ms')}")
    return grade(falls and slower, falls or slower), measured


@judges("observation.3_3_3.stiction_grows_with_rest",
        reason="phact's friction laws (Coulomb, Stribeck, LuGre) hold a stiction that does not "
        "depend on rest time, and the thesis gives neither the growth's size nor its rate, so "
        "a dwell-time law would be made up")
def _stiction(v: Values) -> tuple[str, str]:
    return "not attempted", ""


@judges("observation.3_3_5_3.deceleration_with_damping",
        tuple(f"observation_data.{DECELERATION}.a_d_{a:g}" for a in FIG3_13_OPENINGS))
def _deceleration(v: Values) -> tuple[str, str]:
    times = [v.data(DECELERATION, f"a_d_{a:g}") for a in FIG3_13_OPENINGS]
    increasing = rising(times)
    return grade(increasing, times[-1] > times[0]), (
        "deceleration " + ", ".join(f"{fmt(t * 1e3, 'ms')} at a_d = {a:g}"
                                     for t, a in zip(times, FIG3_13_OPENINGS, strict=True)))


@judges("observation.3_3_5_4.rest_near_command",
        tuple(f"observation_data.{REST}.kx_{kx:g}.{q}" for kx in FIG3_14_GAINS
              for q in ("peak_to_peak", "final_error")))
def _rest(v: Values) -> tuple[str, str]:
    resting = []
    parts = []
    for kx in FIG3_14_GAINS:
        swing = v.data(REST, f"kx_{kx:g}.peak_to_peak")
        error = v.data(REST, f"kx_{kx:g}.final_error")
        resting.append(swing < 1e-3 and error <= 0.10)
        parts.append(f"k_x = {kx:g}: {fmt(swing * 1e3, 'mm')} peak to peak, error "
                     f"{fmt(100 * error, '%')} of the step")
    return grade(all(resting), any(resting)), "; ".join(parts)
