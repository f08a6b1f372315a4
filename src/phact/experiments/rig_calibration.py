"""The calibrated rig set: the thesis's hardware identified jointly from what the thesis measured.

The thesis characterised its hardware twice: the non-linear model's parameters (Tables 3-II,
3-IV) by matching step responses, and the linear model's G_o and B_o (Table 4-I) by fitting
eq. 4.7 to measured frequency responses (Fig. 4-6). `thesis1983_rig` is the thesis's set with
the rig's parts as Section 2.2 describes them, their unknown values fitted by weighted least
squares so that the *same* tests the thesis ran on its hardware, run on the model, give the
numbers the thesis printed:

- Table 4-I's G_o and B_o in its three damper cases (six numbers, each +-10 %, the scatter of a
  second-order fit to a friction-bound response): eq. 4.7 fitted to a sine test up to 20 Hz
  with the 0.32 slug payload, as the thesis fitted its hardware;
- the blocked, unpowered chambers' pressure, "approximately 80% of the supply pressure"
  (Section 3.3.5.2; +-0.04 P_s);
- the immobilized ram's steady force f_out = 0.82 at rated current (Section 3.3.5.2, Fig. 3-12;
  +-0.01, read off a figure);
- without payload at 110 psig, the bandwidth "approximately 8 hz" and friction halting the ram
  "above approximately 20 hz" (Section 4.3; +-15 % each), from the same sine test without the
  payload and the damper;
- the valve's saturation, "approximately 16 SCFM" (Section 6.2.1; +-30 %: the text gives
  neither the pressures nor the standard it was rated at).

The rig's parts: the two-stage servovalve of Section 2.2 (``phact.valves.two_stage``: a jet-pipe
first stage with Table 4-I's lag T, its pilot fed from the supply it is rated at, and a four-way
spool whose edges are open at null by ``null_opening``), each edge through ISO 6358's law
(sonic conductance and critical ratio: a compressible law that chokes, whose balance of a
supply and an exhaust edge gives the 80 %), the chambers at their own pressure (polytropic,
adiabatic), and a pneumatic line between the valve and each chamber, 1 m of 4 mm bore (assumed:
the thesis gives none; Section 4.4.2 blames the rig's high-frequency instability on "transport
delay in the air supply lines"), carried as an uncertainty (docs/rig.md).

The free values: the edges' conductance and critical ratio, the spool's null opening, the
viscous damping b, the damper's discharge coefficient C_do, and the sine test's current
amplitude, which the thesis does not give. Their 1-sigma uncertainties are the weighted
least-squares covariance (J^T W J)^-1 at the optimum. What the set was not fitted to (the
largest stable stiffness, the force loop's high-frequency limit, the catch, the position loop
at rest) is held out and scored as predictions (``phact.experiments.observations``).

Run ``python -m phact.experiments.rig_calibration`` to repeat it (an hour or more on two busy
cores); it prints the estimates and, with ``--write PATH``, writes the set.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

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
from phact.chambers import PolytropicChamber
from phact.control import OpenLoop
from phact.experiments import chapter4_frequency as frequency
from phact.experiments.rig_set_file import FIELD_UNITS, rig_set_text
from phact.kernel_cache import plain_python
from phact.lines import LumpedLine, NoLine
from phact.lines.base import Line
from phact.loads import Immobilized, RigidPayload
from phact.model.null import null_equilibrium_pressure
from phact.orifices import Iso6358Orifice
from phact.parameters import ActuatorParameters, load_linear_parameters, load_payload
from phact.parameters.reference import air_compliance, reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert
from phact.valves import TwoStageValve

__all__ = [
    "DAMPER_CASES",
    "FREE",
    "RIG_LINE",
    "RIG_SET",
    "TARGETS",
    "Calibration",
    "Target",
    "bandwidth",
    "calibrate",
    "case_actuator",
    "halting_frequency",
    "measure",
    "rig_actuator",
    "saturation_flow",
    "smooth_fit",
    "steady_force",
]

DAMPER_CASES = ("no_damper", "damper_1.0", "damper_0.63")
"""Table 4-I's three cases: the damper removed, and fitted with its valve at a_d = 1.0, 0.63."""

RIG_SET = "thesis1983_rig"

SCFM = convert(1.0, "ft**3/min", "m**3/s")
STANDARD_AIR_DENSITY = 1.204
"""kg/m^3 of a standard cubic foot: dry air at 14.7 psia and 68 degF (20 degC)."""


