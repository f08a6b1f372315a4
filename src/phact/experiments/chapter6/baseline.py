"""Chapter 6's baseline: every figure of merit of the unchanged actuator, on both sets.

``ch6.baseline.<figure>`` (``rig.ch6.baseline.<figure>`` on the rig set) is what each
recommendation's ``ch6.<item>.<figure>`` is set against in the report's summary. The actuator
is the set as it is (damper fitted at a_d = 1), under the impedance law of Sec. 5.4 at
0.1 mA/lbf (``merit.FORCE_GAIN``) carrying Table 4-I's 0.32 slug payload; the open-loop
backdrive force is the bare actuator's. :func:`measure` does the same for any actuator and
loop, so that an item measures its change exactly as the baseline was measured.
"""

from __future__ import annotations

from collections.abc import Iterable

from phact.experiments.base import Metric, Reproduction
from phact.experiments.chapter6 import merit
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.units import convert

__all__ = ["SETS", "baseline", "figure_values", "measure"]

SETS = (THESIS_SET, merit.RIG_SET)
"""The two sets every item is measured on: the thesis's model and the calibrated rig."""

SAMPLE_PERIOD = 1e-3
"""The sampled outer law of the ``z_width_stiffness_1khz`` figure: 1 kHz, one sample of delay."""

_SOURCES = {
    "max_stable_stiffness": "Sec. 5.5.1 and Table 5-I: the largest stable controlled stiffness "
                            "(2050 lbf/ft on the hardware, with velocity feedback)",
    "min_damping": "Sec. 5.2.2, p. 86: damping 'ranged from a minimum of approximately 7 lbf-sec/"
                   "ft with the damper valve full open'",
    "backdrive_force_open_loop": "Sec. 5.5.1: backdrivability (the sealed cylinder, zero "
                                 "current)",
    "backdrive_force_force_feedback": "Sec. 5.4, p. 92: pure force feedback makes the actuator "
                                      "'appear ... completely backdrivable'",
    "z_width_stiffness": "Colgate and Brown (1994): the Z-width; not in the thesis",
    "z_width_stiffness_1khz": "Colgate and Schenkel (1997): the sampled Z-width; not in the "
                              "thesis (its controller was analog, Sec. 2.3)",
    "limit_cycle_amplitude": "Sec. 3.3.5.4, p. 61: the model 'exhibits a limit cycle' (Fig. 3-14)",
    "catch_force_spike": "Sec. 5.5.2, pp. 99-100 (Fig. 5-8): the spike 'slightly' lower with the "
                         "impedance controller",
}

_NOTES = {
    "max_stable_stiffness": "{loop}, K_v = 0, 0.32 slug: the commanded K_x at which the rest "
                            "state (numerical Jacobian, ram free) stops decaying",
    "min_damping": "{loop}: Re Z(j w_n) of the port at K_x = 30 lbf/ft, K_v = 0, w_n = "
                   "sqrt(K_x/M); the damper taken at 1 ft/s (8 c V / 3 pi)",
    "backdrive_force_open_loop": "the 2 Hz push on the bare ram (zero current) when it has moved "
                                 "0.1 mm, friction kept",
    "backdrive_force_force_feedback": "the same push under pure force feedback (K_x = K_v = 0), "
                                      "{loop}",
    "z_width_stiffness": "largest K of a log grid (10 to 1e5 lbf/ft) rendered passively at "
                         "some K_v of 0 to 300 lbf s/ft, continuous outer law",
    "z_width_stiffness_1khz": "the same with the outer law sampled at 1 kHz, zero-order hold, "
                              "one sample of delay",
    "limit_cycle_amplitude": "Fig. 3-14's position loop, k_x = 1.3, 0.1 x* step: peak to peak "
                             "after 1 s (0: the ram comes to rest)",
    "catch_force_spike": "the first impact's spike of the 0.53 slug catch at 1 ft/s, {loop} at "
                         "the air spring's own stiffness, K_v = 0",
}


