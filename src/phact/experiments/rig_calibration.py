"""The calibrated rig set: its added parameters identified from what the thesis measured.

The thesis characterised its hardware twice: the non-linear model's parameters (Tables 3-II,
3-IV) by matching step responses, and the linear model's G_o and B_o (Table 4-I) by fitting
eq. 4.7 to measured frequency responses (Fig. 4-6). On the thesis's set the two disagree: the
orifice law gives a flow gain 2.6-2.7x below Table 4-I's. `thesis1983_rig` resolves it the way
an engineer calibrates a model to a rig: the values the thesis could not measure directly are
fitted, by weighted least squares, so that the *same* identification the thesis ran on its
hardware (a sine test, eq. 4.7 fitted up to 20 Hz) run on the model gives the thesis's numbers:

- Table 4-I's G_o and B_o for its three damper cases (six numbers, each taken as +-10 %, the
  scatter of a second-order fit to a friction-bound response);
- the immobilized ram's steady force f_out = 0.82 at rated current (Section 3.3.5.2, Fig. 3-12;
  +-0.01, read off a figure);
- static friction halting the ram "above approximately 20 hz" (Section 4.3; +-15 %).

The rig's own parts, beside the thesis's model: its Atchley jet-pipe servovalve (Section 2.2),
whose opening is steep at null and saturates at the linear valve's full opening (the thesis
gives the saturation, about 16 SCFM, Section 6.2.1; ``phact.valves.jet_pipe``), and a
pneumatic line between the valve and each chamber (1 m of 4 mm bore: assumed, the thesis
gives none; Section 4.4.2 blames the rig's high-frequency instability on "transport delay in
the air supply lines").

The free values: the jet-pipe's flow gain at null over the linear valve's (``valve.null_gain``,
which sets G_o), the viscous damping b and the damper's discharge coefficient C_do (B_o
without and with the damper), and the sine test's current amplitude, which the thesis does not
give (with the flow gain and friction it sets where friction halts the ram). f_out = 0.82 is
met by the thesis's own leakage at the valve's full opening, and is kept as a check. Their
1-sigma uncertainties are the weighted least-squares covariance (J^T W J)^-1 at the optimum.

Run ``python -m phact.experiments.rig_calibration`` to repeat it (a few minutes); it prints the
estimates and, with ``--write PATH``, writes the set.
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib.resources import files

import numpy as np
from scipy.optimize import least_squares

from phact.analysis.linear.frf_data import FrequencyResponseData
from phact.analysis.linear.frf_fit import FrequencyResponseFit, fit_velocity_response
from phact.analysis.testbench.frequency_test import (
    HALTED_STUCK_FRACTION,
    SimulatedFrequencyResponse,
    simulate_frequency_response,
)
from phact.analysis.testbench.response import steady_value
from phact.control import OpenLoop
from phact.experiments import chapter4_frequency as frequency
from phact.lines import LumpedLine
from phact.loads import Immobilized, RigidPayload
from phact.parameters import ActuatorParameters, load_linear_parameters, load_payload
from phact.parameters.reference import air_compliance, reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import si_unit
from phact.valves import JetPipeValve

__all__ = [
    "DAMPER_CASES",
    "FREE",
    "RIG_SET",
    "TARGETS",
    "Calibration",
    "Target",
    "calibrate",
    "case_actuator",
    "halting_frequency",
    "measure",
    "rig_parts",
    "smooth_fit",
    "steady_force",
]

DAMPER_CASES = ("no_damper", "damper_1.0", "damper_0.63")
"""Table 4-I's three cases: the damper removed, and fitted with its valve at a_d = 1.0, 0.63."""


