"""The figures of merit of chapter 6: the same six numbers measured on every recommendation.

Chapter 6 of the thesis (Secs. 6.2-6.4) is design advice: what to change so that the actuator
renders a wider range of impedance. Each recommendation (an item, ``ch6.<item>``) is measured
here on the same figures, on an actuator (``ActuatorParameters``) and a way of closing the loop
(a :class:`Loop`), so that the summary can set each against the unchanged actuator
(``ch6.baseline``) of the same parameter set:

- :func:`max_stable_stiffness` [N/m]: the largest commanded stiffness K whose rest state
  decays after a small disturbance (Sec. 5.5.1's "maximum stable stiffness", Table 5-I);
- :func:`min_damping` [N s/m]: the damping the port presents when the loop asks for none
  (Sec. 5.2.2's "minimum damping", 7 lbf s/ft with the damper valve full open);
- :func:`backdrive_force` [N]: the push that moves the ram, open loop and under pure force
  feedback (Sec. 5.5.1: "the limit of backdrivability");
- :func:`z_width` and :func:`largest_passive_stiffness` [N/m]: the (K, B) the impedance law
  renders passively, continuous or sampled (item 0, ``phact.analysis.linear.passivity``);
- :func:`limit_cycle_amplitude` [m]: the stiction limit cycle of Fig. 3-14's position loop;
- :func:`catch_force_spike` [N]: the force spike of Fig. 5-8's catch.

The small-signal figures use the compiled system itself, linearized numerically about its rest
state (``phact.analysis.testbench.small_signal``: the ram free and centred, chambers and lines at
the null pressure 0.8 P_s, friction removed), so they hold on the rig set (``thesis1983_rig``:
its leaking valve and lines), whose parts the linear model of eqs. 4.3-4.5 refuses. The port
is the environment's push F_ext on the payload along +x and the velocity v: its impedance
Z(jw) = F_ext/v is read from the Jacobian and one more column, dy'/dF_ext, both by central
differences. Each figure is cheap (a few dozen Jacobians, or one run of 0.03-4 s), so a
whole item costs seconds.

Metric names (:func:`metric_name`): ``ch6.<item>.<figure>`` on ``thesis1983`` and
``rig.ch6.<item>.<figure>`` on ``thesis1983_rig`` (the ``rig.`` prefix of the rig's other
reproductions, so names stay unique; each metric's ``parameter_set`` says the set too).
:func:`merit_metric` builds one with the baseline's value as its ``expected`` (never as its
``thesis``, which holds only a number the thesis prints); ``FIGURES`` says each figure's unit
and which way is better, which the summary (``phact.report.chapter6``) reads.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from phact.analysis.laws.air_spring import model_stiffness
from phact.analysis.linear.passivity import ALIASES, PortModel, ZWidth, continuous_margin
from phact.analysis.linear.passivity import z_width as passive_region
from phact.analysis.testbench import port
from phact.analysis.testbench.response import limit_cycle
from phact.analysis.testbench.small_signal import (
    StabilityLimit,
    rest_poles,
    stability_limit,
)
from phact.control import Controller, ImpedanceController, OpenLoop, PositionFeedback
from phact.elements.damper import describing_function_damping
from phact.engine import Recording
from phact.errors import ParameterError
from phact.experiments.base import Metric
from phact.experiments.chapter5_catch import catch_simulation, summarize_catch
from phact.loads import ShakenPayload
from phact.parameters import THESIS_SET, ActuatorParameters
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert
from phact.validation import positive

__all__ = [
    "BACKDRIVE_TRAVEL",
    "CATCH_DURATION",
    "DAMPING_VELOCITY",
    "FIGURES",
    "FORCE_GAIN",
    "ITEM_FIGURES",
    "PAYLOAD",
    "RIG_SET",
    "SOFT_STIFFNESS",
    "STIFFNESS_SEARCH",
    "Figure",
    "ImpedanceLoop",
    "Loop",
    "MeritName",
    "OpenLoopLoop",
    "Recommendation",
    "backdrive_force",
    "catch_force_spike",
    "closed_port",
    "compared_metrics",
    "largest_passive_stiffness",
    "limit_cycle_amplitude",
    "max_stable_stiffness",
    "merit_metric",
    "metric_name",
    "min_damping",
    "numerical_port",
    "parse_metric_name",
    "port_impedance",
    "port_margin",
    "rest_simulation",
    "with_equivalent_damper",
    "z_width",
]

RIG_SET = "thesis1983_rig"
"""The calibrated rig set (docs/rig.md), measured beside ``thesis1983``."""

PAYLOAD = convert(0.32, "slug", "kg")
"""The payload every small-signal figure carries: Table 4-I's M_L = 0.32 slug (10.3 lb_m), the
mass of the thesis's dynamic tests and of Table 5-I's map; 4.67 kg."""

FORCE_GAIN = convert(0.1, "mA/lbf", "A/N")
"""The impedance law's inner force gain K_aK_F when none is given: 0.1 mA/lbf (k_f = 1.35),
Fig. 5-8's moderate gain, stable on both sets at the compliant end (Sec. 5.5.2)."""

