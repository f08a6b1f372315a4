"""Chapter 5's observations of the hardware measured on a set: the air spring, the damper, the
position servo and the impedance controller's range and dynamics.

Sections 5.2-5.5.2: the open-loop restoring force leaking away, the stiffness along the stroke
and with pressure, the damper's least and largest damping, position feedback holding a load and
winding up against a held ram, the impedance law's range (with Table 5-I's map, read from its
metrics), its position independence and its limits, and the dynamic tests of Figs. 5-6 to 5-8.
"""

from __future__ import annotations

import math

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.testbench.damping_test import measure_damping
from phact.analysis.testbench.impedance_test import (
    disturbance_for,
    measure_impedance,
    toward_centre,
)
from phact.analysis.testbench.leakage_test import held_displacement_decay
from phact.analysis.testbench.second_order_fit import fit_free_response
from phact.analysis.testbench.small_signal import rest_poles
from phact.analysis.testbench.stiffness_test import measure_stiffness
from phact.control import ImpedanceController, OpenLoop, PositionFeedback
from phact.errors import ParameterError
from phact.experiments import chapter5_damping
from phact.experiments.base import Reproduction
from phact.experiments.chapter5_catch import catch_simulation
from phact.experiments.chapter5_dynamics import (
    release_simulation,
    summarize_tracking,
    tracking_simulation,
)
from phact.experiments.chapter6 import merit
from phact.experiments.observations.base import data_metric
from phact.experiments.observations.data_chapter4 import LOW_SUPPLY, PAYLOAD, force_loop_limit
from phact.experiments.observations.data_chapter5_verdicts import (
    BUNGEE,
    CATCH,
    DAMPING,
    DECAY,
    ENDS,
    EXTREMES,
    HOLD,
    JUMP,
    KV,
    LEAK,
    LOAD,
    NO_RETURN,
    POSITION,
    PRESSURE,
    RANGE,
    SECOND,
    SPIKE,
    STIFF_END,
    SUPPLY,
)
from phact.loads import Immobilized, RigidPayload, ShakenPayload
from phact.model.null import null_equilibrium_pressure
from phact.parameters import ActuatorParameters, load_parameter_set
from phact.parameters.reference import reference_variables
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = ["chapter5_data"]

HALF_INCH = convert(0.5, "in", "m")
MIDDLE = convert(300.0, "lbf/ft", "N/m")
STIFF = convert(1000.0, "lbf/ft", "N/m")
TEN_POUNDS = convert(10.0, "lb", "kg")
LOAD_FORCE = convert(20.0, "lbf", "N")
RELEASE_FORCE = convert(25.0, "lbf", "N")
SPIKE_WINDOW = 0.02
"""s: the spike's window after the first impact (the criterion's 20 ms)."""
MOST_GAIN = convert(1.0, "mA/lbf", "A/N")
"""The largest force gain a dynamic test is run at (Fig. 5-8's higher gain)."""
STIFFNESS_SUPPLIES = (convert(40.0, "psi", "Pa"), convert(80.0, "psi", "Pa"),
                      convert(125.0, "psi", "Pa"))
SHAKE = 2.5
"""The shaker's force amplitude over the breakaway friction: enough to keep the ram sliding."""
STIFFNESS_POSITIONS = (0.0, 0.45, 0.9)
"""Fractions of the half stroke of Fig. 5-3's stiffness test."""


def _stable_gain(actuator: ActuatorParameters, payload: float, stiffness: float,
                 fraction: float = 0.5) -> float:
    """A stable force gain at ``stiffness``: ``fraction`` of the small-signal force-gain limit
    there, at most 1 mA/lbf; where the rest state has no limit (a set without the rig's
    high-frequency dynamics), chapter 6's 0.1 mA/lbf (``merit.FORCE_GAIN``), Fig. 5-8's
    moderate gain."""
    limit = force_loop_limit(actuator, payload, stiffness=stiffness)
    return min(fraction * limit.gain, MOST_GAIN) if limit.found else merit.FORCE_GAIN