REST_KNEE = 0.7e-3
"""m: with ``REST_SCALE``, a peak to peak of 0.5 mm is 1 sigma and one of 2.8 mm 3 sigma."""
REST_SCALE = 1.0 / math.log1p(0.5e-3 / REST_KNEE)


@dataclass(frozen=True)
class Target:
    """One number the thesis measured on its hardware, with the uncertainty taken for it."""

    name: str
    thesis: float
    unit: str
    relative_sigma: float | None
    absolute_sigma: float | None
    source: str
    at_most: bool = False
    """A bound rather than a value (a ram 'at rest'): the residual is 0 at rest and grows as
    ``REST_SCALE`` log(1 + value/``REST_KNEE``): 1 sigma at half a millimetre peak to peak, 3
    sigma at the 2.8 mm stiction cycle of the thesis's own model (Fig. 3-14 on thesis1983),
    the behaviour Sec. 3.3.5.4 contrasts with the hardware's rest."""

    def residual(self, value: float) -> float:
        """(value - thesis)/sigma, in log ratio for a relative sigma; a failed measurement
        (NaN) counts as 10 sigma off, so the search walks away from it."""
        if not math.isfinite(value) or (self.relative_sigma is not None and value <= 0.0):
            return 10.0
        if self.at_most:
            return REST_SCALE * math.log1p(max(value, 0.0) / REST_KNEE)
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
    Target("null_pressure_ratio", 0.80, "1", None, 0.04,
           "Section 3.3.5.2, p. 52: the chambers 'equalize at a value dependent upon the "
           "valve's leakage in the null position (approximately 80% of the supply pressure)'"),
    Target("steady_force", 0.82, "1", None, 0.01,
           "Section 3.3.5.2, p. 56 (Fig. 3-12): f_out = 0.82, ram immobilized, rated current"),
    Target("bandwidth", 8.0, "Hz", 0.15, None,
           "Section 4.3, p. 72: the bandwidth is 'approximately 8 hz for M_L = 0 and P_s = 110 "
           "psig' (the damper removed, Fig. 4-3)"),
    Target("halting_frequency", 20.0, "Hz", 0.15, None,
           "Section 4.3, p. 72: static friction halts motion 'above approximately 20 hz' (the "
           "same sentence: M_L = 0, 110 psig, the damper removed)"),
    Target("saturation_flow", 16.0 * SCFM, "m**3/s", 0.30, None,
           "Section 6.2.1, p. 105: the servovalve flow saturates at 'approximately 16 SCFM for "
           "the valve used'"),
    *(Target(f"rest_kx_{kx:g}", 1e-3, "m", None, None,
             f"Section 3.3.5.4, p. 61 (Fig. 3-14): at k_x = {kx:g} 'the real actuator comes to "
             "rest near the command position' (peak to peak over the last second of 4 s, at "
             "most 1 mm)", at_most=True) for kx in (1.3, 1.7)),
)
"""What the rig set is fitted to."""

FREE = ("orifice.sonic_conductance", "orifice.critical_pressure_ratio", "valve.null_opening",
        "viscous_damping", "damper_discharge_coefficient", "amplitude")
"""The values fitted: the valve's edges (conductance, critical ratio, null opening), two of the
actuator's fields and the sine test's current amplitude."""

FREE_UNITS = {"orifice.sonic_conductance": "m**3/(s*Pa)", "orifice.critical_pressure_ratio": "",
              "valve.null_opening": "m", **FIELD_UNITS, "amplitude": "A"}

RIG_LINE = LumpedLine(length=1.0, diameter=4e-3, segments=2)
"""The rig's line, each side: 1 m of 4 mm bore (assumed; carried as an uncertainty over
0.3-3 m and 3-6 mm, docs/rig.md). Two segments place its first resonance within 3 % of
c/(4L)."""

EDGE = "underlap"
"""How the spool's edges are open at null: the identification's choice (docs/rig.md)."""


# ----- the rig's parts ------------------------------------------------------------------------

def rig_actuator(base: ActuatorParameters, values: dict[str, float],
                 line: Line = RIG_LINE) -> ActuatorParameters:
    """``base`` (the thesis's set) with the rig's parts at ``values`` (SI, by FREE's names but
    the amplitude) and ``line``."""
    valve = TwoStageValve(null_opening=values["valve.null_opening"], edge=EDGE,
                          pilot_rated_supply=base.supply_pressure,
                          pilot_vent_pressure=base.atmospheric_pressure)
    orifice = Iso6358Orifice(values["orifice.sonic_conductance"],
                             critical_pressure_ratio=values["orifice.critical_pressure_ratio"])
    chamber = PolytropicChamber(exponent=base.heat_capacity_ratio)
    fields = {name: value for name, value in values.items() if "." not in name}
    return base.with_overrides(**fields).with_parts(valve=valve, orifice=orifice,
                                                    chamber=chamber, line=line)


