"""The calibrated rig (``thesis1983_rig``) beside the thesis's model, against the hardware's words.

Three reproductions, each measured on the rig set and, where the thesis's model answers the
same question differently, on ``thesis1983`` beside it (docs/rig.md):

- ``rig_table4_1``: the thesis's identification (a sine test, eq. 4.7 fitted up to 20 Hz) run
  on the rig set, set against Table 4-I's G_o and B_o, Fig. 3-12's f_out = 0.82 and Sec.
  4.3's friction halting near 20 Hz: the numbers the rig set was fitted to, and how well it
  fits them (``phact.experiments.rig_calibration``);
- ``rig_force_loop``: the force loop's stability limit (Sec. 4.4.2): the highest force gain
  that still settles at the compliant end, where the oscillation starts and at what frequency,
  at the set's supply, at about 10 psig, and with the damper removed;
- ``rig_table5_1``: Table 5-I's map measured on the rig set (``chapter5_map``), its metrics
  named ``rig.impedance.*``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from phact.analysis.testbench.frequency_test import simulate_frequency_response
from phact.analysis.testbench.impedance_test import (
    ImpedanceMeasurement,
    ImpedanceTest,
    disturbance_for,
    measure_impedances,
)
from phact.control import ImpedanceController
from phact.errors import ParameterError
from phact.experiments import chapter4_frequency as frequency
from phact.experiments import chapter5_map
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.rig_calibration import (
    DAMPER_CASES,
    RIG_SET,
    TARGETS,
    case_actuator,
    halting_frequency,
    smooth_fit,
    steady_force,
)
from phact.loads import RigidPayload
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.files import read_document
from phact.signals import Step
from phact.units import convert, parse_quantity

__all__ = [
    "FORCE_GAINS_MA_PER_LBF",
    "ForceLoopLimits",
    "force_loop_limits",
    "rig_frequency_response",
    "rig_impedance",
    "sine_test_amplitude",
]

FORCE_GAINS_MA_PER_LBF = tuple(float(g) for g in np.geomspace(0.01, 10.0, 31))
"""Force gains K_aK_F tried (mA/lbf), log-spaced over three decades."""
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


def rig_frequency_response() -> Reproduction:
    """The thesis's identification run on the rig set: Table 4-I, Fig. 3-12, Sec. 4.3."""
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
        table = load_linear_parameters(frequency.LINEAR_SET, case)
        try:
            fit = smooth_fit(variant, response)
        except ParameterError as failure:
            metrics.append(Metric(f"rig.table4_1.{case}.fit", math.nan, "1", "eq. 4.7",
                                  note=f"no fit: {failure}"))
            continue
        fits[(case, 2)] = fit
        for name, unit, thesis_unit, value, std, printed in (
            ("flow_gain", "m**5/(s*A)", "ft**5/(s*mA)", fit.flow_gain, fit.flow_gain_std,
             table.flow_gain),
            ("damping", "N*s/m", "lbf*s/ft", fit.damping, fit.damping_std, table.damping),
        ):
            metrics.append(Metric(
                f"rig.table4_1.{case}.fitted_{name}", value, unit,
                f"Table 4-I, p. 74 ({case})", thesis=printed,
                note=f"eq. 4.7 fitted to the rig set's sine test at {amplitude * 1e3:.3g} mA "
                f"(identified with the set), payload {convert(payload, 'kg', 'slug'):.2f} "
                f"slug, up to {frequency.FIT_LIMIT:g} Hz; +- {std:.2g} {unit} (1 sigma); one "
                f"of the targets the set was fitted to (+-10 %)",
                thesis_unit=thesis_unit, ours_in_thesis_unit=convert(value, unit, thesis_unit),
                thesis_in_thesis_unit=convert(printed, unit, thesis_unit),
            ))
    halting = halting_frequency(responses["no_damper"])
    metrics.append(Metric(
        "rig.sec_4_3.halting_frequency", halting, "Hz", _target("halting_frequency").source,
        thesis=20.0,
        note=f"frequency where the ram is stuck 90 % of the time, interpolated between test "
        f"frequencies; damper removed, {amplitude * 1e3:.3g} mA, 0.32 slug; fitted to it "
        "(+-15 %)",
    ))
    metrics.append(Metric(
        "rig.fig3_12.steady_force", steady_force(rig), "1", _target("steady_force").source,
        thesis=0.82,
        note="f_out = steady sensor force / (A_p P*) of the immobilized, centred ram at rated "
        "current (damper fitted); fitted to it (+-0.01)",
    ))
    metrics = [replace(m, parameter_set=RIG_SET) for m in metrics]
    return Reproduction(
        "rig_table4_1", "The rig set's frequency response and Table 4-I",
        "Table 4-I and Figure 4-5, on the calibrated rig set",
        "The rig set (thesis1983 with the valve's flow gain, leakage, viscous damping and "
        "damper discharge coefficient identified) driven with the sine current identified "
        "with it; eq. 4.7 fitted to each case as the thesis fitted its hardware, with points "
        "that friction disturbs weighted down (docs/rig.md).",
        metrics=metrics,
        data=frequency.BodeFamily(responses, fits, frequency.fitted_models(fits)),
        settings={"parameter set": RIG_SET,
                  "current": f"{amplitude * 1e3:.3g} mA sine, open loop",
                  "payload": f"{convert(payload, 'kg', 'slug'):.2f} slug"},
    )


