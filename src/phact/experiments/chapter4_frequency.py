"""Chapter 4's frequency responses (Figs. 4-3 to 4-5) on the non-linear model, and their fits.

The thesis drove its hardware with sine currents and fitted eq. 4.7 to the velocity responses
(Fig. 4-6, Table 4-I). Its plots are lost; here the non-linear model with friction stands in
for the hardware, so the families show what the model predicts (amplitude dependence, motion
halted at high frequency) and the fits give the G_o and B_o a thesis-style identification of
the model would find, set beside Table 4-I's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from phact.analysis.linear.frf_data import FrequencyResponseData
from phact.analysis.linear.frf_fit import FrequencyResponseFit, fit_velocity_response
from phact.analysis.testbench.frequency_test import (
    SimulatedFrequencyResponse,
    simulate_frequency_response,
)
from phact.elements.damper import coulomb_describing_function_damping, describing_function_damping
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.poles import PoleMap
from phact.loads import RigidPayload
from phact.model.linear import open_loop
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    load_linear_parameters,
    load_parameter_set,
)
from phact.parameters import load_payload as _load_payload
from phact.parameters.reference import air_compliance
from phact.units import convert

__all__ = [
    "FLOW_GAIN_DOC",
    "FLOW_GAIN_REASON",
    "FREQUENCIES",
    "BodeFamily",
    "Variant",
    "damper_case_fits",
    "damping_family",
    "fit_variant",
    "fitted_models",
    "fitted_poles",
    "mass_family",
    "pressure_family",
]

LINEAR_SET = "thesis1983_linear"
FREQUENCIES = tuple(float(f) for f in np.geomspace(1.0, 40.0, 14))
"""Test frequencies, Hz: the thesis's responses reach past the ~20 Hz where friction halts the
ram (Sec. 4.3)."""
AMPLITUDE = 2e-3
"""Sine current amplitude, A (0.2 I*): the thesis gives none; large enough to keep the ram
moving below ~20 Hz, small enough to stay off the stops at 1 Hz."""
HALTING_CLAIM = 20.0
"""Sec. 4.3, p. 72: with M_L = 0 at 110 psig, static friction halts motion 'above
approximately 20 hz', Hz; the thesis gives no current amplitude."""
HALTING_AMPLITUDES = (1e-3, 2e-3, 3e-3, 4e-3, 6e-3, 8e-3, 10e-3)
"""Current amplitudes (A) across which the halting frequency is shown: 0.1 I* to the rated
current, a plausible range for the thesis's unstated drive."""
HALTING_FREQUENCIES = tuple(float(f) for f in np.geomspace(5.0, 60.0, 25))
"""Test frequencies (Hz) of the halting sweep: 5 Hz (moving at every amplitude) to 60 Hz
(halted at every amplitude), 11 % apart."""
FIT_LIMIT = 20.0
"""Highest frequency (Hz) used in the second-order fit, as the thesis's data stopped there."""
FIT_MAX_STUCK = 0.25
FIT_MAX_DISTORTION = 0.25
"""Points where friction holds the ram for more than a quarter of the time, or bends the
velocity that far from a sine, are no linear response: the fits leave them out, as the
thesis says such points are 'difficult to evaluate' (Sec. 4.3)."""


@dataclass(frozen=True)
class BodeFamily(FigureData):
    """Figs. 4-3 to 4-5: a family of the non-linear model's frequency responses, the models
    fitted to each, and the fitted second order drawn on a fine grid."""

    responses: dict[str, SimulatedFrequencyResponse]
    """Each curve's simulated sine test by its legend label: v/I [m/(s A)] at each test
    frequency [Hz], with the flags of the points friction halted or an end stop touched."""
    fits: dict[tuple[str, int], FrequencyResponseFit]
    """(label, order) -> the fit to that curve: order 2 is eq. 4.7, order 3 eq. 4.6 with
    the spool lag; a fit that failed is absent."""
    models: dict[str, tuple[np.ndarray, np.ndarray]]
    """label -> (frequency [Hz], v/I [complex, m/(s A)]) of its second-order fit on a fine
    grid, drawn as lines."""


@dataclass(frozen=True)
class Variant:
    """One curve of a family: an actuator, its payload mass (kg) and the current amplitude."""

    label: str
    actuator: ActuatorParameters
    payload_mass: float
    amplitude: float = AMPLITUDE
    table_case: str | None = None


def _base() -> ActuatorParameters:
    return load_parameter_set(THESIS_SET)


def _thesis_payload_mass() -> float:
    return _load_payload(THESIS_SET).mass