def figure_values(actuator: ActuatorParameters, loop: merit.Loop | None = None,
                  names: Iterable[str] | None = None) -> dict[str, float]:
    """Each figure of merit (``merit.FIGURES`` names, or ``names``) of ``actuator`` under
    ``loop`` (default the impedance law at ``merit.FORCE_GAIN``), SI. The continuous Z-width
    judges any loop as it is; the sampled one needs the ideal impedance law (its outer law
    apart) and is skipped for other loops. The open-loop backdrive force is always the bare
    actuator's."""
    loop = merit.ImpedanceLoop() if loop is None else loop
    wanted = [f.name for f in merit.FIGURES] if names is None else list(names)
    ideal = isinstance(loop, merit.ImpedanceLoop) and not loop.signal_path
    values: dict[str, float] = {}
    for name in wanted:
        if name == "max_stable_stiffness":
            values[name] = merit.max_stable_stiffness(actuator, loop).gain
        elif name == "min_damping":
            values[name] = merit.min_damping(actuator, loop)
        elif name == "backdrive_force_open_loop":
            values[name] = merit.backdrive_force(actuator)
        elif name == "backdrive_force_force_feedback":
            values[name] = merit.backdrive_force(actuator, loop)
        elif name == "z_width_stiffness":
            values[name] = merit.largest_passive_stiffness(actuator, loop=loop)
        elif name == "z_width_stiffness_1khz" and ideal:
            values[name] = merit.largest_passive_stiffness(actuator, loop=loop,
                                                           period=SAMPLE_PERIOD)
        elif name == "limit_cycle_amplitude":
            values[name] = merit.limit_cycle_amplitude(actuator)
        elif name == "catch_force_spike":
            values[name] = merit.catch_force_spike(actuator, loop)
    return values


def measure(item: str, actuator: ActuatorParameters, parameter_set: str,
            loop: merit.Loop | None = None, names: Iterable[str] | None = None,
            source: str = "", note: str = "",
            baseline: dict[str, float] | None = None) -> list[Metric]:
    """:func:`figure_values` as metrics ``ch6.<item>.<figure>`` of ``parameter_set``, each
    with the baseline's source and note, ``note`` (what the item changed) before it, and
    ``baseline[figure]`` as its expected value where given."""
    if loop is None or isinstance(loop, merit.ImpedanceLoop):
        gain = convert(getattr(loop, "force_gain", merit.FORCE_GAIN), "A/N", "mA/lbf")
        described = f"the impedance law at K_aK_F = {gain:.3g} mA/lbf"
    else:
        described = f"the item's loop ({type(loop).__name__})"
    metrics = []
    for name, value in figure_values(actuator, loop, names).items():
        words = _NOTES[name].format(loop=described)
        if name == "max_stable_stiffness" and value >= merit.STIFFNESS_SEARCH[1]:
            words += "; stable up to the largest stiffness searched (a lower bound)"
        elif name == "max_stable_stiffness" and value == 0.0:
            words += "; unstable already at the softest searched (1 lbf/ft)"
        metrics.append(merit.merit_metric(
            item, name, value, parameter_set=parameter_set,
            source=source or _SOURCES[name], note=f"{note}; {words}" if note else words,
            baseline=None if baseline is None else baseline.get(name)))
    return metrics


def baseline() -> Reproduction:
    """``ch6.baseline.*``: every figure of merit of thesis1983 and thesis1983_rig as they are."""
    metrics: list[Metric] = []
    for set_name in SETS:
        metrics += measure("baseline", load_parameter_set(set_name), set_name)
    return Reproduction(
        "ch6_baseline", "Chapter 6's figures of merit of the unchanged actuator",
        "Chapter 6 (Secs. 6.2-6.4): the actuator each recommendation would improve",
        "The figures every chapter 6 recommendation is measured on (docs/chapter6.md), for "
        "the thesis's model and the calibrated rig set as they are: the impedance law of Sec. "
        "5.4 at 0.1 mA/lbf carrying 0.32 slug. The small-signal figures come from the compiled "
        "system linearized numerically at rest (so the rig's lines and leaking valve are in "
        "them); the others from short runs with friction.",
        metrics=metrics,
        settings={"sets": ", ".join(SETS), "force gain": "0.1 mA/lbf",
                  "payload": "0.32 slug", "sampled law": "1 kHz, ZOH, one sample of delay"},
    )