SOFT_STIFFNESS = convert(30.0, "lbf/ft", "N/m")
"""The compliant end's K_x, 30 lbf/ft (438 N/m): the softest spring of Table 5-I, where the
thesis judges backdrivability and minimum damping (Sec. 5.5.1)."""

STIFFNESS_SEARCH = (convert(1.0, "lbf/ft", "N/m"), convert(1e5, "lbf/ft", "N/m"))
"""The commanded stiffnesses searched for the stability limit, 1 to 1e5 lbf/ft (Table 5-I's
largest stable stiffness is 2050 lbf/ft)."""

DAMPING_VELOCITY = convert(1.0, "ft/s", "m/s")
"""The velocity amplitude at which the damper's quadratic law (eq. 5.6) is taken as a linear
damping in :func:`min_damping`, 1 ft/s (0.305 m/s): a hand's brisk push, the catch's speed
(its law has no slope at rest, so the small-signal model alone would not see it)."""

BACKDRIVE_TRAVEL = 1e-4
"""How far the ram must have moved, 0.1 mm, for :func:`backdrive_force` to call it moved."""

BACKDRIVE_FREQUENCY = 2.0
"""Hz of the backdriving push (a hand's push, as in Sec. 4.4.2's backdriven runs)."""

BACKDRIVE_PUSH = 2.0
"""The push's amplitude in breakaway frictions: enough to move the open-loop ram."""

LIMIT_CYCLE_GAIN = 1.3
"""Fig. 3-14's smaller position gain, k_x = 1.3 (28 mA/ft, Sec. 3.3.5.4)."""

LIMIT_CYCLE_DURATION, LIMIT_CYCLE_SETTLE = 4.0, 1.0
"""Seconds of the Fig. 3-14 run, and from when its limit cycle is measured: those of
``chapter3.position_closed_loop`` (the model's cycle with the damper has a period near 1 s)."""

CATCH_DURATION = 0.03
"""Seconds of the catch run: the first impact (at 3.3 ms, over within 1 ms) and the spike it
makes, with margin; the rest of Fig. 5-8 is not needed for its spike."""


# ----- how the loop is closed -------------------------------------------------------------


class Loop(Protocol):
    """How a figure closes the loop: the controller that asks the port for a stiffness K [N/m]
    and a damping B [N s/m] on ``actuator``. An item with its own controller (state feedback,
    a two-input damper law) passes its own object with this one method."""

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> Controller:
        """The controller rendering ``stiffness`` and ``damping``, its set-point at 0."""
        ...


@dataclass(frozen=True)
class ImpedanceLoop:
    """The impedance controller of Sec. 5.4 (eq. 5.11) at inner force gain ``force_gain``
    K_aK_F [A/N]; ``signal_path`` the keyword options of its signal path (SI, e.g.
    ``{"velocity_filter": 100.0}``; ideal when empty)."""

    force_gain: float = FORCE_GAIN
    signal_path: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        positive("force_gain", self.force_gain, "must be a positive K_aK_F in A/N")

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> Controller:
        """``ImpedanceController(Step(0), stiffness, force_gain, damping, **signal_path)``."""
        return ImpedanceController(Step(0.0), stiffness, self.force_gain, damping,
                                   **dict(self.signal_path))


def rest_simulation(actuator: ActuatorParameters, controller: Controller,
                    payload: float = PAYLOAD, push: float = 0.0) -> Simulation:
    """``port.rest_simulation`` with chapter 6's payload by default."""
    return port.rest_simulation(actuator, controller, payload, push)


