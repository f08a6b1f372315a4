"""Section 5.2.1's inherent air stiffness (Figs. 5-1 to 5-3): the laws and the model's measure.

Fig. 5-1 is pure theory (eqs. 5.4-5.5). For Figs. 5-2 and 5-3 the thesis shook its sealed
hardware and compared force and displacement amplitudes; here the non-linear model stands in
for the hardware (``phact.analysis.testbench.stiffness_test.measure_stiffness``), on the set without
Coulomb friction so that small forces still move the ram (one point with the friction is
shown beside it), and with the model's chamber compliance taken about the chamber pressure
P_i so that the measurement can be laid against eq. 5.3 at P_i; the set's own P_av is
measured too, so the difference shows. The piston leakage that made the thesis's static
measurements "difficult" is demonstrated beside Fig. 5-2: a held ram's restoring force
relaxes, and a pushed ram creeps, with the time constant C_air/R_al.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from phact.analysis.laws.air_spring import (
    leakage_time_constant,
    linear_stiffness,
    model_static_force,
    natural_stiffness,
)
from phact.analysis.testbench.leakage_test import (
    CreepTest,
    LeakageDecay,
    creep_under_constant_force,
    held_displacement_decay,
)
from phact.analysis.testbench.stiffness_test import (
    DEFAULT_FREQUENCY,
    StiffnessMeasurement,
    StiffnessTest,
    measure_stiffness_batch,
)
from phact.elements.air_spring import dimensionless_linear_force, dimensionless_static_force
from phact.elements.orifice import NULL_PRESSURE_FRACTION, null_pressure
from phact.engine import RK4
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.parameters import THESIS_SET, ActuatorParameters, load_parameter_set
from phact.parameters.reference import reference_variables
from phact.units import convert

__all__ = [
    "CONTROLLED_STIFFNESS_LBF_PER_FT",
    "EXPONENTS",
    "FRICTION_FORCE_MULTIPLE",
    "PRESSURES_PSIA",
    "STROKE_FRACTIONS",
    "LeakageDemonstration",
    "StiffnessAgainstPosition",
    "StiffnessAgainstPressure",
    "StiffnessCurves",
    "stiffness_curves",
    "stiffness_vs_position",
    "stiffness_vs_pressure",
]


EXPONENTS = (1.0, 1.4)
"""The extremes of the polytropic exponent that Fig. 5-1 compares (isothermal, isentropic)."""

PRESSURES_PSIA = (30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0)
"""Fig. 5-2's chamber pressures, psia. Each is the null pressure (80 % of supply) of its
supply, so the sweep ends at the rig's 125 psia supply; the text gives no range."""

STROKE_FRACTIONS = tuple(float(f) for f in np.round(np.linspace(-0.9, 0.9, 13), 6))
"""Fig. 5-3's equilibrium positions as fractions of the half stroke (the text gives none)."""

FRICTION_FORCE_MULTIPLE = 5.0
"""The friction point of Fig. 5-2 is shaken with this many times the set's stiction, so that
the ram slides most of each cycle."""

CONTROLLED_STIFFNESS_LBF_PER_FT = 2050.0
"""Section 5.5.2, p. 97: the stiffest stable impedance-controlled setting, 2050 lbf/ft;
Section 5.5.1 calls the stiffest "more than three times the natural stiffness of the centered
open-loop air cylinder"."""

_LBF_PER_FT = convert(1.0, "N/m", "lbf/ft")
_PSI = convert(1.0, "psi", "Pa")


@dataclass(frozen=True)
class StiffnessCurves(FigureData):
    """Fig. 5-1: dimensionless force f = F/(A_p P*) [-] against s_x = x/x* [-]."""

    s_x: np.ndarray
    """The dimensionless displacements [-] over the set's stroke."""
    non_linear: dict[float, np.ndarray]
    """Eq. 5.4 at each s_x, by polytropic exponent n."""
    linear: dict[float, np.ndarray]
    """Eq. 5.5, f = 2 n s_x, by the same exponents."""
    model_law: np.ndarray
    """The non-linear model's own chamber law, compliance about P*, at each s_x."""
    model_exponent: float
    """k, the heat capacity ratio of that law [-]."""


