"""Passive hydraulic damping (sec. 5.2.2) measured on the model, and the valve chart (Fig. 6-3).

``passive_damping`` repeats the thesis's test on the non-linear model with friction: the
pneumatic cylinder, driven open loop by a sine current with no payload, acts as a force
generator on the damper; the first-harmonic force into the damper over the velocity amplitude
is its damping, for several valve openings and with the damper removed. ``valve_selection_chart``
draws Fig. 6-3 from eqs. 6.1-6.2 for the thesis's oil cylinder (A_h = 0.0014 ft^2).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.laws.damper import damper_coefficient, damper_seal_friction
from phact.analysis.testbench.damping_test import (
    DampingMeasurement,
    damper_input_force,
    measure_dampings,
)
from phact.design import damper_valve
from phact.elements.damper import (
    DESCRIBING_FUNCTION_FACTOR,
    coulomb_describing_function_damping,
    linearized_damping,
    velocity_for_damping,
)
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    load_linear_parameters,
    load_parameter_set,
)
from phact.units import convert

__all__ = [
    "CURRENT_AMPLITUDE",
    "FREQUENCY",
    "OPENINGS",
    "SWEEP_CURRENTS",
    "THESIS_MINIMUM_DAMPING",
    "DampingLoop",
    "PassiveDamping",
    "ValveChart",
    "passive_damping",
    "valve_selection_chart",
]

LINEAR_SET = "thesis1983_linear"
THESIS_MINIMUM_DAMPING = convert(7.0, "lbf*s/ft", "N*s/m")
"""Sec. 5.2.2, p. 87: 'a minimum of approximately 7 lbf-sec/ft with the damper valve full
open', N s/m."""

OPENINGS = (1.0, 0.63, 0.4, 0.25, 0.16, 0.1)
"""Damper openings a_d: full open, Table 4-I's 0.63, and on towards nearly closed."""
CURRENT_AMPLITUDE = 5e-3
"""Sine current amplitude, A: half the rated current, as the Fig. 3-13 pulse (errata item 28).
The thesis gives none; at 3 Hz it moves the ram +-3 cm at 0.56 m/s (1.8 ft/s) with the valve
full open, well inside the stroke, with friction holding the ram under 10 % of the time."""
FREQUENCY = 3.0
"""Sine frequency, Hz: far below the air spring's 16 Hz without payload, so the pneumatic side
acts as a force generator, and fast enough to keep the stroke short at full current."""
SWEEP_CURRENTS = (1e-3, 2e-3, 3e-3, 4e-3, 6e-3, 8e-3, 10e-3)
"""Current amplitudes (A) of the velocity sweep with the valve full open, up to rated."""
TABLE_CASES = {None: "no_damper", 1.0: "damper_1.0", 0.63: "damper_0.63"}
"""Table 4-I's cases by damper opening (None: the damper removed)."""
PRINTED_FLOW_COEFFICIENT = 5.9e-6
"""Sec. 6.2.3.2, p. 112: C = 5.9e-6 Q_rated ft^4/(lbf^0.5 s), Q_rated in gpm at 1000 psi."""
PRINTED_EQ6_3_CONSTANT = 5.8e10
"""Eq. 6.3 as printed: b_h = 5.8e10 x 2 A_h^3 v_ss/Q_rated lbf s/ft (errata item 24)."""
CHART_VELOCITIES = (0.25, 0.5, 1.0, 2.0, 4.0)
"""Steady velocities of Fig. 6-3's lines, ft/s (the figure's own values are lost)."""
CHART_FLOWS = (0.1, 100.0)
"""Range of rated flows drawn in Fig. 6-3, gpm at 1000 psi: small to three-stage servovalves."""


@dataclass(frozen=True)
class DampingLoop:
    """One force-velocity loop of the damper over the last period of a sine test."""

    velocity: np.ndarray
    """Ram velocity [m/s] over the period."""
    force: np.ndarray
    """Force into the damper [N], rebuilt from the force balance."""
    force_coefficient: float
    """c of the orifice law F = c |v| v (eq. 5.6) [N s^2/m^2], drawn dashed beside it."""


