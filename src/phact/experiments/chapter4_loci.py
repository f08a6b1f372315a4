"""Chapter 4's feedback analysis: Table 4-I's stability numbers and the loci of Figs. 4-8 to 4-11.

The linear model is Table 4-I's (``thesis1983_linear``), as the thesis drew its loci; the
non-linear model (``thesis1983`` with its 0.32 slug payload) stands in for the hardware the
thesis stepped at four points along each locus.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cache

import control
import numpy as np

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import (
    StabilityLimit,
    critical_gain,
    gain_locus,
    marginal_poles,
    parameter_locus,
)
from phact.analysis.testbench.response import limit_cycle
from phact.control import PositionVelocityForceFeedback
from phact.control.base import dimensional_gain
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.experiments.poles import PoleMap, RootLocus
from phact.loads import RigidPayload
from phact.model.linear import (
    closed_loop,
    loop_transfer_function,
    open_loop,
    velocity_transfer_function,
)
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    LinearParameters,
    linear_cases,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import (
    dimensionless_position_gain,
    dimensionless_velocity_gain,
    reference_variables,
)
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

__all__ = [
    "LocusFigure",
    "ParameterLoci",
    "ParameterSweep",
    "damped_position_loci",
    "force_locus",
    "parameter_loci",
    "position_locus",
    "table4_1",
    "velocity_locus",
]

LINEAR_SET = "thesis1983_linear"
CASE_WORDS = {"no_damper": "damper removed", "damper_1.0": "a_d = 1.0",
              "damper_0.63": "a_d = 0.63"}
DAMPER_OPENING = {"no_damper": None, "damper_1.0": 1.0, "damper_0.63": 0.63}
STEP_FRACTION = 0.1
"""Command step as a fraction of x* (0.56 in), as for Fig. 3-14 (errata item 29)."""
STEP_START = 0.01
STEP_DURATION = 1.5


@dataclass(frozen=True)
class LocusFigure(FigureData):
    """Figs. 4-8 to 4-11: root loci against one gain, the closed-loop poles at the gains the
    steps were run at, and the linear model's step response at each."""

    loci: dict[str, RootLocus]
    """Each locus by its legend label (the damping case)."""
    gain_unit: str
    """SI unit of the gain along the loci ("A/m", "A s/m", "A/N"), named in the title."""
    marks: list[tuple[str, np.ndarray]] = field(default_factory=list)
    """(label, closed-loop poles [complex, 1/s]) at each gain a step was run at, drawn as
    squares; empty where no steps were run (Fig. 4-11)."""
    linear_steps: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    """The linear model's response to the command step by the run's label: (time [s],
    position [m]), dashed beside the non-linear run."""
    limit: StabilityLimit | None = None
    """The one loop's stability limit where the figure has one loop (Figs. 4-8, 4-9)."""


@dataclass(frozen=True)
class ParameterSweep:
    """Closed-loop poles and the critical position gain as one physical parameter changes."""

    values: np.ndarray
    """The parameter's values, in ``unit``."""
    poles: np.ndarray
    """Closed-loop poles [complex, 1/s] at each value, shape (values, poles), columns
    matched branch by branch."""
    critical_gain: np.ndarray
    """Critical K_aK_x [A/m] of pure position feedback at each value (inf: stable at any)."""
    unit: str
    """SI unit of ``values``: "Pa", "kg" or "1"."""


@dataclass(frozen=True)
class ParameterLoci(FigureData):
    """The loci against physical parameters (beyond the thesis): one sweep per parameter."""

    sweeps: dict[str, ParameterSweep]
    """Each sweep by the parameter's name ("supply pressure", "payload mass", ...)."""
    kx: float
    """The dimensionless position gain k_x = K_aK_x x*/I* [-] (eq. 3.32) of the poles."""


@cache
def _thesis_actuator() -> ActuatorParameters:
    return load_parameter_set(THESIS_SET)


def _kx(gain: float) -> float:
    """Dimensionless k_x = K_aK_x x*/I* (eq. 3.32) of a gain in A/m, thesis references."""
    return dimensionless_position_gain(_thesis_actuator(), gain)