def numerical_port(actuator: ActuatorParameters, force_gain: float = FORCE_GAIN,
                   payload: float = PAYLOAD) -> PortModel:
    """``port.numerical_port`` (the impedance law's port from the compiled system's Jacobian
    at rest, the outer law off) at chapter 6's force gain and payload by default."""
    return port.numerical_port(actuator, force_gain, payload)


def closed_port(actuator: ActuatorParameters, controller: Controller,
                payload: float = PAYLOAD) -> PortModel:
    """``port.closed_port`` (any closed loop's port, F_ext its only input) with chapter 6's
    payload by default."""
    return port.closed_port(actuator, controller, payload)


def port_impedance(actuator: ActuatorParameters, controller: Controller, omega,
                   payload: float = PAYLOAD) -> np.ndarray:
    """Z(jw) = F_ext/v [N s/m] of the closed loop at rest, at ``omega`` [rad/s]: what the
    environment beyond the payload feels (the payload's own m s included)."""
    impedance, _ = closed_port(actuator, controller, payload).responses(np.asarray(omega, float))
    return impedance


def port_margin(actuator: ActuatorParameters, controller: Controller,
                payload: float = PAYLOAD) -> float:
    """min over w of Re Z(jw) [N s/m] of the closed loop (>= 0 with a stable loop: passive);
    -inf where its rest state does not decay."""
    return continuous_margin(closed_port(actuator, controller, payload), 0.0, 0.0)


# ----- the figures ------------------------------------------------------------------------


def max_stable_stiffness(actuator: ActuatorParameters, loop: Loop | None = None,
                         payload: float = PAYLOAD, damping: float = 0.0,
                         search: tuple[float, float] = STIFFNESS_SEARCH) -> StabilityLimit:
    """The commanded stiffness [N/m] at which the rest state stops decaying, with the loop's
    ``damping`` [N s/m]: ``.gain`` the stiffness, ``.frequency`` [Hz] of the crossing pair,
    ``.found`` False where it is stable up to ``search[1]`` (then a lower bound); 0 where
    the loop is unstable already at ``search[0]``.

    Friction is removed (the ram slides), so it is the limit of a disturbed, moving ram."""
    loop = ImpedanceLoop() if loop is None else loop

    def build(stiffness: float) -> Simulation:
        return rest_simulation(actuator, loop.controller(actuator, stiffness, damping), payload)

    poles = rest_poles(build(search[0]))
    growing = poles[(np.abs(poles) >= 1e-6) & (poles.real > 0.0)]
    if growing.size:  # unstable at the softest spring searched: no stable stiffness at all
        return StabilityLimit(0.0, float(np.max(np.abs(growing.imag))) / (2.0 * math.pi), True)
    return stability_limit(build, search[0], search[1], rtol=0.02)


def with_equivalent_damper(actuator: ActuatorParameters,
                           velocity_amplitude: float = DAMPING_VELOCITY) -> ActuatorParameters:
    """``actuator`` with its damper (eq. 5.6, c |v| v) replaced by the linear damping a sine of
    ``velocity_amplitude`` [m/s] sees, b_eq = 8 c V/(3 pi), added to the viscous damping (the
    damper removed, so its seal friction goes with it; friction is off in the small signal)."""
    if not actuator.damper_installed:
        return actuator
    extra = describing_function_damping(actuator.damper_force_coefficient, velocity_amplitude)
    return actuator.with_overrides(damper_installed=False,
                                   viscous_damping=actuator.viscous_damping + extra)


def min_damping(actuator: ActuatorParameters, loop: Loop | None = None,
                stiffness: float = SOFT_STIFFNESS, payload: float = PAYLOAD,
                velocity_amplitude: float = DAMPING_VELOCITY) -> float:
    """The damping [N s/m] the port presents when the loop asks for ``stiffness`` [N/m] and no
    damping: Re Z(jw_n) at w_n = sqrt(K/M) (M the ram and payload), the frequency at which the
    rendered spring and mass exchange energy, so the damping that sets the decay there. The
    damper enters at ``velocity_amplitude`` (:func:`with_equivalent_damper`). ``loop=None``
    is the impedance law; :class:`OpenLoopLoop` is the bare actuator."""
    loop = ImpedanceLoop() if loop is None else loop
    positive("stiffness", stiffness, "must be a positive stiffness in N/m")
    linear = with_equivalent_damper(actuator, velocity_amplitude)
    controller = loop.controller(linear, stiffness, 0.0)
    mass = rest_simulation(linear, controller, payload).moving_mass() or payload
    omega = math.sqrt(stiffness / mass)
    return float(port_impedance(linear, controller, [omega], payload)[0].real)