@dataclass(frozen=True)
class PassiveDamping(FigureData):
    """Sec. 5.2.2's figure: loops, damping against velocity and against the opening."""

    openings: list[DampingMeasurement]
    """The test at each damper opening, the damper removed last (``opening`` None)."""
    sweep: list[DampingMeasurement]
    """The valve full open at each sweep current: damping against velocity amplitude."""
    loops: dict[str, DampingLoop]
    """Each opening's force-velocity loop by its label ("a_d = 1.00", "damper removed")."""
    thesis_minimum: float
    """The thesis's 'approximately 7 lbf-sec/ft' full open [N s/m] (p. 87)."""


@dataclass(frozen=True)
class ValveChart(FigureData):
    """Fig. 6-3: the linearized damping of a valve against its rated flow, per velocity."""

    rated_flows: np.ndarray
    """Rated flows Q_rated at 1000 psi [m^3/s] along the chart."""
    steady_velocities: np.ndarray
    """Steady velocities v_ss [m/s], one line each."""
    damping: np.ndarray
    """b_h [N s/m] (eqs. 6.1-6.2), shape (velocities, flows)."""
    thesis_valve_flow: float
    """Rated flow at 1000 psi [m^3/s] of the thesis damper's orifice full open."""
    thesis_minimum: float
    """The thesis's 7 lbf s/ft [N s/m] (Sec. 5.2.2)."""
    hydraulic_piston_area: float
    """The oil cylinder's area A_h [m^2] the chart is drawn for."""


def _lbf_s_ft(value: float) -> float:
    return convert(value, "N*s/m", "lbf*s/ft")


def _ft_s(value: float) -> float:
    return convert(value, "m/s", "ft/s")


def _label(opening: float | None) -> str:
    return "damper removed" if opening is None else f"a_d = {opening:.2f}"


def _key(opening: float | None) -> str:
    return "damper_removed" if opening is None else f"a_d_{opening:.2f}"


def _loop(measurement: DampingMeasurement) -> DampingLoop:
    """Velocity and force into the damper over the last period of the run."""
    result = measurement.result
    force = damper_input_force(result)
    last = result.time >= result.time[-1] - 1.0 / measurement.frequency
    return DampingLoop(np.asarray(result["velocity"])[last], force[last],
                       measurement.force_coefficient)


def _crossing(measurements: list[DampingMeasurement], attribute: str, target: float) -> float:
    """Velocity amplitude (m/s) where the measured ``attribute`` damping reaches ``target``,
    interpolated on the upper (orifice-dominated) branch; NaN if the sweep does not reach it."""
    ordered = sorted(measurements, key=lambda m: m.velocity_amplitude)
    speeds = [m.velocity_amplitude for m in ordered]
    values = [getattr(m, attribute) for m in ordered]
    for i in range(len(ordered) - 1, 0, -1):
        low, high = values[i - 1], values[i]
        if (low - target) * (high - target) <= 0.0 and high != low:
            return speeds[i - 1] + (target - low) * (speeds[i] - speeds[i - 1]) / (high - low)
    return math.nan


def _opening_metrics(measurements: list[DampingMeasurement]) -> list[Metric]:
    metrics = []
    source = "Sec. 5.2.2, p. 87 (amplitudes measured 'for several damper conditions')"
    for m in measurements:
        key = _key(m.opening)
        if m.opening is None:
            metrics.append(_velocity_metric(m, key))
            continue
        metrics.append(_metric(
            f"damping.load_cell.{key}", m.load_cell_damping, "N*s/m", "lbf*s/ft", source,
            note=f"first-harmonic force into the damper (orifice and its seals) over velocity "
            f"amplitude {m.velocity_amplitude:.3g} m/s ({_ft_s(m.velocity_amplitude):.3g} ft/s); "
            f"describing function with seal friction predicts {m.predicted_load_cell_damping:.4g}"
            " N s/m",
        ))
        metrics.append(_metric(
            f"damping.orifice.{key}", m.damping, "N*s/m", "lbf*s/ft", "eq. 5.6",
            note=f"the orifice alone; describing function 8cV/(3π) = "
            f"{m.describing_function:.4g} N s/m ({m.damping / m.describing_function:.3f} of "
            f"it: the velocity is {m.velocity_distortion:.0%} off a sine), eq. 5.7 at "
            f"v_ss = V: {m.linearized:.4g} N s/m",
        ))
        metrics.append(_velocity_metric(m, key))
    return metrics


