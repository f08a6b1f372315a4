"""Section 5.3: position feedback as a stiffness, the two experiments on the non-linear model.

Position feedback I = K_aK_x (x_set - x) on a flow source is not a spring: the servovalve
(a flow source) and the chamber air (a capacitor) integrate the position error into load
pressure, C_air dP_pl/dt = (G_o/A_p) K_aK_x (x_set - x) - C_1 P_pl (eq. 4.4 at rest), which only
the leak C_1 stops. So (eq. 5.10) a steady load F_ext costs the position error
x - x_set = C_1 F_ext/(G_o K_aK_x), just what drives the leakage flow, and a held displacement
meets a force that grows until the orifices, not the leak, limit it: near A_p (P_s - P_atm).

The non-linear counterpart of eq. 5.10 is the leakage balance of eqs. 3.20-3.27 at rest: both
orifices pass the leak R_al |P_L - P_R|, which puts the mean chamber pressure at
(P_s + P_atm)/2 and gives C_d w |z| sqrt(2 (D - |P_L - P_R|)/(2 rho_av)) = R_al |P_L - P_R|,
D = P_s - P_atm (Coulomb friction aside).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.laws.air_spring import model_stiffness
from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.analysis.testbench.response import crossing_time
from phact.control import PositionFeedback
from phact.elements.chamber import chamber_volumes
from phact.elements.orifice import null_pressure
from phact.engine import Recording
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.kernel_cache import plain_python
from phact.loads import Immobilized, RigidPayload
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    LinearParameters,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import reference_variables
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.units import convert
from phact.validation import positive, within

__all__ = [
    "FRICTION_CASES",
    "HOLD_CASES",
    "LOAD_CASES",
    "THESIS_RESTORING_FORCE",
    "PositionStiffness",
    "balance_linearization",
    "initial_force_rate",
    "leakage_balance_load_pressure",
    "leakage_balance_spool_opening",
    "maximum_force",
    "position_feedback_static_stiffness",
    "position_feedback_stiffness",
    "restoring_force",
    "steady_displacement",
]

LINEAR_SET = "thesis1983_linear"
LOAD_CASES = ((0.7, 10.0), (1.3, 10.0), (0.7, 50.0), (1.3, 50.0))
"""(k_x, F_ext in lbf) of experiment (a): a steady force on the payload, friction off."""
FRICTION_CASES = ((0.7, 50.0), (1.3, 50.0))
"""(k_x, F_ext in lbf) of experiment (a) again with the rig's Coulomb friction."""
HOLD_CASES = ((1.3, 1.0), (1.3, 2.0), (0.7, 2.0), (1.7, 4.0))
"""(k_x, displacement x_0 - x_set in inches) of experiment (b), the ram held; the last one
asks 12 mA, beyond the rated 10 mA, so the spool is fully open."""
LOAD_DURATION = 30.0
"""s: the mean chamber pressure settles to (P_s + P_atm)/2 only through the small steady
spool opening, with a time constant of seconds (longest for the 10 lbf loads)."""
HOLD_DURATION = 2.5
RECORD_INTERVAL = 1e-3
SETTLED_WINDOW = 0.5
"""s at the end of a run averaged as its steady state."""
THESIS_RESTORING_FORCE = convert(120.0, "lbf", "N")
"""Sec. 5.3, p. 89: 'the displaced ram, with a 120 lb_f restoring force behind it'."""

_POSITION_GAIN = "must be a positive position gain K_aK_x in A/m"


@dataclass(frozen=True)
class PositionStiffness(FigureData):
    """Sec. 5.3's figure: what the leakage balance predicts beside each run, and the limits."""

    balance_displacements: dict[str, float]
    """x - x_set [m] the leakage balance predicts for each loaded run, by the run's label."""
    balance_forces: dict[str, float]
    """A_p |P_L - P_R| [N] the leakage balance predicts for each held run, by its label."""
    maximum_force: float
    """A_p (P_s - P_atm) [N]: one chamber at supply, the other at atmosphere."""
    thesis_force: float
    """The thesis's 120 lbf restoring force [N] (Sec. 5.3, p. 89)."""


# ----- the static relations ---------------------------------------------------------------------