def _air_spring(actuator: ActuatorParameters, add) -> None:
    null = null_equilibrium_pressure(actuator)
    decay = held_displacement_decay(actuator, displacement=HALF_INCH, chamber_pressure=null,
                                    duration=10.0)
    force, time = np.abs(decay.result["piston_force"]), decay.result.time
    add(DECAY, "fall_in_5s", 1.0 - force[np.searchsorted(time, 5.0)] / np.max(force), "1",
        "fall of the restoring force within 5 s of a 0.5 in displacement, over its peak")
    held = decay.result
    start = InitialState(pressure_left=float(held["pressure_left"][-1]),
                         pressure_right=float(held["pressure_right"][-1]),
                         position=float(held["position"][-1]))
    released = Simulation(actuator, RigidPayload(PAYLOAD, 0.0), OpenLoop(Step(0.0)),
                          start).run(3.0)
    back = (start.position - released["position"][-1]) / HALF_INCH
    add(NO_RETURN, "returned", back, "1", "share of the 0.5 in the ram comes back 3 s after a "
        "10 s hold, released with the payload")
    for fraction in STIFFNESS_POSITIONS:
        measured = measure_stiffness(actuator, position=fraction * actuator.half_stroke,
                                     force_amplitude=SHAKE * actuator.stiction)
        add(POSITION, f"at_{fraction:g}", measured.stiffness, "N/m",
            f"measured (oscillating force), {fraction:g} of the half stroke")
    for supply in STIFFNESS_SUPPLIES:
        supplied = actuator.with_supply_pressure(supply)
        measured = measure_stiffness(supplied, force_amplitude=SHAKE * actuator.stiction)
        psi = f"{convert(supply, 'Pa', 'psi'):.0f}psia"
        add(PRESSURE, f"{psi}.measured", measured.stiffness, "N/m", "measured, centred")
        add(PRESSURE, f"{psi}.eq_5_3", natural_stiffness(supplied), "N/m",
            "eq. 5.3, n = 1.4, at the chambers' null pressure")


def _damper(actuator: ActuatorParameters, add) -> None:
    for name, opening in (("full_open", 1.0), ("closed", 0.01)):
        try:
            damping = measure_damping(
                actuator.with_overrides(damper_installed=True),
                current_amplitude=chapter5_damping.CURRENT_AMPLITUDE,
                frequency=chapter5_damping.FREQUENCY, opening=opening).damping
        except ParameterError:  # the ram barely moves against the closed valve
            damping = math.inf
        add(DAMPING if name == "full_open" else LEAK, name, damping, "N*s/m",
            f"Sec. 5.2.2's test at a_d = {opening:g}")


def _position_servo(actuator: ActuatorParameters, add) -> None:
    ref = reference_variables(actuator)
    servo = PositionFeedback.from_dimensionless(Step(0.0), 1.3, ref.position, ref.current)
    loaded = Simulation(actuator, ShakenPayload(mass=PAYLOAD, force_offset=LOAD_FORCE), servo,
                        InitialState.at_null(actuator)).run(4.0)
    deflection = abs(float(loaded["position"][-1]))
    add(LOAD, "stiffness", LOAD_FORCE / deflection if deflection > 0.0 else math.inf, "N/m",
        "20 lbf over the steady deflection, k_x = 1.3")
    add(LOAD, "natural", natural_stiffness(actuator), "N/m", "eq. 5.3, centred")
    held = Simulation(actuator, Immobilized(), servo,
                      InitialState.at_null(actuator, position=HALF_INCH)).run(3.0)
    force = -np.asarray(held["piston_force"])
    add(HOLD, "final_force", float(force[-1]), "N", "piston force after 3 s, 0.5 in held")
    add(HOLD, "force_at_0.3s", float(force[np.searchsorted(held.time, 0.3)]), "N",
        "the same at 0.3 s")
    add(HOLD, "force_at_2s", float(force[np.searchsorted(held.time, 2.0)]), "N",
        "the same at 2 s")