def fit_variant(variant: Variant, response: SimulatedFrequencyResponse,
                order: int) -> FrequencyResponseFit:
    """Eq. 4.7 (order 2) or 4.6 (order 3) fitted to one curve as the thesis fitted its
    hardware: points friction leaves sinusoidal, up to 20 Hz for the second order."""
    usable = (response.usable() & (response.stuck_fraction <= FIT_MAX_STUCK)
              & (np.nan_to_num(response.distortion, nan=1.0) <= FIT_MAX_DISTORTION))
    if order == 2:
        usable &= response.frequency <= FIT_LIMIT
    data = FrequencyResponseData(response.frequency[usable], response.response[usable],
                                 label=variant.label)
    a = variant.actuator
    return fit_velocity_response(
        data, piston_area=a.piston_area, total_mass=a.actuator_mass + variant.payload_mass,
        air_compliance=air_compliance(a),
        spool_time_constant=a.spool_time_constant if order == 3 else None,
    )


def _run_family(key: str, variants: list[Variant]):
    responses, fits, metrics = {}, {}, []
    for variant in variants:
        response = simulate_frequency_response(
            variant.actuator, RigidPayload(variant.payload_mass, 0.0), FREQUENCIES,
            variant.amplitude, label=variant.label,
        )
        responses[variant.label] = response
        tag = variant.label.replace(" ", "").replace("=", "_").replace(",", ".")
        metrics.append(Metric(
            f"{key}.{tag}.lowest_halted_frequency", _lowest_halted(response), "Hz",
            "Sec. 4.3, p. 72: static friction halts motion 'above approximately 20 hz', "
            "stated for M_L = 0 at 110 psig",
            note=f"lowest test frequency at which the ram is stuck 90 % of the time, at "
            f"{variant.amplitude * 1e3:g} mA sine, {_conditions(variant)}; the thesis's 20 Hz "
            "is for M_L = 0 at 110 psig only (fig4_3.M_L_0.00slug)",
        ))
        for order in (2, 3):
            try:
                fits[(variant.label, order)] = fit_variant(variant, response, order)
            except ParameterError as failure:
                metrics.append(Metric(f"{key}.{tag}.fit_order_{order}", math.nan, "1",
                                      "eq. 4.7 / 4.6", note=f"no fit: {failure}"))
        fit = fits.get((variant.label, 2))
        if fit is not None:
            metrics += _fit_metrics(key, tag, variant, fit, response)
    return responses, fits, metrics


FLOW_GAIN_REASON = (  # why a fitted G_o departs from Table 4-I's, and where that is shown
    ". The thesis fitted hardware, whose flow near null the critically lapped orifice model "
    "of Tables 3-II/3-IV does not pass (errata item 31)"
)
FLOW_GAIN_DOC = "docs/thesis-errata.md#chapter-4-linear-analysis"
DAMPING_DOC = "docs/linear.md#why-the-fitted-damping-departs"
DESCRIBING_TOLERANCE = 0.15
"""How close the describing functions' estimate must come to a fitted B_o to explain it."""


def describing_function_estimate(variant: Variant, response: SimulatedFrequencyResponse,
                                 fit: FrequencyResponseFit) -> tuple[float, float]:
    """(B [N s/m], V [m/s]): the damping a sine fit sees: b + b_L, and the damper's
    8 c V/(3 pi) and sliding friction's 4 F_slip/(pi V) (their describing functions) averaged
    over the points the fit used (moving, up to ``FIT_LIMIT``), as a least-squares fit weighs
    them alike; V is their mean velocity amplitude."""
    a = variant.actuator
    used = (response.valid() & (response.frequency <= FIT_LIMIT)
            & (response.velocity_amplitude > 0.0))
    velocities = np.asarray(response.velocity_amplitude[used], dtype=float)
    if velocities.size == 0:
        return math.nan, math.nan
    damping = a.viscous_damping + float(np.mean(
        [describing_function_damping(a.damper_force_coefficient, v)
         + coulomb_describing_function_damping(a.slip, v) for v in velocities]))
    return damping, float(np.mean(velocities))