def position_feedback_static_stiffness(lp: LinearParameters, position_gain: float) -> float:
    """F_ext/x in steady state under I = K_aK_x (x_set - x), eq. 5.10: G_o K_aK_x / C_1 [N/m].

    ``position_gain`` K_aK_x in A/m. ``math.inf`` when C_1 = 0 (Table 4-I): with no leak the
    integrating air column holds any load at zero error.
    """
    positive("position_gain", position_gain, _POSITION_GAIN)
    if lp.leakage == 0.0:
        return math.inf
    return lp.flow_gain * position_gain / lp.leakage


def _orifice_constant(actuator: ActuatorParameters) -> float:
    """C_d w sqrt(2/rho_av): an orifice's flow per spool opening per root pressure drop
    [m^2/s per sqrt(Pa)] (eq. 3.26)."""
    return (actuator.discharge_coefficient * actuator.port_width
            * math.sqrt(2.0 / actuator.average_density))


def maximum_force(actuator: ActuatorParameters) -> float:
    """A_p (P_s - P_atm) [N]: one chamber at supply, the other at atmosphere."""
    return actuator.piston_area * (actuator.supply_pressure - actuator.atmospheric_pressure)


def leakage_balance_load_pressure(actuator: ActuatorParameters, spool_opening: float) -> float:
    """|P_L - P_R| [Pa] at which a steady spool opening |z| [m] just feeds the piston leak.

    Solves R_al u = c |z| sqrt((D - u)/2) (module docstring) for u: below D = P_s - P_atm
    for any leak, D itself without one.
    """
    within("spool_opening", spool_opening, 0.0, actuator.max_spool_position,
           f"must be an opening |z| between 0 and max_spool_position = "
           f"{actuator.max_spool_position:.6g} m")
    span = actuator.supply_pressure - actuator.atmospheric_pressure
    leak = actuator.leakage_coefficient
    if spool_opening == 0.0:
        return 0.0  # a closed spool feeds nothing: the leak equalizes the chambers
    if leak == 0.0:
        return span
    b = 0.5 * (_orifice_constant(actuator) * spool_opening) ** 2
    # Root of leak^2 u^2 + b u - b span = 0, in the form that keeps its digits for small b.
    return 2.0 * b * span / (b + math.sqrt(b * b + 4.0 * leak**2 * b * span))


def leakage_balance_spool_opening(actuator: ActuatorParameters, load_pressure: float) -> float:
    """The steady spool opening |z| [m] that holds a load pressure |P_L - P_R| [Pa] against
    the piston leak: R_al |P_pl| / (c sqrt((D - |P_pl|)/2)), the inverse of
    :func:`leakage_balance_load_pressure`."""
    span = actuator.supply_pressure - actuator.atmospheric_pressure
    held = abs(within(
        "load_pressure", load_pressure, -span, span,
        f"must be smaller in size than P_s - P_atm = {span:.6g} Pa: no opening holds more",
        include_low=False, include_high=False,
    ))
    opening = (actuator.leakage_coefficient * held
               / (_orifice_constant(actuator) * math.sqrt(0.5 * (span - held))))
    if opening > actuator.max_spool_position:
        raise ParameterError(
            "load_pressure", load_pressure,
            "needs more than the full spool opening to feed the leak; choose a smaller load",
        )
    return opening


def steady_displacement(
    actuator: ActuatorParameters, position_gain: float, external_force: float
) -> float:
    """x - x_set [m] at which position feedback holds a steady ``external_force`` [N] on the
    non-linear model (friction aside): the error whose current K_aK_x |x - x_set| opens the
    spool to :func:`leakage_balance_spool_opening` of |F_ext|/A_p. Same sign as F_ext."""
    positive("position_gain", position_gain, _POSITION_GAIN)
    opening = leakage_balance_spool_opening(actuator, external_force / actuator.piston_area)
    return math.copysign(opening / (actuator.spool_gain * position_gain), external_force)