def case_actuator(actuator: ActuatorParameters, case: str) -> ActuatorParameters:
    """``actuator`` in one of Table 4-I's damper cases."""
    if case == "no_damper":
        return actuator.with_overrides(damper_installed=False)
    return actuator.with_overrides(damper_installed=True,
                                   damper_opening=float(case.split("_")[1]))


# ----- the thesis's tests, on the model -------------------------------------------------------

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


def response_weights(response: SimulatedFrequencyResponse) -> np.ndarray:
    """Each test point's weight: 1 below 15 % of the time stuck and 15 % distortion, 0 above
    35 %, linear between (so the fits change continuously with the parameters)."""
    return _taper(response.stuck_fraction) * _taper(response.distortion)


def bandwidth(response: SimulatedFrequencyResponse) -> float:
    """The -3 dB bandwidth of |v/I|, Hz: where the magnitude, past its peak, falls to 1/sqrt(2)
    of the lowest undisturbed test frequency's (weight >= 0.5), interpolated in log-log; inf
    if it stays above within the test, NaN if no point is undisturbed."""
    weight = response_weights(response)
    magnitude = np.abs(response.response)
    good = np.flatnonzero((weight >= 0.5) & np.isfinite(magnitude) & (magnitude > 0.0))
    if good.size == 0:
        return math.nan
    reference = magnitude[good[0]] / math.sqrt(2.0)
    peak = int(np.nanargmax(np.where(weight > 0.0, magnitude, -np.inf)))
    for i in range(max(peak, good[0]) + 1, magnitude.size):
        if magnitude[i] < reference:
            if not magnitude[i] > 0.0:  # the ram stopped: no level to interpolate to
                return float(response.frequency[i])
            low, high = np.log(magnitude[i - 1]), np.log(magnitude[i])
            share = (low - math.log(reference)) / (low - high)
            f_low, f_high = np.log(response.frequency[i - 1]), np.log(response.frequency[i])
            return float(np.exp(f_low + share * (f_high - f_low)))
    return math.inf


def smooth_fit(variant: frequency.Variant,
               response: SimulatedFrequencyResponse) -> FrequencyResponseFit:
    """Eq. 4.7 fitted to the sine test up to 20 Hz as chapter 4 fits it, except that a point
    friction disturbs is weighted down smoothly (:func:`response_weights`) instead of kept or
    dropped at 25 %: so the fitted G_o and B_o, and with them the calibration's least squares,
    change continuously with the parameters."""
    weight = response_weights(response)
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


def saturation_flow(actuator: ActuatorParameters) -> float:
    """The valve's largest flow, standard m^3/s: one supply edge at the spool's full travel
    passing supply to atmosphere by the set's orifice law, as mass over standard air's
    density."""
    valve, law = actuator.valve, actuator.orifice
    openings = plain_python(type(valve).openings)
    states = tuple(float(s) for s in valve.initial_state())
    full = actuator.port_width * actuator.max_spool_position
    area = openings(actuator.max_spool_position, actuator.port_width,
                    actuator.max_spool_position, states, valve.kernel_parameters())[0]
    volume = plain_python(type(law).volume_flow)(
        area, full, actuator.supply_pressure, actuator.atmospheric_pressure,
        actuator.discharge_coefficient, actuator.average_density, actuator.supply_temperature,
        actuator.gas_constant, actuator.heat_capacity_ratio, law.kernel_parameters())
    return volume * actuator.average_density / STANDARD_AIR_DENSITY


def _sine_test(actuator: ActuatorParameters, payload: float, amplitude: float,
               label: str) -> SimulatedFrequencyResponse:
    return simulate_frequency_response(actuator, RigidPayload(payload, 0.0),
                                       frequency.FREQUENCIES, amplitude, label=label)


