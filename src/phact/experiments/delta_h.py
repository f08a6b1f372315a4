"""Table 3-IV's printed delta_h = 0.76 against the corrected 0.0455: what errata item 8 decides.

delta_h = (A_h/A_p) P_hl*/P* scales the damper's force (eq. A.8: f_d = delta_h |s_v| s_v /
(C_do a_d)^2); phact computes 0.0455 from the dimensional values of Table 3-II, where the
table prints 0.76 (docs/thesis-errata.md, item 8). Of the dimensional values only the oil
density rho_oil (backed out of P_hl*, never printed) sets delta_h alone, so the printed value
is had by scaling rho_oil by 0.76/0.0455 = 16.7: the damper force coefficient c (eq. 5.6)
grows by the same factor and nothing else changes. Each damper-dependent result that the
thesis gives a number for is computed under both, with the same drive as its own metric, and
shown once: ours under the printed value, the thesis's number, and phact's own result with
the corrected value as ``expected``.
"""

from __future__ import annotations

from phact.analysis.laws.damper import damper_coefficient
from phact.analysis.testbench.damping_test import measure_dampings
from phact.design import damper_valve
from phact.experiments import chapter3, chapter4_frequency, chapter5_damping
from phact.experiments.base import Metric, Reproduction, thesis_metric
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import dimensionless_parameters
from phact.units import convert

__all__ = [
    "PRINTED_DELTA_H",
    "PRINTED_SET",
    "printed_against_corrected",
    "with_printed_delta_h",
]

PRINTED_DELTA_H = 0.76
"""Table 3-IV, p. 57: delta_h as printed (a misprint: errata item 8)."""
PRINTED_SET = f"{THESIS_SET} with delta_h = {PRINTED_DELTA_H:g} (printed)"
"""The parameter set label of the metrics computed with the printed delta_h."""
_PREFIX = "printed_delta_h"
_LINEAR_SET = "thesis1983_linear"


def _delta_h(params: ActuatorParameters) -> float:
    payload = load_payload(THESIS_SET)
    mass = 0.0 if payload is None else payload.mass
    return dimensionless_parameters(params, mass).delta_h


def with_printed_delta_h(params: ActuatorParameters) -> ActuatorParameters:
    """``params`` with rho_oil scaled so that delta_h is the printed 0.76 (nothing else moves)."""
    return params.with_overrides(
        oil_density=params.oil_density * PRINTED_DELTA_H / _delta_h(params))


def _pair(name: str, printed: float, corrected: float, unit: str, thesis_unit: str,
          source: str, thesis: float | None, note: str, corrected_delta_h: float,
          explained_by: str = "") -> Metric:
    return thesis_metric(
        f"{_PREFIX}.{name}", printed, unit, thesis_unit, source, thesis=thesis,
        note=f"ours with Table 3-IV's delta_h = {PRINTED_DELTA_H:g}; {note}",
        expected=corrected,
        expected_formula=f"phact's {name} with the corrected delta_h = "
        f"{corrected_delta_h:.3g} (errata item 8)",
        explained_by=explained_by, parameter_set=PRINTED_SET,
    )


def _damping_metrics(corrected: ActuatorParameters, printed: ActuatorParameters,
                     delta_h: float) -> list[Metric]:
    """The passive damping test of sec. 5.2.2 at its own drive (5 mA, 3 Hz), valve full open
    and at Table 4-I's a_d = 0.63, with either delta_h, in one batch."""
    current, frequency = chapter5_damping.CURRENT_AMPLITUDE, chapter5_damping.FREQUENCY
    cases = [p.with_overrides(damper_installed=True, damper_opening=a)
             for p in (printed, corrected) for a in (1.0, 0.63)]
    m = measure_dampings(cases, [current] * len(cases), frequency=frequency)
    drive = f"a_d = 1, {current * 1e3:g} mA at {frequency:g} Hz, no payload, as damping.*"
    metrics = [_pair(
        "damping.passive_minimum", m[0].load_cell_damping, m[2].load_cell_damping, "N*s/m",
        "lbf*s/ft", "Sec. 5.2.2, p. 87: 'approximately 7 lbf-sec/ft with the damper valve "
        "full open'", chapter5_damping.THESIS_MINIMUM_DAMPING,
        f"{drive}; velocity amplitude {m[0].velocity_amplitude:.3g} m/s against "
        f"{m[2].velocity_amplitude:.3g} m/s with the corrected value", delta_h,
    )]
    for i, (opening, case) in enumerate(((1.0, "damper_1.0"), (0.63, "damper_0.63"))):
        metrics.append(_pair(
            f"damping.total.a_d_{opening:.2f}", m[i].total_damping, m[2 + i].total_damping,
            "N*s/m", "lbf*s/ft", f"Table 4-I, p. 74: B_o ({case})",
            load_linear_parameters(_LINEAR_SET, case).damping,
            f"a_d = {opening:g}, {current * 1e3:g} mA at {frequency:g} Hz, no payload: the "
            "actuator's first-harmonic damping, what eq. 4.7's B_o lumps", delta_h,
        ))
    return metrics