def initial_force_rate(
    actuator: ActuatorParameters, position_gain: float, displacement: float,
    chamber_pressure: float,
) -> float:
    """d|F|/dt [N/s] of the held ram's restoring force at the start, once the spool is open.

    The orifice law (eqs. 3.20-3.27) at the initial state: both chambers at
    ``chamber_pressure`` [Pa, absolute], the ram held ``displacement`` [m] from the set-point,
    the spool at K_s K_aK_x |displacement| (at most its travel). An upper bound of the
    simulated rate: during the 8 ms spool lag the pressures already move toward the limits.
    """
    opening = min(actuator.spool_gain * position_gain * abs(displacement),
                  actuator.max_spool_position)
    # Displaced toward +x the ram calls for -x force: the enlarged (+x side) chamber exhausts,
    # the shrunken one fills.
    large, small = plain_python(chamber_volumes)(
        actuator.centre_chamber_volume, actuator.piston_area, abs(displacement)
    )
    drops = (math.sqrt(chamber_pressure - actuator.atmospheric_pressure) / large
             + math.sqrt(actuator.supply_pressure - chamber_pressure) / small)
    stiffness = actuator.heat_capacity_ratio * actuator.average_pressure  # eq. 3.20
    return actuator.piston_area * stiffness * _orifice_constant(actuator) * opening * drops


def balance_linearization(actuator: ActuatorParameters) -> LinearParameters:
    """phact's linear model at the pressure a position loop settles to, (P_s + P_atm)/2 in
    both chambers, with the thesis payload: there C_1 = R_al and C_z is the orifice slope."""
    balance = 0.5 * (actuator.supply_pressure + actuator.atmospheric_pressure)
    return linearize(actuator, load_payload(THESIS_SET),
                     OperatingPoint.at_rest(actuator, chamber_pressure=balance))


# ----- the experiments --------------------------------------------------------------------------


def _gain(actuator: ActuatorParameters, kx: float) -> float:
    ref = reference_variables(actuator)
    return kx * ref.current / ref.position


def _settled(run: SimulationResult, channel: str) -> float:
    times = np.asarray(run.time)
    return float(np.mean(np.asarray(run[channel])[times >= times[-1] - SETTLED_WINDOW]))


def _load_runs(actuator: ActuatorParameters) -> dict[str, SimulationResult]:
    payload = load_payload(THESIS_SET)
    cases = [(kx, f, actuator.without_friction(), "") for kx, f in LOAD_CASES]
    cases += [(kx, f, actuator, ", with friction") for kx, f in FRICTION_CASES]
    sims = [
        Simulation(act, RigidPayload(payload.mass, payload.damping, convert(f, "lbf", "N")),
                   PositionFeedback(Step(0.0), _gain(act, kx)), InitialState.at_null(act))
        for kx, f, act, _ in cases
    ]
    results = run_batch(sims, LOAD_DURATION, recording=Recording(interval=RECORD_INTERVAL))
    return {f"load k_x = {kx:g}, {f:g} lbf{how}": run
            for (kx, f, _, how), run in zip(cases, results, strict=True)}


def _hold_runs(actuator: ActuatorParameters) -> dict[str, SimulationResult]:
    sims = [
        Simulation(actuator, Immobilized(), PositionFeedback(Step(0.0), _gain(actuator, kx)),
                   InitialState.at_null(actuator, position=convert(x0, "in", "m")))
        for kx, x0 in HOLD_CASES
    ]
    results = run_batch(sims, HOLD_DURATION, recording=Recording(interval=RECORD_INTERVAL))
    return {f"hold k_x = {kx:g}, {x0:g} in": run
            for (kx, x0), run in zip(HOLD_CASES, results, strict=True)}


def _key(kx: float, amount: float, unit: str) -> str:
    return f"kx_{kx:g}_{amount:g}{unit}"


