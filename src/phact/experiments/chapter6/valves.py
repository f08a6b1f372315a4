"""Chapter 6 item 5: valve choices (6.2.1, 6.4.1-6): open-centre, pressure control, the pilot.

Sec. 6.2.1 (p. 106): "the possible use of an underlapped valve spool to make the actuator look
more like an effort source. As yet it is not clear whether the results of such an approach
will justify the loss of efficiency due to continuous leakage from supply to exhaust inherent
in open-center valves"; "while pressure control servovalves are available, their dynamics are
considerably more complex than flow control valves"; and, with the pilot fed from the supply,
"the dynamic response of the spool is substantially degraded as the pilot pressure drops.
Modification of the valve to include a fifth port accomodating the pilot flow independent of
the supply pressure ... cannot be overlooked." 6.4.1-6: "investigate the possibilities of using
open-center and pressure control electropneumatic servovalves in order to make the natural
actuator look more like an effort source."

Each choice replaces the set's valve (the thesis's critically lapped spool on ``thesis1983``,
the identified two-stage valve on ``thesis1983_rig``; the lines and the rest kept) and is
measured on ``merit``'s figures: maximum stable stiffness and minimum damping (the small
signal at merit's rest state), the open-loop backdrive force and Fig. 3-14's limit cycle; and
the null flow an open centre costs. The pilot is compared at 10 psig (24.7 psia, Sec. 4.4.2's
low supply): fed from the supply (its dynamics rated at the set's own supply, so the spool is
sqrt(P_s / 24.7 psia) slower) against a separate fifth port (the spool's rated speed).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from phact.elements.orifice import rated_mass_flow
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Reproduction
from phact.experiments.chapter5_map import LOW_SUPPLY_PSIA
from phact.experiments.chapter6.merit import (
    RIG_SET,
    OpenLoopLoop,
    Recommendation,
    backdrive_force,
    limit_cycle_amplitude,
    max_stable_stiffness,
    merit_metric,
    min_damping,
)
from phact.kernel_cache import plain_python
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.units import convert
from phact.valves import PressureControlValve, SpoolValve, Valve

__all__ = ["UNDERLAPS", "VALVES", "ValveChoices", "null_flow", "stable_stiffness", "valve_choices"]

ITEM = "valves"

VALVES = Recommendation(
    ITEM, "Valve choices: open-centre, pressure control, a separate pilot", "6.2.1",
    "Sec. 6.2.1, p. 106, and 6.4.1-6: 'investigate the possibilities of using open-center "
    "and pressure control electropneumatic servovalves in order to make the natural actuator "
    "look more like an effort source'; a fifth port for the pilot 'cannot be overlooked' "
    "when the supply pressure is lowered.")

UNDERLAPS = (0.02, 0.05, 0.1)
"""Underlaps swept, as fractions of the spool's travel z_max (the thesis names no value)."""

HEADLINE = "pressure_control"
"""The choice whose figures are the item's own in the summary: the valve that makes the
actuator "look more like an effort source" (6.4.1-6)."""

FIGURE_NAMES = ("max_stable_stiffness", "min_damping", "backdrive_force_open_loop",
                "limit_cycle_amplitude")


@dataclass(frozen=True)
class ValveChoices(FigureData):
    """``values[(set, valve, figure)]`` in SI (merit's units) and ``baseline[(set, figure)]``,
    the set's own valve; ``null_flow[(set, valve)]`` kg/s through an open centre at rest."""

    values: dict[tuple[str, str, str], float]
    baseline: dict[tuple[str, str], float]
    null_flow: dict[tuple[str, str], float]


def stable_stiffness(actuator: ActuatorParameters) -> float:
    """``merit.max_stable_stiffness``'s stiffness, N/m; 0.0 where the loop is unstable at
    every stiffness searched (from 1 lbf/ft: no stiffness is stable)."""
    try:
        return max_stable_stiffness(actuator).gain
    except ParameterError:
        return 0.0


def _figures(actuator: ActuatorParameters) -> dict[str, float]:
    return {
        "max_stable_stiffness": stable_stiffness(actuator),
        "min_damping": min_damping(actuator),
        "backdrive_force_open_loop": backdrive_force(actuator, OpenLoopLoop()),
        "limit_cycle_amplitude": limit_cycle_amplitude(actuator),
    }


def _choices(actuator: ActuatorParameters) -> dict[str, Valve]:
    z_max = actuator.max_spool_position
    choices: dict[str, Valve] = {f"underlap_{round(100 * u)}pct": SpoolValve(underlap=u * z_max)
                                 for u in UNDERLAPS}
    choices["pressure_control"] = PressureControlValve.rated(
        actuator.supply_pressure, actuator.atmospheric_pressure, actuator.rated_current)
    return choices