def _velocity_metric(m: DampingMeasurement, key: str) -> Metric:
    return _metric(
        f"damping.velocity_amplitude.{key}", m.velocity_amplitude, "m/s", "ft/s",
        "Sec. 5.2.2 (the thesis gives no amplitude)",
        note=f"at {m.current_amplitude * 1e3:g} mA, {m.frequency:g} Hz; friction held the "
        f"ram {m.stuck_fraction:.0%} of the time",
    )


def _trend_metrics(measurements: list[DampingMeasurement]) -> list[Metric]:
    fitted = sorted((m for m in measurements if m.opening is not None), key=lambda m: m.opening)
    by_opening = [m.load_cell_damping for m in fitted]
    falls = float(all(a > b for a, b in itertools.pairwise(by_opening)))
    widest, narrowest = fitted[-1], fitted[0]

    def per_velocity(m: DampingMeasurement) -> float:
        return m.damping / m.velocity_amplitude * m.opening**2

    return [
        Metric(
            "damping.falls_as_the_valve_opens", falls, "1",
            "Sec. 5.2.2, p. 87: damping from a minimum with the valve full open to a maximum "
            "with it closed", thesis=1.0,
            note="1 if the measured (load-cell) damping falls at every step up in a_d",
        ),
        Metric(
            "damping.opening_scaling", per_velocity(narrowest) / per_velocity(widest), "1",
            "eq. 5.6: c ∝ 1/(C_do a_d)^2, so b/V ∝ 1/a_d^2", expected=1.0,
            expected_formula="1: eq. 5.6's c ∝ 1/a_d^2 at equal velocity (phact's reading of "
            "the law; the thesis prints no such ratio)",
            note=f"(b a_d^2/V) of the orifice at a_d = {narrowest.opening:g} over that at "
            f"a_d = {widest.opening:g}: 1 if damping scales as 1/a_d^2 at equal velocity",
        ),
    ]


def _table_metrics(measurements: list[DampingMeasurement]) -> list[Metric]:
    metrics = []
    for m in measurements:
        case = TABLE_CASES.get(m.opening)
        if case is None:
            continue
        printed = load_linear_parameters(LINEAR_SET, case).damping
        metrics.append(_metric(
            f"damping.total.{_key(m.opening)}", m.total_damping, "N*s/m", "lbf*s/ft",
            "Sec. 5.2.2, p. 87: the damper's test (the thesis prints only its minimum, "
            "damping.passive_minimum)",
            note="first-harmonic force the piston pushes against besides inertia (viscous b, "
            "all seals, the damper) over velocity amplitude, at "
            f"{m.current_amplitude * 1e3:g} mA, {m.frequency:g} Hz, "
            f"V = {_ft_s(m.velocity_amplitude):.2g} ft/s, no payload. Table 4-I's B_o "
            f"({convert(printed, 'N*s/m', 'lbf*s/ft'):.3g} lbf s/ft for {case}) is another "
            "test's (a sine fit of eq. 4.7 with the 0.32 slug payload, fig4_5), so it is not "
            "set against this one",
        ))
    return metrics