def _load_metrics(actuator: ActuatorParameters, runs: dict) -> list[Metric]:
    linear = balance_linearization(actuator.without_friction())
    smooth = actuator.without_friction()
    metrics = []
    source = ("Sec. 5.3, p. 89: 'the steady state error need only be large enough to overcome "
              "internal leakage'")
    for kx, f in LOAD_CASES:
        run = runs[f"load k_x = {kx:g}, {f:g} lbf"]
        force, gain = convert(f, "lbf", "N"), _gain(smooth, kx)
        ours = _settled(run, "position")
        balance = steady_displacement(smooth, gain, force)
        eq_5_10 = force / position_feedback_static_stiffness(linear, gain)
        key = f"position_stiffness_5_3.load.{_key(kx, f, 'lbf')}"
        metrics += [
            _metric(f"{key}.steady_displacement", ours, "m", "in", source,
                    note=f"non-linear model, friction off, mean of the last {SETTLED_WINDOW:g} s"),
            _metric(f"{key}.leakage_balance_displacement", balance, "m", "in",
                    "orifice law at rest with the mean pressure at (P_s + P_atm)/2",
                    note=f"{(ours - balance) / balance:+.2%} from the run"),
            _metric(f"{key}.eq_5_10_displacement", eq_5_10, "m", "in",
                    "eq. 5.10: G_o K_x x = C_1 F_ext",
                    note=f"phact's linearization at (P_s + P_atm)/2; "
                    f"{(ours - eq_5_10) / eq_5_10:+.1%} from the run: the linear G_o takes "
                    "the orifice drop D/2 where the loaded exhaust has (D - |P_pl|)/2"),
            _metric(f"{key}.static_stiffness", force / ours, "N/m", "lbf/ft", source,
                    note="F_ext over the steady displacement; the sealed air column is "
                    f"{convert(model_stiffness(smooth), 'N/m', 'lbf/ft'):.0f} lbf/ft"),
        ]
    for kx, f in FRICTION_CASES:
        run = runs[f"load k_x = {kx:g}, {f:g} lbf, with friction"]
        metrics.append(_metric(
            f"position_stiffness_5_3.load.{_key(kx, f, 'lbf')}.steady_displacement_with_friction",
            _settled(run, "position"), "m", "in", source,
            note="the rig's stiction stops the ram anywhere in a band around the leakage "
            "balance: the seals carry part of the load",
        ))
    table = load_linear_parameters(LINEAR_SET, "no_damper")
    for kx in sorted({kx for kx, _ in LOAD_CASES}):
        gain = _gain(smooth, kx)
        for name, lp in (("thesis1983_linear", table), ("linearized", linear)):
            metrics.append(_metric(
                f"position_stiffness_5_3.stiffness_5_10.{name}.kx_{kx:g}",
                position_feedback_static_stiffness(lp, gain), "N/m", "lbf/ft",
                "eq. 5.10: F_ext/x = G_o K_aK_x/C_1; 'in steady state the stiffness ... "
                "should be quite high'",
                note="infinite: Table 4-I has C_1 = 0" if lp.leakage == 0.0 else
                "C_1 = R_al, G_o at the balance pressure (P_s + P_atm)/2",
            ))
    return metrics


def restoring_force(run: SimulationResult, channel: str = "sensor_force") -> np.ndarray:
    """The held ram's restoring force [N]: minus the force it passes toward +x."""
    return -np.asarray(run[channel])


def _hold_metrics(actuator: ActuatorParameters, runs: dict) -> list[Metric]:
    metrics = []
    source = ("Sec. 5.3, p. 89: 'a time increasing restoring force that, allowing for leakage, "
              "stabilizes near the maximum force output'")
    finals = []
    for kx, x0 in HOLD_CASES:
        run = runs[f"hold k_x = {kx:g}, {x0:g} in"]
        gain, displacement = _gain(actuator, kx), convert(x0, "in", "m")
        opening = min(actuator.spool_gain * gain * displacement, actuator.max_spool_position)
        piston = restoring_force(run, "piston_force")
        times = np.asarray(run.time)
        rate = float(np.max(np.gradient(piston, times)))
        half = crossing_time(times, piston, 0.5 * piston[-1], rising=True)
        balance = actuator.piston_area * leakage_balance_load_pressure(actuator, opening)
        finals.append(piston[-1])
        bound = initial_force_rate(
            actuator, gain, displacement, null_pressure(actuator.supply_pressure)
        )
        key = f"position_stiffness_5_3.hold.{_key(kx, x0, 'in')}"
        metrics += [
            _metric(f"{key}.final_piston_force", float(piston[-1]), "N", "lbf", source,
                    note=f"A_p |P_L - P_R| at {HOLD_DURATION:g} s; the leakage balance at the "
                    f"opening |z| = {opening / actuator.max_spool_position:.2f} z* gives "
                    f"{convert(balance, 'N', 'lbf'):.4g} lbf"),
            _metric(f"{key}.final_sensor_force", float(restoring_force(run)[-1]), "N", "lbf",
                    source, note="what the fixture feels: the piston force less the seals' "
                    "stiction (eq. 3.31)"),
            _metric(f"{key}.initial_force_rate", rate, "N/s", "lbf/s",
                    "Sec. 5.3, p. 89: gain and displacement set 'the rate at which the "
                    "actuator force increases'",
                    note=f"steepest rise of the piston force; the orifice law at the initial "
                    f"state bounds it by {convert(bound, 'N/s', 'lbf/s'):.4g} lbf/s"),
            Metric(f"{key}.time_to_half_force", half, "s",
                   "Sec. 5.3, p. 89 (the rate of force increase)",
                   note="first time the piston force reaches half its final value"),
        ]
    metrics += [
        _metric("position_stiffness_5_3.max_restoring_force", float(max(finals)), "N", "lbf",
                "Sec. 5.3, p. 89: 'a 120 lb_f restoring force'", thesis=THESIS_RESTORING_FORCE,
                note="largest final piston force of the held runs (spool fully open in the "
                "last); the leak keeps it just below A_p (P_s - P_atm)"),
        _metric("position_stiffness_5_3.max_force_available", maximum_force(actuator), "N",
                "lbf", "Sec. 5.3, p. 89: 'the maximum force output of the actuator'",
                thesis=THESIS_RESTORING_FORCE, note="A_p (P_s - P_atm)"),
    ]
    return metrics


