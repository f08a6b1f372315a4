"""The calibrated rig (``thesis1983_rig``) beside the thesis's model, against the hardware's words.

Three reproductions, each measured on the rig set and, where the thesis's model answers the
same question differently, on ``thesis1983`` beside it (docs/rig.md):

- ``rig_table4_1``: the thesis's identification (a sine test, eq. 4.7 fitted up to 20 Hz) run
  on the rig set, set against Table 4-I's G_o and B_o, Fig. 3-12's f_out = 0.82 and Sec.
  4.3's friction halting near 20 Hz: the numbers the rig set was fitted to, and how well it
  fits them (``phact.experiments.rig_calibration``);
- ``rig_force_loop``: the force loop's stability limit (Sec. 4.4.2): the force gain at which
  the rest state at the compliant end goes unstable (``phact.analysis.testbench.small_signal``)
  and the frequency of the oscillation, at the set's supply, at about 10 psig and with the
  damper removed; and a run past the limit;
- ``rig_table5_1``: Table 5-I's map measured on the rig set (``chapter5_map``), its metrics
  named ``rig.impedance.*``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from phact.analysis.testbench.frequency_test import simulate_frequency_response
from phact.analysis.testbench.small_signal import StabilityLimit, rest_poles, stability_limit
from phact.control import ImpedanceController
from phact.errors import ParameterError
from phact.experiments import chapter4_frequency as frequency
from phact.experiments import chapter5_map
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.rig_calibration import (
    DAMPER_CASES,
    RIG_SET,
    TARGETS,
    bandwidth,
    case_actuator,
    halting_frequency,
    saturation_flow,
    smooth_fit,
    steady_force,
)
from phact.loads import RigidPayload, ShakenPayload
from phact.model.null import null_equilibrium_pressure
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.files import read_document
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert, parse_quantity

__all__ = [
    "ForceLoopLimits",
    "force_loop_limits",
    "rig_frequency_response",
    "rig_impedance",
    "sine_test_amplitude",
]

SOFT_STIFFNESS_LBF_PER_FT = 30.0
"""The compliant end's K_x (lbf/ft): the softest spring of Table 5-I's grid, where the thesis
says backdrivability is limited by 'the maximum force gain realizable without exciting the high
frequency ... oscillations described in Section 4.4.2' (Sec. 5.5.1)."""
LOW_SUPPLY_PSIA = chapter5_map.LOW_SUPPLY_PSIA
FORCE_LOOP = "force_loop_4_4_2"
"""The force loop's metrics: ``force_loop_4_4_2.*`` on the thesis's model, ``rig.`` before it
on the rig set."""
CONFIGURATIONS = ("nominal", "low_supply", "damper_removed")
"""The force loop's cases: the set as it is (125 psia, damper fitted at a_d = 1), about 10 psig
(24.7 psia), and the damper removed."""


def sine_test_amplitude(parameter_set: str = RIG_SET) -> float:
    """The sine test's current amplitude (A) identified with a calibrated set (its
    ``[calibration]`` table); chapter 4's 2 mA for a set without one."""
    document, _ = read_document(parameter_set)
    entry = document.get("calibration", {}).get("sine_test_amplitude")
    if entry is None:
        return frequency.AMPLITUDE
    return parse_quantity(entry["value"], "[current]", "calibration.sine_test_amplitude")


# ----- Table 4-I on the rig ------------------------------------------------------------------


def _target(name: str):
    return next(t for t in TARGETS if t.name == name)


_FITTED = "docs/rig.md#what-was-identified-and-from-what"
"""Where the fit's residuals are shown: a fitted target within 1.5 sigma of its thesis number
departs within the uncertainty the identification took for it."""
EXPLAINED_WITHIN = 1.5
"""Sigmas within which a fitted target's departure counts as explained by its uncertainty."""

_TARGET_METRICS = {
    "null_pressure_ratio": ("rig.null_3_3_5_2.pressure_ratio", "1", ""),
    "steady_force": ("rig.fig3_12.steady_force", "1", ""),
    "bandwidth": ("rig.sec_4_3.bandwidth_without_payload", "Hz", ""),
    "halting_frequency": ("rig.sec_4_3.halting_frequency", "Hz", ""),
    "saturation_flow": ("rig.sec_6_2_1.saturation_flow", "m**3/s", "ft**3/min"),
}
"""The fit's other targets: (metric name, unit, thesis unit)."""