def _gain_from_kx(kx: float) -> float:
    ref = reference_variables(_thesis_actuator())
    return dimensional_gain(kx, ref.position, ref.current)


def _kv(gain: float) -> float:
    return dimensionless_velocity_gain(_thesis_actuator(), gain)


def _dominant_pair(lp: LinearParameters) -> tuple[float, float]:
    """(omega_n [rad/s], zeta) of the open-loop pair of eq. 4.7 (no spool dynamics)."""
    poles = open_loop(lp, spool_dynamics=False, with_position=False).poles()
    pole = poles[np.argmax(np.abs(poles.imag))]
    omega = float(abs(pole))
    return omega, float(-pole.real / omega)


# ----- Table 4-I --------------------------------------------------------------------------------


def table4_1() -> Reproduction:
    """Table 4-I: each damping case's open-loop pair and the exact position-gain limits."""
    metrics, poles = [], {}
    for case in linear_cases(LINEAR_SET):
        lp = load_linear_parameters(LINEAR_SET, case)
        omega, zeta = _dominant_pair(lp)
        words = CASE_WORDS.get(case, case)
        source = f"Table 4-I, p. 74 ({words}), eq. 4.7"
        metrics.append(Metric(
            f"table4_1.{case}.natural_frequency", omega, "rad/s", source,
            note=f"{omega / (2 * math.pi):.3g} Hz; sqrt((C_1 B_o + A_p^2)/(C_air M_T)), the "
            "open-loop pair without spool dynamics; the thesis prints no value",
        ))
        metrics.append(Metric(
            f"table4_1.{case}.damping_ratio", zeta, "1", source,
            note="(C_1/C_air + B_o/M_T) / (2 omega_n)",
        ))
        for spool, suffix in ((False, ""), (True, "_with_spool")):
            limit = critical_gain(loop_transfer_function(lp, "position", spool_dynamics=spool))
            order = "fourth order, T = 8 ms" if spool else "third order, no spool dynamics"
            metrics.append(_metric(
                f"table4_1.{case}.critical_position_gain{suffix}", limit.gain, "A/m",
                "mA/ft", f"Table 4-I ({words}), Fig. 4-7 ({order})",
                note=f"pure position feedback; k_x = {_kx(limit.gain):.3g}; the poles cross "
                f"at {limit.frequency:.4g} rad/s",
            ))
        poles[case] = {
            "without spool": open_loop(lp, spool_dynamics=False, with_position=False).poles(),
            "with spool": open_loop(lp, spool_dynamics=True, with_position=False).poles(),
        }
    metrics += _table4_1_against_actuator_set()
    return Reproduction(
        "table4_1", "Parameters of the linear analysis",
        "Table 4-I: Parameters Used in Linear Analysis",
        "The three damping cases of Table 4-I (thesis1983_linear) give the open-loop pair of "
        "eq. 4.7 and, from the characteristic polynomials of Fig. 4-7, the exact position gain "
        "at which each loop goes unstable. The thesis prints neither; its k_x = 1.7 being "
        "unstable without the damper (Fig. 4-8d) is consistent. Below: Table 4-I's printed "
        "values against the same quantities computed from the thesis1983 actuator set.",
        metrics=metrics, data=PoleMap(poles),
        settings={"linear set": LINEAR_SET, "actuator set": THESIS_SET},
    )