def position_feedback_stiffness() -> Reproduction:
    """Sec. 5.3: position feedback against a steady force (a) and a held displacement (b)."""
    actuator = load_parameter_set(THESIS_SET)
    runs = _load_runs(actuator) | _hold_runs(actuator)
    linear = balance_linearization(actuator.without_friction())
    leak_time = linear.air_compliance / linear.leakage
    return Reproduction(
        "position_stiffness_5_3", "Position feedback as a stiffness",
        "Section 5.3: Control of Stiffness With Position Feedback (no figure)",
        "The thesis1983 rig (damper at a_d = 1.0, 0.32 slug payload) under I = K_aK_x "
        "(x_set - x), x_set = 0. (a) A steady force on the payload: the ram settles where its "
        "error opens the spool just enough to feed the piston leak R_al |P_L - P_R|; the "
        "mean chamber pressure drifts to (P_s + P_atm)/2 meanwhile. Eq. 5.10 with phact's "
        "linearization there (C_1 = R_al) gives the error of a small load; the leakage balance "
        "of the orifice law gives it at any load. With Table 4-I's C_1 = 0 eq. 5.10 says "
        "infinitely stiff. Either way the port is many times stiffer than the sealed air "
        "column. (b) The ram held off its set-point: the constant error current is an "
        "integrator's input, the servovalve a flow source charging the chamber capacitor, "
        "so the restoring force winds up (in the linear model A_p P_pl approaches "
        "G_o K_aK_x e/C_1 with the leak's time constant C_air/C_1 = "
        f"{leak_time:.2f} s, or ramps forever with C_1 = 0) until the orifices cap it: the "
        "final force is the leakage balance of the spool's opening, near A_p (P_s - P_atm) "
        "once the current saturates the spool, while gain times displacement sets how fast "
        "it gets there.",
        runs=runs,
        metrics=_load_metrics(actuator, runs) + _hold_metrics(actuator, runs),
        data=PositionStiffness(
            balance_displacements={
                f"load k_x = {kx:g}, {f:g} lbf": steady_displacement(
                    actuator.without_friction(), _gain(actuator, kx), convert(f, "lbf", "N"))
                for kx, f in LOAD_CASES},
            balance_forces={
                f"hold k_x = {kx:g}, {x0:g} in": actuator.piston_area
                * leakage_balance_load_pressure(actuator, min(
                    actuator.spool_gain * _gain(actuator, kx) * convert(x0, "in", "m"),
                    actuator.max_spool_position))
                for kx, x0 in HOLD_CASES},
            maximum_force=maximum_force(actuator),
            thesis_force=THESIS_RESTORING_FORCE,
        ),
        settings={"actuator set": f"{THESIS_SET} (damper a_d = 1.0)",
                  "(a) loads": "; ".join(f"k_x = {kx:g}, {f:g} lbf" for kx, f in LOAD_CASES)
                  + " (friction off), and 50 lbf with friction",
                  "(b) held displacements": "; ".join(f"k_x = {kx:g}, {x0:g} in"
                                                      for kx, x0 in HOLD_CASES),
                  "initial state": "both chambers at 80 % of supply, at rest"},
    )