@dataclass(frozen=True)
class LeakageDemonstration:
    """Beside Fig. 5-2: a held ram's force relaxing and a pushed ram creeping, both sealed."""

    held: LeakageDecay
    """The ram held 5 % of x* off centre, its restoring force decaying."""
    creep: CreepTest
    """The ram pushed by a constant force giving that displacement at first."""
    stiffness: float
    """The sealed air spring K [N/m] (eq. 5.3 at the set's P_av) the push is sized by."""


@dataclass(frozen=True)
class StiffnessAgainstPressure(FigureData):
    """Fig. 5-2: the model's air stiffness [N/m] against the initial chamber pressure P_i."""

    pressures: np.ndarray
    """Chamber pressures P_i [Pa, absolute]."""
    measured: np.ndarray
    """Measured stiffness [N/m] at each P_i, compliance about P_i, no friction."""
    measured_own_average_pressure: np.ndarray
    """Measured stiffness [N/m] with the set's own P_av instead."""
    own_average_pressures: np.ndarray
    """That P_av [Pa] at each point."""
    expected: np.ndarray
    """The linear model's prediction with leakage (eqs. 4.3-4.5) [N/m]."""
    friction_pressure: float
    """P_i [Pa] of the one point shaken with the set's Coulomb friction."""
    friction_stiffness: float
    """Its measured stiffness [N/m]."""
    ideal: dict[float, np.ndarray]
    """Eq. 5.3 [N/m] at each P_i, by polytropic exponent n."""
    measurements: list[StiffnessMeasurement]
    """Every test: compliance about P_i, then own P_av, then the friction point."""
    leakage: LeakageDemonstration
    """The leakage panels."""


@dataclass(frozen=True)
class StiffnessAgainstPosition(FigureData):
    """Fig. 5-3: the model's air stiffness [N/m] against the equilibrium position."""

    positions: np.ndarray
    """Equilibrium positions x [m] from centre."""
    measured: np.ndarray
    """Measured stiffness [N/m] at each x, compliance about P_i, no friction."""
    measured_own_average_pressure: np.ndarray
    """Measured stiffness [N/m] with the set's own P_av instead."""
    expected: np.ndarray
    """The linear model's prediction with leakage (eqs. 4.3-4.5) [N/m]."""
    line_positions: np.ndarray
    """Positions [m] of the eq. 5.3 lines, nearly stop to stop."""
    ideal: dict[float, np.ndarray]
    """Eq. 5.3 [N/m] along ``line_positions``, by polytropic exponent n."""
    chamber_pressure: float
    """P_i [Pa, absolute] of every test."""
    measurements: list[StiffnessMeasurement]
    """Every test: compliance about P_i, then own P_av."""


def _thesis_parameters(params: ActuatorParameters | None) -> ActuatorParameters:
    return load_parameter_set(THESIS_SET) if params is None else params


def _stiffness_metric(
    name: str, value: float, source: str, note: str = "", thesis_lbf_per_ft: float | None = None
) -> Metric:
    thesis = None if thesis_lbf_per_ft is None else thesis_lbf_per_ft / _LBF_PER_FT
    return Metric(
        name, value, "N/m", source, thesis=thesis, note=note, thesis_unit="lbf/ft",
        ours_in_thesis_unit=value * _LBF_PER_FT, thesis_in_thesis_unit=thesis_lbf_per_ft,
    )


# ----- Fig. 5-1 -------------------------------------------------------------------------------


def _linear_range(exponent: float, tolerance: float, law) -> float:
    """Largest s_x at which the linear law 2 n s_x is within ``tolerance`` of ``law``."""
    def excess(s_x: float) -> float:
        return law(s_x) / float(dimensionless_linear_force(s_x, exponent)) - 1.0 - tolerance

    return float(brentq(excess, 1e-6, 0.999))