@dataclass(frozen=True)
class Target:
    """One number the thesis measured on its hardware, with the uncertainty taken for it."""

    name: str
    thesis: float
    unit: str
    relative_sigma: float | None
    absolute_sigma: float | None
    source: str

    def residual(self, value: float) -> float:
        """(value - thesis)/sigma, in log ratio for a relative sigma; a failed measurement
        (NaN) counts as 10 sigma off, so the search walks away from it."""
        if not math.isfinite(value) or (self.relative_sigma is not None and value <= 0.0):
            return 10.0
        if self.relative_sigma is not None:
            return math.log(value / self.thesis) / self.relative_sigma
        return (value - self.thesis) / self.absolute_sigma


def _table_targets() -> list[Target]:
    targets = []
    for case in DAMPER_CASES:
        table = load_linear_parameters(frequency.LINEAR_SET, case)
        targets.append(Target(f"{case}.flow_gain", table.flow_gain, "m**5/(s*A)", 0.10, None,
                              f"Table 4-I, p. 74 ({case}): G_o"))
        targets.append(Target(f"{case}.damping", table.damping, "N*s/m", 0.10, None,
                              f"Table 4-I, p. 74 ({case}): B_o"))
    return targets


TARGETS: tuple[Target, ...] = (
    *_table_targets(),
    Target("steady_force", 0.82, "1", None, 0.01,
           "Section 3.3.5.2, p. 56 (Fig. 3-12): f_out = 0.82, ram immobilized, rated current"),
    Target("halting_frequency", 20.0, "Hz", 0.15, None,
           "Section 4.3, p. 72: friction halts motion 'above approximately 20 hz' (no damper)"),
)
"""What the rig set is fitted to."""

FREE = ("valve.null_gain", "viscous_damping", "damper_discharge_coefficient", "amplitude")
"""The values fitted: the valve's null gain, two of the actuator's fields and the sine test's
current amplitude."""

RIG_LINE = LumpedLine(length=1.0, diameter=4e-3, segments=2)
"""The rig's line, each side: 1 m of 4 mm bore (assumed; docs/rig.md shows the force loop's
limit across 0.5-3 m). Two segments place its first resonance within 3 % of c/(4L)."""

LINE_SOURCES = {
    "line.length": "assumed: 1 m between the valve and each cylinder port (the thesis gives no "
                   "length; Sec. 4.4.2 blames 'transport delay in the air supply lines'); "
                   "docs/rig.md shows 0.5-3 m",
    "line.diameter": "assumed: 4 mm bore (6 mm outside) tube, a common size for a valve of "
                     "16 SCFM",
    "line.segments": "chosen: 2 segments put the first resonance within 3 % of c/(4L) "
                     "(docs/model.md)",
    "line.exponent": "default: adiabatic waves in the line (k = 1.4)",
    "line.viscosity": "default: air at 15-20 degC",
}


def rig_parts(null_gain: float) -> dict:
    """The rig's parts at a given jet-pipe null gain: its valve and its line."""
    return {"valve": JetPipeValve(null_gain=null_gain), "line": RIG_LINE}


def halting_frequency(response: SimulatedFrequencyResponse) -> float:
    """The frequency (Hz) at which the ram's stuck fraction first reaches 0.9, interpolated in
    log frequency between the test frequencies that bracket it (inf if it never does)."""
    stuck = response.stuck_fraction
    above = np.flatnonzero(stuck >= HALTED_STUCK_FRACTION)
    if above.size == 0:
        return math.inf
    i = int(above[0])
    if i == 0:
        return float(response.frequency[0])
    f_low, f_high = np.log(response.frequency[i - 1]), np.log(response.frequency[i])
    share = (HALTED_STUCK_FRACTION - stuck[i - 1]) / (stuck[i] - stuck[i - 1])
    return float(np.exp(f_low + share * (f_high - f_low)))


TAPER = (0.15, 0.35)
"""Stuck fraction and distortion over which a point's weight in the fit falls from 1 to 0."""


def _taper(values: np.ndarray) -> np.ndarray:
    low, high = TAPER
    return np.clip((high - np.nan_to_num(values, nan=1.0)) / (high - low), 0.0, 1.0)