def _velocity_metrics(actuator: ActuatorParameters,
                      sweep: list[DampingMeasurement]) -> list[Metric]:
    c = damper_coefficient(actuator, 1.0)
    seal = damper_seal_friction(actuator.with_overrides(damper_installed=True))
    target = THESIS_MINIMUM_DAMPING
    source = "Sec. 5.2.2, p. 87: 'approximately 7 lbf-sec/ft with the damper valve full open'"
    slope, friction_term = DESCRIBING_FUNCTION_FACTOR * c, 4.0 * seal / math.pi
    least = 2.0 * math.sqrt(slope * friction_term)
    metrics = []
    for attribute, name, what, friction in (
        ("load_cell_damping", "load_cell", "orifice and damper seals", seal),
        ("damping", "orifice", "orifice alone", 0.0),
    ):
        predicted = velocity_for_damping(c, target, friction)
        measured = _crossing(sweep, attribute, target)
        ours = measured if math.isfinite(measured) else predicted
        how = ("interpolated in the velocity sweep" if math.isfinite(measured)
               else "the sweep does not reach it; from the describing function")
        metrics.append(_metric(
            f"damping.velocity_for_thesis_minimum.{name}", ours, "m/s", "ft/s", source,
            note=f"velocity amplitude at which the {what} measure 7 lbf s/ft, a_d = 1 ({how}); "
            f"describing function: {predicted:.3g} m/s ({_ft_s(predicted):.3g} ft/s)",
        ))
    eq_5_7 = target / linearized_damping(c, 1.0)
    metrics.append(_metric(
        "damping.velocity_for_thesis_minimum.eq_5_7", eq_5_7, "m/s", "ft/s", "eq. 5.7",
        note="v_ss at which the tangent 2 c v_ss is 7 lbf s/ft: an amplitude-ratio test sees "
        f"only 8/(3π)/2 = {DESCRIBING_FUNCTION_FACTOR / 2:.3f} of the tangent at v_ss = V",
    ))
    metrics.append(_metric(
        "damping.load_cell_least_over_velocity", least, "N*s/m", "lbf*s/ft",
        "describing functions of eq. 5.6 and of the damper seals' friction",
        note=f"with the valve full open 8cV/(3π) + 4F_seal/(πV) is never below this, reached "
        f"at V = {math.sqrt(friction_term / slope):.3g} m/s; F_seal = {seal:.3g} N "
        f"({convert(seal, 'N', 'lbf'):.3g} lbf, slip with the damper less without)",
    ))
    return metrics


def _passive_minimum(params: ActuatorParameters, widest: DampingMeasurement,
                     seal_damping: float, sweep: list[DampingMeasurement]) -> Metric:
    """The full-open damping at the chosen drive against the thesis's 7 lbf s/ft, explained
    by the unstated drive where the sweep over current amplitude brackets 7 lbf s/ft."""
    swept = [m.load_cell_damping for m in sweep]
    brackets = bool(swept) and min(swept) <= THESIS_MINIMUM_DAMPING <= max(swept)
    span = (f"The thesis gives no drive: across {sweep[0].current_amplitude * 1e3:g}-"
            f"{sweep[-1].current_amplitude * 1e3:g} mA at {widest.frequency:g} Hz it moves from "
            f"{_lbf_s_ft(min(swept)):.3g} to {_lbf_s_ft(max(swept)):.3g} lbf s/ft "
            "(damping.passive_minimum.at_*), with the velocity amplitude" if swept else "")
    return _metric(
        "damping.passive_minimum", widest.load_cell_damping, "N*s/m", "lbf*s/ft",
        "Sec. 5.2.2, p. 87: 'a minimum of approximately 7 lbf-sec/ft with the damper valve "
        "full open'", thesis=THESIS_MINIMUM_DAMPING,
        note=f"a_d = {widest.opening:g}, {widest.current_amplitude * 1e3:g} mA at "
        f"{widest.frequency:g} Hz, no payload, {_supply_psig(params)}, velocity amplitude "
        f"{widest.velocity_amplitude:.3g} m/s ({_ft_s(widest.velocity_amplitude):.3g} ft/s): "
        "first-harmonic force into the damper over velocity; orifice "
        f"{_lbf_s_ft(widest.damping):.3g} lbf s/ft (describing function "
        f"{_lbf_s_ft(widest.describing_function):.3g}) + seals {_lbf_s_ft(seal_damping):.2g}; "
        f"eq. 5.7 at v_ss = V gives {_lbf_s_ft(widest.linearized):.3g} lbf s/ft. {span}",
        explained_by="docs/report.md#the-passive-minimum-damping-sec-522" if brackets else "",
    )