def null_flow(actuator: ActuatorParameters, underlap: float) -> float:
    """kg/s an open centre passes from supply to exhaust at rest with the chambers at the
    mean (P_s + P_atm)/2 (its blocked equilibrium): two paths, each two openings w u in series,
    the incompressible law (eq. 3.26) across each half of the drop."""
    if underlap == 0.0:
        return 0.0
    middle = 0.5 * (actuator.supply_pressure + actuator.atmospheric_pressure)
    one = plain_python(rated_mass_flow)(actuator.discharge_coefficient,
                                        actuator.port_width * underlap,
                                        actuator.average_density, actuator.supply_pressure,
                                        middle)
    return 2.0 * one


def _pilot_figures(base: ActuatorParameters) -> dict[str, dict[str, float]]:
    low = base.with_supply_pressure(convert(LOW_SUPPLY_PSIA, "psi", "Pa"))
    # The spool valves rate their pilot as pilot_pressure, the two-stage valve as
    # pilot_rated_supply: either, at the set's supply or 0 (a fifth port).
    field = ("pilot_rated_supply" if hasattr(base.valve, "pilot_rated_supply")
             else "pilot_pressure")
    fed = dataclasses.replace(base.valve, **{field: base.supply_pressure})
    separate = dataclasses.replace(base.valve, **{field: 0.0})
    return {name: {"max_stable_stiffness": stable_stiffness(low.with_parts(valve=v)),
                   "min_damping": min_damping(low.with_parts(valve=v))}
            for name, v in (("pilot_supply_fed", fed), ("pilot_separate", separate))}


_SOURCE = "Sec. 6.2.1, p. 106, and Sec. 6.4.1-6"


def valve_choices() -> Reproduction:
    """Every valve choice against the set's own valve, on both sets."""
    values, baseline, flows, metrics = {}, {}, {}, []
    for set_name in (THESIS_SET, RIG_SET):
        base = load_parameter_set(set_name)
        for figure, value in _figures(base).items():
            baseline[(set_name, figure)] = value
        for name, valve in _choices(base).items():
            actuator = base.with_parts(valve=valve)
            flows[(set_name, name)] = null_flow(base, getattr(valve, "underlap", 0.0))
            for figure, value in _figures(actuator).items():
                values[(set_name, name, figure)] = value
                # The pressure-control valve is the item's answer (``ch6.valves.<figure>``, set
                # against the baseline in the summary); the open centres are variants.
                label = figure if name == HEADLINE else f"{figure}.{name}"
                metrics.append(merit_metric(
                    ITEM, label, value, parameter_set=set_name, source=_SOURCE,
                    baseline=baseline[(set_name, figure)] or None,
                    note=f"{name.replace('_', ' ')} in place of the set's valve "
                    f"({type(base.valve).__name__}); small-signal figures at merit's rest "
                    "state (chambers at 0.8 P_s, the critically lapped valve's null: an "
                    "underlapped valve's own rest is (P_s + P_atm)/2)"))
            if flows[(set_name, name)]:
                metrics.append(merit_metric(
                    ITEM, f"null_flow.{name}", flows[(set_name, name)], unit="kg/s",
                    parameter_set=set_name, source=_SOURCE + ": 'continuous leakage from "
                    "supply to exhaust inherent in open-center valves'",
                    note="supply to exhaust at rest, the chambers at (P_s + P_atm)/2, eq. 3.26"))
        pilot = _pilot_figures(base)
        for figure in ("max_stable_stiffness", "min_damping"):
            fed, separate = (pilot[n][figure] for n in ("pilot_supply_fed", "pilot_separate"))
            values[(set_name, "pilot_supply_fed", figure)] = fed
            values[(set_name, "pilot_separate", figure)] = separate
            metrics.append(merit_metric(
                ITEM, f"{figure}.pilot_separate_low_supply", separate, parameter_set=set_name,
                source="Sec. 6.2.1, p. 106: a fifth port for the pilot", baseline=fed,
                note=f"at {LOW_SUPPLY_PSIA:g} psia, the pilot fed separately (the spool at its "
                f"rated speed); expected: fed from the supply, the spool "
                f"{math.sqrt(base.supply_pressure / convert(LOW_SUPPLY_PSIA, 'psi', 'Pa')):.2f}"
                " times slower"))
    return Reproduction(
        "ch6_valves", "Valve choices: open-centre, pressure control, the pilot (item 5)",
        "Section 6.2.1: the controlled energy gate (electro-pneumatic servovalve)",
        "Each valve in place of the set's own (the critically lapped spool on thesis1983, the "
        "leaking valve on thesis1983_rig), on chapter 6's figures of merit; the pilot at "
        f"{LOW_SUPPLY_PSIA:g} psia fed from the supply or through a fifth port.",
        metrics=metrics, data=ValveChoices(values, baseline, flows),
        settings={"sets": f"{THESIS_SET}, {RIG_SET}",
                  "underlaps": ", ".join(f"{u:g} z_max" for u in UNDERLAPS),
                  "pressure gain": "G_p = (P_s - P_atm) / I*",
                  "low supply": f"{LOW_SUPPLY_PSIA:g} psia"},
    )