def stiffness_curves(
    params: ActuatorParameters | None = None,
    exponents: tuple[float, ...] = EXPONENTS,
    points: int = 169,
    tolerance: float = 0.10,
) -> Reproduction:
    """Fig. 5-1: dimensionless non-linear (eq. 5.4) and linear (eq. 5.5) stiffness curves.

    For each polytropic exponent, f = F/(A_p P*) against s_x = x/x* over the stroke of
    ``params`` (|s_x| <= half_stroke/x*); beside them, the non-linear model's own law with its
    chambers' compliance about P* (``model_static_force``: k ln((1 + s_x)/(1 - s_x))).
    Metrics: the slope at s_x = 0 (eq. 5.5's 2n) and the excursion at which the linear
    approximation is ``tolerance`` off.
    """
    params = _thesis_parameters(params)
    ref = reference_variables(params)
    reach = params.half_stroke / ref.position
    s_x = np.linspace(-reach, reach, points)
    non_linear = {n: dimensionless_static_force(s_x, n) for n in exponents}
    linear = {n: dimensionless_linear_force(s_x, n) for n in exponents}
    supply = params.with_overrides(average_pressure=params.supply_pressure)
    model = model_static_force(supply, s_x * ref.position) / (params.piston_area * ref.pressure)
    metrics = []
    for n in exponents:
        step = 1e-5
        slope = float(
            (dimensionless_static_force(step, n) - dimensionless_static_force(-step, n))
            / (2.0 * step)
        )
        metrics.append(Metric(
            f"fig5_1.slope_at_zero.n_{n:.1f}", slope, "1",
            "eq. 5.5, p. 85: f = 2 n s_x, the slope of eq. 5.4 at s_x = 0", expected=2.0 * n,
            expected_formula="2 n: eq. 5.5's slope (the thesis prints the law, not a number)",
            note="central difference of eq. 5.4 at s_x = 0",
        ))
        reach_n = _linear_range(
            n, tolerance, lambda s, n=n: float(dimensionless_static_force(s, n))
        )
        metrics.append(Metric(
            f"fig5_1.linear_within_{tolerance:.0%}.n_{n:.1f}".replace("%", "pct"), reach_n, "1",
            "Section 5.2.1, p. 85: 'the linear approximation is good for small excursions from "
            "equilibrium'",
            note=f"|s_x| at which eq. 5.4 exceeds eq. 5.5 by {tolerance:.0%}",
        ))
    k = params.heat_capacity_ratio
    metrics.append(Metric(
        f"fig5_1.model_law_linear_within_{tolerance:.0%}".replace("%", "pct"),
        _linear_range(k, tolerance, lambda s: k * math.log((1.0 + s) / (1.0 - s))), "1",
        "Section 3.3.2 (eqs. 3.20-3.21): the model's chambers change pressure by k P_av dV/V",
        note=f"|s_x| at which the model's static law exceeds 2 k s_x by {tolerance:.0%}; it "
        "stiffens more slowly than the polytropic law (eq. 5.4)",
    ))
    return Reproduction(
        "fig5_1",
        "Dimensionless air stiffness curves",
        "Figure 5-1: Dimensionless linear and non-linear stiffness curves.",
        "Theory only, as in the thesis: eq. 5.4 against eq. 5.5 for n = 1 and 1.4 over the "
        "stroke of the parameter set, with the non-linear model's own (logarithmic) chamber "
        "law beside them.",
        {},
        metrics,
        {
            "exponents": ", ".join(f"{n:g}" for n in exponents),
            "range": f"|s_x| <= {reach:.3f} (the set's half stroke over x*)",
        },
        StiffnessCurves(s_x, non_linear, linear, model, k),
    )


# ----- Fig. 5-2 -------------------------------------------------------------------------------


def _pressure_tests(
    params: ActuatorParameters, pressures: np.ndarray, frequency: float
) -> list[StiffnessTest]:
    """At each P_i, the set supplied at P_i/0.8 without friction: compliance about P_i, then
    the set's own P_av (0.64 of that supply, 0.8 P_i)."""
    smooth = params.without_friction()
    tests = []
    for own in (False, True):
        for pressure in pressures:
            supplied = smooth.with_supply_pressure(pressure / NULL_PRESSURE_FRACTION)
            tests.append(StiffnessTest.build(
                supplied, chamber_pressure=pressure, frequency=frequency,
                own_average_pressure=own,
                label=f"{pressure / _PSI:.0f} psia, {'own P_av' if own else 'P_av = P_i'}",
            ))
    return tests


