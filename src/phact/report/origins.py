"""Where each number set against the thesis comes from: input, closed form, run, fit or prediction.

A metric with a thesis number agrees with it for one of five reasons, and only some of them
say anything: a parameter value echoed back (``input``: Table 3-IV's C_d against the set built
from it), arithmetic on the parameters (``closed form``: Table 3-II's K* = A_p^2 P*/V*), a run
of a set that was not fitted to it (``simulation``), a number a set was fitted to (``fit
target``: the rig set's Table 4-I G_o), or a simulated number of a set identified without it
(``prediction``). A metric may say its own ``origin``; the others take it from
:data:`ORIGIN_RULES`, one row per family of metrics with the reason, so that every judgement
stands in one table a reader can check. The report counts agreements by origin and never
counts an ``input`` as one.
"""

from __future__ import annotations

import re

from phact.experiments.base import Metric

__all__ = ["ORIGIN_RULES", "origin_of"]

ORIGIN_RULES: tuple[tuple[str, str, str], ...] = (
    # Table 3-II: the values the set was written from, and the reference variables computed.
    (r"table3_2\.(pressure|temperature|volume|spool_position|current|damper_orifice_area)$",
     "input", "the set's own value, printed in the same table"),
    (r"table3_2\.", "closed form", "a reference variable computed from the set (x* = V*/A_p, "
     "v*, K*, b*, omega_n*, zeta*)"),
    # Table 3-IV: the groups the set was built from; delta_h and r_m are computed.
    (r"table3_4\.(delta_h|r_m)$", "closed form", "computed from dimensional values"),
    (r"table3_4\.", "input", "the set was built from the printed group"),
    (r"fig3_12\.steady_force\.no_leakage_no_friction$", "closed form",
     "(P* - P_atm)/P* by arithmetic, the run only confirms it"),
    (r"fig3_14\.position_gain_ma_per_ft\.", "closed form", "k_x converted to mA/ft"),
    (r"table4_1\.(air_compliance|total_mass|no_damper\.flow_gain_linearized|"
     r"bandwidth_without_payload)$", "closed form", "Table 4-I's quantities computed from "
     "the thesis1983 set or its linear model"),
    (r"fig4_11\.", "closed form", "a property of the linear model's locus"),
    (r"stiffness\.controlled_over_natural$", "closed form",
     "the thesis's 2050 lbf/ft over eq. 5.3"),
    (r"position_stiffness_5_3\.max_force_available$", "closed form", "A_p (P_s - P_atm)"),
    (r"fig6_3\.", "closed form", "the valve chart's constants"),
    # The rig set: what it was fitted to, and what it predicts.
    (r"rig\.(table4_1|sec_4_3|sec_6_2_1|null_3_3_5_2)\.|rig\.fig3_12\.steady_force$",
     "fit target", "phact.experiments.rig_calibration fits the rig set to it"),
    (r"rig\.", "prediction", "a simulated number of the rig set, which was not fitted to it"),
    # Everything else: runs of the thesis's own model, fitted to nothing of phact's.
    (r".", "simulation", "a run or analysis of the thesis1983 model"),
)
"""(pattern of the metric's name, origin, why), the first matching row deciding."""

_COMPILED = tuple((re.compile(pattern), origin) for pattern, origin, _ in ORIGIN_RULES)


def origin_of(metric: Metric) -> str:
    """``metric``'s origin: its own, else the first rule its name matches; "" without a
    thesis number."""
    if metric.thesis is None:
        return metric.origin
    if metric.origin:
        return metric.origin
    for pattern, origin in _COMPILED:
        if pattern.match(metric.name):
            return origin
    return ""