def _fit_metrics(corrected: ActuatorParameters, printed: ActuatorParameters,
                 delta_h: float) -> list[Metric]:
    """Fig. 4-5's fits of eq. 4.7 (2 mA sine, 0.32 slug) in the damped cases of Table 4-I."""
    ours = chapter4_frequency.damper_case_fits(printed)
    theirs = chapter4_frequency.damper_case_fits(corrected)
    metrics = []
    for case, label in (("damper_1.0", "a_d_1.0"), ("damper_0.63", "a_d_0.63")):
        if case not in ours or case not in theirs:
            continue
        table = load_linear_parameters(_LINEAR_SET, case)
        for name, unit, thesis_unit, attribute, printed_value, reason, doc in (
            ("fitted_damping", "N*s/m", "lbf*s/ft", "damping", table.damping, "", ""),
            # The flow gain departs whatever delta_h, for the reason fig4_5 gives.
            ("fitted_flow_gain", "m**5/(s*A)", "ft**5/(s*mA)", "flow_gain", table.flow_gain,
             chapter4_frequency.FLOW_GAIN_REASON, chapter4_frequency.FLOW_GAIN_DOC),
        ):
            metrics.append(_pair(
                f"fig4_5.{label}.{name}", getattr(ours[case], attribute),
                getattr(theirs[case], attribute), unit, thesis_unit,
                f"Table 4-I, p. 74 ({case})", printed_value,
                "eq. 4.7 fitted to the non-linear model's response as in fig4_5 "
                f"({chapter4_frequency.AMPLITUDE * 1e3:g} mA sine, 0.32 slug){reason}",
                delta_h, doc,
            ))
    return metrics


def _trend_metric(corrected: ActuatorParameters, printed: ActuatorParameters,
                  delta_h: float) -> Metric:
    """Fig. 3-13's trend: deceleration after the pulse lengthens with hydraulic damping."""
    name = "fig3_13.deceleration_lengthens_with_damping"

    def holds(params: ActuatorParameters) -> float:
        rep = chapter3.velocity_open_loop(params)
        return next(m.ours for m in rep.metrics if m.name == name)

    return _pair(
        name, holds(printed), holds(corrected), "1", "",
        "Section 3.3.5.3, p. 59: 'the time required for deceleration after the step is "
        "turned off increases as hydraulic damping is increased'", 1.0,
        "1 if the deceleration time rises from damper removed through a_d = 1, 0.63, 0.4 "
        "(Fig. 3-13's 5 mA pulse, 0.32 slug)", delta_h,
    )


def _valve_metric(corrected: ActuatorParameters, printed: ActuatorParameters,
                  delta_h: float) -> Metric:
    """Fig. 6-3's reading of the thesis's own valve at v_ss = 1 ft/s (no thesis number)."""
    one_ft_s = convert(1.0, "ft/s", "m/s")

    def damping(params: ActuatorParameters) -> float:
        flow = damper_valve.rated_flow(damper_valve.actuator_flow_coefficient(params))
        return damper_valve.valve_damping(flow, params.hydraulic_piston_area, one_ft_s)

    return _pair(
        "fig6_3.thesis_damper_damping.v_ss_1_ft_s", damping(printed), damping(corrected),
        "N*s/m", "lbf*s/ft", "eq. 6.2 with eq. 6.1 = eq. 5.7", None,
        "b_h of the thesis's valve full open at 1 ft/s (the thesis prints no number; set "
        "it beside the '~7 lbf s/ft' of sec. 5.2.2, which also holds the seals)", delta_h,
    )


def printed_against_corrected(params: ActuatorParameters | None = None) -> Reproduction:
    """Every damper-dependent result with a thesis number, under the printed delta_h = 0.76
    and the corrected 0.0455, side by side (``params`` defaults to thesis1983)."""
    corrected = load_parameter_set(THESIS_SET) if params is None else params
    printed = with_printed_delta_h(corrected)
    delta_h = _delta_h(corrected)
    factor = damper_coefficient(printed, 1.0) / damper_coefficient(corrected, 1.0)
    metrics = [
        *_damping_metrics(corrected, printed, delta_h),
        *_fit_metrics(corrected, printed, delta_h),
        _trend_metric(corrected, printed, delta_h),
        _valve_metric(corrected, printed, delta_h),
    ]
    return Reproduction(
        "printed_delta_h",
        "The printed delta_h = 0.76 against the corrected 0.0455 (errata item 8)",
        "Table 3-IV: delta_h = 0.76 as printed; phact computes (A_h/A_p) P_hl*/P* = 0.0455.",
        "Each damper-dependent result the thesis gives a number for, computed twice with the "
        "same drive as its own metric: 'ours' with the printed delta_h = 0.76 (rho_oil scaled "
        f"by {factor:.3g}, so the damper's c of eq. 5.6 is {factor:.3g} times larger), "
        f"'expected' with the corrected {delta_h:.3g} that every other section uses. These "
        "metrics count under their own parameter set in the status table, so the table shows "
        "what the correction decides. Damper-dependent results with no thesis number (the "
        "deceleration times of Fig. 3-13, Fig. 3-14's limit cycles with the damper, Fig. "
        "4-10's responses, the damper sweep of the parameter loci, the impedance map's open-loop "
        "damping) are not repeated here: without a thesis number there is nothing for the "
        "correction to decide.",
        metrics=metrics,
        settings={"parameter sets": f"{THESIS_SET} (delta_h = {delta_h:.3g}) and "
                  f"{PRINTED_SET} (rho_oil x {factor:.3g})"},
    )