def _fit_target_metric(target_name: str, metric_name: str, value: float, unit: str,
                       thesis_unit: str, note: str) -> Metric:
    """A target the rig set was fitted to, with its residual in sigmas; explained (by the
    uncertainty the fit took for it) where it departs within ``EXPLAINED_WITHIN`` sigmas."""
    target = _target(target_name)
    residual = target.residual(value)
    sigma = (f"{100 * target.relative_sigma:g} %" if target.relative_sigma
             else f"{target.absolute_sigma:g}")
    fields = {"thesis_unit": thesis_unit,
              "ours_in_thesis_unit": convert(value, unit, thesis_unit),
              "thesis_in_thesis_unit": convert(target.thesis, unit, thesis_unit)
              } if thesis_unit else {}
    return Metric(
        metric_name, value, unit, target.source, thesis=target.thesis,
        note=f"{note}; a target the set was fitted to, {residual:+.2f} sigma (sigma {sigma})",
        parameter_set=RIG_SET, origin="fit target",
        explained_by=_FITTED if abs(residual) <= EXPLAINED_WITHIN else "", **fields)


def rig_frequency_response() -> Reproduction:
    """The thesis's tests run on the rig set, against what it was fitted to: Table 4-I's G_o and
    B_o (sine tests, eq. 4.7), the null pressure and f_out of Sec. 3.3.5.2, the bandwidth and
    friction's halting without payload (Sec. 4.3) and the saturation flow (Sec. 6.2.1)."""
    rig = load_parameter_set(RIG_SET)
    amplitude = sine_test_amplitude()
    payload = load_payload(RIG_SET).mass
    responses, fits, metrics = {}, {}, []
    for case in DAMPER_CASES:
        variant = frequency.Variant(case, case_actuator(rig, case), payload, amplitude,
                                    table_case=case)
        response = simulate_frequency_response(variant.actuator, RigidPayload(payload, 0.0),
                                               frequency.FREQUENCIES, amplitude, label=case)
        responses[case] = response
        try:
            fit = smooth_fit(variant, response)
        except ParameterError as failure:
            metrics.append(Metric(f"rig.table4_1.{case}.fit", math.nan, "1", "eq. 4.7",
                                  note=f"no fit: {failure}", parameter_set=RIG_SET))
            continue
        fits[(case, 2)] = fit
        for name, unit, thesis_unit, value, std in (
            ("flow_gain", "m**5/(s*A)", "ft**5/(s*mA)", fit.flow_gain, fit.flow_gain_std),
            ("damping", "N*s/m", "lbf*s/ft", fit.damping, fit.damping_std),
        ):
            metrics.append(_fit_target_metric(
                f"{case}.{name}", f"rig.table4_1.{case}.fitted_{name}", value, unit,
                thesis_unit,
                f"eq. 4.7 fitted to the rig set's sine test at {amplitude * 1e3:.3g} mA "
                f"(identified with the set), payload {convert(payload, 'kg', 'slug'):.2f} "
                f"slug, up to {frequency.FIT_LIMIT:g} Hz; +- {std:.2g} {unit} (1 sigma)"))
    unloaded = simulate_frequency_response(case_actuator(rig, "no_damper"),
                                           RigidPayload(0.0, 0.0), frequency.FREQUENCIES,
                                           amplitude, label="no payload, no damper")
    responses["no payload, no damper"] = unloaded
    for name, value, note in (
        ("bandwidth", bandwidth(unloaded), "-3 dB of |v/I| without payload at 125 psia, the "
         "damper removed"),
        ("halting_frequency", halting_frequency(unloaded), "stuck 90 % of the time from here, "
         "interpolated between test frequencies, without payload at 125 psia, no damper"),
        ("null_pressure_ratio", null_equilibrium_pressure(rig) / rig.supply_pressure,
         "the blocked chambers' rest pressure over supply, where the valve's edges balance"),
        ("steady_force", steady_force(rig), "f_out = steady sensor force / (A_p P*) of the "
         "immobilized, centred ram at rated current (damper fitted)"),
        ("saturation_flow", saturation_flow(rig), "one supply edge at the spool's full travel, "
         "125 psia to atmosphere, by the set's ISO 6358 law, standard air (1.204 kg/m^3)"),
    ):
        metric_name, unit, thesis_unit = _TARGET_METRICS[name]
        metrics.append(_fit_target_metric(name, metric_name, value, unit, thesis_unit, note))
    return Reproduction(
        "rig_table4_1", "The rig set against what it was fitted to",
        "Table 4-I, Figure 4-5, Sections 3.3.5.2, 4.3 and 6.2.1, on the identified rig set",
        "The rig set (thesis1983 with the rig's two-stage servovalve, its ISO 6358 edges open "
        "at null, chambers at their own pressure and lines, identified jointly: docs/rig.md) "
        "driven with the sine current identified with it; eq. 4.7 fitted to each Table 4-I "
        "case as the thesis fitted its hardware, with points that friction disturbs weighted "
        "down, and the same test without payload; every target the set was fitted to, with "
        "its residual in sigmas.",
        metrics=metrics,
        data=frequency.BodeFamily(responses, fits, frequency.fitted_models(fits)),
        settings={"parameter set": RIG_SET,
                  "current": f"{amplitude * 1e3:.3g} mA sine, open loop",
                  "payload": f"{convert(payload, 'kg', 'slug'):.2f} slug (and none)"},
    )