def _supply_psig(a: ActuatorParameters) -> str:
    return f"P_s = {convert(a.supply_pressure - a.atmospheric_pressure, 'Pa', 'psi'):.0f} psig"


def _sweep_metrics(params: ActuatorParameters,
                   sweep: list[DampingMeasurement]) -> list[Metric]:
    """The full-open damping at each current amplitude of the sweep: how the passive
    minimum moves with the drive the thesis does not state."""
    return [
        _metric(
            f"damping.passive_minimum.at_{m.current_amplitude * 1e3:g}mA", m.load_cell_damping,
            "N*s/m", "lbf*s/ft", "Sec. 5.2.2, p. 87 (no drive given)",
            note=f"a_d = 1, {m.current_amplitude * 1e3:g} mA at {m.frequency:g} Hz, no payload, "
            f"{_supply_psig(params)}: velocity amplitude {m.velocity_amplitude:.3g} m/s "
            f"({_ft_s(m.velocity_amplitude):.3g} ft/s), friction held the ram "
            f"{m.stuck_fraction:.0%} of the time",
        )
        for m in sweep
    ]


def passive_damping(
    params: ActuatorParameters | None = None,
    openings: tuple[float, ...] = OPENINGS,
    current_amplitude: float = CURRENT_AMPLITUDE,
    frequency: float = FREQUENCY,
    sweep_currents: tuple[float, ...] = SWEEP_CURRENTS,
    solver=None,
) -> Reproduction:
    """Sec. 5.2.2: passive damping measured the thesis's way on the non-linear model.

    Open loop, no payload, a sine current of ``current_amplitude`` A at ``frequency`` Hz, the
    damper at each of ``openings`` and removed; and with the valve full open, a sweep over
    ``sweep_currents`` (A) to show how the measured damping grows with velocity amplitude.
    ``params`` defaults to ``thesis1983`` (with its friction). All runs go in one batch.
    """
    params = load_parameter_set(THESIS_SET) if params is None else params
    cases = [params.with_overrides(damper_installed=True, damper_opening=a) for a in openings]
    cases.append(params.with_overrides(damper_installed=False))
    full_open = params.with_overrides(damper_installed=True, damper_opening=1.0)
    amplitudes = [current_amplitude] * len(cases) + list(sweep_currents)
    measured = measure_dampings(cases + [full_open] * len(sweep_currents), amplitudes,
                                frequency=frequency, solver=solver)
    by_opening, sweep = measured[:len(cases)], measured[len(cases):]
    widest = max((m for m in by_opening if m.opening is not None), key=lambda m: m.opening)
    seal_damping = coulomb_describing_function_damping(widest.seal_friction,
                                                       widest.velocity_amplitude)
    headline = _passive_minimum(params, widest, seal_damping, sweep)
    metrics = [headline, *_sweep_metrics(params, sweep), *_opening_metrics(by_opening),
               *_trend_metrics(by_opening), *_table_metrics(by_opening),
               *_velocity_metrics(params, sweep)]
    runs = {_label(m.opening): m.result for m in by_opening}
    return Reproduction(
        "damping_5_2_2",
        "Passive hydraulic damping measured with the pneumatic cylinder as force generator",
        "Section 5.2.2: Passive hydraulic damping (no figure; damping from about 7 lbf s/ft "
        "with the valve full open to a maximum limited by leakage when closed).",
        "The thesis measured force and velocity amplitudes with a sine servo current and "
        "minimal inertial load. Here the non-linear model with friction stands in for the "
        "hardware; the damper sits on the ram, so the force into it is rebuilt from the force "
        "balance: piston force less ram inertia and viscous friction plus the seal friction the "
        "ram felt (the orifice's force), and plus the damper seals' share of that friction "
        "(slip with the damper less without) for what a load cell in front of the damper "
        "reads. Damping is the first-harmonic force over the velocity amplitude, to be "
        "compared with the describing function 8cV/(3π) of eq. 5.6, not with eq. 5.7's tangent "
        "2cV. The model has no valve or seal leakage, so it has no upper limit when closed.",
        runs,
        metrics,
        {
            "current": f"{current_amplitude * 1e3:g} mA sine at {frequency:g} Hz, open loop",
            "openings": ", ".join(f"{a:g}" for a in openings) + ", and the damper removed",
            "velocity sweep": "a_d = 1, " + ", ".join(f"{a * 1e3:g}" for a in sweep_currents)
            + " mA",
            "payload": "none ('minimal inertial loading')",
            "friction": "thesis1983 (Table 3-IV), damper seals = slip with less without damper",
        },
        data=PassiveDamping(
            openings=by_opening,
            sweep=sweep,
            loops={_label(m.opening): _loop(m) for m in by_opening},
            thesis_minimum=THESIS_MINIMUM_DAMPING,
        ),
    )