def _slope_through_origin(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.dot(x, y) / np.dot(x, x))


def stiffness_vs_pressure(
    params: ActuatorParameters | None = None,
    pressures_psia: tuple[float, ...] = PRESSURES_PSIA,
    frequency: float = DEFAULT_FREQUENCY,
    solver: RK4 | None = None,
) -> Reproduction:
    """Fig. 5-2: stiffness against initial chamber pressure, ram centred; and leakage.

    Measured on the non-linear model (sinusoidal force at ``frequency`` Hz, spool at null)
    at each of ``pressures_psia``, each the null pressure of a supply P_i/0.8, against the
    ideal linear relation (eq. 5.3). One more point with the set's Coulomb friction, at the
    highest pressure, is shaken with ``FRICTION_FORCE_MULTIPLE`` times the stiction. The
    leakage panel holds the ram 5 % of x* off centre, and pushes it with a constant force,
    both with the set as it is (its own P_av), and compares the relaxation time with
    C_air/R_al.
    """
    params = _thesis_parameters(params)
    pressures = np.asarray(pressures_psia, dtype=float) * _PSI
    tests = _pressure_tests(params, pressures, frequency)
    top = pressures.max()
    rig = params.with_supply_pressure(top / NULL_PRESSURE_FRACTION)
    tests.append(StiffnessTest.build(
        rig, chamber_pressure=top, frequency=frequency,
        force_amplitude=FRICTION_FORCE_MULTIPLE * rig.stiction,
        label=f"{top / _PSI:.0f} psia, P_av = P_i, with friction",
    ))
    measured = measure_stiffness_batch(tests, solver)
    count = pressures.size
    at_pi, own, with_friction = measured[:count], measured[count:2 * count], measured[-1]
    ideal = {n: np.array([linear_stiffness(params, 0.0, p, n) for p in pressures])
             for n in (params.heat_capacity_ratio, 1.0)}
    leakage = _leakage_demonstration(params)
    metrics = _pressure_metrics(params, pressures, at_pi, own, with_friction, ideal)
    metrics += _leakage_metrics(params, leakage)
    runs = {m.test.label: m.result for m in (at_pi[-1], own[-1], with_friction)}
    runs["held displacement"] = leakage.held.result
    runs["constant force"] = leakage.creep.result
    return Reproduction(
        "fig5_2",
        "Air stiffness against chamber pressure",
        "Figure 5-2: Variation of stiffness with air pressure.",
        "The thesis's measured points are lost. Here the non-linear model is shaken the "
        "thesis's way (amplitude ratio, inertia added back) without Coulomb friction; with "
        "its compliance taken about P_i it follows eq. 5.3 with n = k, with the set's own "
        "P_av (0.8 P_i here) it is 20 % softer. Leakage relaxes the sealed air spring with "
        "tau = C_air/R_al, which is why the thesis could only estimate the static stiffness.",
        runs,
        metrics,
        {
            "disturbance": f"sine at {frequency:g} Hz; amplitude for 5 % of the clearance "
            "(linear model)",
            "supply": f"P_i/{NULL_PRESSURE_FRACTION:g} at each point (chambers at the null "
            "pressure)",
            "friction": "none, except the one point shaken with "
            f"{FRICTION_FORCE_MULTIPLE:g} x stiction",
            "moving mass": f"ram only, {params.actuator_mass:.3g} kg",
        },
        StiffnessAgainstPressure(
            pressures=pressures,
            measured=np.array([m.stiffness for m in at_pi]),
            measured_own_average_pressure=np.array([m.stiffness for m in own]),
            own_average_pressures=np.array([m.average_pressure for m in own]),
            expected=np.array([m.expected for m in at_pi]),
            friction_pressure=top,
            friction_stiffness=with_friction.stiffness,
            ideal=ideal,
            measurements=measured,
            leakage=leakage,
        ),
    )


