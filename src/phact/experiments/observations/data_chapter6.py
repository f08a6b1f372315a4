"""Chapter 6's observations of the hardware measured on a set: the valve, friction, the damper,
the load cell's noise.

Sections 6.2.1-6.3.2.1: the valve's saturation flow and its spool slowed by a supply-fed pilot,
Coulomb friction limiting the force loop, the damper not helping at high force gain, and the
force measurement's noise amplified in the loop.
"""

from __future__ import annotations

import math

import numpy as np

from phact.analysis.testbench.response import crossing_time
from phact.control import ImpedanceController, OpenLoop
from phact.experiments import rig_calibration as rc
from phact.experiments.base import Reproduction
from phact.experiments.chapter6 import merit
from phact.experiments.observations.base import (
    Values,
    data_metric,
    data_names,
    fmt,
    grade,
    judges,
    within,
)
from phact.experiments.observations.data_chapter4 import (
    LOW_SUPPLY,
    PAYLOAD,
    SOFT,
    force_loop_limit,
    pushed_run,
)
from phact.loads import Immobilized, RigidPayload
from phact.parameters import ActuatorParameters, load_parameter_set
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = ["chapter6_data"]

SATURATION = "6_2_1.saturation_16_scfm"
PILOT = "6_2_1.pilot_slows_spool"
COULOMB = "6_2_2_2.coulomb_limits_force_gain"
DAMPER = "6_2_3_1.damper_no_help_at_high_gain"
NOISE = "6_3_2_1.noise_limits_force_gain"

RING_LIMIT = convert(0.5, "lbf", "N")
"""Sensor force rms above 20 Hz under which a pushed run does not ring."""
RING_GAINS = tuple(convert(g, "mA/lbf", "A/N") for g in np.geomspace(0.01, 10.0, 13))
"""The force gains of the ringing test, mA/lbf: two per decade... thirteen in three decades."""
NOISE_RMS = convert(0.25, "lbf", "N")
"""Sec. 2.4: repeatability +-0.05 % of the 500 lb_f rated output, taken as the noise's rms."""
NOISE_BANDWIDTH = 2500.0
"""Hz: the tape recorder's band (Sec. 2.5), the band the thesis saw its signals in."""


def _spool_time_constant(actuator: ActuatorParameters) -> float:
    """The spool's 63 % time, s, for a small current step with the ram immobilized."""
    current = 0.2 * actuator.rated_current
    run = Simulation(actuator, Immobilized(), OpenLoop(Step(current)),
                     InitialState.at_null(actuator)).run(0.3)
    final = actuator.spool_gain * current
    return crossing_time(run.time, run["spool_position"], (1.0 - math.exp(-1.0)) * final,
                         rising=True)


def _rings(run) -> float:
    """Sensor force rms above 20 Hz over the run's second half, N."""
    time, force = run.time, run["sensor_force"]
    late = time >= 0.5 * time[-1]
    grid = np.linspace(time[late][0], time[-1], int(late.sum()))
    samples = np.interp(grid, time, force)
    spectrum = np.fft.rfft(samples - samples.mean())
    spectrum[np.fft.rfftfreq(grid.size, grid[1] - grid[0]) < 20.0] = 0.0
    return float(np.std(np.fft.irfft(spectrum, n=grid.size)))


def _highest_quiet_gain(actuator: ActuatorParameters) -> float:
    """The highest gain of ``RING_GAINS`` (A/N) below every gain whose pushed run rings."""
    quiet = 0.0
    for gain in RING_GAINS:
        if _rings(pushed_run(actuator, PAYLOAD, gain)) >= RING_LIMIT:
            break
        quiet = gain
    return quiet