@dataclass(frozen=True)
class OpenLoopLoop:
    """The bare actuator: zero current (the critically lapped spool at null seals the
    chambers), whatever stiffness and damping are asked."""

    def controller(self, actuator: ActuatorParameters, stiffness: float,
                   damping: float) -> Controller:
        """``OpenLoop(Step(0))``."""
        return OpenLoop(Step(0.0))


def backdrive_force(actuator: ActuatorParameters, loop: Loop | None = None,
                    payload: float = 0.0, travel: float = BACKDRIVE_TRAVEL) -> float:
    """The push [N] on the ram when it has first moved ``travel`` [m]: a 2 Hz sine push of
    twice the breakaway friction (``BACKDRIVE_*``) on the ram at rest, friction kept.

    ``loop=None`` is the open loop (zero current); an ``ImpedanceLoop`` asked for K = B = 0 is
    pure force feedback (Sec. 5.4: "completely backdrivable"). math.inf if the push never
    moves it that far within its first half period."""
    loop = OpenLoopLoop() if loop is None else loop
    positive("travel", travel, "must be a positive distance in m")
    amplitude = BACKDRIVE_PUSH * max(actuator.stiction, 1.0)
    push = ShakenPayload(mass=payload, force_amplitude=amplitude, frequency=BACKDRIVE_FREQUENCY)
    simulation = Simulation(actuator, push, loop.controller(actuator, 0.0, 0.0),
                            InitialState.at_null(actuator))
    result = simulation.run(0.5 / BACKDRIVE_FREQUENCY, recording=Recording(interval=1e-4))
    moved = np.flatnonzero(np.abs(np.asarray(result["position"])) >= travel)
    if moved.size == 0:
        return math.inf
    t = float(result.time[moved[0]])
    return amplitude * math.sin(2.0 * math.pi * BACKDRIVE_FREQUENCY * t)


def z_width(actuator: ActuatorParameters, stiffness, damping, force_gain: float = FORCE_GAIN,
            payload: float = PAYLOAD, period: float | None = None, delay: int = 1,
            aliases: int = ALIASES) -> ZWidth:
    """The impedance law's passive region over ``stiffness`` [N/m] x ``damping`` [N s/m]
    (item 0), its port from the compiled system (:func:`numerical_port`); continuous when
    ``period`` is None, else sampled every ``period`` s, zero-order hold, ``delay`` samples,
    ``aliases`` each side in the sums (``passivity.ALIASES``)."""
    port = numerical_port(actuator, force_gain, payload)
    return passive_region(port, stiffness, damping, period=period, delay=delay,
                          aliases=aliases)


FIGURE_ALIASES = 100
"""Aliases each side in the sampled figure: its truncation error is about 1 % (against 0.25 %
at ``passivity.ALIASES``), at a quarter of the cost."""

_PASSIVE_DAMPINGS_LBF_S_PER_FT = (0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0)


def largest_passive_stiffness(actuator: ActuatorParameters, force_gain: float = FORCE_GAIN,
                              payload: float = PAYLOAD, period: float | None = None,
                              points: int = 13, loop: Loop | None = None) -> float:
    """The Z-width's reach, N/m: the largest K of a log grid (10 to 1e5 lbf/ft, ``points``)
    rendered passively at some damping of 0 to 300 lbf s/ft (seven values).

    Without ``loop`` (or with an ideal ``ImpedanceLoop``, whose ``force_gain`` it takes) the
    impedance law split as ``passivity`` takes it, continuous or sampled every ``period`` s;
    any other loop is judged as it is, each (K, B) its own closed loop (:func:`port_margin`),
    continuous only (its outer law is not a separate sampled one)."""
    stiffness = np.geomspace(*(convert(k, "lbf/ft", "N/m") for k in (10.0, 1e5)), points)
    damping = np.array([convert(b, "lbf*s/ft", "N*s/m") for b in _PASSIVE_DAMPINGS_LBF_S_PER_FT])
    if isinstance(loop, ImpedanceLoop) and not loop.signal_path:
        force_gain, loop = loop.force_gain, None
    if loop is None:
        return z_width(actuator, stiffness, damping, force_gain, payload, period,
                       aliases=FIGURE_ALIASES).largest_stiffness()
    if period is not None:
        raise ParameterError("period", period, "a sampled Z-width needs the impedance law's "
                             "outer law apart: leave period None for this loop")
    best = 0.0
    for k in stiffness:
        if any(port_margin(actuator, loop.controller(actuator, float(k), float(b)), payload)
               >= 0.0 for b in damping):
            best = float(k)
    return best