def _pressure_metrics(
    params: ActuatorParameters,
    pressures: np.ndarray,
    at_pi: list[StiffnessMeasurement],
    own: list[StiffnessMeasurement],
    with_friction: StiffnessMeasurement,
    ideal: dict[float, np.ndarray],
) -> list[Metric]:
    k = params.heat_capacity_ratio
    natural = natural_stiffness(params)
    isothermal = natural_stiffness(params, exponent=1.0)
    top = at_pi[-1]
    eq53_top = ideal[k][-1]
    controlled = CONTROLLED_STIFFNESS_LBF_PER_FT / _LBF_PER_FT
    measured = np.array([m.stiffness for m in at_pi])
    return [
        _stiffness_metric(
            "stiffness.natural_centred", natural,
            "eq. 5.3, p. 85, centred, P_i = 0.8 P_s (p. 52), n = k; the thesis quotes no "
            "number", note=f"isothermal (n = 1): {isothermal * _LBF_PER_FT:.0f} lbf/ft",
        ),
        Metric(
            "stiffness.controlled_over_natural", controlled / natural, "1",
            "Section 5.5.1: 'more than three times the natural stiffness of the "
            "centered open-loop air cylinder' with 2050 lbf/ft (p. 97)", thesis=3.0,
            note=f"the thesis's '> 3' as 3.0; with n = 1: {controlled / isothermal:.2f}; "
            f"2050/3 = {CONTROLLED_STIFFNESS_LBF_PER_FT / 3:.0f} lbf/ft bounds the natural one",
        ),
        _stiffness_metric(
            "fig5_2.measured.centred_100psia", top.stiffness,
            "Fig. 5-2 (lost): measured by force and displacement amplitudes",
            note=f"non-linear model, compliance about P_i, no friction, {top.test.frequency:g} "
            f"Hz; eq. 5.3 gives {eq53_top * _LBF_PER_FT:.0f} lbf/ft",
        ),
        Metric(
            "fig5_2.measured_over_eq5_3.centred_100psia", top.stiffness / eq53_top, "1",
            "Fig. 5-2: measured against 'the ideal linear relation' (eq. 5.3)",
            note="below 1 by the leakage relaxed within a period, "
            f"1/(1 + 1/(omega tau)^2); the linear model predicts {top.expected / eq53_top:.4f}",
        ),
        Metric(
            "fig5_2.measured_own_average_pressure_over_eq5_3.centred_100psia",
            own[-1].stiffness / eq53_top, "1",
            "eqs. 3.20-3.21: the model's compliance is V/(k P_av) whatever the chamber holds",
            note=f"with the set's P_av = {own[-1].average_pressure / _PSI:.0f} psia at "
            f"P_i = {pressures[-1] / _PSI:.0f} psia the model is P_av/P_i as stiff",
        ),
        _stiffness_metric(
            "fig5_2.measured_with_friction.centred_100psia", with_friction.stiffness,
            "Table 3-IV: f_stat = 0.052, f_slip = 0.030 with the damper (7.0, 4.1 lbf)",
            note=f"shaken with {with_friction.force_amplitude:.0f} N = "
            f"{FRICTION_FORCE_MULTIPLE:g} x stiction; stuck {with_friction.stuck_fraction:.0%} "
            f"of the time; {with_friction.stiffness / top.stiffness:.3f} x the frictionless "
            "value",
        ),
        Metric(
            "fig5_2.stiffness_per_pressure.measured_over_eq5_3",
            _slope_through_origin(pressures, measured)
            / _slope_through_origin(pressures, ideal[k]), "1",
            "Fig. 5-2: eq. 5.3 is proportional to P_i",
            note="least-squares slopes through the origin of measured and eq. 5.3 stiffness "
            "against P_i",
        ),
    ]


# ----- leakage --------------------------------------------------------------------------------