def chapter6_data(parameter_set: str) -> Reproduction:
    """Chapter 6's observations measured on ``parameter_set``."""
    actuator = load_parameter_set(parameter_set)
    metrics, runs = [], {}

    def add(slug: str, quantity: str, value: float, unit: str, note: str) -> None:
        metrics.append(data_metric(parameter_set, slug, quantity, value, unit, note))

    add(SATURATION, "flow", rc.saturation_flow(actuator), "m**3/s",
        "one supply edge at full travel, 125 psia to atmosphere, standard m^3/s")
    for name, supplied in (("nominal", actuator),
                           ("low", actuator.with_supply_pressure(LOW_SUPPLY))):
        add(PILOT, name, _spool_time_constant(supplied), "s", "the spool's 63 % time")
    add(COULOMB, "with_friction", _highest_quiet_gain(actuator), "A/N",
        "highest force gain whose 2 Hz, 5 lbf push does not ring")
    add(COULOMB, "without_friction", _highest_quiet_gain(actuator.without_friction()), "A/N",
        "the same, friction removed")
    damped = actuator.with_overrides(damper_installed=True, damper_opening=0.63)
    bare = actuator.with_overrides(damper_installed=False)
    for name, case in (("damper", damped), ("bare", bare)):
        limit = force_loop_limit(case, PAYLOAD)
        add(DAMPER, f"{name}.force_limit", limit.gain if limit.found else math.inf, "A/N",
            "small-signal force-gain limit, K_x = 30 lbf/ft")
        add(DAMPER, f"{name}.max_stiffness", merit.max_stable_stiffness(case).gain, "N/m",
            "chapter 6's largest stable stiffness")
    # At 0.8 x the limit, or of the top of the search where none is found (then stable).
    limit = force_loop_limit(actuator, PAYLOAD)
    controller = ImpedanceController(Step(0.0), SOFT, 0.8 * limit.gain,
                                     force_noise=NOISE_RMS,
                                     force_noise_bandwidth=NOISE_BANDWIDTH, noise_seed=7)
    run = Simulation(actuator, RigidPayload(PAYLOAD, 0.0), controller,
                     InitialState.at_null(actuator)).run(1.0)
    runs["load-cell noise at 0.8 x the force-loop limit"] = run
    # The servo current the valve gets (the amplifier's state stays 0 when it is ideal).
    current = np.asarray(run["current"])
    add(NOISE, "current_rms", float(np.std(current[run.time >= 0.5])) /
        actuator.rated_current, "1", "rms of the servo current over the rated current")
    return Reproduction(
        f"observations6_{parameter_set}", f"Chapter 6's observations of the hardware "
        f"({parameter_set})", "Sections 6.2.1-6.3.2.1",
        "What the observations of chapter 6 need, measured on the set: the valve's saturation "
        "and spool speed, the force loop pushed by hand with and without friction, the "
        "damper's effect and the load cell's noise (shown). The verdicts are in the "
        "scoreboard.", runs, metrics, {"parameter set": parameter_set})


# ----- the verdicts ---------------------------------------------------------------------------

@judges("observation.6_2_1.saturation_16_scfm", data_names(SATURATION, "flow"))
def _saturation(v: Values) -> tuple[str, str]:
    scfm = v.data(SATURATION, "flow") / rc.SCFM
    return grade(within(scfm, 12.0, 20.0), within(scfm, 8.0, 32.0)), fmt(scfm, "SCFM")


@judges("observation.6_2_1.pilot_slows_spool", data_names(PILOT, "nominal", "low"))
def _pilot(v: Values) -> tuple[str, str]:
    nominal, low = v.data(PILOT, "nominal"), v.data(PILOT, "low")
    return (grade(low >= 1.5 * nominal, low > nominal),
            f"the spool's time constant {fmt(low * 1e3, 'ms')} at 24.7 psia against "
            f"{fmt(nominal * 1e3, 'ms')} at 125 psia")


@judges("observation.6_2_2_2.coulomb_limits_force_gain",
        data_names(COULOMB, "with_friction", "without_friction"))
def _coulomb(v: Values) -> tuple[str, str]:
    with_f, without = v.data(COULOMB, "with_friction"), v.data(COULOMB, "without_friction")
    ratio = with_f / without if without > 0.0 else math.nan
    return (grade(ratio <= 0.7, ratio < 1.0),
            f"highest quiet gain {fmt(convert(with_f, 'A/N', 'mA/lbf'), 'mA/lbf')} with "
            f"friction, {fmt(convert(without, 'A/N', 'mA/lbf'), 'mA/lbf')} without")


@judges("observation.6_2_3_1.damper_no_help_at_high_gain",
        data_names(DAMPER, *(f"{n}.{q}" for n in ("damper", "bare")
                     for q in ("force_limit", "max_stiffness"))))
def _damper(v: Values) -> tuple[str, str]:
    limits = [v.data(DAMPER, f"{n}.force_limit") for n in ("damper", "bare")]
    stiff = [v.data(DAMPER, f"{n}.max_stiffness") for n in ("damper", "bare")]
    same = (all(math.isinf(x) for x in limits)
            or (all(math.isfinite(x) for x in limits) and within(limits[0] / limits[1], 0.9,
                                                                  1.1)))
    no_more = stiff[0] <= 1.1 * stiff[1]
    return (grade(same and no_more, same or no_more),
            f"force-gain limit {fmt(convert(limits[0], 'A/N', 'mA/lbf'), 'mA/lbf')} with the "
            f"damper at a_d = 0.63, {fmt(convert(limits[1], 'A/N', 'mA/lbf'), 'mA/lbf')} "
            f"without; largest stable stiffness {fmt(stiff[0] / stiff[1])} x with it")


@judges("observation.6_3_2_1.noise_limits_force_gain", data_names(SATURATION, "flow"))
def _noise(v: Values) -> tuple[str, str]:
    if f"observation_data.{NOISE}.current_rms" not in v:
        return "not reproduced", "no force-loop limit to run at 0.8 x"
    share = v.data(NOISE, "current_rms")
    return (grade(share > 0.10, share > 0.02),
            f"the noise drives the servo current to {fmt(100 * share, '%', 2)} of rated (rms)")
