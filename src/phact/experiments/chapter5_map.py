"""Section 5.5.1's reachable impedance (Table 5-I, values lost): natural against controlled.

The thesis gives the ends of the map in words: "more than 2000 lbf/ft" marginally stable,
reached by lowering the force gain (p. 95); "more than three times the natural stiffness of
the centered open-loop air cylinder" (p. 93); "near a completely backdrivable mechanism", best
at about 10 psig supply (p. 80); "less stable at the extremes of its travel" though the
stiffness "does not vary with ram position" (p. 93); natural damping from about 7 lbf s/ft
with the damper valve full open (p. 88). Here the non-linear model (thesis1983, damper fitted
full open as shipped, the 0.32 slug payload) is pushed by a step force at every setting of a
grid of the impedance controller's gains (eq. 5.11) and at two supplies, as a test engineer
would (``phact.analysis.testbench.impedance_map``); the open-loop air spring is measured the
same way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.testbench.coast_test import PUSH_VELOCITY, CoastMeasurement, coast
from phact.analysis.testbench.impedance_map import (
    END_FRACTION,
    ImpedanceMap,
    NaturalRange,
    end_of_travel,
    impedance_map,
    natural_range,
)
from phact.analysis.testbench.impedance_test import DEFAULT_DURATION, FIT_TOLERANCE, Progress
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set, load_payload
from phact.units import convert

__all__ = [
    "DAMPINGS_LBF_S_PER_FT",
    "FORCE_GAINS_MA_PER_LBF",
    "LOW_SUPPLY_PSIA",
    "PLANE_POINTS",
    "STIFFNESSES_LBF_PER_FT",
    "SUPPLIES_PSIA",
    "ReachableImpedance",
    "reachable_impedance",
]


STIFFNESSES_LBF_PER_FT = (30.0, 100.0, 300.0, 1000.0, 2050.0, 3000.0, 6000.0)
"""K_x of the default grid, lbf/ft: from near backdrivable to three times the thesis's 2050
(at low force gain the leakage keeps the static stiffness well below K_x)."""

DAMPINGS_LBF_S_PER_FT = (0.0, 5.0, 20.0)
"""K_v of the default grid, lbf s/ft: none (the thesis's route to 2050), about the natural
damping, and four times it."""

FORCE_GAINS_MA_PER_LBF = (0.001, 0.002, 0.004, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
"""K_aK_F of the default grid, mA/lbf: half-decade steps, finer at the low end where the stiff
settings sit; at 3 mA/lbf a 7 lbf stiction error already asks for twice the rated 10 mA."""

PLANE_POINTS = 100
"""Tests along each axis of the fine (K_x, K_aK_F) plane: 100 x 100 = 10,000 in all."""

PLANE_STIFFNESSES_LBF_PER_FT = (30.0, 6000.0)
PLANE_FORCE_GAINS_MA_PER_LBF = (0.001, 3.0)
"""Ends of the fine plane's log-spaced axes, those of the coarse grid."""

SUPPLIES_PSIA = (125.0, 24.7)
"""Supplies of the map, psia: the rig's 125 psia and about 10 psig (p. 80)."""

LOW_SUPPLY_PSIA = 24.7
"""About 10 psig, the lowest supply the thesis tried (p. 80)."""

NATURAL_SUPPLIES_PSIA = (24.7, 60.0, 125.0)
NATURAL_POSITIONS = (-0.8, -0.4, 0.0, 0.4, 0.8)
"""Open-loop positions, fractions of the half stroke (Fig. 5-3 shows several; none given)."""
NATURAL_DAMPERS: tuple[float | None, ...] = (None, 1.0, 0.63)
"""Damper removed, full open, and Table 4-I's other opening."""

THESIS_MAX_STIFFNESS_LBF_PER_FT = 2050.0
THESIS_RATIO = 3.0
_SI = {"lbf/ft": "N/m", "lbf*s/ft": "N*s/m", "mA/lbf": "A/N", "psi": "Pa"}


@dataclass(frozen=True)
class ReachableImpedance(FigureData):
    """Table 5-I as a figure: the step-force map of the controller and the natural range."""

    grid: ImpedanceMap
    """Every (K_x, K_v, K_aK_F, supply) test of the impedance controller, centred."""
    plane: ImpedanceMap
    """The fine (K_x, K_aK_F) plane without velocity feedback at the set's supply, centred:
    ``PLANE_POINTS`` log-spaced values along each axis."""
    ends: ImpedanceMap
    """The settled centred tests without velocity feedback repeated near both ends."""
    natural: NaturalRange
    """The open-loop air spring by supply, position and damper opening."""
    coasts: dict[str, CoastMeasurement]
    """The coast tests: "nominal", "low" (about 10 psig) and each's open loop "..._open"."""
    natural_eq_5_3: float
    """Eq. 5.3 centred at 80 % of supply, n = k [N/m]: the natural stiffness line."""
    thesis_max_stiffness: float
    """The thesis's 2050 lbf/ft [N/m] (p. 97)."""


def _si(values: Sequence[float], unit: str) -> list[float]:
    return [convert(v, unit, _SI[unit]) for v in values]


def _lbf_ft(value: float) -> float:
    return convert(value, "N/m", "lbf/ft")


def _setting(row: dict[str, Any] | None) -> str:
    """The controller settings of a map row, in the thesis's units."""
    if row is None:
        return "no settled test"
    return (f"K_x = {_lbf_ft(row['stiffness']):.4g} lbf/ft, K_v = "
            f"{convert(row['damping'], 'N*s/m', 'lbf*s/ft'):.3g} lbf s/ft, K_aK_F = "
            f"{convert(row['force_gain'], 'A/N', 'mA/lbf'):.3g} mA/lbf at "
            f"{convert(row['supply_pressure'], 'Pa', 'psi'):.3g} psia")


def _at(rows: list[dict[str, Any]], supply: float, velocity_feedback: bool | None = None):
    return [r for r in rows if math.isclose(r["supply_pressure"], supply)
            and (velocity_feedback is None or (r["damping"] > 0.0) == velocity_feedback)]


def _max_settled(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    settled = [r for r in rows if r["settled"]]
    return max(settled, key=lambda r: r["measured_stiffness"]) if settled else None


def _value(row: dict[str, Any] | None, key: str) -> float:
    return math.nan if row is None else float(row[key])


_REACHABLE_DOC = "docs/impedance.md#the-reachable-impedance-measured-551-table-5-i"


def _stiff_end_metrics(grid: ImpedanceMap, actuator: ActuatorParameters,
                       top_lbf: float) -> list[Metric]:
    nominal = actuator.supply_pressure
    without = _max_settled(_at(grid.rows, nominal, velocity_feedback=False))
    with_kv = _max_settled(_at(grid.rows, nominal))
    natural = natural_stiffness(actuator)
    best = _value(without, "measured_stiffness")
    passes_ratio = best / natural >= THESIS_RATIO
    at_top = with_kv is not None and math.isclose(_lbf_ft(with_kv["stiffness"]), top_lbf)
    edge = (f" (the grid's largest K_x, {top_lbf:.4g} lbf/ft: a lower bound)" if at_top
            else "")
    leak = ("at the low K_aK_F that stability needs the static stiffness falls short of K_x "
            "by the piston leakage C_1 = R_al, K = K_x G K_F/(G K_F + C_1) (eq. 5.12 at "
            "s = 0; Table 4-I's linear model has C_1 = 0 and no shortfall); a larger K_x at a "
            "still lower K_F makes the controller a position servo whose leakage-limited "
            "stiffness G K_aK_x/C_1 (eq. 5.10) tends to (B/M_T) A_p^2/C_1, about 4400 lbf/ft, "
            "at the stability limit")
    return [
        _metric("impedance.max_stable_stiffness", best, "N/m", "lbf/ft",
                "Sec. 5.5.1, p. 95: 'a maximum, marginally-stable steady state stiffness of "
                "more than 2000 lbf/ft', by lowering the force gain; p. 97: 'as high as "
                "stability will allow (2050 lb_f/ft)'",
                thesis=convert(THESIS_MAX_STIFFNESS_LBF_PER_FT, "lbf/ft", "N/m"),
                note=f"the thesis's route: no velocity feedback, the force gain lowered; "
                f"highest settled static stiffness F/deflection over the grid and its fine "
                f"plane at {_setting(without)}; {leak}. 2050 lbf/ft is the point stability "
                "allowed on the hardware (p. 97), scored as a point"),
        _metric("impedance.max_stable_stiffness_with_velocity_feedback",
                _value(with_kv, "measured_stiffness"), "N/m", "lbf/ft",
                "Sec. 5.5.1, p. 95: velocity feedback 'marginally effective for stabilizing "
                "the actuator at high stiffnesses'",
                note=f"any K_v, at {_setting(with_kv)}{edge}: with K_v the Routh limit "
                "K_x < (M_L/M_T) (A_p^2 + G K_F K_v)/C_air of eq. 5.12 grows with K_F, and the "
                "model has none of the high-frequency dynamics that limited the rig's force "
                "gain (Sec. 4.4.2), so high K_F with velocity feedback, not the thesis's low "
                "K_F, reaches the stiffest settings here"),
        Metric("impedance.stiffness_ratio_to_natural", float(passes_ratio), "1",
               "Sec. 5.5.1, p. 93: 'more than three times the natural stiffness of the "
               "centered open-loop air cylinder'", thesis=1.0,
               note=f"1 if impedance.max_stable_stiffness is more than 3 x eq. 5.3 centred at "
               f"the null pressure, n = k ({_lbf_ft(natural):.0f} lbf/ft): the ratio is "
               f"{best / natural:.3g}; a lower bound, scored as the claim it is"),
    ]


def _soft_end_metrics(grid: ImpedanceMap, actuator: ActuatorParameters) -> list[Metric]:
    rows = _at(grid.rows, actuator.supply_pressure)
    settled = [r for r in rows if r["settled"]]
    softest = min(settled, key=lambda r: r["measured_stiffness"]) if settled else None
    least = ImpedanceMap(rows, grid.payload_mass, grid.duration).min_damping()
    return [
        _metric("impedance.min_stiffness", _value(softest, "measured_stiffness"), "N/m",
                "lbf/ft", "Sec. 5.5.1, p. 93: 'near a completely backdrivable mechanism'",
                note=f"lowest settled static stiffness, at {_setting(softest)}: it follows "
                "K_x down to the softest spring of the grid"),
        _metric("impedance.min_damping", _value(least, "measured_damping"), "N*s/m",
                "lbf*s/ft", "Sec. 5.5.1, p. 93: backdrivability 'limited by natural damping "
                "in the system and the maximum force gain'",
                note=f"lowest fitted B of a stable test whose mass-spring-damper fits within "
                f"{FIT_TOLERANCE:.0%}, at {_setting(least)}"),
    ]


def _stiffest_note(stiffest: dict[str, Any] | None, natural: NaturalRange,
                   actuator: ActuatorParameters) -> str:
    if stiffest is not None:
        return (f"at x = {stiffest['position'] / actuator.half_stroke:+.1f} half stroke, "
                f"{convert(stiffest['supply_pressure'], 'Pa', 'psi'):.3g} psia supply")
    verdicts = sorted({str(r["verdict"]) for r in natural.rows})
    return (f"no open-loop test held still long enough to fit an air spring (verdicts: "
            f"{', '.join(verdicts)}): the valve's leakage at null lets the pushed ram creep "
            f"within the {natural.duration:g} s window")


def _natural_metrics(natural: NaturalRange, actuator: ActuatorParameters) -> list[Metric]:
    def pick(opening: float | None, position: float = 0.0) -> dict[str, Any] | None:
        for row in natural.rows:
            if (row["damper_opening"] == opening and row["position"] == position
                    and math.isclose(row["supply_pressure"], actuator.supply_pressure)):
                return row
        return None

    centred = pick(actuator.damper_opening if actuator.damper_installed else None)
    open_damper = pick(1.0)
    measured = [r for r in natural.rows if math.isfinite(r["dynamic_stiffness"])]
    # A valve that leaks enough at null lets every pushed ram creep to a stop within the
    # window: then no air spring was measured, and the metric says so rather than pick one.
    stiffest = max(measured, key=lambda r: r["dynamic_stiffness"]) if measured else None
    removed = pick(None)
    return [
        _metric("impedance.natural.centred_stiffness", _value(centred, "dynamic_stiffness"),
                "N/m", "lbf/ft", "Sec. 5.2.1, Fig. 5-2 (lost): the centred air column",
                note=f"fitted dynamic stiffness of the open-loop step test at "
                f"{convert(actuator.supply_pressure, 'Pa', 'psi'):.3g} psia; the model's own "
                f"k P_av A_p^2 (2/V*) = {_lbf_ft(_value(centred, 'model_stiffness')):.0f} "
                f"lbf/ft, eq. 5.3 at 80 % of supply "
                f"{_lbf_ft(_value(centred, 'eq_5_3_stiffness')):.0f} lbf/ft (the model's "
                "compliance uses P_av, 0.64 P*)"),
        _metric("impedance.natural.max_stiffness", _value(stiffest, "dynamic_stiffness"), "N/m",
                "lbf/ft", "Sec. 5.2.1, Fig. 5-3 (lost): 'very high as the equilibrium "
                "position approaches the limits of piston travel'",
                note=_stiffest_note(stiffest, natural, actuator)),
        _metric("impedance.natural.min_damping", _value(open_damper, "measured_damping"),
                "N*s/m", "lbf*s/ft", "Sec. 5.2.2, p. 88 (the damper alone: about 7 "
                "lb_f-sec/ft full open, compared in damping.passive_minimum); Table 4-I B_o",
                thesis=None,
                note="the whole ram's damping, not the damper's alone, so not set against the "
                "thesis's 7 lbf s/ft: "
                "fitted B of the open-loop step test, centred, damper full open (a_d = 1): "
                "viscous b = 0.40 b* (5.75 lbf s/ft), the damper's |v| v law at the test's "
                "velocities, and the stiction that stops the swing; damper removed "
                f"{convert(_value(removed, 'measured_damping'), 'N*s/m', 'lbf*s/ft'):.3g} "
                "lbf s/ft. Table 4-I's B_o: 7.0 (removed), 11.8 (a_d = 1.0); the thesis drove "
                "the ram as a force generator with a sine instead"),
    ]


def _low_supply_metrics(grid: ImpedanceMap, low: ActuatorParameters,
                        coasts: dict[str, CoastMeasurement]) -> list[Metric]:
    best = _max_settled(_at(grid.rows, low.supply_pressure))
    low_coast, open_coast, nominal_coast = coasts["low"], coasts["low_open"], coasts["nominal"]
    return [
        _metric("impedance.low_supply.max_stable_stiffness",
                _value(best, "measured_stiffness"), "N/m", "lbf/ft",
                "Sec. 5.5.1, p. 93: lowering the supply decreases 'the inherent stiffness of "
                "the air column'",
                note=f"at {_setting(best)}; eq. 5.3 there: "
                f"{_lbf_ft(natural_stiffness(low)):.0f} lbf/ft"),
        _metric("impedance.low_supply.coast_distance", low_coast.coast_distance, "m", "in",
                "Sec. 4.4.2, p. 80: at about 10 psig and the highest stable gain 'the inertia "
                "of the payload alone is enough to sustain motion after an externally applied "
                "force ... is removed'",
                note=f"pure force control (K_x = K_v = 0) at K_aK_F = "
                f"{convert(low_coast.force_gain, 'A/N', 'mA/lbf'):.3g} mA/lbf (the highest "
                f"of the grid stable with the softest spring at {LOW_SUPPLY_PSIA} psia), "
                f"payload pushed to {PUSH_VELOCITY:g} m/s and let go; equivalent damping "
                f"{convert(low_coast.equivalent_damping, 'N*s/m', 'lbf*s/ft'):.2g} lbf s/ft; "
                f"open loop at the same supply coasts "
                f"{convert(open_coast.coast_distance, 'm', 'in'):.2g} in; at 125 psia and "
                f"{convert(nominal_coast.force_gain, 'A/N', 'mA/lbf'):.3g} mA/lbf "
                f"{convert(nominal_coast.coast_distance, 'm', 'in'):.2g} in"
                + (" (to the end stop)" if low_coast.reached_stop else "")),
    ]


def _end_metrics(centre: list[dict[str, Any]], ends: ImpedanceMap) -> list[Metric]:
    pairs = list(zip(centre, zip(ends.rows[0::2], ends.rows[1::2], strict=True), strict=True))
    kept = [c for c, (lo, hi) in pairs if lo["stable"] and hi["stable"]]
    changes = [
        abs(side["measured_stiffness"] / c["measured_stiffness"] - 1.0)
        for c, both in pairs for side in both if side["settled"]
    ]
    fraction = len(kept) / len(pairs) if pairs else math.nan
    lost = [c for c, (lo, hi) in pairs if not (lo["stable"] and hi["stable"])]
    words = "; ".join(_setting(c) for c in lost[:3]) or "none"
    changes.sort()
    median = changes[len(changes) // 2] if changes else math.nan
    return [
        Metric("impedance.end_of_travel.stable_fraction", fraction, "1",
               "Sec. 5.5.1, p. 93: 'it is less stable at the extremes of its travel'",
               note=f"share of the {len(pairs)} settled centred tests without velocity "
               f"feedback still stable at both x = +-{END_FRACTION} half stroke (pushed toward "
               f"the centre); lost, e.g.: {words}"),
        Metric("impedance.end_of_travel.stiffness_change", median, "1",
               "Sec. 5.5.1, p. 93: 'the stiffness of the impedance controlled actuator does "
               "not vary with ram position'",
               note="median |K_end/K_centre - 1| of the static stiffness over the tests settled "
               "at an end; the natural air spring, by contrast, is several times stiffer "
               "there (impedance.natural.max_stiffness)"),
    ]


def _spearman(x: Sequence[float], y: Sequence[float]) -> float:
    """Spearman's rank correlation of two equal-length sequences (NaN for fewer than 3)."""
    if len(x) < 3:
        return math.nan
    from scipy.stats import spearmanr

    return float(spearmanr(x, y).statistic)


def _shape_metrics(everything: ImpedanceMap, actuator: ActuatorParameters) -> list[Metric]:
    """How the map's edges run: the compliant end's highest stable force gain and least
    damping, how damping follows the force gain at a middle stiffness (Sec. 5.5.1's 'reduce
    the force gain'), and the stiffness reached at the highest force gain of the grid."""
    rows = _at(everything.rows, actuator.supply_pressure, velocity_feedback=False)
    softest = min(r["stiffness"] for r in rows)
    soft = [r for r in rows if math.isclose(r["stiffness"], softest)]
    soft_stable = [r for r in soft if r["stable"]]
    middle = min({r["stiffness"] for r in rows},
                 key=lambda k: abs(math.log(k / convert(300.0, "lbf/ft", "N/m"))))
    settled_middle = sorted((r for r in rows if math.isclose(r["stiffness"], middle)
                             and r["settled"] and math.isfinite(r["measured_damping"])),
                            key=lambda r: r["force_gain"])
    top_gain = max(r["force_gain"] for r in rows)
    at_top = [r["measured_stiffness"] for r in rows
              if math.isclose(r["force_gain"], top_gain) and r["settled"]]
    source = "Sec. 5.5.1, pp. 93-95"
    return [
        _metric("impedance.compliant_end.max_stable_force_gain",
                max((r["force_gain"] for r in soft_stable), default=math.nan), "A/N",
                "mA/lbf", source, note=f"the highest force gain stable at the softest K_x "
                f"({_lbf_ft(softest):.3g} lbf/ft), K_v = 0, the set's supply"),
        _metric("impedance.compliant_end.min_damping",
                min((r["measured_damping"] for r in soft_stable
                     if math.isfinite(r["measured_damping"])), default=math.nan), "N*s/m",
                "lbf*s/ft", source, note="the least fitted damping among them"),
        Metric("impedance.force_gain_damping_correlation",
               _spearman([r["force_gain"] for r in settled_middle],
                         [r["measured_damping"] for r in settled_middle]), "1", source,
               note=f"Spearman's rank correlation of the fitted damping with the force gain "
                    f"over the settled tests at K_x = {_lbf_ft(middle):.3g} lbf/ft, K_v = 0: "
                    "negative where a lower force gain adds damping"),
        _metric("impedance.stiffness_at_top_force_gain", max(at_top, default=0.0), "N/m",
                "lbf/ft", source, note=f"the largest settled static stiffness at the grid's "
                f"highest force gain ({convert(top_gain, 'A/N', 'mA/lbf'):.3g} mA/lbf); 0 "
                "if none settles there"),
    ]


def _coasts(actuator: ActuatorParameters, low: ActuatorParameters, grid: ImpedanceMap,
            payload_mass: float) -> dict[str, CoastMeasurement]:
    """The coast test at each supply at the highest force gain stable with the softest K_x."""
    found = {}
    for key, supplied in (("nominal", actuator), ("low", low)):
        rows = _at(grid.rows, supplied.supply_pressure, velocity_feedback=False)
        softest = min(r["stiffness"] for r in rows)
        stable = [r["force_gain"] for r in rows if r["stiffness"] == softest and r["stable"]]
        gain = max(stable) if stable else min(r["force_gain"] for r in rows)
        closed, opened = coast(supplied, force_gains=[gain, 0.0], payload_mass=payload_mass)
        found[key], found[f"{key}_open"] = closed, opened
    return found


def reachable_impedance(
    stiffnesses: Sequence[float] = STIFFNESSES_LBF_PER_FT,
    dampings: Sequence[float] = DAMPINGS_LBF_S_PER_FT,
    force_gains: Sequence[float] = FORCE_GAINS_MA_PER_LBF,
    supplies: Sequence[float] = SUPPLIES_PSIA,
    progress: Progress | None = None,
    plane_points: int = PLANE_POINTS,
    parameter_set: str = THESIS_SET,
) -> Reproduction:
    """Table 5-I: the stiffness and damping ranges of the natural and controlled actuator.

    Measured on ``parameter_set`` (the thesis's model by default) with its payload.

    The grids are in the thesis's units (lbf/ft, lbf s/ft, mA/lbf, psia); the first supply is
    the set's own (125 psia) and ``LOW_SUPPLY_PSIA`` must be among them. Without velocity
    feedback at the set's supply the (K_x, K_aK_F) plane is also tested on a fine
    ``plane_points`` x ``plane_points`` log grid (from which the stiff and soft ends are
    read too).
    """
    if not (isinstance(plane_points, int) and plane_points >= 2):
        raise ParameterError("plane_points", plane_points,
                             "must be a whole number of at least 2 tests per axis, e.g. 100")
    actuator = load_parameter_set(parameter_set)
    payload_mass = load_payload(parameter_set).mass
    own = convert(actuator.supply_pressure, "Pa", "psi")
    for needed in (own, LOW_SUPPLY_PSIA):
        if not any(math.isclose(p, needed, rel_tol=1e-6) for p in supplies):
            raise ParameterError(
                "supplies", tuple(supplies),
                f"must include {needed:g} psia: the metrics compare the set's supply "
                f"({own:g} psia) with about 10 psig ({LOW_SUPPLY_PSIA} psia)",
            )
    low = actuator.with_supply_pressure(convert(LOW_SUPPLY_PSIA, "psi", "Pa"))
    grid = impedance_map(
        actuator, stiffnesses=_si(stiffnesses, "lbf/ft"), dampings=_si(dampings, "lbf*s/ft"),
        force_gains=_si(force_gains, "mA/lbf"), supply_pressures=_si(supplies, "psi"),
        payload_mass=payload_mass, progress=progress,
    )
    plane = impedance_map(
        actuator,
        stiffnesses=np.geomspace(*_si(PLANE_STIFFNESSES_LBF_PER_FT, "lbf/ft"), plane_points),
        dampings=[0.0],
        force_gains=np.geomspace(*_si(PLANE_FORCE_GAINS_MA_PER_LBF, "mA/lbf"), plane_points),
        supply_pressures=[actuator.supply_pressure], payload_mass=payload_mass,
        progress=progress,
    )
    everything = ImpedanceMap(grid.rows + plane.rows, payload_mass, grid.duration)
    centre = [r for r in _at(grid.rows, actuator.supply_pressure, velocity_feedback=False)
              if r["settled"]]
    ends = end_of_travel(actuator, centre, payload_mass=payload_mass)
    natural = natural_range(
        actuator, supply_pressures=_si(NATURAL_SUPPLIES_PSIA, "psi"),
        positions=[f * actuator.half_stroke for f in NATURAL_POSITIONS],
        damper_openings=NATURAL_DAMPERS, payload_mass=payload_mass,
    )
    coasts = _coasts(actuator, low, grid, payload_mass)
    metrics = (
        _stiff_end_metrics(everything, actuator, max(stiffnesses))
        + _soft_end_metrics(everything, actuator)
        + _natural_metrics(natural, actuator)
        + _low_supply_metrics(grid, low, coasts)
        + _end_metrics(centre, ends)
        + _shape_metrics(everything, actuator)
    )
    return Reproduction(
        "table5_1", "Reachable stiffness and damping, natural and controlled",
        "Table 5-I: Stiffness and Damping Ranges of the Natural and Controlled Actuator",
        "The thesis's values are lost; its text gives the ends of the ranges. Each point of the "
        "map is a step-force test of the non-linear model under the impedance controller "
        "(eq. 5.11): stable if the oscillation does not persist or grow and the ram stays off "
        "the stops, settled if it ends within 5 % of its peak deflection, when the static "
        "stiffness F/deflection is read; K and B are the fitted mass-spring-damper. The open-"
        "loop air spring is measured by the same test (its leakage creep fitted out). At low "
        "force gain the controller becomes a position servo whose static stiffness the piston "
        "leakage caps (eq. 5.10); with velocity feedback and high force gain the model, which "
        "lacks the rig's high-frequency instability (Sec. 4.4.2), is stable well past 2050 "
        "lbf/ft.",
        metrics=metrics,
        data=ReachableImpedance(
            grid=grid, plane=plane, ends=ends, natural=natural, coasts=coasts,
            natural_eq_5_3=natural_stiffness(actuator),
            thesis_max_stiffness=convert(THESIS_MAX_STIFFNESS_LBF_PER_FT, "lbf/ft", "N/m"),
        ),
        settings={
            "parameter set": f"{parameter_set} (damper fitted, a_d = "
                             f"{actuator.damper_opening:g})",
            "payload": f"{convert(payload_mass, 'kg', 'lb'):.3g} lb rigid (Table 4-I)",
            "K_x": ", ".join(f"{v:g}" for v in stiffnesses) + " lbf/ft",
            "K_v": ", ".join(f"{v:g}" for v in dampings) + " lbf s/ft",
            "K_aK_F": ", ".join(f"{v:g}" for v in force_gains) + " mA/lbf",
            "supply": ", ".join(f"{v:g}" for v in supplies) + " psia",
            "fine plane": f"{plane_points} x {plane_points} (K_x log-spaced "
            f"{PLANE_STIFFNESSES_LBF_PER_FT[0]:g}-{PLANE_STIFFNESSES_LBF_PER_FT[1]:g} lbf/ft, "
            f"K_aK_F {PLANE_FORCE_GAINS_MA_PER_LBF[0]:g}-{PLANE_FORCE_GAINS_MA_PER_LBF[1]:g} "
            f"mA/lbf), K_v = 0, {own:g} psia",
            "test": f"step force (disturbance_for), {DEFAULT_DURATION:g} s window",
            "ends of travel": f"x = +-{END_FRACTION} half stroke, pushed toward the centre",
        },
    )