def _table4_1_against_actuator_set() -> list[Metric]:
    actuator = load_parameter_set(THESIS_SET)
    payload = load_payload(THESIS_SET)
    table = load_linear_parameters(LINEAR_SET, "no_damper")
    at_rest = linearize(actuator.with_overrides(damper_installed=False), payload)
    bare = math.sqrt(table.air_stiffness / table.actuator_mass)
    unloaded = velocity_transfer_function(replace(table, payload_mass=0.0))[0, 0]
    bandwidth = float(control.bandwidth(unloaded)) / (2 * math.pi)
    return [
        Metric("table4_1.bandwidth_without_payload", bandwidth, "Hz",
               "Sec. 4.3, p. 72: 'approximately 8 hz for M_L = 0 and P_s = 110 psig'",
               thesis=8.0,
               note=f"-3 dB bandwidth of |v/I| of Table 4-I's eq. 4.6 (spool lag T, B_o = "
               f"7.0 lbf s/ft, C_1 = 0) with M_L = 0; its air-spring pair is at "
               f"{bare / (2 * math.pi):.3g} Hz = sqrt(A_p^2/(C_air m)). The thesis's 8 Hz was "
               "measured on hardware, whose friction adds damping a linear model lacks "
               "(errata item 32; the rig set's non-linear test is observation 4_3.bandwidth_8hz)",
               explained_by="docs/thesis-errata.md#chapter-4-linear-analysis"),
        _metric("table4_1.air_compliance", at_rest.air_compliance, "m**5/N", "ft**5/lbf",
                "Table 4-I, p. 74: C_air = 1.1e-7 ft^5/lbf", thesis=table.air_compliance,
                note="ours: V*/(2 k P_av) from Tables 3-II and 3-IV (eq. 4.4)"),
        _metric("table4_1.total_mass", actuator.actuator_mass + payload.mass, "kg", "slug",
                "Table 4-I, p. 74: M_T = 0.37 slug", thesis=table.total_mass,
                note="ours: m + M_L of the thesis1983 set"),
        _metric("table4_1.no_damper.flow_gain_linearized", at_rest.flow_gain, "m**5/(s*A)",
                "ft**5/(s*mA)", "Table 4-I, p. 74: G_o = 6.6e-5 ft^5/(s mA), damper removed",
                thesis=table.flow_gain,
                note="ours: C_z K_s A_p from the orifice law at rest, both chambers at 80 % of "
                "supply (Section 4.2); the thesis fitted hardware instead, whose flow gain near "
                "null the critically lapped orifice model does not reach (errata item 31)",
                explained_by="docs/thesis-errata.md#chapter-4-linear-analysis"),
    ]


# ----- step responses at points along a locus ---------------------------------------------------


def _actuator_for(case: str):
    actuator = _thesis_actuator()
    opening = DAMPER_OPENING.get(case)
    if opening is None:
        return actuator.with_overrides(damper_installed=False)
    return actuator.with_overrides(damper_installed=True, damper_opening=opening)


def _steps(key: str, case: str, lp: LinearParameters, gains: list[tuple[str, float, float]],
           spool_dynamics: bool = True):
    """Non-linear runs and linear responses to the command step at each (label, K_x, K_v)."""
    actuator = _actuator_for(case)
    payload = load_payload(THESIS_SET)
    step = Step(amplitude=STEP_FRACTION * reference_variables(actuator).position,
                start=STEP_START)
    runs, linear, metrics = {}, {}, []
    for label, position_gain, velocity_gain in gains:
        controller = PositionVelocityForceFeedback(step, position_gain, velocity_gain)
        sim = Simulation(actuator, RigidPayload(payload.mass, payload.damping), controller,
                         InitialState.at_null(actuator))
        run = sim.run(STEP_DURATION)
        runs[label] = run
        system = closed_loop(lp, position_gain, velocity_gain, spool_dynamics=spool_dynamics)
        times = np.asarray(run.time)
        command = np.where(times >= STEP_START, step.amplitude, 0.0)
        response = control.forced_response(system[["position"], ["position_command"]],
                                           times, command)
        linear[label] = (times, np.asarray(response.outputs))
        growth = float(np.max(system.poles().real))
        cycle = limit_cycle(run.time, run["position"], after=0.5 * STEP_DURATION)
        point = label.replace(" ", "").replace("=", "_").replace(",", ".")
        metrics.append(Metric(
            f"{key}.{point}.linear_growth_rate", growth, "1/s", "Fig. 4-7 (linear model)",
            note="largest real part of the closed-loop poles (Table 4-I, "
            f"{'with' if spool_dynamics else 'without'} spool dynamics): positive is unstable",
        ))
        metrics.append(_metric(
            f"{key}.{point}.nonlinear_oscillation", cycle.amplitude, "m", "in",
            "the non-linear model standing in for the hardware's step response",
            note="peak-to-peak position in the second half of the run (a limit cycle or "
            "growing oscillation if large)",
        ))
    return runs, linear, metrics


