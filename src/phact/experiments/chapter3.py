"""Chapter 3's three validation experiments of the non-linear model (Figs. 3-12 to 3-14).

Each function takes an actuator parameter set (default: ``thesis1983``, Table 3-IV) and a
solver, runs the experiment as the thesis describes it, and returns a ``Reproduction`` with
the runs and the numbers the text quotes beside ours. The thesis's figures are lost; where
the text gives only a trend, the metric's ``thesis`` is None and the note says what to see.
"""

from __future__ import annotations

import numpy as np

from phact.analysis.testbench.response import (
    deceleration_time,
    limit_cycle,
    peak,
    response_time,
    steady_value,
    time_to_rest,
)
from phact.control import OpenLoop, PositionFeedback
from phact.elements.orifice import NULL_PRESSURE_FRACTION
from phact.experiments.base import Metric, Reproduction
from phact.loads import Immobilized, RigidPayload
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set, load_payload
from phact.parameters.reference import reference_variables
from phact.signals import Pulse, Step
from phact.simulation import InitialState, Simulation


def _thesis_parameters(params: ActuatorParameters | None) -> ActuatorParameters:
    return load_parameter_set(THESIS_SET) if params is None else params


def _thesis_payload() -> RigidPayload:
    payload = load_payload(THESIS_SET)
    return RigidPayload(mass=payload.mass, damping=payload.damping)


def _null_initial(params: ActuatorParameters, position: float = 0.0) -> InitialState:
    return InitialState.at_null(params, position=position)


def force_immobilized(
    params: ActuatorParameters | None = None,
    positions: tuple[float, ...] = (-0.5, 0.0, 0.5),
    current_fraction: float = 1.0,
    duration: float = 0.3,
    solver=None,
) -> Reproduction:
    """Fig. 3-12: force response to a step in current with the ram immobilized.

    ``positions`` are dimensionless s_x = x/x*; the step is ``current_fraction`` of the rated
    current at t = 0 with the spool at null and both chambers at 80 % of supply. Positive
    current fills the left chamber, so larger x means a smaller exhaust (right) chamber.
    """
    params = _thesis_parameters(params)
    ref = reference_variables(params)
    step = Step(amplitude=current_fraction * ref.current, start=0.0)
    runs, metrics = {}, []
    force_scale = params.piston_area * ref.pressure
    times = {}
    for s_x in positions:
        sim = Simulation(
            params, Immobilized(), OpenLoop(step), _null_initial(params, s_x * ref.position)
        )
        result = sim.run(duration, solver)
        label = f"s_x = {s_x:+.2f}"
        runs[label] = result
        f_out = steady_value(result.time, result["sensor_force"]) / force_scale
        t90 = response_time(result.time, result["sensor_force"], 0.9)
        times[s_x] = t90
        metrics.append(
            Metric(
                f"fig3_12.steady_force.s_x_{s_x:+.2f}", f_out, "1",
                "Section 3.3.5.2, p. 56: f_out = 0.82", thesis=0.82,
                note="dimensionless sensor force f_out = (p_L - p_R) - f_coul (eq. 3.31)",
            )
        )
        metrics.append(
            Metric(
                f"fig3_12.response_time_90.s_x_{s_x:+.2f}", t90, "s",
                "Fig. 3-12 (lost): response time falls as the exhaust chamber shrinks",
                note="time to 90 % of the steady force",
            )
        )
    metrics += pressure_swings(runs["s_x = +0.00"], params, "fig3_12")
    ideal_params = params.without_friction().with_overrides(leakage_coefficient=0.0)
    ideal = Simulation(
        ideal_params, Immobilized(), OpenLoop(step), _null_initial(ideal_params)
    ).run(duration, solver)
    runs["s_x = +0.00, no leakage or friction"] = ideal
    metrics.append(
        Metric(
            "fig3_12.steady_force.no_leakage_no_friction",
            steady_value(ideal.time, ideal["sensor_force"]) / force_scale, "1",
            "Section 3.3.5.2, p. 56: f_max = (P* - P_atm)/P* = 0.88 without leakage and "
            "friction", thesis=0.88,
            note="the same run with R_al = 0 and no friction: the chambers reach supply and "
            "atmosphere",
        )
    )
    ordered = sorted(times)
    if len(ordered) >= 2:
        metrics.append(
            Metric(
                "fig3_12.response_time_ratio.smallest_to_largest_exhaust_chamber",
                times[ordered[-1]] / times[ordered[0]], "1",
                "Section 3.3.5.2, p. 56: 'as the exhaust chamber volume decreases the force "
                "output reaches steady state in less time'",
                note="below 1 means faster with the smaller exhaust chamber, as the thesis says",
            )
        )
    return Reproduction(
        "fig3_12",
        "Force response with the ram immobilized",
        "Figure 3-12: Force response with the actuator immobilized.",
        "The thesis's plots of model and hardware are lost; its text gives the steady force "
        "(0.82, against 0.88 without leakage and friction) and the trend of response time with "
        "ram position, which are compared here.",
        runs,
        metrics,
        {
            "current step": f"{current_fraction * ref.current * 1e3:.3g} mA at t = 0",
            "initial pressures": f"{NULL_PRESSURE_FRACTION:.0%} of supply",
            "damper": "installed" if params.damper_installed else "removed",
        },
    )