def smooth_fit(variant: frequency.Variant,
               response: SimulatedFrequencyResponse) -> FrequencyResponseFit:
    """Eq. 4.7 fitted to the sine test up to 20 Hz as chapter 4 fits it, except that a point
    friction disturbs is weighted down smoothly (weight 1 below 15 % stuck or distorted, 0
    above 35 %) instead of kept or dropped at 25 %: so the fitted G_o and B_o, and with them
    the calibration's least squares, change continuously with the parameters."""
    weight = _taper(response.stuck_fraction) * _taper(response.distortion)
    keep = (response.valid() & (response.response != 0.0)
            & (response.frequency <= frequency.FIT_LIMIT) & (weight > 0.0))
    data = FrequencyResponseData(response.frequency[keep], response.response[keep],
                                 label=variant.label)
    a = variant.actuator
    return fit_velocity_response(
        data, piston_area=a.piston_area, total_mass=a.actuator_mass + variant.payload_mass,
        air_compliance=air_compliance(a), weights=weight[keep],
    )


def steady_force(actuator: ActuatorParameters) -> float:
    """f_out of Fig. 3-12: the immobilized ram's steady sensor force over A_p P* at rated
    current, centred, from the null state."""
    ref = reference_variables(actuator)
    sim = Simulation(actuator, Immobilized(), OpenLoop(Step(ref.current)),
                     InitialState.at_null(actuator))
    result = sim.run(0.3)
    return steady_value(result.time, result["sensor_force"]) / (actuator.piston_area
                                                                 * ref.pressure)


def case_actuator(actuator: ActuatorParameters, case: str) -> ActuatorParameters:
    if case == "no_damper":
        return actuator.with_overrides(damper_installed=False)
    return actuator.with_overrides(damper_installed=True,
                                   damper_opening=float(case.split("_")[1]))


def measure(actuator: ActuatorParameters, amplitude: float,
            frequencies: Sequence[float] = frequency.FREQUENCIES) -> dict[str, float]:
    """Each target's value on ``actuator`` driven at ``amplitude`` A: the thesis's own
    identification (eq. 4.7 fitted to the sine test up to 20 Hz) and Fig. 3-12's f_out."""
    payload = load_payload("thesis1983").mass
    values: dict[str, float] = {}
    for case in DAMPER_CASES:
        variant = frequency.Variant(case, case_actuator(actuator, case), payload, amplitude,
                                    table_case=case)
        response = simulate_frequency_response(variant.actuator, RigidPayload(payload, 0.0),
                                               frequencies, amplitude, label=case)
        try:
            fit = smooth_fit(variant, response)
            values[f"{case}.flow_gain"], values[f"{case}.damping"] = fit.flow_gain, fit.damping
        except Exception:  # a response friction leaves nothing to fit: the target fails
            values[f"{case}.flow_gain"] = values[f"{case}.damping"] = math.nan
        if case == "no_damper":
            values["halting_frequency"] = halting_frequency(response)
    values["steady_force"] = steady_force(actuator)
    return values


@dataclass(frozen=True)
class Calibration:
    """The fitted values (SI; the amplitude in A), their 1-sigma uncertainties and
    correlations, and each target's fitted value and residual in sigmas."""

    names: tuple[str, ...]
    estimates: dict[str, float]
    sigmas: dict[str, float]
    correlation: np.ndarray
    measured: dict[str, float]
    residuals: dict[str, float]

    def actuator(self, base: ActuatorParameters) -> ActuatorParameters:
        """``base`` with the fitted values and the rig's parts."""
        values = dict(self.estimates)
        values.pop("amplitude")
        return with_values(base, values)


def with_values(base: ActuatorParameters, values: dict[str, float]) -> ActuatorParameters:
    """``base`` with the rig's parts at ``values["valve.null_gain"]`` and its other fields."""
    values = dict(values)
    parts = rig_parts(values.pop("valve.null_gain"))
    return base.with_overrides(**values).with_parts(**parts)