def _damping_reason(variant: Variant, response: SimulatedFrequencyResponse,
                    fit: FrequencyResponseFit) -> tuple[str, str]:
    """The note's reason for a fitted B_o and the doc that explains it, where the describing
    functions account for the fit within ``DESCRIBING_TOLERANCE`` ("" otherwise)."""
    estimate, velocity = describing_function_estimate(variant, response, fit)
    share = fit.damping / estimate - 1.0
    words = (f". The describing functions over the fitted points (mean velocity amplitude "
             f"{velocity:.3g} m/s: viscous b, the damper's 8 c V/(3 pi), friction's "
             f"4 F_slip/(pi V)) give B = {estimate:.4g} N s/m, {share:+.0%} from the fit")
    explained = abs(share) <= DESCRIBING_TOLERANCE
    return words + ("; Table 4-I's B_o is the hardware's, whose ram moves faster for a "
                    "given current (errata item 31) so friction weighs less"
                    if explained else ""), DAMPING_DOC if explained else ""




def _lowest_halted(response: SimulatedFrequencyResponse) -> float:
    halted = response.frequency[response.halted()]
    return float(halted.min()) if halted.size else math.inf


def _conditions(variant: Variant) -> str:
    a = variant.actuator
    supply = convert(a.supply_pressure - a.atmospheric_pressure, "Pa", "psi")
    damper = f"a_d = {a.damper_opening:g}" if a.damper_installed else "damper removed"
    return (f"M_L = {convert(variant.payload_mass, 'kg', 'slug'):.2f} slug, "
            f"P_s = {supply:.0f} psig, {damper}")


def _halting_metrics(actuator: ActuatorParameters, at_default: float) -> list[Metric]:
    """The halting frequency with M_L = 0 at 110 psig, the thesis's conditions, across
    ``HALTING_AMPLITUDES``: the headline at ``AMPLITUDE`` (``at_default``, from the family's
    grid) against the thesis's 20 Hz, explained where the sweep brackets it."""
    sweep = {}
    for amplitude in HALTING_AMPLITUDES:
        response = simulate_frequency_response(
            actuator, RigidPayload(0.0, 0.0), HALTING_FREQUENCIES, amplitude)
        sweep[amplitude] = _lowest_halted(response)
    finite = [f for f in sweep.values() if math.isfinite(f)]
    brackets = bool(finite) and min(finite) <= HALTING_CLAIM <= max(sweep.values())
    where = [a for a, f in sweep.items() if f >= HALTING_CLAIM]
    crossing = (f"it reaches 20 Hz from about {where[0] * 1e3:g} mA" if where
                else "it stays below 20 Hz")
    span = (f"across {HALTING_AMPLITUDES[0] * 1e3:g}-{HALTING_AMPLITUDES[-1] * 1e3:g} mA it "
            f"moves from {min(sweep.values()):.3g} to {max(sweep.values()):.3g} Hz and "
            f"{crossing} (fig4_3.halting_vs_amplitude.*)")
    conditions = "M_L = 0, P_s = 110 psig, damper removed"
    metrics = [Metric(
        "fig4_3.M_L_0.00slug.lowest_halted_frequency", at_default, "Hz",
        "Sec. 4.3, p. 72: static friction halts motion 'above approximately 20 hz' with M_L = 0 "
        "at 110 psig", thesis=HALTING_CLAIM,
        note=f"lowest test frequency at which the ram is stuck 90 % of the time, at "
        f"{AMPLITUDE * 1e3:g} mA sine, {conditions}. The thesis gives no amplitude: {span}",
        explained_by=("docs/report.md#the-friction-halting-frequency-sec-43" if brackets
                      else ""),
    )]
    for amplitude, frequency in sweep.items():
        metrics.append(Metric(
            f"fig4_3.halting_vs_amplitude.{amplitude * 1e3:g}mA", frequency, "Hz",
            "Sec. 4.3, p. 72 (no amplitude given)",
            note=f"lowest of {len(HALTING_FREQUENCIES)} test frequencies "
            f"{HALTING_FREQUENCIES[0]:g}-{HALTING_FREQUENCIES[-1]:g} Hz at which the ram is "
            f"stuck 90 % of the time, {amplitude * 1e3:g} mA sine, {conditions}",
        ))
    return metrics