def _locus(loop, limit_gain: float, points: int = 400) -> RootLocus:
    top = limit_gain * 4.0 if math.isfinite(limit_gain) and limit_gain > 0 else 1.0
    gains = np.concatenate([[0.0], np.geomspace(top * 1e-4, top, points)])
    return RootLocus(gains, gain_locus(loop, gains), loop.zeros(), loop.poles())


def _marks(loop, gains: list[tuple[str, float]]) -> list[tuple[str, np.ndarray]]:
    return [(label, gain_locus(loop, [gain])[0]) for label, gain in gains]


# ----- Fig. 4-8: position gain, damper removed --------------------------------------------------


def position_locus(kx_points: tuple[float, ...] = (0.2, 0.4, 0.7, 1.7)) -> Reproduction:
    """Fig. 4-8: root locus against the position gain (damper removed) and four step
    responses along it, linear beside non-linear."""
    case = "no_damper"
    lp = load_linear_parameters(LINEAR_SET, case)
    loop = loop_transfer_function(lp, "position", spool_dynamics=True)
    limit = critical_gain(loop)
    gains = [(f"k_x = {kx:.2f}", _gain_from_kx(kx), 0.0) for kx in kx_points]
    runs, linear, step_metrics = _steps("fig4_8", case, lp, gains)
    metrics = [
        _metric(
            "fig4_8.critical_position_gain", limit.gain, "A/m", "mA/ft",
            "Sec. 4.4.1, p. 75: 'the model's prediction of the stability limit ... is quite "
            "good'",
            note=f"k_x = {_kx(limit.gain):.3g} (Table 4-I no damper, with spool dynamics); "
            "the thesis's k_x = 1.7 of Fig. 4-8d lies beyond it",
        ),
        *step_metrics,
    ]
    return Reproduction(
        "fig4_8", "Position feedback root locus",
        "Figure 4-8: Position feedback root locus and experimental responses.",
        "Locus of the Table 4-I model (damper removed, spool dynamics included) against "
        "K_aK_x, the exact crossing gain, and the step response at four points: the linear "
        "model (dashed) beside the non-linear model with friction (solid), which stands in "
        "for the lost hardware traces.",
        runs=runs, metrics=metrics,
        data=LocusFigure({CASE_WORDS[case]: _locus(loop, limit.gain)}, "A/m",
                         _marks(loop, [(g[0], g[1]) for g in gains]), linear, limit),
        settings={"linear set": f"{LINEAR_SET}, {case}", "non-linear set": THESIS_SET,
                  "command": f"{STEP_FRACTION:g} x* step at {STEP_START:g} s"},
    )


# ----- Fig. 4-9: velocity gain at k_x = 1.7 -----------------------------------------------------


def velocity_locus(kx: float = 1.7, multiples: tuple[float, ...] = (0.5, 1.5, 3.0, 6.0)
                   ) -> Reproduction:
    """Fig. 4-9: root locus against the velocity gain at k_x = 1.7, damper removed, without
    spool dynamics as the thesis drew it (eq. 4.7); steps at multiples of the gain that
    first stabilizes the loop."""
    case = "no_damper"
    lp = load_linear_parameters(LINEAR_SET, case)
    position_gain = _gain_from_kx(kx)
    loop = loop_transfer_function(lp, "velocity", position_gain=position_gain,
                                  spool_dynamics=False)
    limit = critical_gain(loop)
    with_spool = critical_gain(loop_transfer_function(
        lp, "velocity", position_gain=position_gain, spool_dynamics=True))
    base = limit.stable_from
    gains = [(f"k_v = {_kv(m * base):.3f}", position_gain, m * base) for m in multiples]
    runs, linear, step_metrics = _steps("fig4_9", case, lp, gains, spool_dynamics=False)
    metrics = [
        _metric("fig4_9.stabilizing_velocity_gain", base, "A*s/m", "mA*s/ft",
                "Sec. 4.4.1, p. 77: velocity feedback 'moves the unstable poles back'",
                note=f"k_v = {_kv(base):.3g} at k_x = {kx:g}, no spool dynamics"),
        _metric("fig4_9.stabilizing_velocity_gain_with_spool", with_spool.stable_from,
                "A*s/m", "mA*s/ft", "Fig. 4-7, fourth order",
                note="infinite: with the 8 ms spool lag no velocity gain stabilizes "
                "k_x = 1.7 without the damper (Routh: a2^2/4 < a0)"
                if math.isinf(with_spool.stable_from) else ""),
        *step_metrics,
    ]
    return Reproduction(
        "fig4_9", "Velocity feedback root locus at k_x = 1.7",
        "Figure 4-9: Velocity feedback root locus and experimental responses with constant "
        "position feedback gain (k_x = 1.7).",
        "Locus of the Table 4-I model (damper removed, eq. 4.7 without spool dynamics) against "
        "K_aK_v with K_aK_x fixed at k_x = 1.7. Steps: the same linear model (dashed) and the "
        "non-linear model (solid); as the thesis says, larger velocity gains "
        "slow the rise.",
        runs=runs, metrics=metrics,
        data=LocusFigure({CASE_WORDS[case]: _locus(loop, 4 * base)}, "A s/m",
                         _marks(loop, [(g[0], g[2]) for g in gains]), linear, limit),
        settings={"k_x": f"{kx:g} ({convert(position_gain, 'A/m', 'mA/ft'):.3g} mA/ft)"},
    )