def pressure_swings(run, params: ActuatorParameters, prefix: str,
                    parameter_set: str = THESIS_SET) -> list[Metric]:
    """The chambers' swings of Fig. 3-12's centred run, as fractions of supply (p. 56): 'The
    supply chamber need only raise its pressure by about 20% of the supply pressure, while the
    exhaust chamber must lower its pressure from 80% of supply to atmospheric pressure (about
    10% of supply for P* equal to 125 psia)'."""
    supply = params.supply_pressure
    left, right = run["pressure_left"], run["pressure_right"]
    source = "Section 3.3.5.2, p. 56"
    return [
        Metric(f"{prefix}.supply_chamber_rise", (left[-1] - left[0]) / supply, "1", source,
               thesis=0.20, note="the supply (left) chamber's rise over the step, over P_s",
               parameter_set=parameter_set),
        Metric(f"{prefix}.exhaust_chamber_start", right[0] / supply, "1", source, thesis=0.80,
               note="the exhaust (right) chamber's pressure before the step, over P_s",
               parameter_set=parameter_set),
        Metric(f"{prefix}.exhaust_chamber_end", right[-1] / supply, "1", source, thesis=0.10,
               note="the exhaust chamber's pressure at the end, over P_s: atmospheric is "
               f"{params.atmospheric_pressure / supply:.3f} of it", parameter_set=parameter_set),
    ]


def velocity_open_loop(
    params: ActuatorParameters | None = None,
    openings: tuple[float, ...] = (1.0, 0.63, 0.4),
    current_fraction: float = 0.5,
    pulse_width: float = 0.15,
    duration: float = 0.6,
    solver=None,
) -> Reproduction:
    """Fig. 3-13: open-loop velocity response to a current pulse, ram initially at rest.

    Run with the damper at each dimensionless ``opening`` a_d and with it removed (lower
    friction pair, Table 3-IV), carrying the thesis's payload. The thesis's finding: the
    deceleration after the pulse takes longer with more damping, since a larger damping force
    leaves a larger pressure difference across the piston to equalize.
    """
    params = _thesis_parameters(params)
    ref = reference_variables(params)
    pulse = Pulse(amplitude=current_fraction * ref.current, start=0.01, width=pulse_width)
    start_position = -0.5 * params.half_stroke
    cases = [(f"a_d = {a:.2f}", params.with_overrides(damper_installed=True, damper_opening=a))
             for a in openings]
    cases.append(("damper removed", params.with_overrides(damper_installed=False)))
    runs, metrics = {}, []
    deceleration_times = []
    end = pulse.start + pulse.width
    for label, case in cases:
        sim = Simulation(
            case, _thesis_payload(), OpenLoop(pulse), _null_initial(case, start_position)
        )
        result = sim.run(duration, solver)
        runs[label] = result
        stop = deceleration_time(result.time, result["velocity"], end)
        deceleration_times.append(stop)
        key = label.replace(" = ", "_").replace(" ", "_")
        metrics.append(
            Metric(
                f"fig3_13.deceleration_time.{key}", stop, "s",
                "Fig. 3-13 (lost), p. 59: deceleration time grows with hydraulic damping",
                note="time from the end of the pulse until the velocity first reaches zero",
            )
        )
        metrics.append(
            Metric(
                f"fig3_13.time_to_rest.{key}",
                time_to_rest(result.time, result["velocity"], end), "s", "Fig. 3-13 (lost)",
                note="time from the end of the pulse until the ram sticks for good",
            )
        )
        metrics.append(
            Metric(
                f"fig3_13.peak_velocity.{key}", peak(result["velocity"]), "m/s",
                "Fig. 3-13 (lost)",
            )
        )
    # Order the cases from least to most damped: damper removed, then falling opening a_d.
    times = deceleration_times
    by_damping = [times[-1]] + [times[i] for i in np.argsort(openings)[::-1]]
    increasing_with_damping = bool(np.all(np.diff(by_damping) > 0.0))
    metrics.append(
        Metric(
            "fig3_13.deceleration_lengthens_with_damping", float(increasing_with_damping), "1",
            "Section 3.3.5.3, p. 59: 'the time required for deceleration after the step is "
            "turned off increases as hydraulic damping is increased'", thesis=1.0,
            note="1 if the deceleration time rises from damper removed through falling a_d",
        )
    )
    return Reproduction(
        "fig3_13",
        "Open-loop velocity response",
        "Figure 3-13: Open-loop velocity response.",
        "The thesis's plots are lost and its text gives no numbers; it states that "
        "deceleration after the pulse takes longer with more hydraulic damping, which is "
        "checked here across damper openings and with the damper removed.",
        runs,
        metrics,
        {
            "current pulse": f"{current_fraction * ref.current * 1e3:.3g} mA for "
            f"{pulse_width * 1e3:.0f} ms",
            "payload": f"{_thesis_payload().mass:.3g} kg",
            "start position": f"{start_position * 1e3:.1f} mm",
        },
    )