def _fit_metrics(key: str, tag: str, variant: Variant, fit: FrequencyResponseFit,
                 response: SimulatedFrequencyResponse):
    table = (load_linear_parameters(LINEAR_SET, variant.table_case)
             if variant.table_case else None)
    source = (f"Table 4-I, p. 74 ({variant.table_case})" if table
              else "Fig. 4-6 (lost): a second-order fit per response")
    metrics = []
    for name, unit, thesis_unit, value, std, printed in (
        ("flow_gain", "m**5/(s*A)", "ft**5/(s*mA)", fit.flow_gain, fit.flow_gain_std,
         table.flow_gain if table else None),
        ("damping", "N*s/m", "lbf*s/ft", fit.damping, fit.damping_std,
         table.damping if table else None),
    ):
        reason, doc = ((FLOW_GAIN_REASON, FLOW_GAIN_DOC) if name == "flow_gain"
                       else _damping_reason(variant, response, fit))
        metrics.append(Metric(
            f"{key}.{tag}.fitted_{name}", value, unit, source, thesis=printed,
            note=f"eq. 4.7 fitted to the non-linear model's response up to {FIT_LIMIT:g} Hz "
            f"where friction leaves it sinusoidal, C_1 = 0; ± {std:.2g} {unit} (1 σ); rms "
            f"misfit {fit.rms_relative_error:.0%}; {variant.amplitude * 1e3:g} mA sine, "
            f"{_conditions(variant)}" + (reason if printed is not None else ""),
            explained_by=doc if printed is not None else "",
            thesis_unit=thesis_unit, ours_in_thesis_unit=convert(value, unit, thesis_unit),
            thesis_in_thesis_unit=None if printed is None else convert(printed, unit,
                                                                       thesis_unit),
        ))
    metrics.append(Metric(
        f"{key}.{tag}.fitted_natural_frequency", fit.natural_frequency, "rad/s",
        "Fig. 4-6 (lost): open-loop poles of each fit",
        note=f"{fit.natural_frequency / (2 * math.pi):.3g} Hz, damping ratio "
        f"{fit.damping_ratio:.3g}",
    ))
    return metrics


def fitted_models(fits: dict, order: int = 2) -> dict:
    """label -> (frequency [Hz], v/I [complex]) of each fit of ``order`` on a fine grid."""
    grid = np.geomspace(0.5, 60.0, 200)
    return {label: (grid, fit.response(grid)) for (label, o), fit in fits.items() if o == order}


def _reproduction(key: str, title: str, caption: str, note: str, variants: list[Variant],
                  settings: dict[str, str]) -> Reproduction:
    responses, fits, metrics = _run_family(key, variants)
    return Reproduction(
        key, title, caption, note, metrics=metrics,
        data=BodeFamily(responses, fits, fitted_models(fits)),
        settings={"current": f"{AMPLITUDE * 1e3:g} mA sine, open loop",
                  "frequencies": f"{FREQUENCIES[0]:g} to {FREQUENCIES[-1]:g} Hz, "
                  f"{len(FREQUENCIES)} points", **settings},
    )


_NOTE = (
    "Sine servo current into the non-linear model with friction (standing in for the lost "
    "hardware traces); points are the velocity fundamentals, hollow where friction halts the "
    "ram; lines are eq. 4.7 fitted to each curve where friction leaves the response "
    "sinusoidal (stuck under 25 % of the time, distortion under 25 %), up to 20 Hz."
)


def mass_family() -> Reproduction:
    """Fig. 4-3: payloads of 0, half and the whole 0.32 slug, damper removed; and the full
    payload at half and twice the current, to show the amplitude dependence."""
    actuator = _base().with_overrides(damper_installed=False)
    full = _thesis_payload_mass()
    variants = [Variant(f"M_L = {convert(m, 'kg', 'slug'):.2f} slug", actuator, m)
                for m in (0.0, 0.5 * full, full)]
    variants += [Variant(f"M_L = 0.32 slug, {a * 1e3:g} mA", actuator, full, a)
                 for a in (0.5 * AMPLITUDE, 2 * AMPLITUDE)]
    rep = _reproduction(
        "fig4_3", "Frequency response, variable mass",
        "Figure 4-3: Experimental frequency response - Variable mass/no hydraulic damping.",
        _NOTE + " Two extra curves at half and twice the current show the amplitude "
        "dependence the thesis reports.", variants, {"damper": "removed"},
    )
    ratio = _amplitude_ratio(rep, "M_L = 0.32 slug, 1 mA", "M_L = 0.32 slug, 4 mA")
    headline = "fig4_3.M_L_0.00slug.lowest_halted_frequency"
    default = next(m.ours for m in rep.metrics if m.name == headline)
    halting = _halting_metrics(actuator, default)
    rep = replace(rep, metrics=[halting[0] if m.name == headline else m for m in rep.metrics]
                  + halting[1:])
    return _with_metric(rep, Metric(
        "fig4_3.amplitude_dependence", ratio, "1",
        "Sec. 4.3, p. 71: 'the response is amplitude dependent'",
        note="|v/I| at 1 mA over |v/I| at 4 mA, averaged over 2-10 Hz (1 if linear)",
    ))


