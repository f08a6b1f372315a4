"""Item 8 of chapter 6: the design studies of Secs. 6.2.2 and 6.2.3.3, each a small sweep.

- Inherent stiffness against bore and stroke (6.2.2.1), and a short large-bore ("pancake")
  cylinder with a transmission of ratio n, taken at the port (:func:`with_transmission`:
  area A_p/n, stroke n L, mass m/n^2, damping b/n^2, friction F/n, damper area A_h/n; the
  chambers and valve unchanged);
- seal friction (6.2.2.2): stiction and slip scaled;
- the supply pressure's range (Secs. 4.4.2 and 5.5.1: lower supply, higher usable force gain);
- the damper's closed circuit (6.2.3.3, Figs. 6-4 and 6-5, both lost): the accumulator's
  pressure P_a bounds the damper's force before the low side cavitates, 2 A_h P_a for the
  symmetric, double-rodded cylinder the text asks for (the low side falls by half the
  orifice's drop); Fig. 6-5's single orifice puts two check valves in the flow's path each
  way, each adding its cracking pressure, a Coulomb force 2 A_h P_c on the ram.

Each study is a recommendation of the summary at the point the thesis argues for (its
``ch6.<key>.<figure>`` metrics), its sweep a figure and ``...<figure>.<point>`` metrics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from phact.analysis.laws.air_spring import model_stiffness
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.chapter6 import merit
from phact.experiments.chapter6.baseline import SETS, figure_values, measure
from phact.parameters import ActuatorParameters, load_parameter_set
from phact.units import convert
from phact.validation import non_negative, positive

__all__ = [
    "DESIGN_RECOMMENDATIONS",
    "Curve",
    "Sweeps",
    "cavitation_force",
    "design_studies",
    "scaled_cylinder",
    "with_check_valves",
    "with_friction_scaled",
    "with_transmission",
]

DESIGN_RECOMMENDATIONS = (
    merit.Recommendation(
        "stiffer_cylinder", "Maximize inherent stiffness: half the air column", "6.2.2.1",
        "'decreasing the air chamber volumes to increase the inherent stiffness ... should "
        "actually improve compliant performance' and widen 'the range of stable stiffnesses'"
        " (p. 107)"),
    merit.Recommendation(
        "less_friction", "Minimize Coulomb friction: seal friction halved", "6.2.2.2",
        "Coulomb friction places 'a tremendous burden on the electro-pneumatic servovalve "
        "when a force loop is closed ..., severely limiting the maximum stable force gain' "
        "(p. 108)"),
    merit.Recommendation(
        "low_supply", "Lower the supply pressure to about 10 psig", "5.5.1, 4.4.2",
        "'Lowering the supply pressure delivered to the servovalve results in improved "
        "compliant performance' (p. 101)"),
    merit.Recommendation(
        "single_orifice_circuit", "The damper circuit of Fig. 6-5 (one orifice, check valves "
        "in the path at 2 psi)", "6.2.3.3",
        "an accumulator and check valves solve leakage, cavitation and air ingress; Fig. 6-5 "
        "needs 'only one orifice, but two more check valves' (p. 115)"),
)

BORE_RATIOS = (0.5, 1.0, 2.0, 4.0)
STROKE_RATIOS = (0.25, 0.5, 1.0, 2.0)
TRANSMISSION_RATIOS = (1.0, 1.5, 2.0, 3.0, 4.0)
FRICTION_SCALES = (0.0, 0.25, 0.5, 1.0, 2.0)
SUPPLIES_PSIA = (24.7, 40.0, 60.0, 90.0, 125.0)
ACCUMULATOR_PSIG = (0.0, 10.0, 25.0, 50.0, 100.0)
CRACKING_PSI = (0.0, 1.0, 2.0, 5.0)
"""The sweeps' points: ratios to the set's bore area, stroke (with its air column) and
friction; supplies (absolute); accumulator and check-valve cracking pressures (gauge)."""

RECOMMENDED_CRACKING_PSI = 2.0
"""The check valves' cracking pressure of the Fig. 6-5 recommendation: 2 psi, a soft-spring
check valve (the text gives none)."""


# ----- the changed actuators ---------------------------------------------------------------


def scaled_cylinder(actuator: ActuatorParameters, bore: float = 1.0,
                    stroke: float = 1.0) -> ActuatorParameters:
    """A cylinder of ``bore`` times the piston area and ``stroke`` times the half stroke, its
    centre chamber volume scaled with both (the same dead volume fraction at the stops)."""
    positive("bore", bore, "must be a positive ratio to the set's piston area")
    positive("stroke", stroke, "must be a positive ratio to the set's half stroke")
    return actuator.with_overrides(piston_area=actuator.piston_area * bore,
                                   half_stroke=actuator.half_stroke * stroke,
                                   centre_chamber_volume=actuator.centre_chamber_volume
                                   * bore * stroke)


def with_transmission(actuator: ActuatorParameters, ratio: float) -> ActuatorParameters:
    """``actuator`` seen at the port of a lossless transmission of ``ratio`` n (port travel
    n times the ram's): a force F/n and travel n x, so area A_p/n, stroke n L, mass m/n^2,
    damping b/n^2, friction F/n and damper area A_h/n (its c |v| v force goes as 1/n^3).
    The stiffness at the port falls as 1/n^2 (Sec. 6.2.2.1, p. 108)."""
    positive("ratio", ratio, "must be a positive transmission ratio (port travel / ram travel)")
    n = ratio
    return actuator.with_overrides(
        piston_area=actuator.piston_area / n, half_stroke=actuator.half_stroke * n,
        actuator_mass=actuator.actuator_mass / n**2,
        viscous_damping=actuator.viscous_damping / n**2,
        hydraulic_piston_area=actuator.hydraulic_piston_area / n,
        stiction_with_damper=actuator.stiction_with_damper / n,
        slip_with_damper=actuator.slip_with_damper / n,
        stiction_without_damper=actuator.stiction_without_damper / n,
        slip_without_damper=actuator.slip_without_damper / n)


def with_friction_scaled(actuator: ActuatorParameters, scale: float) -> ActuatorParameters:
    """Every stiction and slip level times ``scale`` (0: frictionless seals)."""
    non_negative("scale", scale, "must be a ratio >= 0 to the set's seal friction")
    return actuator.with_overrides(**{name: getattr(actuator, name) * scale for name in (
        "stiction_with_damper", "slip_with_damper", "stiction_without_damper",
        "slip_without_damper")})


def with_check_valves(actuator: ActuatorParameters, cracking_pressure: float,
                      in_path: int = 2) -> ActuatorParameters:
    """The damper's flow through ``in_path`` check valves each way (Fig. 6-5: two), each
    opening at ``cracking_pressure`` [Pa]: a Coulomb force in_path A_h P_c added to the
    damper-fitted stiction and slip."""
    non_negative("cracking_pressure", cracking_pressure, "must be a pressure >= 0 in Pa")
    force = in_path * actuator.hydraulic_piston_area * cracking_pressure
    return actuator.with_overrides(stiction_with_damper=actuator.stiction_with_damper + force,
                                   slip_with_damper=actuator.slip_with_damper + force)


def cavitation_force(actuator: ActuatorParameters, accumulator_pressure: float) -> float:
    """The damper force [N] at which its low side reaches vacuum (0 Pa absolute): 2 A_h P_a
    with the circuit charged to ``accumulator_pressure`` P_a [Pa absolute] (the symmetric
    cylinder's sides part equally about it)."""
    non_negative("accumulator_pressure", accumulator_pressure, "must be a pressure >= 0 in Pa")
    return 2.0 * actuator.hydraulic_piston_area * accumulator_pressure


# ----- the sweeps ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Curve:
    """One panel: ``values`` (label -> y along ``x``) in the labels' units."""

    title: str
    x: np.ndarray
    x_label: str
    y_label: str
    values: dict[str, np.ndarray]
    logx: bool = False
    logy: bool = False


@dataclass(frozen=True)
class Sweeps(FigureData):
    """The design studies' panels by key."""

    curves: dict[str, Curve]


def _lbf_ft(value: float) -> float:
    return convert(value, "N/m", "lbf/ft")


def _sweep(sets: dict[str, ActuatorParameters], change: Callable, points,
           figure: Callable[[ActuatorParameters], float]) -> dict[str, np.ndarray]:
    return {name: np.array([figure(change(a, p)) for p in points]) for name, a in sets.items()}


def _kmax(actuator: ActuatorParameters) -> float:
    return _lbf_ft(merit.max_stable_stiffness(actuator).gain)


def _curves(sets: dict[str, ActuatorParameters]) -> dict[str, Curve]:
    natural = lambda a: _lbf_ft(model_stiffness(a))  # noqa: E731
    curves = {}
    for key, ratios, label, change in (
        ("bore", BORE_RATIOS, "bore area / the set's", lambda a, r: scaled_cylinder(a, bore=r)),
        ("stroke", STROKE_RATIOS, "stroke / the set's (air column with it)",
         lambda a, r: scaled_cylinder(a, stroke=r)),
    ):
        values = {f"{n}, natural": v for n, v in _sweep(sets, change, ratios, natural).items()}
        values.update({f"{n}, max stable": v
                       for n, v in _sweep(sets, change, ratios, _kmax).items()})
        curves[key] = Curve(f"Stiffness against {key} (6.2.2.1)", np.array(ratios), label,
                            "stiffness (lbf/ft)", values, logx=True, logy=True)
    pancake = lambda a, n: with_transmission(scaled_cylinder(a, bore=n, stroke=1.0 / n), n)  # noqa: E731
    values = {f"{n}, natural": v for n, v in _sweep(sets, pancake, TRANSMISSION_RATIOS,
                                                     natural).items()}
    values.update({f"{n}, pancake without transmission": v for n, v in _sweep(
        sets, lambda a, n: scaled_cylinder(a, bore=n, stroke=1.0 / n), TRANSMISSION_RATIOS,
        natural).items()})
    curves["pancake"] = Curve("A pancake cylinder (bore x n, stroke / n) and a transmission n",
                              np.array(TRANSMISSION_RATIOS), "n", "natural stiffness (lbf/ft)",
                              values, logy=True)
    curves["friction"] = Curve(
        "Seal friction (6.2.2.2)", np.array(FRICTION_SCALES), "friction / the set's",
        "backdrive force (lbf)",
        {f"{n}, {w}": convert(1.0, "N", "lbf") * v for w, fig in (
            ("open loop", merit.backdrive_force),
            ("force feedback", lambda a: merit.backdrive_force(a, merit.ImpedanceLoop())))
         for n, v in _sweep(sets, with_friction_scaled, FRICTION_SCALES, fig).items()})
    curves["supply"] = Curve(
        "Supply pressure (4.4.2, 5.5.1)", np.array(SUPPLIES_PSIA), "supply (psia)",
        "stiffness (lbf/ft)",
        {f"{n}, {w}": v for w, fig in (("natural", natural), ("max stable", _kmax))
         for n, v in _sweep(sets, lambda a, p: a.with_supply_pressure(convert(p, "psi", "Pa")),
                            SUPPLIES_PSIA, fig).items()}, logy=True)
    atmosphere = convert(14.7, "psi", "Pa")
    curves["accumulator"] = Curve(
        "Damper circuit: cavitation force against the accumulator (6.2.3.3)",
        np.array(ACCUMULATOR_PSIG), "accumulator (psig)", "force (lbf)",
        {n: np.array([convert(cavitation_force(a, atmosphere + convert(p, "psi", "Pa")), "N",
                              "lbf") for p in ACCUMULATOR_PSIG]) for n, a in sets.items()})
    curves["check_valves"] = Curve(
        "Fig. 6-5's check valves: backdrive force against their cracking pressure",
        np.array(CRACKING_PSI), "cracking pressure (psi)", "backdrive force, open loop (lbf)",
        {n: convert(1.0, "N", "lbf") * v for n, v in _sweep(
            sets, lambda a, p: with_check_valves(a, convert(p, "psi", "Pa")), CRACKING_PSI,
            merit.backdrive_force).items()})
    return curves


_SOURCE = "Sec. 6.2.2.1, pp. 106-108"

_RECOMMENDED: dict[str, tuple[Callable[[ActuatorParameters], ActuatorParameters], str]] = {
    "stiffer_cylinder": (lambda a: scaled_cylinder(a, stroke=0.5),
                         "half the stroke and its air column (the same bore)"),
    "less_friction": (lambda a: with_friction_scaled(a, 0.5), "seal friction halved"),
    "low_supply": (lambda a: a.with_supply_pressure(convert(24.7, "psi", "Pa")),
                   "supply at 24.7 psia (about 10 psig)"),
    "single_orifice_circuit": (
        lambda a: with_check_valves(a, convert(RECOMMENDED_CRACKING_PSI, "psi", "Pa")),
        f"two check valves of {RECOMMENDED_CRACKING_PSI:g} psi in the damper's path"),
}


def _point_metrics(sets: dict[str, ActuatorParameters], curves: dict[str, Curve]
                   ) -> list[Metric]:
    metrics = []
    for name in sets:
        for key, item, unit, si in (("pancake", "stiffer_cylinder", "lbf/ft", "N/m"),
                                    ("accumulator", "single_orifice_circuit", "lbf", "N")):
            curve = curves[key]
            values = curve.values[f"{name}, natural" if key == "pancake" else name]
            for x, y in zip(curve.x, values, strict=True):
                point = f"{key}_{x:g}".replace(".", "p")
                metrics.append(merit.merit_metric(
                    item, f"{'natural_stiffness' if key == 'pancake' else 'cavitation_force'}"
                    f".{point}", convert(float(y), unit, si), unit=si, parameter_set=name,
                    source=_SOURCE if key == "pancake" else "Sec. 6.2.3.3, p. 114",
                    note=f"{curve.title}: {curve.x_label} = {x:g}"))
    return metrics


def design_studies() -> Reproduction:
    """Item 8: the sweeps, and each study's recommended point on every figure of merit."""
    sets = {name: load_parameter_set(name) for name in SETS}
    curves = _curves(sets)
    metrics: list[Metric] = []
    small_signal = ("max_stable_stiffness", "min_damping", "backdrive_force_force_feedback")
    names = {"stiffer_cylinder": small_signal, "low_supply": small_signal,
             "less_friction": ("backdrive_force_open_loop", "backdrive_force_force_feedback",
                               "limit_cycle_amplitude"),
             "single_orifice_circuit": ("backdrive_force_open_loop",
                                        "backdrive_force_force_feedback",
                                        "limit_cycle_amplitude")}
    for rec in DESIGN_RECOMMENDATIONS:
        change, words = _RECOMMENDED[rec.key]
        for name, actuator in sets.items():
            base = figure_values(actuator, names=names[rec.key])
            metrics += measure(rec.key, change(actuator), name, names=names[rec.key],
                               source=f"Sec. {rec.section}: {rec.thesis_expects}",
                               note=words, baseline=base)
    metrics += _point_metrics(sets, curves)
    return Reproduction(
        "ch6_design", "Design studies: bore, stroke, transmission, friction, supply, damper "
        "circuit", "Item 8 (Secs. 6.2.2, 6.2.3.3): the design studies",
        "Each of the thesis's forward-path recommendations as a small sweep on both sets: the "
        "natural (sealed) stiffness and the largest stable stiffness of the impedance law at "
        "0.1 mA/lbf against bore, stroke and supply; a pancake cylinder with a transmission "
        "(at the port, stiffness times travel squared is fixed by the air volume); the push "
        "that backdrives the ram against seal friction and Fig. 6-5's check valves; the force "
        "at which the damper cavitates against the accumulator's charge.",
        metrics=metrics, data=Sweeps(curves),
        settings={"sets": ", ".join(SETS), "force gain": "0.1 mA/lbf",
                  "payload": "0.32 slug", "cylinder": "dead volume kept a fraction of V*"},
    )