# ----- the force loop's limit ----------------------------------------------------------------


@dataclass(frozen=True)
class ForceLoopLimits(FigureData):
    """Each (set, configuration)'s impedance tests along the force gain at the soft end."""

    force_gains: tuple[float, ...]
    """K_aK_F tried, A/N."""
    verdicts: dict[tuple[str, str], tuple[str, ...]]
    """(set, configuration) -> the verdict at each force gain."""
    onset_runs: dict[tuple[str, str], object]
    """(set, configuration) -> the SimulationResult at the first unstable gain."""


def _configured(actuator: ActuatorParameters, configuration: str) -> ActuatorParameters:
    if configuration == "low_supply":
        return actuator.with_supply_pressure(convert(LOW_SUPPLY_PSIA, "psi", "Pa"))
    if configuration == "damper_removed":
        return actuator.with_overrides(damper_installed=False)
    return actuator


def _sweep(actuator: ActuatorParameters, payload: float) -> list[ImpedanceMeasurement]:
    stiffness = convert(SOFT_STIFFNESS_LBF_PER_FT, "lbf/ft", "N/m")
    force = disturbance_for(actuator, stiffness)
    tests = [ImpedanceTest(actuator, ImpedanceController(Step(0.0), stiffness,
                                                         convert(g, "mA/lbf", "A/N")),
                           payload, force) for g in FORCE_GAINS_MA_PER_LBF]
    return measure_impedances(tests, keep_runs=True)


def _limit(measurements: list[ImpedanceMeasurement]) -> int | None:
    """Index of the first force gain that is not stable above the lowest stable one (at the
    lowest gains friction holds the ram or a slow servo creeps: no stability limit); None if
    every gain from there up is stable, 0 if none is."""
    stable = [m.stable for m in measurements]
    if not any(stable):
        return 0
    start = stable.index(True)
    for index in range(start, len(stable)):
        if not stable[index]:
            return index
    return None


def oscillation_frequency(run) -> float:
    """The dominant frequency (Hz) of the ram's velocity over the second half of a run: its
    spectrum's peak, zero-padded to 0.05 Hz bins (the mean and trend removed)."""
    time, velocity = run.time, run["velocity"]
    late = time >= 0.5 * time[-1]
    grid = np.linspace(time[late][0], time[-1], int(late.sum()))
    samples = np.interp(grid, time, velocity)
    samples = samples - np.polyval(np.polyfit(grid, samples, 1), grid)
    spacing = grid[1] - grid[0]
    size = max(samples.size, round(20.0 / spacing))
    spectrum = np.abs(np.fft.rfft(samples * np.hanning(samples.size), n=size))
    frequencies = np.fft.rfftfreq(size, spacing)
    return float(frequencies[1 + int(np.argmax(spectrum[1:]))])