def _impedance(actuator: ActuatorParameters, add) -> None:
    add(RANGE, "natural", natural_stiffness(actuator), "N/m", "eq. 5.3, centred")
    gain = _stable_gain(actuator, PAYLOAD, MIDDLE)
    for fraction in (-0.8, 0.0, 0.8):
        position = fraction * actuator.half_stroke
        # Pushed toward the centre, away from the nearer stop, as the map's ends are.
        push = toward_centre(position) * disturbance_for(actuator, MIDDLE)
        found = measure_impedance(actuator, ImpedanceController(Step(position), MIDDLE, gain),
                                  payload_mass=PAYLOAD, position=position,
                                  disturbance_force=push)
        add(ENDS, f"at_{fraction:+g}", found.static_stiffness, "N/m",
            f"static stiffness, K_x = 300 lbf/ft, {fraction:+g} of the half stroke")
        add(ENDS, f"natural_{fraction:+g}", natural_stiffness(actuator, position=position),
            "N/m", "eq. 5.3 there")
        limit = force_loop_limit(actuator, PAYLOAD, stiffness=MIDDLE, position=position)
        add(EXTREMES, f"at_{fraction:+g}", limit.gain if limit.found else math.inf, "A/N",
            "small-signal force-gain limit, K_x = 300 lbf/ft")
    low = actuator.with_supply_pressure(LOW_SUPPLY)
    for name, supplied in (("nominal", actuator), ("low", low)):
        add(SUPPLY, f"{name}.natural", natural_stiffness(supplied), "N/m", "eq. 5.3, centred")
        # At 0.8 x the limit, or of the top of the search where none is found (then stable).
        limit = force_loop_limit(supplied, PAYLOAD)
        loop = merit.ImpedanceLoop(force_gain=0.8 * limit.gain)
        add(SUPPLY, f"{name}.backdrive", merit.backdrive_force(supplied, loop), "N",
            "backdrive force under pure force feedback at 0.8 x the limit")
    heavy = force_loop_limit(actuator, PAYLOAD, damping=convert(20.0, "lbf*s/ft", "N*s/m"))
    add(KV, "with_kv.limit", heavy.gain if heavy.found else math.inf, "A/N",
        "K_x = 30 lbf/ft, K_v = 20 lbf s/ft")
    add(KV, "with_kv.frequency", heavy.frequency if heavy.found else math.nan, "Hz", "crossing")
    _stiff_end(actuator, add)


def _stiff_end(actuator: ActuatorParameters, add) -> None:
    limit = merit.max_stable_stiffness(actuator)
    add(STIFF_END, "max_stiffness", limit.gain, "N/m", "chapter 6's figure of merit")
    if not (limit.found and limit.gain > 0.0):
        return
    past = 1.3 * limit.gain
    controller = ImpedanceController(Step(0.0), past, merit.FORCE_GAIN)
    poles = rest_poles(merit.rest_simulation(actuator, controller, PAYLOAD))
    growing = poles[poles.real > 0.0]
    add(STIFF_END, "frequency", float(np.max(np.abs(growing.imag))) / (2 * math.pi)
        if growing.size else math.nan, "Hz", "the growing pair at 1.3 x")
    push = disturbance_for(actuator, past)
    run = Simulation(actuator, ShakenPayload(mass=PAYLOAD, force_offset=push), controller,
                     InitialState.at_null(actuator)).run(3.0)
    late = run.time >= 1.0
    add(STIFF_END, "swing", float(np.ptp(run["position"][late])), "m",
        "peak to peak after 1 s of a step force")