# ----- the force loop's limit ----------------------------------------------------------------


SEARCH_GAINS_MA_PER_LBF = (1e-3, 1e3)
"""The force gains searched for the small-signal limit, mA/lbf."""
CURVE_GAINS = 49
"""Force gains along the growth-rate curve drawn."""
SIMULATED_MARGIN = 10.0
"""The runs that show the oscillation are at this multiple of the rig's limit, where the
rig's rest state grows at about 50/s: fast against the push and the friction's events."""


@dataclass(frozen=True)
class ForceLoopLimits(FigureData):
    """The rest state's fastest growth rate along the force gain, per (set, configuration),
    and two runs at 10 times the rig's limit: the rig's and the thesis model's."""

    force_gains: np.ndarray
    """K_aK_F along the curves, A/N."""
    growth: dict[tuple[str, str], np.ndarray]
    """(set, configuration) -> the largest real part of the rest state's poles, 1/s."""
    limits: dict[tuple[str, str], StabilityLimit]
    """(set, configuration) -> its small-signal limit (gain in A/N)."""
    runs: dict[str, object]
    """Set name -> the backdriven run at 4 times the rig's nominal limit."""


def _configured(actuator: ActuatorParameters, configuration: str) -> ActuatorParameters:
    if configuration == "low_supply":
        return actuator.with_supply_pressure(convert(LOW_SUPPLY_PSIA, "psi", "Pa"))
    if configuration == "damper_removed":
        return actuator.with_overrides(damper_installed=False)
    return actuator


def _builder(actuator: ActuatorParameters, payload: float):
    """A Simulation at rest about the null pressure 0.8 P_s under the soft impedance
    controller, as a function of its force gain (A/N)."""
    stiffness = convert(SOFT_STIFFNESS_LBF_PER_FT, "lbf/ft", "N/m")
    initial = InitialState.at_null(actuator)

    def build(gain: float) -> Simulation:
        return Simulation(actuator, RigidPayload(payload, 0.0),
                          ImpedanceController(Step(0.0), stiffness, gain), initial)

    return build


def oscillation_frequency(run, above: float = 20.0) -> float:
    """The dominant frequency (Hz) above ``above`` Hz of a run's sensor force: its
    spectrum's peak, zero-padded to 0.05 Hz bins, the mean and trend removed."""
    time, force = run.time, run["sensor_force"]
    grid = np.linspace(time[0], time[-1], time.size)
    samples = np.interp(grid, time, force)
    samples = samples - np.polyval(np.polyfit(grid, samples, 1), grid)
    spacing = grid[1] - grid[0]
    size = max(samples.size, round(20.0 / spacing))
    spectrum = np.abs(np.fft.rfft(samples * np.hanning(samples.size), n=size))
    frequencies = np.fft.rfftfreq(size, spacing)
    band = frequencies > above
    return float(frequencies[band][int(np.argmax(spectrum[band]))])


def _growth_curve(build, gains: np.ndarray) -> np.ndarray:
    return np.array([_fastest(rest_poles(build(g))) for g in gains])


def _fastest(poles: np.ndarray) -> float:
    return float(np.max(np.where(np.abs(poles) < 1e-6, -np.inf, poles.real)))


PUSH_FREQUENCY = 2.0
"""Hz of the hand's push in the runs that show the oscillation."""
PUSH_STICTION_MULTIPLE = 1.5
"""The push's amplitude, times the breakaway friction: enough to keep the ram sliding (the
oscillation lives only while it slides: a stuck ram opens the loop through its payload)."""