def measure(actuator: ActuatorParameters, amplitude: float) -> dict[str, float]:
    """Each target's value on ``actuator`` with the sine tests driven at ``amplitude`` A."""
    payload = load_payload("thesis1983").mass
    values: dict[str, float] = {}
    for case in DAMPER_CASES:
        variant = frequency.Variant(case, case_actuator(actuator, case), payload, amplitude,
                                    table_case=case)
        response = _sine_test(variant.actuator, payload, amplitude, case)
        try:
            fit = smooth_fit(variant, response)
            values[f"{case}.flow_gain"], values[f"{case}.damping"] = fit.flow_gain, fit.damping
        except Exception:  # a response friction leaves nothing to fit: the target fails
            values[f"{case}.flow_gain"] = values[f"{case}.damping"] = math.nan
    unloaded = _sine_test(case_actuator(actuator, "no_damper"), 0.0, amplitude, "no payload")
    values["bandwidth"] = bandwidth(unloaded)
    values["halting_frequency"] = halting_frequency(unloaded)
    values["null_pressure_ratio"] = null_equilibrium_pressure(actuator) / actuator.supply_pressure
    values["steady_force"] = steady_force(actuator)
    values["saturation_flow"] = saturation_flow(actuator)
    for kx in (1.3, 1.7):
        values[f"rest_kx_{kx:g}"] = fig3_14_swing(actuator, kx)
    return values


def fig3_14_swing(actuator: ActuatorParameters, kx: float) -> float:
    """Fig. 3-14's position loop at ``kx`` (a step of 0.1 x*, the damper as the set has it,
    the thesis's payload): the ram's peak to peak over the last second of 4 s, m."""
    from phact.control import PositionFeedback

    ref = reference_variables(actuator)
    command = Step(amplitude=0.1 * ref.position, start=0.01)
    controller = PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    run = Simulation(actuator, RigidPayload(load_payload("thesis1983").mass, 0.0), controller,
                     InitialState.at_null(actuator)).run(4.0)
    late = run.time >= 3.0
    return float(np.ptp(run["position"][late]))


# ----- the fit --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Calibration:
    """The fitted values (SI; the amplitude in A), their 1-sigma uncertainties and
    correlations, each target's fitted value and residual in sigmas, and the line it was
    fitted with."""

    names: tuple[str, ...]
    estimates: dict[str, float]
    sigmas: dict[str, float]
    correlation: np.ndarray
    measured: dict[str, float]
    residuals: dict[str, float]
    line: Line = RIG_LINE

    def actuator(self, base: ActuatorParameters) -> ActuatorParameters:
        """``base`` with the fitted values and the rig's parts."""
        values = {n: v for n, v in self.estimates.items() if n != "amplitude"}
        return rig_actuator(base, values, self.line)

    @property
    def cost(self) -> float:
        """Half the sum of the squared residuals."""
        return 0.5 * sum(r * r for r in self.residuals.values())


_BOUNDS = {"orifice.critical_pressure_ratio": (0.2, 0.75)}
"""Bounds other than a factor of 4 either way of the start (a ratio in (0, 1))."""


def calibrate(base: ActuatorParameters, start: dict[str, float], line: Line = RIG_LINE,
              progress: Callable[[str], None] | None = None, max_evaluations: int = 200,
              ) -> Calibration:
    """Fit ``FREE`` (starting from ``start``, SI) so that :func:`measure` on the rig's parts
    with them gives ``TARGETS``: weighted least squares in y = 1 + log(value / start), so
    that each finite-difference step (2 % of y) is 2 % of its value: the response is rough at
    finer scales (friction's sticking flips from step to step)."""
    names = FREE
    origin = np.array([start[n] for n in names])

    def values_at(scaled: np.ndarray) -> dict[str, float]:
        return dict(zip(names, origin * np.exp(scaled - 1.0), strict=True))

    def evaluate(scaled: np.ndarray) -> dict[str, float]:
        values = values_at(scaled)
        amplitude = values.pop("amplitude")
        return measure(rig_actuator(base, values, line), amplitude)

    def residuals(scaled: np.ndarray) -> np.ndarray:
        try:
            measured = evaluate(scaled)
            r = np.array([t.residual(measured[t.name]) for t in TARGETS])
        except Exception as failure:  # a trial the set refuses (a chamber emptied, ...)
            if progress is not None:
                progress(f"failed trial: {failure}")
            r = np.full(len(TARGETS), 10.0)
        if progress is not None:
            shown = ", ".join(f"{n}={v:.4g}" for n, v in values_at(scaled).items())
            progress(f"cost {0.5 * float(r @ r):8.3f}  {shown}")
        return r

    lower = np.full(len(names), -math.log(4.0))
    upper = np.full(len(names), math.log(4.0))
    for name, (low, high) in _BOUNDS.items():
        at = names.index(name)
        lower[at] = max(lower[at], math.log(low / origin[at]))
        upper[at] = min(upper[at], math.log(high / origin[at]))
    rated = base.rated_current
    at = names.index("amplitude")
    lower[at] = max(lower[at], math.log(0.05 * rated / origin[at]))
    upper[at] = min(upper[at], math.log(0.9 * rated / origin[at]))
    fit = least_squares(residuals, np.ones(len(names)), bounds=(lower + 1.0, upper + 1.0),
                        diff_step=0.02, xtol=1e-3, ftol=1e-4, max_nfev=max_evaluations)
    covariance = np.linalg.pinv(fit.jac.T @ fit.jac)
    log_sigma = np.sqrt(np.diag(covariance))
    estimates = values_at(fit.x)
    sigmas = {n: estimates[n] * s for n, s in zip(names, log_sigma, strict=True)}
    correlation = covariance / np.outer(log_sigma, log_sigma)
    measured = evaluate(fit.x)
    return Calibration(names, estimates, sigmas, correlation, measured,
                       {t.name: t.residual(measured[t.name]) for t in TARGETS}, line)