def _amplitude_ratio(rep: Reproduction, small: str, large: str) -> float:
    responses = rep.figure_data(BodeFamily).responses
    low, high = responses[small], responses[large]
    band = (low.frequency >= 2.0) & (low.frequency <= 10.0)
    return float(np.mean(np.abs(low.response[band]) / np.abs(high.response[band])))


def _with_metric(rep: Reproduction, metric: Metric) -> Reproduction:
    return replace(rep, metrics=[*rep.metrics, metric])


def pressure_family(gauge_pressures: tuple[float, ...] = (40.0, 75.0, 110.0)) -> Reproduction:
    """Fig. 4-4: supply pressures (psig) with the 0.32 slug payload, damper removed."""
    actuator = _base().with_overrides(damper_installed=False)
    variants = [
        Variant(f"P_s = {p:g} psig", actuator.with_supply_pressure(
            convert(p, "psi", "Pa") + actuator.atmospheric_pressure), _thesis_payload_mass())
        for p in gauge_pressures
    ]
    return _reproduction(
        "fig4_4", "Frequency response, variable supply pressure",
        "Figure 4-4: Experimental frequency response – Variable pressure/no hydraulic damping.",
        _NOTE + " P_av and rho_av scale with the supply (Table 3-IV's p_av, r_rho).",
        variants, {"damper": "removed", "payload": "0.32 slug"},
    )


@cache
def damping_family() -> Reproduction:
    """Fig. 4-5: damper removed, a_d = 1.0 and a_d = 0.63 with the 0.32 slug payload: the
    three cases of Table 4-I, whose G_o and B_o the fits are compared with. Cached: Fig. 4-6
    reuses its fits."""
    base = _base()
    cases = (("damper removed", base.with_overrides(damper_installed=False), "no_damper"),
             ("a_d = 1.0", base.with_overrides(damper_opening=1.0), "damper_1.0"),
             ("a_d = 0.63", base.with_overrides(damper_opening=0.63), "damper_0.63"))
    variants = [Variant(label, a, _thesis_payload_mass(), table_case=case)
                for label, a, case in cases]
    return _reproduction(
        "fig4_5", "Frequency response, variable hydraulic damping",
        "Figure 4-5: Experimental frequency response – Variable hydraulic damping.",
        _NOTE + " The fitted G_o and B_o are set beside Table 4-I's, which the thesis fitted "
        "to hardware.", variants, {"payload": "0.32 slug"},
    )


def damper_case_fits(base: ActuatorParameters) -> dict[str, FrequencyResponseFit]:
    """Eq. 4.7 fitted to ``base``'s responses with the damper at a_d = 1.0 and 0.63 (Table
    4-I's damped cases, by their case name) as in Fig. 4-5: the 0.32 slug payload, the
    family's current and frequencies. A case whose fit fails is absent."""
    fits = {}
    for opening, case in ((1.0, "damper_1.0"), (0.63, "damper_0.63")):
        variant = Variant(case, base.with_overrides(damper_installed=True,
                                                    damper_opening=opening),
                          _thesis_payload_mass(), table_case=case)
        response = simulate_frequency_response(
            variant.actuator, RigidPayload(variant.payload_mass, 0.0), FREQUENCIES,
            variant.amplitude, label=variant.label)
        try:
            fits[case] = fit_variant(variant, response, 2)
        except ParameterError:
            continue
    return fits


def fitted_poles() -> Reproduction:
    """Fig. 4-6: the open-loop poles of the second-order fits of the damping family beside
    those of Table 4-I."""
    family = damping_family()
    poles, metrics = {}, []
    table_poles = {}
    for (label, order), fit in family.figure_data(BodeFamily).fits.items():
        if order != 2:
            continue
        poles[f"fit: {label}"] = fit.poles
    for case in ("no_damper", "damper_1.0", "damper_0.63"):
        lp = load_linear_parameters(LINEAR_SET, case)
        table_poles[case] = {
            "Table 4-I": open_loop(lp, spool_dynamics=False, with_position=False).poles()
        }
    for metric in family.metrics:
        if "fitted_" in metric.name:
            metrics.append(replace(metric, name=metric.name.replace("fig4_5", "fig4_6")))
    return Reproduction(
        "fig4_6", "Open-loop poles of the fits",
        "Figure 4-6: Placement of open-loop poles corresponding to experimental frequency "
        "responses.",
        "Poles of eq. 4.7 fitted to the non-linear model's responses (circles) beside those of "
        "Table 4-I (crosses), which the thesis fitted to its hardware.",
        metrics=metrics, data=PoleMap(table_poles, poles),
    )