def _run_at(actuator: ActuatorParameters, payload: float, gain: float):
    """The payload pushed back and forth by a 2 Hz force (a hand backdriving the ram, Sec.
    4.4.2) under the soft impedance controller at ``gain`` A/N."""
    stiffness = convert(SOFT_STIFFNESS_LBF_PER_FT, "lbf/ft", "N/m")
    push = ShakenPayload(mass=payload, force_amplitude=PUSH_STICTION_MULTIPLE
                         * actuator.stiction, frequency=PUSH_FREQUENCY)
    sim = Simulation(actuator, push, ImpedanceController(Step(0.0), stiffness, gain),
                     InitialState.at_null(actuator))
    return sim.run(RUN_DURATION)


def high_frequency_force(run, centre: float) -> float:
    """RMS (N) of a run's sensor force within 30 % of ``centre`` Hz (the spectrum cut
    sharply), over its second half: the oscillation, apart from the broadband steps of
    stick and slip."""
    time, force = run.time, run["sensor_force"]
    late = time >= 0.5 * time[-1]
    grid = np.linspace(time[late][0], time[-1], int(late.sum()))
    samples = np.interp(grid, time, force)
    spectrum = np.fft.rfft(samples - samples.mean())
    frequencies = np.fft.rfftfreq(grid.size, grid[1] - grid[0])
    spectrum[np.abs(frequencies / centre - 1.0) > 0.3] = 0.0
    return float(np.std(np.fft.irfft(spectrum, n=grid.size)))


RUN_DURATION = 2.0
"""Seconds of the runs that show the oscillation: four pushes."""


def force_loop_limits() -> Reproduction:
    """Sec. 4.4.2: the force gain at which the rest state goes unstable at the compliant end,
    and the oscillation's frequency, at the set's supply, at about 10 psig and without the
    damper, on the rig set and on the thesis's model; and a run past the rig's limit."""
    low, high = (convert(g, "mA/lbf", "A/N") for g in SEARCH_GAINS_MA_PER_LBF)
    gains = np.geomspace(low, high, CURVE_GAINS)
    growth, limits, runs = {}, {}, {}
    for set_name in (RIG_SET, THESIS_SET):
        base, payload = load_parameter_set(set_name), load_payload(set_name).mass
        for configuration in CONFIGURATIONS:
            build = _builder(_configured(base, configuration), payload)
            growth[(set_name, configuration)] = _growth_curve(build, gains)
            limits[(set_name, configuration)] = stability_limit(build, low, high)
    shown = SIMULATED_MARGIN * limits[(RIG_SET, "nominal")].gain
    for set_name in (RIG_SET, THESIS_SET):
        runs[set_name] = _run_at(load_parameter_set(set_name), load_payload(set_name).mass,
                                 shown)
    metrics = _force_loop_metrics(limits, runs, shown)
    return Reproduction(
        "rig_force_loop", "The force loop's stability limit, rig and model",
        "Section 4.4.2: unstable behaviour at high force gains, a high-frequency oscillation",
        f"The impedance controller at the compliant end (K_x = {SOFT_STIFFNESS_LBF_PER_FT:g} "
        "lbf/ft, K_v = 0) on the 0.32 slug payload: the fastest growth rate of the model's "
        "rest state (its compiled equations linearized numerically, the ram free, chambers at "
        "0.8 P_s) along the force gain; and, at 10 times the rig's limit on both sets, the "
        "payload backdriven by a 2 Hz push. Top: above zero, the rest state is unstable.",
        metrics=metrics,
        data=ForceLoopLimits(gains, growth, limits, runs),
        settings={"sets": f"{RIG_SET}, {THESIS_SET}",
                  "K_x": f"{SOFT_STIFFNESS_LBF_PER_FT:g} lbf/ft", "K_v": "0",
                  "supplies": f"the set's, and {LOW_SUPPLY_PSIA:g} psia",
                  "damper": "fitted at a_d = 1.0, and removed",
                  "search": f"K_aK_F {SEARCH_GAINS_MA_PER_LBF[0]:g} to "
                  f"{SEARCH_GAINS_MA_PER_LBF[1]:g} mA/lbf, to 1 %"},
    )


def _gain_metric(set_name: str, name: str, value: float, source: str, note: str) -> Metric:
    return Metric(name, value, "A/N", source, note=note, thesis_unit="mA/lbf",
                  ours_in_thesis_unit=convert(value, "A/N", "mA/lbf"),
                  parameter_set=set_name)


_SOURCE_442 = ("Sec. 4.4.2, p. 79: 'unstable behavior at high force gains characterized by a "
               "high frequency oscillation that is not predicted by the linear model, nor by the "
               "more complex nonlinear model'")