def _leakage_demonstration(params: ActuatorParameters) -> LeakageDemonstration:
    """A held, displaced ram and a pushed one, both sealed, with the set as it is."""
    ref = reference_variables(params)
    held = held_displacement_decay(params, displacement=0.05 * ref.position)
    # A push giving the same initial displacement; no friction, or stiction would hold it.
    smooth = params.without_friction()
    stiffness = natural_stiffness(
        smooth, chamber_pressure=smooth.average_pressure, exponent=smooth.heat_capacity_ratio
    )
    force = 0.05 * ref.position * stiffness
    creep = creep_under_constant_force(smooth, force=force, duration=held.derived)
    return LeakageDemonstration(held, creep, stiffness)


def _leakage_metrics(params: ActuatorParameters, leakage: LeakageDemonstration) -> list[Metric]:
    held, creep = leakage.held, leakage.creep
    physical = leakage_time_constant(params)
    return [
        Metric(
            "fig5_2.leakage.time_constant_held", held.time_constant, "s",
            "Section 5.2.1, p. 85: the restoring force of a displaced piston 'tends to decay "
            "with time' (leakage)",
            note=f"exponential fit to the held ram's piston force; derived C_air/R_al = "
            f"A_p^2/(R_al K) = {held.derived:.4f} s with the set's P_av",
        ),
        Metric(
            "fig5_2.leakage.time_constant_derived", held.derived, "s",
            "eq. 4.4 with v = 0 and the ports sealed: C_air dP_pl/dt = -R_al P_pl",
            note=f"C_air = V_L V_R/((V_L + V_R) k P_av); with the compliance about P_i = "
            f"{NULL_PRESSURE_FRACTION:.0%} of supply instead: {physical:.4f} s",
        ),
        Metric(
            "fig5_2.leakage.held_over_derived", held.time_constant / held.derived, "1",
            "the model's chamber and leakage laws (eqs. 3.20-3.21) against their derivation",
        ),
        Metric(
            "fig5_2.leakage.creep_velocity", creep.creep_velocity, "m/s",
            "Section 5.2.1, p. 85: the restoring force 'tends to decay with time'; under a "
            "constant force the sealed ram creeps instead",
            note=f"{creep.force:.1f} N on the sealed ram; derived F/(b + A_p^2/R_al) = "
            f"{creep.derived_velocity:.5g} m/s",
        ),
        Metric(
            "fig5_2.leakage.time_constant_creep", creep.time_constant, "s",
            "x(t) = (F/K)(1 + t/tau) under a constant force",
            note=f"intercept/slope of the creep; derived (K tau^2 - M)/(b + K tau) = "
            f"{creep.derived_time_constant:.4f} s",
        ),
    ]


# ----- Fig. 5-3 -------------------------------------------------------------------------------