def _apply(base: ActuatorParameters, names: Sequence[str], start: np.ndarray,
           scaled: np.ndarray) -> tuple[ActuatorParameters, float]:
    values = dict(zip(names, start * np.exp(scaled), strict=True))
    amplitude = values.pop("amplitude")
    return with_values(base, values), amplitude


def calibrate(base: ActuatorParameters, start: dict[str, float],
              progress: Callable[[str], None] | None = None) -> Calibration:
    """Fit ``FREE`` (starting from ``start``, SI) so that :func:`measure` on ``base`` with
    them gives ``TARGETS``: weighted least squares in y = 1 + log(value / start), so that
    each finite-difference step (2 % of y) is 2 % of its value: the response is rough at
    finer scales (friction's sticking flips from step to step)."""
    names = FREE
    origin = np.array([start[n] for n in names])

    def residuals(scaled: np.ndarray) -> np.ndarray:
        actuator, amplitude = _apply(base, names, origin, scaled - 1.0)
        measured = measure(actuator, amplitude)
        r = np.array([t.residual(measured[t.name]) for t in TARGETS])
        if progress is not None:
            shown = ", ".join(f"{n}={v:.4g}" for n, v in
                              zip(names, origin * np.exp(scaled - 1.0), strict=True))
            progress(f"cost {0.5 * float(r @ r):8.3f}  {shown}")
        return r

    lower = np.full(len(names), -math.log(4.0))
    upper = np.full(len(names), math.log(4.0))
    if "valve.null_gain" in names:  # a jet-pipe's null gain is 1 at least (the linear valve)
        at = names.index("valve.null_gain")
        lower[at] = max(lower[at], math.log(1.01 / origin[at]))
    rated = base.rated_current
    lower[-1] = math.log(0.05 * rated / origin[-1])
    upper[-1] = math.log(0.9 * rated / origin[-1])
    fit = least_squares(residuals, np.ones(len(names)), bounds=(lower + 1.0, upper + 1.0),
                        diff_step=0.02, xtol=1e-3, ftol=1e-4)
    covariance = np.linalg.pinv(fit.jac.T @ fit.jac)
    log_sigma = np.sqrt(np.diag(covariance))
    values = origin * np.exp(fit.x - 1.0)
    estimates = dict(zip(names, values, strict=True))
    sigmas = {n: v * s for n, v, s in zip(names, values, log_sigma, strict=True)}
    correlation = covariance / np.outer(log_sigma, log_sigma)
    actuator, amplitude = _apply(base, names, origin, fit.x - 1.0)
    measured = measure(actuator, amplitude)
    return Calibration(names, estimates, sigmas, correlation, measured,
                       {t.name: t.residual(measured[t.name]) for t in TARGETS})


# ----- the set file ---------------------------------------------------------------------------

RIG_SET = "thesis1983_rig"


def _thesis_text() -> str:
    return files("phact.parameters").joinpath("sets/thesis1983.toml").read_text()