def _force_loop_metrics(limits: dict, runs: dict, shown: float) -> list[Metric]:
    metrics = []
    top = SEARCH_GAINS_MA_PER_LBF[1]
    for set_name, prefix in ((RIG_SET, f"rig.{FORCE_LOOP}"), (THESIS_SET, FORCE_LOOP)):
        for configuration in CONFIGURATIONS:
            limit = limits[(set_name, configuration)]
            words = (f"unstable from here, a pair at {limit.frequency:.3g} Hz crossing"
                     if limit.found else f"stable up to the largest gain searched, {top:g} "
                     "mA/lbf (a lower bound)")
            metrics.append(_gain_metric(
                set_name, f"{prefix}.{configuration}.max_stable_force_gain", limit.gain,
                _SOURCE_442,
                f"{set_name}, {configuration.replace('_', ' ')}: the force gain K_aK_F at which "
                f"the rest state (chambers at 0.8 P_s, ram free) of the impedance controller at "
                f"K_x = {SOFT_STIFFNESS_LBF_PER_FT:g} lbf/ft goes unstable: {words}",
            ))
            if limit.found:
                metrics.append(Metric(
                    f"{prefix}.{configuration}.oscillation_frequency", limit.frequency, "Hz",
                    _SOURCE_442, parameter_set=set_name,
                    note=f"{set_name}: the frequency of the pair of poles that crosses into "
                    "the right half plane at the limit",
                ))
    rig = {c: limits[(RIG_SET, c)].gain for c in CONFIGURATIONS}
    metrics.append(Metric(
        f"rig.{FORCE_LOOP}.low_supply_gain_ratio", rig["low_supply"] / rig["nominal"], "1",
        "Sec. 4.4.2, p. 80: lowering the supply to about 10 psig allowed 'a higher force gain'",
        note="the rig's limit at 24.7 psia over that at 125 psia (> 1: the thesis's "
        "observation)", parameter_set=RIG_SET,
    ))
    metrics.append(Metric(
        f"rig.{FORCE_LOOP}.damper_gain_ratio", rig["nominal"] / rig["damper_removed"], "1",
        "Sec. 6.2.3, p. 110: hydraulic damping 'does not attenuate the high frequency "
        "oscillations observed at high force gains'",
        note="the rig's limit with the damper fitted over that with it removed (1: the damper "
        "buys no force gain; its force c|v|v has no slope at rest)", parameter_set=RIG_SET,
    ))
    centre = limits[(RIG_SET, "nominal")].frequency
    for set_name, prefix in ((RIG_SET, f"rig.{FORCE_LOOP}"), (THESIS_SET, FORCE_LOOP)):
        run = runs[set_name]
        metrics.append(Metric(
            f"{prefix}.simulated.oscillation_force", high_frequency_force(run, centre), "N",
            _SOURCE_442, parameter_set=set_name,
            note=f"{set_name}: the payload backdriven by a {PUSH_FREQUENCY:g} Hz push of "
            f"{PUSH_STICTION_MULTIPLE:g} times the breakaway friction at K_aK_F = "
            f"{convert(shown, 'A/N', 'mA/lbf'):.3g} mA/lbf ({SIMULATED_MARGIN:g} times the "
            f"rig's limit): rms of the sensor force within 30 % of the rig's "
            f"{centre:.3g} Hz over the last {RUN_DURATION / 2:g} s; its strongest frequency "
            f"above 20 Hz {oscillation_frequency(run):.3g} Hz",
        ))
    return metrics


# ----- Table 5-I on the rig ------------------------------------------------------------------


RIG_PLANE_POINTS = 16
"""The rig's fine (K_x, K_aK_F) plane: 16 x 16 (the thesis model's is 100 x 100), since its
lines make each test several times dearer."""


def rig_impedance() -> Reproduction:
    """Table 5-I's map on the rig set; metrics ``rig.impedance.*``."""
    table = chapter5_map.reachable_impedance(plane_points=RIG_PLANE_POINTS,
                                             parameter_set=RIG_SET)
    metrics = [replace(m, name=f"rig.{m.name}", parameter_set=RIG_SET) for m in table.metrics]
    return replace(
        table, key="rig_table5_1", metrics=metrics,
        title="Reachable stiffness and damping on the rig set",
        thesis_caption="Table 5-I, on the calibrated rig set",
        note="Table 5-I's step-force map measured on the rig set: its stability limits come "
        "from the rig's own dynamics (docs/rig.md), not from a static reading. "
        + table.note.split(" At low force gain")[0],
    )
