"""Chapter 6 item 6: Fig. 3-14 redone with Stribeck and LuGre friction (Sec. 3.3.5.4).

Sec. 3.3.5.4 (p. 61): after the real actuator comes to rest near the command, "the effects of
static friction and servovalve leakage past the spool near the null position combine to keep
the ram at rest", while "the model instead exhibits a limit cycle behavior" that "repeat[s]
indefinitely"; "the form of the model might be improved ... by developing a more
sophisticated model of static friction." Here the position loop of Fig. 3-14 (k_x = 1.3 and
1.7, a step of 0.1 x*, the 0.32 slug payload, the damper fitted) runs with the thesis's
Coulomb friction and with the two laws of ``phact.friction`` at the same breakaway and Coulomb
levels: Stribeck (v_s = 1 mm/s) and LuGre scaled from Canudas de Wit et al. (1995) to this
actuator (``LuGreFriction.scaled``). Measured: the limit cycle's peak-to-peak amplitude
(0 where the ram comes to rest, as ``merit.limit_cycle_amplitude``) and the push that
backdrives the ram (``merit.backdrive_force``), on ``thesis1983`` and ``thesis1983_rig``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from phact.analysis.testbench.response import limit_cycle
from phact.control import PositionFeedback
from phact.engine import RK4
from phact.experiments.base import FigureData, Reproduction
from phact.experiments.chapter6.merit import (
    LIMIT_CYCLE_DURATION,
    LIMIT_CYCLE_SETTLE,
    PAYLOAD,
    RIG_SET,
    ImpedanceLoop,
    Recommendation,
    backdrive_force,
    catch_force_spike,
    merit_metric,
)
from phact.friction import CoulombFriction, Friction, LuGreFriction, StribeckFriction
from phact.loads import ShakenPayload
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.parameters.reference import reference_variables
from phact.result import SimulationResult
from phact.signals import Step
from phact.simulation import InitialState, Simulation

__all__ = ["FRICTION", "GAINS", "LAWS", "FrictionLaws", "friction_laws", "laws_for"]

ITEM = "friction"

FRICTION = Recommendation(
    ITEM, "A friction model without the spurious limit cycle", "3.3.5.4",
    "Sec. 3.3.5.4, p. 61: the model's limit cycle about the command, which the hardware did "
    "not show, might be removed 'by developing a more sophisticated model of static "
    "friction. The benifits of such an approach are unclear and left as an area for further "
    "work.'")

GAINS = (1.3, 1.7)
"""Fig. 3-14's dimensionless position gains k_x (28 and 37 mA/ft, Sec. 3.3.5.4)."""

LAWS = ("coulomb", "stribeck", "lugre")

LUGRE_STEP = 2e-5
"""s: the RK4 step of the LuGre runs, a third of the default's size (which resolves the
bristles' relaxation at the reference velocity v* = 2.9 m/s, ten times faster than these runs
move); the limit cycle is the same to four digits at 5 us
(tests/integration/test_chapter6_friction.py)."""


def laws_for(actuator: ActuatorParameters, payload: float = PAYLOAD) -> dict[str, Friction]:
    """The three laws at ``actuator``'s levels: Coulomb (the thesis's), Stribeck with the
    paper's v_s = 1 mm/s, and LuGre scaled to its breakaway, Coulomb level and moving mass
    (the actuator's and ``payload`` kg), its sigma_2 left to the set's viscous damping."""
    mass = actuator.actuator_mass + payload
    return {
        "coulomb": CoulombFriction(),
        "stribeck": StribeckFriction(),
        "lugre": LuGreFriction.scaled(actuator.stiction, actuator.slip, mass, viscous=0.0),
    }


def fig3_14_run(actuator: ActuatorParameters, kx: float,
                duration: float = LIMIT_CYCLE_DURATION) -> SimulationResult:
    """Fig. 3-14's run as ``merit.limit_cycle_amplitude`` makes it: k_x (eq. 3.32), a step of
    0.1 x* at 10 ms from the centre, the 0.32 slug payload, friction kept."""
    ref = reference_variables(actuator)
    command = Step(amplitude=0.1 * ref.position, start=0.01)
    controller = PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    solver = None if actuator.friction.STICKS else RK4(step=LUGRE_STEP)
    return Simulation(actuator, ShakenPayload(mass=PAYLOAD), controller,
                      InitialState.at_null(actuator)).run(duration, solver)


def cycle_amplitude(run: SimulationResult) -> float:
    """Peak-to-peak of the position after ``LIMIT_CYCLE_SETTLE`` s, m; 0 with fewer than two
    cycles (the ram at rest), as ``merit.limit_cycle_amplitude``."""
    cycle = limit_cycle(np.asarray(run.time), np.asarray(run["position"]),
                        after=LIMIT_CYCLE_SETTLE)
    return cycle.amplitude if cycle.cycles >= 2 else 0.0