def rig_set_text(calibration: Calibration, extra_tables: str = "") -> str:
    """thesis1983.toml with the fitted values (SI, with uncertainty and source) in place of the
    thesis's, a [calibration] table for the drive amplitude, and ``extra_tables`` (parts)."""
    text = _thesis_text()
    text = text.replace("# The 1983 MIT thesis rig:", "# The 1983 MIT thesis rig, calibrated "
                        "(phact.experiments.rig_calibration writes this file):", 1)
    text = text.replace('name = "thesis1983"', f'name = "{RIG_SET}"')
    text = re.sub(r'description = """\\\n.*?"""', _description(), text, count=1, flags=re.S)
    for name, value in calibration.estimates.items():
        if name in ("amplitude", "valve.null_gain"):
            continue
        unit = _SI_UNITS[name]
        sigma = calibration.sigmas[name]
        entry = (f'{name} = {{ value = "{f"{value:.5g} {unit}".strip()}", uncertainty = '
                 f'"{f"{sigma:.2g} {unit}".strip()}", source = "{_IDENTIFIED}; was '
                 f'{_thesis_entry(text, name)}" }}')
        text = re.sub(rf"^{name} = .*$", lambda _m, e=entry: e, text, count=1, flags=re.M)
    amplitude = calibration.estimates["amplitude"]
    text += (
        "\n[calibration]\n"
        f'sine_test_amplitude = {{ value = "{amplitude * 1e3:.4g} mA", uncertainty = '
        f'"{calibration.sigmas["amplitude"] * 1e3:.2g} mA", source = "identified with the '
        'set: the current amplitude of the thesis\'s sine test (Sec. 4.3), which it does not '
        'print" }\n'
    )
    gain, gain_sigma = calibration.estimates["valve.null_gain"], calibration.sigmas[
        "valve.null_gain"]
    text += (
        '\n[valve]\nkind = "jet_pipe"\n'
        f'null_gain = {{ value = {gain:.4g}, uncertainty = "{gain_sigma:.2g}", source = '
        f'"{_IDENTIFIED}: the Atchley jet-pipe valve (Sec. 2.2), its flow at full deflection '
        'the linear valve\'s w z_max (about 16 SCFM, Sec. 6.2.1)" }\n'
        '\n[line]\nkind = "lumped"\n'
    )
    for key in ("length", "diameter", "segments", "exponent", "viscosity"):
        key_spec = next(k for k in type(RIG_LINE).KEYS if k.name == key)
        unit = si_unit(key_spec.quantity.dimension) if key_spec.quantity else ""
        value = f"{float(getattr(RIG_LINE, key_spec.target)):.9g} {unit}".strip()
        text += (f'{key} = {{ value = "{value}", source = "{LINE_SOURCES["line." + key]}" '
                 "}\n")
    return text + extra_tables


_IDENTIFIED = ("identified (phact.experiments.rig_calibration): fitted so that the thesis's "
               "identification run on the model gives Table 4-I's G_o and B_o and friction "
               "halting near 20 Hz")

_SI_UNITS = {"viscous_damping": "N*s/m", "damper_discharge_coefficient": ""}


def _thesis_entry(text: str, name: str) -> str:
    found = re.search(rf'^{name} = \{{ value = "([^"]+)"', text, flags=re.M)
    return f"{found.group(1)} in thesis1983" if found else "not in thesis1983"


def _description() -> str:
    return ('description = """\\\nThe 1983 thesis\'s rig calibrated: thesis1983 with the '
            "rig's jet-pipe valve and lines, its null flow gain, viscous damping and damper "
            "discharge coefficient identified from Table 4-I and Sec. 4.3 "
            '(phact.experiments.rig_calibration; docs/rig.md)."""')


def main(argv: Sequence[str] = ()) -> int:
    """Fit the rig set from the thesis's set and print it (``--write PATH`` writes it)."""
    from phact.parameters import load_parameter_set

    base = load_parameter_set("thesis1983")
    # Where an earlier run of this fit ended: the search is rough (friction), so it starts
    # near its optimum; from the thesis's own values it walks there in ~10 iterations.
    start = {"valve.null_gain": 3.0, "viscous_damping": 60.0,
             "damper_discharge_coefficient": 0.12, "amplitude": 1.5e-3}
    calibration = calibrate(base, start, progress=lambda line: print(line, flush=True))
    for name in calibration.names:
        print(f"{name:30s} {calibration.estimates[name]:.5g} +- {calibration.sigmas[name]:.2g}")
    for name, residual in calibration.residuals.items():
        print(f"{name:30s} {calibration.measured[name]:.5g}  ({residual:+.2f} sigma)")
    print("correlation\n", np.array2string(calibration.correlation, precision=2))
    text = rig_set_text(calibration)
    if "--write" in argv:
        path = argv[list(argv).index("--write") + 1]
        with open(path, "w") as out:
            out.write(text)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