def valve_selection_chart(
    params: ActuatorParameters | None = None,
    velocities_ft_s: tuple[float, ...] = CHART_VELOCITIES,
    flows_gpm: tuple[float, float] = CHART_FLOWS,
    points: int = 61,
) -> Reproduction:
    """Fig. 6-3: linearized damping b_h against rated flow at 1000 psi for several v_ss.

    Eqs. 6.1-6.2 for ``params``' oil cylinder (default thesis1983: A_h = 0.0014 ft^2), rated
    flows from ``flows_gpm[0]`` to ``flows_gpm[1]`` gpm, one line per v_ss in
    ``velocities_ft_s``. The thesis's own valve is marked by the rated flow its orifice
    C_do A_d* would have.
    """
    params = load_parameter_set(THESIS_SET) if params is None else params
    area = params.hydraulic_piston_area
    drop = damper_valve.RATED_PRESSURE_DROP
    flows = np.geomspace(*(damper_valve.parse_rated_flow(f"{q} gpm") for q in flows_gpm),
                         points)
    velocities = np.array([convert(v, "ft/s", "m/s") for v in velocities_ft_s])
    chart = damper_valve.selection_chart(flows, velocities, area, drop)
    thesis_valve = damper_valve.rated_flow(damper_valve.actuator_flow_coefficient(params), drop)
    one_ft_s = convert(1.0, "ft/s", "m/s")
    target = THESIS_MINIMUM_DAMPING
    for_target = damper_valve.rated_flow_for_damping(target, area, one_ft_s, drop)
    factor = damper_valve.thesis_flow_coefficient_factor()
    constant = damper_valve.thesis_selection_constant()
    at_120_psi = damper_valve.valve_damping(flows[0], area, one_ft_s, convert(120, "psi", "Pa"))
    scaling = at_120_psi / damper_valve.valve_damping(flows[0], area, one_ft_s, drop)
    flow_unit = "m**3/(s*Pa**0.5)"
    metrics = [
        _metric("fig6_3.flow_coefficient_per_gpm", convert(factor, "ft**4/(lbf**0.5*s)",
                                                           flow_unit), flow_unit,
                "ft**4/(lbf**0.5*s)", "Sec. 6.2.3.2, p. 112: C = 5.9e-6 Q_rated",
                thesis=convert(PRINTED_FLOW_COEFFICIENT, "ft**4/(lbf**0.5*s)", flow_unit),
                note="C of a valve rated 1 gpm at 1000 psi: 1 gpm / sqrt(1000 psi)"),
        Metric("fig6_3.eq6_3_constant", constant, "1",
               "eq. 6.3, p. 112: b_h = 5.8e10 x 2 A_h^3 v_ss/Q_rated (as printed)",
               thesis=PRINTED_EQ6_3_CONSTANT, expected=1.0 / PRINTED_FLOW_COEFFICIENT**2,
               expected_formula="1/(5.9e-6)^2: eq. 6.2 with the printed C = 5.9e-6 Q_rated "
               "(the corrected eq. 6.3, errata item 24)",
               note="ours: 1/(C per gpm)^2 in lbf-ft-gpm units, C = 1 gpm/sqrt(1000 psi), so "
               "b_h = 2.9e10 x 2 A_h^3 v_ss/Q_rated^2. The printed 5.8e10 x 2 A_h^3 "
               "v_ss/Q_rated is twice this constant with the 2 written again, and Q_rated not "
               "squared (errata item 24)"),
        _metric("fig6_3.thesis_damper_rated_flow", thesis_valve, "m**3/s", "gallon/minute",
                "Table 3-II/3-IV: C_do A_d* = 0.16 x 1.9e-4 ft^2, rho_oil (errata item 6)",
                note="the rated flow at 1000 psi of a valve with the thesis damper's orifice "
                "full open, C = C_do A_d* sqrt(2/rho) "
                f"({convert(thesis_valve, 'm**3/s', 'L/min'):.3g} L/min)"),
        _metric("fig6_3.rated_flow_for_7_lbf_s_per_ft.v_ss_1_ft_s", for_target, "m**3/s",
                "gallon/minute", "Sec. 5.2.2: the thesis damper's ~7 lbf s/ft; eq. 6.2",
                note="rated flow at 1000 psi whose linearized damping is 7 lbf s/ft at "
                "v_ss = 1 ft/s; the rated flow scales as sqrt(v_ss)"),
        _metric("fig6_3.thesis_damper_damping.v_ss_1_ft_s",
                damper_valve.valve_damping(thesis_valve, area, one_ft_s, drop), "N*s/m",
                "lbf*s/ft", "eq. 6.2 with eq. 6.1 = eq. 5.7",
                note="b_h of the thesis's valve read off the chart at 1 ft/s; equals eq. 5.7, "
                "2 c v_ss, for the same orifice"),
        Metric("fig6_3.pressure_drop_scaling", scaling, "1",
               "Sec. 6.2.3.2, p. 113: 'multiply b_h by dP_new/dP_old'",
               expected=convert(120, "psi", "Pa") / drop,
               expected_formula="dP_new/dP_old = 120 psi/1000 psi, the thesis's rule (it "
               "prints the rule, not the number)",
               note="b_h of a flow number rated at 120 psi (Bosch's 8 bar) over the chart's "
               "at 1000 psi, from eqs. 6.1-6.2: C^2 = Q^2/dP, so b_h ∝ dP at fixed Q"),
    ]
    return Reproduction(
        "fig6_3",
        "Damper valve selection chart",
        "Figure 6-3: Damper valve selection chart.",
        "Linearized damping b_h = 2 A_h^3 v_ss dP_rated/Q_rated^2 (eqs. 6.1-6.2, the corrected "
        "eq. 6.3) of a valve rated Q_rated at 1000 psi, for the thesis's oil cylinder "
        f"A_h = {convert(area, 'm**2', 'ft**2'):.2g} ft^2, neglecting friction and leakage. "
        "Other bores scale as (A_h,new/A_h,old)^3, other velocities as v_new/v_old, flows rated "
        "at other drops as dP_new/dP_old. The figure's own velocities are lost.",
        metrics=metrics,
        settings={
            "A_h": f"{convert(area, 'm**2', 'ft**2'):.2g} ft^2 ({area * 1e4:.3g} cm^2)",
            "v_ss": ", ".join(f"{v:g}" for v in velocities_ft_s) + " ft/s",
            "rated pressure drop": "1000 psi",
        },
        data=ValveChart(
            rated_flows=flows,
            steady_velocities=velocities,
            damping=chart,
            thesis_valve_flow=thesis_valve,
            thesis_minimum=target,
            hydraulic_piston_area=area,
        ),
    )