# ----- Fig. 4-10: position gain with the damper variants ----------------------------------------


def damped_position_loci(kx_points: tuple[float, ...] = (0.5, 1.0, 1.3, 1.7)) -> Reproduction:
    """Fig. 4-10: position-gain loci for the three damping cases; steps with a_d = 1.0."""
    loci, metrics = {}, []
    for case in linear_cases(LINEAR_SET):
        lp = load_linear_parameters(LINEAR_SET, case)
        loop = loop_transfer_function(lp, "position", spool_dynamics=True)
        limit = critical_gain(loop)
        loci[CASE_WORDS[case]] = _locus(loop, limit.gain)
        metrics.append(_metric(
            f"fig4_10.critical_position_gain.{case}", limit.gain, "A/m", "mA/ft",
            "Sec. 4.4.1, p. 77: the damper is 'a much more effective way' than velocity "
            "feedback", note=f"k_x = {_kx(limit.gain):.3g}, with spool dynamics",
        ))
    case = "damper_1.0"
    lp = load_linear_parameters(LINEAR_SET, case)
    loop = loop_transfer_function(lp, "position", spool_dynamics=True)
    gains = [(f"k_x = {kx:.2f}", _gain_from_kx(kx), 0.0) for kx in kx_points]
    runs, linear, step_metrics = _steps("fig4_10", case, lp, gains)
    return Reproduction(
        "fig4_10", "Position feedback root loci with hydraulic damping",
        "Figure 4-10: Position feedback root loci and experimental responses with variable "
        "hydraulic damping.",
        "Loci of the three Table 4-I cases against K_aK_x (spool dynamics included) and the "
        "steps with the damper at a_d = 1.0: linear (dashed) beside non-linear (solid).",
        runs=runs, metrics=metrics + step_metrics,
        data=LocusFigure(loci, "A/m", _marks(loop, [(g[0], g[1]) for g in gains]), linear),
        settings={"steps": f"{CASE_WORDS[case]}, command {STEP_FRACTION:g} x*"},
    )


# ----- Fig. 4-11: force gain --------------------------------------------------------------------