@dataclass(frozen=True)
class FrictionLaws(FigureData):
    """Fig. 3-14 per friction law: ``runs[(set, law, k_x)]`` and the limit cycle's
    peak-to-peak ``amplitude[(set, law, k_x)]`` (m)."""

    runs: dict[tuple[str, str, float], SimulationResult]
    amplitude: dict[tuple[str, str, float], float]


_SOURCE = ("Sec. 3.3.5.4, p. 61: the model 'exhibits a limit cycle' about the command where "
           "the hardware came to rest")


_FORCE_FIGURES = (
    ("backdrive_force_open_loop", "the 2 Hz push when the open-loop ram has moved 0.1 mm"),
    ("backdrive_force_force_feedback", "the 2 Hz push when the ram under pure force feedback "
     "has moved 0.1 mm"),
    ("catch_force_spike", "the first impact's force spike of Fig. 5-8's catch"),
)
_FORCE_SOURCES = ("Sec. 5.5.1: the limit of backdrivability is the seals' friction",) * 2 + (
    "Fig. 5-8: the catch of a 0.53 slug mass",)


def _name(figure: str, law: str, kx: float = GAINS[0]) -> str:
    """The metric's figure: LuGre's at k_x = 1.3 is the item's own (``ch6.friction.<figure>``,
    what the summary sets against the baseline); the others are variants after a dot."""
    variant = "" if kx == GAINS[0] else f"_kx{kx:g}".replace(".", "p")
    if law == "lugre" and not variant:
        return figure
    return f"{figure}.{law}{variant}"


def friction_laws() -> Reproduction:
    """Fig. 3-14 with each friction law on both sets: the limit cycle and the backdrive."""
    runs, amplitude, metrics = {}, {}, []
    for set_name in (THESIS_SET, RIG_SET):
        base = load_parameter_set(set_name)
        laws = laws_for(base)
        backdrive = {}
        for law, friction in laws.items():
            actuator = base.with_parts(friction=friction)
            for kx in GAINS:
                run = fig3_14_run(actuator, kx)
                runs[(set_name, law, kx)] = run
                amplitude[(set_name, law, kx)] = cycle_amplitude(run)
            backdrive[law] = (backdrive_force(actuator),
                              backdrive_force(actuator, ImpedanceLoop()),
                              catch_force_spike(actuator))
        for law in ("stribeck", "lugre"):
            for kx in GAINS:
                value = amplitude[(set_name, law, kx)]
                metrics.append(merit_metric(
                    ITEM, _name("limit_cycle_amplitude", law, kx), value,
                    parameter_set=set_name, source=_SOURCE,
                    baseline=amplitude[(set_name, "coulomb", kx)] or None,
                    note=f"{law} friction, k_x = {kx:g}: peak-to-peak after "
                    f"{LIMIT_CYCLE_SETTLE:g} s of a {LIMIT_CYCLE_DURATION:g} s run "
                    f"({'the ram comes to rest' if value == 0.0 else 'a limit cycle'}); "
                    f"expected: Coulomb's {amplitude[(set_name, 'coulomb', kx)] * 1e3:.2f} mm"))
            for index, (figure, words) in enumerate(_FORCE_FIGURES):
                metrics.append(merit_metric(
                    ITEM, _name(figure, law), backdrive[law][index], parameter_set=set_name,
                    source=_FORCE_SOURCES[index], baseline=backdrive["coulomb"][index],
                    note=f"{law} friction: {words}"))
    shown = {f"{law}, k_x = {kx:g}": run for (s, law, kx), run in runs.items()
             if s == THESIS_SET}
    return Reproduction(
        "ch6_friction", "Fig. 3-14 with Stribeck and LuGre friction (item 6)",
        "Figure 3-14: Closed-loop position response (redone with each friction law).",
        "The position loop of Fig. 3-14 with the damper fitted, on thesis1983 and "
        "thesis1983_rig, with Coulomb friction (the thesis's), Stribeck friction (v_s = 1 mm/s) "
        "and LuGre friction (Canudas de Wit et al. 1995, scaled: sigma_0 = 1e5 N/m x F_s / "
        "1.5 N, sigma_1 = sqrt(sigma_0 m)). The LuGre ram comes to rest at k_x = 1.3, the "
        "hardware's behaviour; at k_x = 1.7 its loop still hunts.",
        runs=shown, metrics=metrics, data=FrictionLaws(runs, amplitude),
        settings={"sets": f"{THESIS_SET}, {RIG_SET}", "gains": "k_x = 1.3, 1.7",
                  "payload": f"{PAYLOAD:.3g} kg", "LuGre step": f"{LUGRE_STEP:g} s"},
    )