def position_closed_loop(
    params: ActuatorParameters | None = None,
    gains: tuple[float, ...] = (1.3, 1.7),
    command_fraction: float = 0.1,
    duration: float = 4.0,
    settle: float = 1.0,
    solver=None,
) -> Reproduction:
    """Fig. 3-14: closed-loop step response of position with k_x = 1.3 and 1.7 (eq. 3.32).

    With and without the damper, carrying the thesis's payload; the command is a step of
    ``command_fraction`` x* at t = 0.01 s from the centred position. The thesis reports that
    its model, unlike the hardware, ends in a stiction limit cycle about the command.
    """
    params = _thesis_parameters(params)
    ref = reference_variables(params)
    command = Step(amplitude=command_fraction * ref.position, start=0.01)
    runs, metrics = {}, []
    for damper in (True, False):
        case = params.with_overrides(damper_installed=damper)
        for kx in gains:
            controller = PositionFeedback.from_dimensionless(
                command, kx, ref.position, ref.current
            )
            sim = Simulation(case, _thesis_payload(), controller, _null_initial(case))
            result = sim.run(duration, solver)
            label = f"k_x = {kx:.1f}, damper {'installed' if damper else 'removed'}"
            runs[label] = result
            key = f"kx_{kx:.1f}.{'damper' if damper else 'no_damper'}"
            gain_thesis_units = controller.gain * 0.3048 * 1e3  # A/m -> mA/ft
            thesis_gain = {1.3: 28.0, 1.7: 37.0}.get(round(kx, 1))
            metrics.append(
                Metric(
                    f"fig3_14.position_gain_ma_per_ft.{key}", gain_thesis_units, "mA/ft",
                    "Section 3.3.5.4, p. 61: k_x = 1.3 is 28 mA/ft, k_x = 1.7 is 37 mA/ft",
                    thesis=thesis_gain,
                )
            )
            x = result["position"]
            overshoot = (np.max(x) - command.amplitude) / command.amplitude
            metrics.append(
                Metric(
                    f"fig3_14.overshoot.{key}", float(overshoot), "1", "Fig. 3-14 (lost)",
                    note="(x_max - x_set)/x_set",
                )
            )
            cycle = limit_cycle(result.time, x, after=settle)
            metrics.append(
                Metric(
                    f"fig3_14.limit_cycle_amplitude.{key}", cycle.amplitude, "m",
                    "Section 3.3.5.4, p. 61: the model 'exhibits a limit cycle' about the "
                    "command (stiction), the hardware does not",
                    note=f"peak-to-peak after {settle:g} s; {cycle.cycles} cycles seen",
                )
            )
            metrics.append(
                Metric(
                    f"fig3_14.limit_cycle_period.{key}", cycle.period, "s",
                    "Section 3.3.5.4, p. 61", note="mean period of the stiction limit cycle",
                )
            )
    return Reproduction(
        "fig3_14",
        "Closed-loop position response",
        "Figure 3-14: Closed-loop position response.",
        "The thesis's plots are lost; the text gives the gains (k_x = 1.3 = 28 mA/ft, "
        "k_x = 1.7 = 37 mA/ft) and describes the model's stiction limit cycle about the "
        "command, which is measured here.",
        runs,
        metrics,
        {
            "command step": f"{command.amplitude * 1e3:.1f} mm at t = 0.01 s",
            "payload": f"{_thesis_payload().mass:.3g} kg",
        },
    )


def all_chapter3(solver=None) -> list[Reproduction]:
    """Every chapter 3 reproduction with the thesis's parameter set."""
    return [
        force_immobilized(solver=solver),
        velocity_open_loop(solver=solver),
        position_closed_loop(solver=solver),
    ]