def force_locus() -> Reproduction:
    """Fig. 4-11: root locus against the force gain, no spool dynamics, damper removed."""
    lp = load_linear_parameters(LINEAR_SET, "no_damper")
    loop = loop_transfer_function(lp, "force", spool_dynamics=False)
    limit = critical_gain(loop)
    spool = critical_gain(loop_transfer_function(lp, "force", spool_dynamics=True))
    locus = _locus(loop, 0.0)
    big = gain_locus(loop, [1e3])[0]
    slowest = float(np.sort(np.abs(big))[min(1, big.size - 1)])
    metrics = [
        Metric("fig4_11.immobile_poles", float(marginal_poles(loop)), "1",
               "Sec. 4.4.2, p. 78: 'the third pole has remained immobile (because K_x = 0)'",
               thesis=1.0),
        _metric("fig4_11.critical_force_gain", limit.gain, "A/N", "mA/lbf",
                "Sec. 4.4.2, p. 78: the instability seen at high force gain is 'not predicted "
                "by the linear model'", note="infinite: no force gain destabilizes eq. 4.7"),
        _metric("fig4_11.critical_force_gain_with_spool", spool.gain, "A/N", "mA/lbf",
                "Fig. 4-7, fourth order", note="infinite as well: the spool lag alone does "
                "not explain the hardware's instability (the thesis blames unmodelled "
                "dynamics and transport delay)" if not spool.finite else ""),
        Metric("fig4_11.second_pole_at_high_gain", slowest, "rad/s",
               "Sec. 4.4.2, eq. 4.10: as K_F grows one pole approaches the origin",
               note="|pole| of the slow branch at K_aK_F = 1000 A/N"),
    ]
    return Reproduction(
        "fig4_11", "Force feedback root locus",
        "Figure 4-11: Force feedback root locus. No servovalve dynamics/no hydraulic damping.",
        "Locus of the Table 4-I model against K_aK_F with K_x = K_v = 0: one pole stays at "
        "the origin, one goes to minus infinity, one approaches the origin (eq. 4.10).",
        metrics=metrics, data=LocusFigure({"damper removed": locus}, "A/N"),
    )


# ----- loci against physical parameters --------------------------------------------------------


def _linearized(actuator: ActuatorParameters, payload_mass: float | None = None):
    payload = load_payload(THESIS_SET)
    if payload_mass is not None:
        payload = payload.with_overrides(mass=payload_mass)
    return linearize(actuator, payload, damping_velocity=DAMPING_VELOCITY)


DAMPING_VELOCITY = convert(0.88, "ft/s", "m/s")
"""The steady velocity the damper is linearized about (eq. 5.7) in the parameter loci: the
one at which Table 4-I's B_o(a_d = 1) - B_o(no damper) comes back (errata item 8)."""


def parameter_loci(kx: float = 1.3) -> Reproduction:
    """Closed-loop poles at k_x = 1.3 as supply pressure, payload mass and damper opening
    change, from phact's linearization of the thesis1983 actuator (at rest, damper about
    0.88 ft/s), with the critical position gain of each."""
    gain = _gain_from_kx(kx)
    base = _thesis_actuator()
    sweeps: dict[str, tuple[np.ndarray, Callable[[float], LinearParameters], str]] = {
        "supply pressure": (
            np.linspace(0.4, 1.0, 13) * base.supply_pressure,
            lambda p: _linearized(base.with_supply_pressure(p)), "Pa"),
        "payload mass": (
            np.linspace(0.0, 2.0, 11) * load_payload(THESIS_SET).mass,
            lambda m: _linearized(base, payload_mass=m), "kg"),
        "damper opening": (
            np.linspace(0.3, 1.0, 8),
            lambda a: _linearized(base.with_overrides(damper_installed=True,
                                                      damper_opening=a)), "1"),
    }
    found, metrics = {}, []
    for name, (values, build, unit) in sweeps.items():
        loci = parameter_locus(lambda v, b=build: closed_loop(b(v), gain), values)
        limits = np.array([
            critical_gain(loop_transfer_function(build(v), "position")).gain for v in values
        ])
        found[name] = ParameterSweep(values, loci, limits, unit)
        metrics.append(_metric(
            f"parameter_loci.{name.replace(' ', '_')}.critical_position_gain_range_low",
            float(np.min(limits)), "A/m", "mA/ft", "Sec. 4.3 (trends of Figs. 4-3 to 4-5)",
            note=f"lowest critical K_aK_x over the {name} sweep",
        ))
    return Reproduction(
        "parameter_loci", "Loci against physical parameters",
        "Root loci against supply pressure, payload mass and damper opening (beyond the thesis)",
        f"Closed-loop poles with pure position feedback at k_x = {kx:g} as one physical "
        "parameter changes, for phact's linearization of the thesis1983 actuator (at rest, "
        "80 % of supply, damper about 0.88 ft/s): what python-control's gain loci cannot draw.",
        metrics=metrics, data=ParameterLoci(found, kx),
    )