# Where a first fit without the lines ended; the search is rough (friction), so it starts here.
START = {"orifice.sonic_conductance": 1.284e-8, "orifice.critical_pressure_ratio": 0.403,
         "valve.null_opening": 1.2e-4, "viscous_damping": 75.0,
         "damper_discharge_coefficient": 0.1228, "amplitude": 1.105e-3}


def _arguments(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m phact.experiments.rig_calibration",
        description="Fit the rig set from the thesis's set (docs/rig.md) and print it.")
    parser.add_argument("--no-line", action="store_true",
                        help="fit without the lines: the quick first pass")
    parser.add_argument("--start", default="", metavar="NAME=VALUE,...",
                        help=f"start the search elsewhere; names: {', '.join(FREE)}")
    parser.add_argument("--max-evaluations", type=int, default=200, metavar="N",
                        help="stop the search after N evaluations (default 200)")
    parser.add_argument("--write", default=None, metavar="PATH",
                        help="write the fitted set as a parameter file")
    arguments = parser.parse_args(list(argv))
    if arguments.max_evaluations < 1:
        parser.error("--max-evaluations must be a positive count, e.g. 200")
    return arguments


def _start(text: str) -> dict[str, float]:
    start = dict(START)
    for pair in filter(None, (part.strip() for part in text.split(","))):
        name, sign, value = pair.partition("=")
        if not sign or name not in FREE:
            raise SystemExit(f"--start: {pair!r} is not NAME=VALUE with NAME one of "
                             f"{', '.join(FREE)}")
        try:
            start[name] = float(value)
        except ValueError:
            raise SystemExit(f"--start: {name}'s value {value!r} is not a number, "
                             f"e.g. {name}={START[name]:g}") from None
        if not np.isfinite(start[name]) or start[name] <= 0.0:
            raise SystemExit(f"--start: {name} must be a positive finite number, "
                             f"e.g. {name}={START[name]:g}")
    return start


def main(argv: Sequence[str] = ()) -> int:
    """Fit the rig set from the thesis's set and print it (``--write PATH`` writes it;
    ``--no-line`` fits without the lines, the quick first pass; ``--start NAME=VALUE,...``
    starts elsewhere; ``--max-evaluations N`` stops the search after N evaluations)."""
    from phact.parameters import load_parameter_set

    arguments = _arguments(argv)
    start = _start(arguments.start)
    base = load_parameter_set("thesis1983")
    line = NoLine() if arguments.no_line else RIG_LINE
    calibration = calibrate(base, start, line, progress=lambda row: print(row, flush=True),
                            max_evaluations=arguments.max_evaluations)
    for name in calibration.names:
        print(f"{name:34s} {calibration.estimates[name]:.5g} +- {calibration.sigmas[name]:.2g}")
    for name, residual in calibration.residuals.items():
        print(f"{name:34s} {calibration.measured[name]:.5g}  ({residual:+.2f} sigma)")
    print("correlation\n", np.array2string(calibration.correlation, precision=2))
    print("start for a next run: --start " + ",".join(
        f"{n}={v:.6g}" for n, v in calibration.estimates.items()))
    if arguments.write:
        with open(arguments.write, "w") as out:
            out.write(rig_set_text(calibration, base, name=RIG_SET, edge=EDGE))
        print(f"wrote {arguments.write}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