def force_loop_limits() -> Reproduction:
    """Sec. 4.4.2: the highest stable force gain at the compliant end, the oscillation past
    it, at the set's supply, at about 10 psig and without the damper; rig and thesis model."""
    gains = FORCE_GAINS_MA_PER_LBF
    verdicts, onsets, metrics = {}, {}, []
    limits: dict[tuple[str, str], float] = {}
    for set_name in (RIG_SET, THESIS_SET):
        base, payload = load_parameter_set(set_name), load_payload(set_name).mass
        for configuration in CONFIGURATIONS:
            found = _sweep(_configured(base, configuration), payload)
            verdicts[(set_name, configuration)] = tuple(m.verdict for m in found)
            first = _limit(found)
            limits[(set_name, configuration)] = (
                gains[-1] if first is None else math.nan if first == 0 else gains[first - 1])
            if first is not None and found[first].run is not None:
                onsets[(set_name, configuration)] = found[first].run
    metrics += _force_loop_metrics(limits, onsets)
    return Reproduction(
        "rig_force_loop", "The force loop's stability limit, rig and model",
        "Section 4.4.2: unstable behaviour at high force gains, a high-frequency oscillation",
        f"Impedance tests (a step force on the 0.32 slug payload) at the compliant end, K_x = "
        f"{SOFT_STIFFNESS_LBF_PER_FT:g} lbf/ft, K_v = 0, for {len(gains)} force gains from "
        f"{gains[0]:g} to {gains[-1]:g} mA/lbf: the highest gain still stable, and the "
        "oscillation at the next. On the rig set and on the thesis's model.",
        metrics=metrics,
        data=ForceLoopLimits(tuple(convert(g, "mA/lbf", "A/N") for g in gains), verdicts,
                             onsets),
        settings={"sets": f"{RIG_SET}, {THESIS_SET}",
                  "K_x": f"{SOFT_STIFFNESS_LBF_PER_FT:g} lbf/ft", "K_v": "0",
                  "supplies": f"the set's, and {LOW_SUPPLY_PSIA:g} psia",
                  "damper": "fitted at a_d = 1.0, and removed"},
    )


def _gain_metric(set_name: str, name: str, value: float, source: str, note: str) -> Metric:
    return Metric(name, convert(value, "mA/lbf", "A/N") if math.isfinite(value) else value,
                  "A/N", source, note=note, thesis_unit="mA/lbf",
                  ours_in_thesis_unit=value, parameter_set=set_name)


def _force_loop_metrics(limits: dict, onsets: dict) -> list[Metric]:
    metrics = []
    top = FORCE_GAINS_MA_PER_LBF[-1]
    for set_name, prefix in ((RIG_SET, f"rig.{FORCE_LOOP}"), (THESIS_SET, FORCE_LOOP)):
        for configuration in CONFIGURATIONS:
            limit = limits[(set_name, configuration)]
            run = onsets.get((set_name, configuration))
            past = (f"; past it, an oscillation at {oscillation_frequency(run):.3g} Hz"
                    if run is not None
                    else f"; stable up to the largest gain tried, {top:g} mA/lbf")
            metrics.append(_gain_metric(
                set_name, f"{prefix}.{configuration}.max_stable_force_gain", limit,
                "Sec. 4.4.2, p. 79: 'unstable behavior at high force gains characterized by a "
                "high frequency oscillation'",
                f"{set_name}, {configuration.replace('_', ' ')}: highest K_aK_F whose step-"
                f"force test at K_x = {SOFT_STIFFNESS_LBF_PER_FT:g} lbf/ft stays stable{past}",
            ))
            if run is not None:
                metrics.append(Metric(
                    f"{prefix}.{configuration}.oscillation_frequency",
                    oscillation_frequency(run), "Hz",
                    "Sec. 4.4.2, p. 79: 'a high frequency oscillation'",
                    note=f"{set_name}: dominant frequency of the ram's velocity over the "
                    "second half of the test at the first unstable force gain",
                    parameter_set=set_name,
                ))
    rig = {c: limits[(RIG_SET, c)] for c in CONFIGURATIONS}
    metrics.append(Metric(
        f"rig.{FORCE_LOOP}.low_supply_gain_ratio", rig["low_supply"] / rig["nominal"], "1",
        "Sec. 4.4.2, p. 80: lowering the supply to about 10 psig allowed 'a higher force gain'",
        note="highest stable K_aK_F at 24.7 psia over that at 125 psia, rig set (> 1: the "
        "thesis's observation)", parameter_set=RIG_SET,
    ))
    metrics.append(Metric(
        f"rig.{FORCE_LOOP}.damper_gain_ratio", rig["nominal"] / rig["damper_removed"], "1",
        "Sec. 6.2.3, p. 110: hydraulic damping 'does not attenuate the high frequency "
        "oscillations observed at high force gains'",
        note="highest stable K_aK_F with the damper fitted over that with it removed, rig set "
        "(<= 1: the damper buys no force gain)", parameter_set=RIG_SET,
    ))
    return metrics


# ----- Table 5-I on the rig ------------------------------------------------------------------


RIG_PLANE_POINTS = 40
"""The rig's fine (K_x, K_aK_F) plane: 40 x 40 (the thesis model's is 100 x 100)."""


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