def stiffness_vs_position(
    params: ActuatorParameters | None = None,
    stroke_fractions: tuple[float, ...] = STROKE_FRACTIONS,
    chamber_pressure: float | None = None,
    frequency: float = DEFAULT_FREQUENCY,
    solver: RK4 | None = None,
) -> Reproduction:
    """Fig. 5-3: stiffness against equilibrium position over the stroke.

    At each of ``stroke_fractions`` x half stroke, chambers at ``chamber_pressure`` (default
    80 % of supply), the frictionless model is shaken (compliance about P_i, then the set's
    P_av) and compared with eq. 5.3 for n = k and n = 1.
    """
    params = _thesis_parameters(params)
    pressure = (null_pressure(params.supply_pressure)
                if chamber_pressure is None else chamber_pressure)
    positions = np.asarray(stroke_fractions, dtype=float) * params.half_stroke
    smooth = params.without_friction()
    tests = [
        StiffnessTest.build(smooth, position=x, chamber_pressure=pressure, frequency=frequency,
                            own_average_pressure=own,
                            label=f"x = {x * 1e3:+.1f} mm, {'own P_av' if own else 'P_av = P_i'}")
        for own in (False, True) for x in positions
    ]
    measured = measure_stiffness_batch(tests, solver)
    count = positions.size
    at_pi, own = measured[:count], measured[count:]
    line = np.linspace(-0.98, 0.98, 197) * params.half_stroke
    ideal = {n: np.array([linear_stiffness(params, x, pressure, n) for x in line])
             for n in (params.heat_capacity_ratio, 1.0)}
    at_points = np.array(
        [linear_stiffness(params, x, pressure, params.heat_capacity_ratio) for x in positions]
    )
    stiffness = np.array([m.stiffness for m in at_pi])
    expected = np.array([m.expected for m in at_pi])
    metrics = _position_metrics(params, positions, pressure, stiffness, at_points, expected)
    centre = int(np.argmin(np.abs(positions)))
    runs = {at_pi[i].test.label: at_pi[i].result for i in (0, centre, count - 1)}
    return Reproduction(
        "fig5_3",
        "Air stiffness against equilibrium position",
        "Figure 5-3: Variation of stiffness with equilibrium position.",
        "The thesis's measured points are lost; its text says the stiffness is lowest "
        "centred (eq. 5.3) and 'becomes very high as the equilibrium position approaches the "
        "limits of piston travel'. The non-linear model, shaken at each position without "
        "friction, follows eq. 5.3 (n = k) across the stroke.",
        runs,
        metrics,
        {
            "chamber pressure": f"{pressure / _PSI:.0f} psia",
            "disturbance": f"sine at {frequency:g} Hz; amplitude for 5 % of the clearance",
            "positions": f"{len(positions)} from {stroke_fractions[0]:+g} to "
            f"{stroke_fractions[-1]:+g} x half stroke ({params.half_stroke * 1e3:.0f} mm)",
        },
        StiffnessAgainstPosition(
            positions=positions,
            measured=stiffness,
            measured_own_average_pressure=np.array([m.stiffness for m in own]),
            expected=expected,
            line_positions=line,
            ideal=ideal,
            chamber_pressure=pressure,
            measurements=measured,
        ),
    )


def _position_metrics(
    params: ActuatorParameters,
    positions: np.ndarray,
    pressure: float,
    stiffness: np.ndarray,
    at_points: np.ndarray,
    expected: np.ndarray,
) -> list[Metric]:
    centre = int(np.argmin(np.abs(positions)))
    end = int(np.argmax(np.abs(positions)))
    lowest = int(np.argmin(stiffness))
    k = params.heat_capacity_ratio
    at_stop = linear_stiffness(params, params.half_stroke, pressure, k)
    return [
        Metric(
            "fig5_3.lowest_at_centre", float(lowest == centre), "1",
            "Section 5.2.1, p. 85: 'the actuator in this position [centred] will have its "
            "lowest stiffness'", thesis=1.0,
            note="1 if the measured stiffness is least at the centre position",
        ),
        Metric(
            "fig5_3.end_over_centre.measured", stiffness[end] / stiffness[centre], "1",
            "p. 86: 'the stiffness becomes very high as the equilibrium position approaches "
            "the limits of piston travel'",
            note=f"at {positions[end] / params.half_stroke:+.2f} half stroke; eq. 5.3 gives "
            f"{at_points[end] / at_points[centre]:.3f}",
        ),
        _stiffness_metric(
            "fig5_3.eq5_3_at_stop", at_stop, "eq. 5.3 at the end stop (11 % of V* left)",
            note=f"{at_stop / at_points[centre]:.2f} x the centred value",
        ),
        Metric(
            "fig5_3.measured_over_eq5_3.largest_deviation",
            float(np.max(np.abs(stiffness / at_points - 1.0))), "1",
            "Fig. 5-3: measured against eq. 5.3 over the stroke",
            note="max |measured/eq. 5.3 - 1| over the positions (compliance about P_i); "
            "largest near the stops, where the stiffer spring relaxes faster through the "
            "leak (tau = A_p^2/(R_al K)) and a period relaxes more of it",
        ),
        Metric(
            "fig5_3.measured_over_linear_model.largest_deviation",
            float(np.max(np.abs(stiffness / expected - 1.0))), "1",
            "eqs. 4.3-4.5 linearized at each position, leakage included",
            note="max |measured/linear-model prediction - 1|: what the amplitude-ratio "
            "method itself gets wrong (the static law's curvature, the creep offset)",
        ),
    ]