def limit_cycle_amplitude(actuator: ActuatorParameters, kx: float = LIMIT_CYCLE_GAIN,
                          payload: float = PAYLOAD,
                          duration: float = LIMIT_CYCLE_DURATION) -> float:
    """Peak-to-peak [m] of Fig. 3-14's stiction limit cycle: the position loop at dimensionless
    gain ``kx`` (eq. 3.32) stepped by 0.1 x* from the centre, friction kept, measured after
    ``LIMIT_CYCLE_SETTLE`` s (0 where the ram comes to rest)."""
    positive("kx", kx, "must be a positive dimensionless position gain k_x (eq. 3.32)")
    ref = reference_variables(actuator)
    command = Step(amplitude=0.1 * ref.position, start=0.01)
    controller = PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    result = Simulation(actuator, ShakenPayload(mass=payload), controller,
                        InitialState.at_null(actuator)).run(duration)
    cycle = limit_cycle(np.asarray(result.time), np.asarray(result["position"]),
                        after=LIMIT_CYCLE_SETTLE)
    return cycle.amplitude if cycle.cycles >= 2 else 0.0


def catch_force_spike(actuator: ActuatorParameters, loop: Loop | None = None,
                      duration: float = CATCH_DURATION) -> float:
    """The first impact's force spike [N] of Fig. 5-8's catch (0.53 slug at 1 ft/s onto the
    load cell, ``chapter5_catch``) with the loop asked for the air spring's own stiffness
    (eq. 5.3 with k P_av) and no damping; ``loop=None`` is the impedance law."""
    loop = ImpedanceLoop() if loop is None else loop
    controller = loop.controller(actuator, model_stiffness(actuator), 0.0)
    result = catch_simulation(actuator, controller).run(
        duration, recording=Recording(interval=2e-5))
    return summarize_catch(result).peak_force


# ----- naming, recommendations, metrics ----------------------------------------------------


@dataclass(frozen=True)
class Figure:
    """One figure of merit: its name in metric names, SI unit, the thesis's unit, the sign of
    an improvement (+1: larger is better), what it is, and ``floor``: a value below which it
    is worse whatever the direction (a negative damping is an active port, not a low one)."""

    name: str
    unit: str
    thesis_unit: str
    better: int
    title: str
    floor: float | None = None


FIGURES: tuple[Figure, ...] = (
    Figure("max_stable_stiffness", "N/m", "lbf/ft", +1, "maximum stable stiffness"),
    Figure("min_damping", "N*s/m", "lbf*s/ft", -1, "minimum damping", floor=0.0),
    Figure("backdrive_force_open_loop", "N", "lbf", -1, "backdrive force, open loop"),
    Figure("backdrive_force_force_feedback", "N", "lbf", -1,
           "backdrive force, pure force feedback"),
    Figure("z_width_stiffness", "N/m", "lbf/ft", +1, "Z-width: largest passive stiffness"),
    Figure("z_width_stiffness_1khz", "N/m", "lbf/ft", +1,
           "Z-width sampled at 1 kHz: largest passive stiffness"),
    Figure("limit_cycle_amplitude", "m", "in", -1, "Fig. 3-14 limit cycle (peak to peak)"),
    Figure("catch_force_spike", "N", "lbf", -1, "Fig. 5-8 catch force spike"),
)
"""The figures every item may report, in the summary's column order; an item reports those
that its change can move (others are left out of its row)."""

ITEM_FIGURES: tuple[Figure, ...] = (
    Figure("max_stable_force_gain", "A/N", "mA/lbf", +1,
           "largest stable force gain K_aK_F (soft impedance loop)"),
    Figure("peak_current", "A", "mA", -1,
           "servovalve peak current, same rendered impedance"),
)
"""Figures only some items measure, each against the item's own run of the unchanged actuator
(its metric's ``expected``), not against ``ch6.baseline``: the summary shows them after
``FIGURES``."""