def _dynamics(parameter_set: str, actuator: ActuatorParameters, add) -> dict:
    runs = {}
    payload = RigidPayload(TEN_POUNDS, 0.0)
    for stiffness in (MIDDLE, STIFF):
        gain = _stable_gain(actuator, TEN_POUNDS, stiffness)
        # Released from where the spring holds 25 lbf (1 in at 300 lbf/ft), within what the
        # chambers can hold about the null pressure.
        displacement = min(convert(1.0, "in", "m"), RELEASE_FORCE / stiffness)
        result = release_simulation(actuator, payload, stiffness, 0.0, gain,
                                    displacement).run(1.5)
        runs[f"released, K_x = {convert(stiffness, 'N/m', 'lbf/ft'):.0f} lbf/ft"] = result
        fit = fit_free_response(result.time, result["position"], mass=TEN_POUNDS)
        key = f"kx_{convert(stiffness, 'N/m', 'lbf/ft'):.0f}"
        add(SECOND, f"{key}.rms_error", fit.relative_rms_error, "1", "the fit's rms error")
        add(SECOND, f"{key}.stiffness_ratio", fit.stiffness / stiffness, "1",
            "fitted over commanded stiffness")
    gain = _stable_gain(actuator, PAYLOAD, STIFF)
    tracked = tracking_simulation(actuator, STIFF, 0.0, gain).run(20.0)
    add(BUNGEE, "stiffness_ratio", summarize_tracking(tracked).stiffness_from_slope / STIFF,
        "1", "stiffness the bungee feels over the commanded 1000 lbf/ft")
    natural = natural_stiffness(actuator)
    open_loop = catch_simulation(actuator, OpenLoop(Step(0.0))).run(0.3)
    runs["catch, open loop"] = open_loop
    _catch_metrics(open_loop, "open", actuator, add)
    gain = _stable_gain(actuator, convert(0.53, "slug", "kg"), natural)
    for name, g in (("closed", gain), ("high", min(2.0 * gain, _stable_gain(
            actuator, convert(0.53, "slug", "kg"), natural, 0.95)))):
        run = catch_simulation(actuator, ImpedanceController(Step(0.0), natural, g)).run(0.3)
        runs[f"catch, force feedback {convert(g, 'A/N', 'mA/lbf'):.3g} mA/lbf"] = run
        _catch_metrics(run, name, actuator, add)
    return runs


def _catch_metrics(run: SimulationResult, name: str, actuator: ActuatorParameters,
                   add) -> None:
    x, mass = np.asarray(run["position"]), np.asarray(run["mass_position"])
    force, time = np.asarray(run["sensor_force"]), run.time
    touching = (x - mass) > 0.0
    onsets = np.flatnonzero(touching[1:] & ~touching[:-1]) + 1
    if onsets.size == 0:
        return
    first = int(onsets[0])
    # The spike is the first 20 ms of contact (the mass bouncing on the light ram included);
    # "for the rest of the process" (Fig. 5-7) is what comes after it.
    settled = time[first] + SPIKE_WINDOW
    early = (time >= time[first]) & (time <= settled) & touching
    later = (time > settled) & touching
    spike = float(np.max(force[early]))
    add(SPIKE, f"{name}.spike", spike, "N", "largest force within 20 ms of impact")
    add(JUMP, f"{name}.impacts", float(1 + np.count_nonzero(time[onsets] > settled)), "1",
        "the first impact and every contact onset after its 20 ms spike window")
    if name != "open":
        return
    add(CATCH, "later_peak", float(np.max(force[later])) if later.any() else 0.0, "N",
        "largest force later in contact, past the spike window")
    ends = np.flatnonzero(touching[:-1] & ~touching[1:] & (time[:-1] > settled))
    deepest = int(np.argmax(-x))
    opened = int(ends[0]) if ends.size else x.size - 1
    add(CATCH, "reversed_before_opening", float(opened > deepest and x[opened] > x[deepest]),
        "1", "1 if the ram reversed before the contact opened")
    add(CATCH, "opening_offset", abs(x[opened] - x[0]) / max(abs(x[deepest] - x[0]), 1e-12),
        "1", "where the contact opened, from the start, over the peak displacement")


def chapter5_data(parameter_set: str) -> Reproduction:
    """Chapter 5's observations measured on ``parameter_set``."""
    actuator = load_parameter_set(parameter_set)
    metrics = []

    def add(slug: str, quantity: str, value: float, unit: str, note: str) -> None:
        metrics.append(data_metric(parameter_set, slug, quantity, value, unit, note))

    _air_spring(actuator, add)
    _damper(actuator, add)
    _position_servo(actuator, add)
    _impedance(actuator, add)
    runs = _dynamics(parameter_set, actuator, add)
    return Reproduction(
        f"observations5_{parameter_set}", f"Chapter 5's observations of the hardware "
        f"({parameter_set})", "Sections 5.2-5.5.2 (Figs. 5-2 to 5-8)",
        "What the observations of chapter 5 need, measured on the set: the air spring's "
        "leakage and stiffness, the damper, the position servo, the impedance law's range and "
        "limits, the released payload and the catches (shown). The verdicts are in the "
        "scoreboard.", runs, metrics, {"parameter set": parameter_set})

