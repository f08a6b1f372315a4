"""Figs. 5-5 and 6-1: root loci of the impedance controller against the force gain.

The linear model is Table 4-I's damper-removed case (``thesis1983_linear``, ``no_damper``):
the thesis's force-feedback locus (Fig. 4-11) is drawn for it, and sec. 6.2.3.1 says the
actuator-side damper only degrades force control; the a_d = 1.0 case is reported beside it.
The three desired stiffnesses are 300 lbf/ft (named in sec. 5.5.1), 2050 lbf/ft (the highest
stable stiffness of sec. 5.5.2) and 1000 lbf/ft between them; K_v = 0 and b_L = 0 as the
caption of Fig. 5-5 says. Fig. 6-1's caption is pure force control (K_x = 0) with the spool
lag; the three stiffnesses are drawn with the lag as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.linear.impedance import (
    breakaway_gains,
    critical_force_gain,
    force_gain_locus,
    impedance_loop_transfer_function,
    marginal_stiffness,
    routh_critical_force_gain,
    static_stiffness,
)
from phact.analysis.linear.linearize import linearize
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.experiments.poles import RootLocus
from phact.parameters import (
    THESIS_SET,
    LinearParameters,
    load_linear_parameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import dimensionless_force_gain
from phact.units import convert

__all__ = [
    "FORCE_GAINS",
    "STIFFNESSES_LBF_FT",
    "CriticalGainCurve",
    "ImpedanceLoci",
    "force_control_loci_with_spool",
    "impedance_loci",
    "linearized_actuator",
]

LINEAR_SET = "thesis1983_linear"
CASE = "no_damper"
DAMPED_CASE = "damper_1.0"
STIFFNESSES_LBF_FT = (300.0, 1000.0, 2050.0)
"""Desired stiffnesses K_x of the loci, lbf/ft (sec. 5.5.1: 300; sec. 5.5.2: 2050)."""
FORCE_GAINS = np.concatenate([[0.0], np.geomspace(1e-9, 1e-2, 500)])
"""K_aK_F along the loci, A/N (1e-2 A/N = 44 mA/lbf: the dominant poles are then within
1e-4 of eq. 5.13's limit)."""
LIMIT_GAIN = 1.0
"""The force gain [A/N] standing in for K_aK_F -> infinity (4448 mA/lbf, far beyond any
usable gain: the dominant poles are then within 1e-5 of eq. 5.13's limit)."""


@dataclass(frozen=True)
class CriticalGainCurve:
    """Fig. 5-5's side panel: how far the force gain may go at each desired stiffness, and
    how close the static stiffness comes to K_x at each force gain."""

    stiffness: np.ndarray
    """Desired stiffnesses K_x [N/m], from just above the marginal stiffness up."""
    critical_without_spool: np.ndarray
    """Critical K_aK_F [A/N] at each K_x, no spool dynamics (eq. 5.12)."""
    critical_with_spool: np.ndarray
    """Critical K_aK_F [A/N] at each K_x with the 8 ms spool lag."""
    gains: np.ndarray
    """Force gains K_aK_F [A/N] of the static-stiffness inset."""
    static_ratio: np.ndarray
    """(F_ext/x)/K_x [-] at s = 0 at each of ``gains``, phact's linearization (C_1 = R_al)."""
    marginal_stiffness: float
    """M_L A_p^2/(C_air M_T) [N/m]: above it a finite force gain destabilizes the loop."""


@dataclass(frozen=True)
class ImpedanceLoci(FigureData):
    """Figs. 5-5 and 6-1: root loci of the impedance loop against the force gain K_aK_F."""

    loci: dict[str, RootLocus]
    """Each locus (gains in A/N, with its critical gain) by the desired stiffness's label."""
    curve: CriticalGainCurve | None = None
    """Fig. 5-5's critical gain against stiffness; None for Fig. 6-1, which draws loci only."""


def _stiffness(lbf_per_ft: float) -> float:
    return convert(lbf_per_ft, "lbf/ft", "N/m")


def _label(lbf_per_ft: float) -> str:
    return f"{lbf_per_ft:g}"


def _kf(gain: float) -> float:
    """k_f = K_aK_F A_p P*/I* (B.3) with the thesis1983 references."""
    return dimensionless_force_gain(load_parameter_set(THESIS_SET), gain)


def linearized_actuator() -> LinearParameters:
    """phact's own linear model of the thesis1983 rig (damper removed, 0.32 slug payload),
    at rest with 80 % of supply: C_1 = R_al, the piston leakage, where Table 4-I has 0."""
    actuator = load_parameter_set(THESIS_SET).with_overrides(damper_installed=False)
    return linearize(actuator, load_payload(THESIS_SET))


def _dominant(poles: np.ndarray) -> complex:
    """The upper dominant pole: the slowest pole with a positive imaginary part."""
    upper = poles[poles.imag > 0.0]
    return complex(upper[np.argmin(np.abs(upper))])


def _locus(lp: LinearParameters, stiffness: float, spool_dynamics: bool) -> RootLocus:
    loop = impedance_loop_transfer_function(lp, stiffness, 0.0, spool_dynamics)
    return RootLocus(
        FORCE_GAINS, force_gain_locus(lp, stiffness, 0.0, spool_dynamics, FORCE_GAINS),
        loop.zeros(), loop.poles(), critical_force_gain(lp, stiffness, 0.0, spool_dynamics),
    )


def _critical_metrics(key: str, lp: LinearParameters, spool: bool, words: str,
                      source: str, prefix: str = "") -> list[Metric]:
    metrics = []
    order = "with the 8 ms spool lag" if spool else "no spool dynamics"
    for lbf_ft in STIFFNESSES_LBF_FT:
        limit = critical_force_gain(lp, _stiffness(lbf_ft), 0.0, spool)
        if limit.finite:
            note = (f"k_f = {_kf(limit.gain):.3g}; the dominant pair crosses at "
                    f"{limit.frequency:.4g} rad/s ({words}, {order})")
        else:
            note = (f"no force gain destabilizes K_x = {lbf_ft:g} lbf/ft ({words}, {order}): "
                    "the dominant pair nears the imaginary axis from the left")
        metrics.append(_metric(
            f"{key}.{prefix}critical_force_gain.{_label(lbf_ft)}", limit.gain, "A/N",
            "mA/lbf", source, note=note,
        ))
    return metrics


def _limit_metrics(key: str, lp: LinearParameters, spool: bool) -> list[Metric]:
    """The dominant pole at ``LIMIT_GAIN`` against eq. 5.13's +-j sqrt(K_x/M_L)."""
    metrics = []
    for lbf in STIFFNESSES_LBF_FT:
        stiffness = _stiffness(lbf)
        pole = _dominant(force_gain_locus(lp, stiffness, 0.0, spool, [LIMIT_GAIN])[0])
        metrics.append(Metric(
            f"{key}.limit_pole_frequency.{_label(lbf)}", pole.imag, "rad/s",
            "Sec. 5.5.1, p. 94: 'In the limit as K_f -> inf, the dominant poles are purely "
            "imaginary'; eq. 5.13 puts them at +-j sqrt(K_x/M_L)",
            expected=math.sqrt(stiffness / lp.payload_mass),
            expected_formula=f"sqrt(K_x/M_L), eq. 5.13's zeros for the chosen K_x = {lbf:g} "
            "lbf/ft and Table 4-I's M_L (the thesis prints no frequency)",
            note=f"dominant pole at K_aK_F = {LIMIT_GAIN:g} A/N; its real part is "
            f"{pole.real:.2e} 1/s ({pole.real / abs(pole):.1e} of its size), falling as 1/K_F",
        ))
    return metrics


# ----- Fig. 5-5 ---------------------------------------------------------------------------------


def impedance_loci() -> Reproduction:
    """Fig. 5-5: impedance-control root loci against K_aK_F, no spool dynamics, K_v = 0."""
    lp = load_linear_parameters(LINEAR_SET, CASE)
    loci = {f"K_x = {lbf:g} lbf/ft": _locus(lp, _stiffness(lbf), False)
            for lbf in STIFFNESSES_LBF_FT}
    metrics = _critical_metrics(
        "fig5_5", lp, False, "Table 4-I, damper removed",
        "Sec. 5.5.1, p. 94: 'it is not hard to believe that under some conditions these "
        "poles may indeed have positive real parts'",
    )
    metrics += _limit_metrics("fig5_5", lp, False)
    marginal = marginal_stiffness(lp)
    _, crossing = routh_critical_force_gain(lp, _stiffness(STIFFNESSES_LBF_FT[-1]))
    metrics += [
        _metric("fig5_5.marginal_stiffness", marginal, "N/m", "lbf/ft",
                "Routh condition of eq. 5.12's cubic (K_v = b_L = 0)",
                note="M_L A_p^2/(C_air M_T): stiffer set-points are stable only below a "
                "finite force gain; the thesis's 2050 lbf/ft needed a lowered force gain "
                "(sec. 5.5.1: 'more than 2000 lb_f/ft' marginally stable)"),
        Metric("fig5_5.crossing_frequency", crossing, "rad/s",
               "Routh condition of eq. 5.12's cubic (K_v = b_L = 0)",
               note="sqrt(A_p^2/(C_air M_T)), the open-loop pair's frequency: the same for "
               "every stiffness above the marginal one"),
    ]
    metrics += _linearized_metrics()
    return Reproduction(
        "fig5_5", "Impedance control root locus against the force gain",
        "Figure 5-5: Root locus for impedance control with increasing force gain. (No "
        "servovalve dynamics/ K_v = 0.0 lb_f-sec/ft)",
        "Closed-loop poles of eq. 5.12 (Table 4-I, damper removed, b_L = 0, K_v = 0) as "
        "K_aK_F grows from 0 to 44 mA/lbf for three desired stiffnesses. The dominant pair "
        "ends on the zeros +-j sqrt(K_x/M_L) (eq. 5.13), purely imaginary as the thesis says; "
        "it arrives from the left half plane when K_x is below M_L A_p^2/(C_air M_T) = "
        f"{convert(marginal, 'N/m', 'lbf/ft'):.0f} lbf/ft and from the right above it, "
        "crossing the axis at the open-loop frequency sqrt(A_p^2/(C_air M_T)) at a force "
        "gain that falls as K_x grows: so 300 lbf/ft is stable at every force gain while "
        "1000 and 2050 lbf/ft need a force gain below the critical one ('reduce the force "
        "gain', sec. 5.5.1). The third pole runs to minus infinity. Eq. 5.12 as printed is "
        "x(s), not v(s). The static stiffness is K_x G_o K_aK_F/(C_1 + G_o K_aK_F): exactly "
        "K_x with Table 4-I's C_1 = 0, but with phact's own linearization (C_1 = piston "
        "leakage) 1 % short of K_x only above K_aK_F = 99 C_1/G_o.",
        metrics=metrics,
        data=ImpedanceLoci(loci, _stiffness_curve()),
        settings={"linear set": f"{LINEAR_SET}, {CASE}",
                  "stiffnesses": ", ".join(f"{s:g} lbf/ft" for s in STIFFNESSES_LBF_FT),
                  "velocity gain": "K_v = 0", "spool dynamics": "none (eq. 5.12)"},
    )


def _linearized_metrics() -> list[Metric]:
    lp = linearized_actuator()
    gain = 99.0 * lp.leakage / lp.flow_gain
    metrics = [_metric(
        "fig5_5.linearized.force_gain_for_1pct_stiffness", gain, "A/N", "mA/lbf",
        "eq. 5.12 at s = 0: F_ext/x = K_x G_o K_F/(C_1 + G_o K_F)",
        note=f"99 C_1/G_o with phact's linearization ({lp.operating_point}); above it the "
        "static stiffness is within 1 % of K_x",
    )]
    for lbf in STIFFNESSES_LBF_FT[1:]:
        stiffness = _stiffness(lbf)
        limit = critical_force_gain(lp, stiffness, 0.0, spool_dynamics=True)
        metrics.append(Metric(
            f"fig5_5.linearized.static_stiffness_ratio_at_critical.{_label(lbf)}",
            static_stiffness(lp, stiffness, 0.0, limit.gain) / stiffness, "1",
            "eq. 5.12 at s = 0 with phact's linearization (C_1 = R_al), spool included",
            note=f"F_ext/x over K_x at the critical K_aK_F = "
            f"{convert(limit.gain, 'A/N', 'mA/lbf'):.3g} mA/lbf: the leak softens the "
            "stiffest stable port below its set-point",
        ))
    return metrics


def _stiffness_curve() -> CriticalGainCurve:
    """Critical force gain against desired stiffness, with and without the spool lag, and the
    static stiffness ratio against force gain for phact's linearization."""
    lp = load_linear_parameters(LINEAR_SET, CASE)
    marginal = marginal_stiffness(lp)
    stiffnesses = np.linspace(1.02, 12.0, 60) * marginal
    critical = {
        spool: np.array([critical_force_gain(lp, k, 0.0, spool).gain for k in stiffnesses])
        for spool in (False, True)
    }
    linearized = linearized_actuator()
    gains = np.geomspace(1e-8, 1e-2, 200)
    ratio = np.array([static_stiffness(linearized, 1.0, 0.0, g) for g in gains])
    return CriticalGainCurve(stiffnesses, critical[False], critical[True], gains, ratio,
                             marginal)


# ----- Fig. 6-1 ---------------------------------------------------------------------------------


def force_control_loci_with_spool() -> Reproduction:
    """Fig. 6-1: force-control root loci with the 8 ms spool lag, K_x = 0 (the caption's pure
    force control) and the three stiffnesses of Fig. 5-5, K_v = 0."""
    lp = load_linear_parameters(LINEAR_SET, CASE)
    loci = {"K_x = 0 (force control)": _locus(lp, 0.0, True)}
    loci |= {f"K_x = {lbf:g} lbf/ft": _locus(lp, _stiffness(lbf), True)
             for lbf in STIFFNESSES_LBF_FT}
    source = ("Sec. 6.2.1, p. 103: with the spool lag 'two of the less dominant closed-loop "
              "poles move away from the real axis'")
    pure = critical_force_gain(lp, 0.0, 0.0, True)
    metrics = [_metric(
        "fig6_1.critical_force_gain.0", pure.gain, "A/N", "mA/lbf", source,
        note="pure force control (K_x = 0) with the spool lag: no force gain destabilizes it "
        "in the linear model; the fast pair's damping falls as K_aK_F grows"
        if not pure.finite else f"crosses at {pure.frequency:.4g} rad/s",
    )]
    metrics += _critical_metrics("fig6_1", lp, True, "Table 4-I, damper removed", source)
    metrics += _limit_metrics("fig6_1", lp, True)
    metrics += _critical_metrics(
        "fig6_1", load_linear_parameters(LINEAR_SET, DAMPED_CASE), True, "Table 4-I, a_d = 1.0",
        "Sec. 6.2.3.1, p. 109: on the actuator side the damper 'actually degrades "
        "performance when force feedback is used'", prefix=f"{DAMPED_CASE}.",
    )
    for lbf in STIFFNESSES_LBF_FT:
        loop = impedance_loop_transfer_function(lp, _stiffness(lbf), 0.0, True)
        points = breakaway_gains(loop)
        gain, where = points[0] if points else (math.inf, math.nan)
        metrics.append(_metric(
            f"fig6_1.breakaway_force_gain.{_label(lbf)}", gain, "A/N", "mA/lbf", source,
            note=f"where the pole from the origin and the spool pole meet at s = {where:.4g} "
            "1/s and leave the real axis as a pair",
        ))
    centroid = -(1.0 / lp.spool_time_constant + lp.damping / lp.total_mass
                 + lp.leakage / lp.air_compliance) / 2.0
    top = force_gain_locus(lp, 0.0, 0.0, True, [LIMIT_GAIN])[0]
    fast = top[np.argmax(np.abs(top))]
    metrics.append(Metric(
        "fig6_1.asymptote_real_part", centroid, "1/s", source,
        note=f"-(1/T + B_o/M_T + C_1/C_air)/2: the fast pair rises along Re s = {centroid:.4g} "
        f"1/s whatever K_x (at {LIMIT_GAIN:g} A/N it is at {fast.real:.4g} +- "
        f"{abs(fast.imag):.4g}j, damping ratio {-fast.real / abs(fast):.2g}): the high "
        "frequency, lightly damped oscillation the thesis warns of",
    ))
    return Reproduction(
        "fig6_1", "Force control root loci with servovalve dynamics",
        "Figure 6-1: Root locus for force control with servovalve dynamics included.",
        "The loci of Fig. 5-5 with the spool's 8 ms lag (Table 4-I, damper removed, "
        "K_v = 0), and the pure force loop (K_x = 0) the caption names. With K_x > 0 the "
        "spool pole and the pole that ran to minus infinity in Fig. 5-5 meet on the real "
        "axis and rise as a pair along the asymptote Re s = -(1/T + B_o/M_T)/2, ever less "
        "damped: the 'less dominant poles [that] move away from the real axis'. With K_x = 0 "
        "the open-loop pair, which in Fig. 4-11 came down to the real axis, rises along the "
        "same asymptote instead, while the spool pole goes to the origin. The dominant pair "
        "still ends on +-j sqrt(K_x/M_L); the lag lowers each stiffness's critical force "
        "gain by 10-15 % and leaves 300 lbf/ft stable at every gain. With the damper "
        "(a_d = 1.0) the linear model's critical gains rise (they scale with B_o), and the "
        "marginal stiffness M_L A_p^2/(C_air M_T) does not depend on damping at all: the "
        "harm the thesis saw from the actuator-side damper is not in the linear model.",
        metrics=metrics, data=ImpedanceLoci(loci),
        settings={"linear set": f"{LINEAR_SET}, {CASE} (and {DAMPED_CASE} for comparison)",
                  "stiffnesses": "0, " + ", ".join(f"{s:g} lbf/ft" for s in STIFFNESSES_LBF_FT),
                  "spool time constant": f"{lp.spool_time_constant * 1e3:g} ms"},
    )