_FIGURE = {f.name: f for f in FIGURES}


@dataclass(frozen=True)
class Recommendation:
    """One of chapter 6's recommendations: ``key`` (the item in metric names, ``ch6.<key>``),
    a short ``title``, the thesis's ``section`` ("6.2.2.1") and ``thesis_expects``: the
    thesis's own words on what it should buy (quoted, with its page where known)."""

    key: str
    title: str
    section: str
    thesis_expects: str

    def __post_init__(self) -> None:
        if not self.key.isidentifier() or self.key == "baseline":
            raise ParameterError("key", self.key,
                                 "must be a Python-identifier-like item key other than "
                                 "'baseline' (it is a part of metric names)")


@dataclass(frozen=True)
class MeritName:
    """A chapter 6 metric name taken apart: item key, figure (and its variant, the rest of the
    name after the figure, "" for the figure itself) and whether it is the rig set's."""

    item: str
    figure: str
    rig: bool


def metric_name(item: str, figure: str, parameter_set: str = THESIS_SET) -> str:
    """``ch6.<item>.<figure>``, with ``rig.`` before it for the rig set; ``item`` is
    "baseline" for the unchanged actuator. ``figure`` may carry a variant after a dot
    ("max_stable_stiffness.bore_2in"); a name in ``FIGURES`` is what the summary compares."""
    prefix = "rig." if parameter_set == RIG_SET else ""
    return f"{prefix}ch6.{item}.{figure}"


def parse_metric_name(name: str) -> MeritName | None:
    """The parts of a chapter 6 metric name, or None for any other metric."""
    parts = name.split(".")
    rig = parts[0] == "rig"
    if rig:
        parts = parts[1:]
    if len(parts) < 3 or parts[0] != "ch6":
        return None
    return MeritName(parts[1], ".".join(parts[2:]), rig)


def merit_metric(item: str, figure: str, value: float, *, parameter_set: str, source: str,
                 note: str = "", baseline: float | None = None, unit: str | None = None,
                 thesis: float | None = None) -> Metric:
    """A figure of merit as a Metric named by :func:`metric_name`, in SI ``unit`` (default the
    figure's in ``FIGURES``), with the thesis's unit beside it; ``baseline`` (the unchanged
    actuator's value of the same set) goes into ``expected``, never ``thesis``, which is only
    for a number the thesis prints."""
    known = _FIGURE.get(figure.split(".")[0])
    if unit is None:
        if known is None:
            raise ParameterError("unit", None, f"a figure not in FIGURES ({figure}) needs a unit")
        unit = known.unit
    fields: dict = {"parameter_set": parameter_set}
    if known is not None and known.unit == unit:
        fields["thesis_unit"] = known.thesis_unit
        if math.isfinite(value):
            fields["ours_in_thesis_unit"] = convert(value, unit, known.thesis_unit)
        if thesis is not None:
            fields["thesis_in_thesis_unit"] = convert(thesis, unit, known.thesis_unit)
    if baseline is not None and math.isfinite(baseline):
        fields["expected"] = baseline
        fields["expected_formula"] = (f"{metric_name('baseline', figure, parameter_set)}: the "
                                      "unchanged actuator of the same set")
    return Metric(metric_name(item, figure, parameter_set), value, unit, source, thesis=thesis,
                  note=note, **fields)


def compared_metrics(
    item: str, ours: Mapping[str, float], base: Mapping[str, float], *, parameter_set: str,
    source: str, note: Callable[[str, float], str],
    unit: Callable[[str], str | None] = lambda figure: None,
    formula: Callable[[str], str | None] = lambda figure: None,
) -> list[Metric]:
    """A :func:`merit_metric` per figure of ``ours`` (the changed actuator), its ``base``
    value (the unchanged one's) as the expected; ``note(figure, value)`` and ``unit(figure)``
    (None: the figure's own) for each, and ``formula(figure)``, where not None, says what the
    expected value is in place of the unchanged actuator's."""
    metrics = []
    for figure, value in ours.items():
        metric = merit_metric(item, figure, value, parameter_set=parameter_set, source=source,
                              baseline=base[figure], unit=unit(figure), note=note(figure, value))
        expected = formula(figure)
        if expected is not None:
            metric = dataclasses.replace(metric, expected_formula=expected)
        metrics.append(metric)
    return metrics
