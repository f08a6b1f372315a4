"""The report's first screen: per parameter set, what was reproduced and what was not.

One card per set, built from the metrics and observations the reproductions carry: the
stiffness and damping Table 5-I's map reached on that set and what bounds it, the rows with a
thesis number counted by status (agreements without the ``input`` rows, which echo a
parameter back and agree by construction) and by origin, and the scoreboard of the
hardware's observations. Beside the cards stands the agreement figure
(``phact.report.agreement``).
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from html import escape

from phact.experiments.base import ORIGINS, Metric, Observation
from phact.report.metrics import format_value, metric_row
from phact.report.metrics_table import status_class
from phact.report.scoreboard import observation_anchor, observation_label, verdict_line
from phact.report.status import AGREES, EXPLAINED, MISPRINT, NO_THESIS_NUMBER, UNEXPLAINED
from phact.units import convert

__all__ = [
    "NO_ORIGIN",
    "SetSummary",
    "set_anchor",
    "set_card",
    "set_summaries",
]

NO_ORIGIN = "not given"
"""The origin counted for a thesis-number row whose metric names none."""

_PREFIX = re.compile(r"^[a-z]+\.(?=impedance\.)")  # "rig.impedance.x" -> "impedance.x"


def set_anchor(parameter_set: str, prefix: str = "set") -> str:
    """A parameter set's anchor on the page ("thesis1983 with ..." -> "set-thesis1983-with-...")."""
    return f"{prefix}-" + re.sub(r"[^A-Za-z0-9_]+", "-", parameter_set).strip("-")


@dataclass
class SetSummary:
    """What one parameter set's card says."""

    parameter_set: str
    statuses: Counter = field(default_factory=Counter)
    """Status -> rows with a thesis number (``agrees`` here without the inputs)."""
    agreeing_inputs: int = 0
    """Rows of origin ``input`` that agree: shown apart, never counted as agreement."""
    origins: Counter = field(default_factory=Counter)
    """Origin (or ``NO_ORIGIN``) -> rows with a thesis number."""
    without_thesis: int = 0
    """Rows without a thesis number."""
    impedance: dict[str, tuple[Metric, str]] = field(default_factory=dict)
    """Table 5-I's range metrics of this set by their name without a set prefix, with the
    anchor of their row."""
    verdicts: Counter = field(default_factory=Counter)
    """Verdict -> observations of the hardware."""
    not_reproduced: list[Observation] = field(default_factory=list)
    """The observations this set does not reproduce, in order."""

    @property
    def compared(self) -> int:
        """Rows with a thesis number (inputs included)."""
        return sum(self.statuses.values()) + self.agreeing_inputs


def set_summaries(rows: Sequence[tuple[Metric, str]],
                  observations: Sequence[Observation]) -> list[SetSummary]:
    """A summary per parameter set from every metric (with its row's anchor) and every
    observation; sets in order of appearance, metrics' sets first."""
    summaries: dict[str, SetSummary] = {}

    def of(parameter_set: str) -> SetSummary:
        return summaries.setdefault(parameter_set, SetSummary(parameter_set))

    for metric, anchor in rows:
        summary = of(metric.parameter_set)
        status = metric_row(metric).status
        plain = _PREFIX.sub("", metric.name)
        if plain.startswith("impedance."):
            summary.impedance[plain] = (metric, anchor)
        if status == NO_THESIS_NUMBER:
            summary.without_thesis += 1
            continue
        summary.origins[metric.origin or NO_ORIGIN] += 1
        if status == AGREES and metric.origin == "input":
            summary.agreeing_inputs += 1
        else:
            summary.statuses[status] += 1
    for observation in observations:
        summary = of(observation.parameter_set)
        summary.verdicts[observation.verdict] += 1
        if observation.verdict == "not reproduced":
            summary.not_reproduced.append(observation)
    return list(summaries.values())


def _number(value: float) -> str:
    """Three figures, thousands written out: 2,530 rather than 2.53e+03."""
    return f"{value:,.0f}" if abs(value) >= 1000 else format_value(value, 3)


def _lbf(metric: Metric) -> str:
    """A stiffness or damping metric in the thesis's unit, as the thesis prints them."""
    unit = {"N/m": "lbf/ft", "N*s/m": "lbf*s/ft"}.get(metric.unit)
    if unit is None:
        return f"{_number(metric.ours)} {metric.unit}"
    return f"{_number(convert(metric.ours, metric.unit, unit))} {unit.replace('*', ' ')}"


def _linked(entry: tuple[Metric, str] | None) -> str | None:
    if entry is None:
        return None
    metric, anchor = entry
    if not math.isfinite(metric.ours):  # no settled test
        return None
    return f'<a href="#{escape(anchor)}">{escape(_lbf(metric))}</a>'


_BOUND = re.compile(r"a lower bound that ours (passes|misses)")


def _thesis_bound(entry: tuple[Metric, str] | None) -> str:
    """What the thesis says of the stiff end ("more than 2,050") and whether ours passes it."""
    if entry is None or entry[0].thesis is None or entry[0].unit != "N/m":
        return ""
    metric = entry[0]
    said = f"thesis: more than {_number(convert(metric.thesis, 'N/m', 'lbf/ft'))}"
    passed = _BOUND.search(metric.note)
    return f"{said}, {passed.group(1)}; " if passed else f"{said}; "


def _impedance_line(summary: SetSummary) -> str:
    """"Table 5-I: K a to b lbf/ft ...; B down to c lbf s/ft ..." from Table 5-I's metrics
    of the set, each number linked to its row, or "" where the set has no map."""
    imp = summary.impedance
    low = _linked(imp.get("impedance.min_stiffness"))
    high = _linked(imp.get("impedance.max_stable_stiffness"))
    with_kv = _linked(imp.get("impedance.max_stable_stiffness_with_velocity_feedback"))
    damping = _linked(imp.get("impedance.min_damping"))
    natural = _linked(imp.get("impedance.natural.centred_stiffness"))
    if not any((low, high, with_kv, damping)):
        return ""
    parts = []
    if high:
        bound = _thesis_bound(imp.get("impedance.max_stable_stiffness"))
        parts.append(f"K {low or '?'} to {high} without velocity feedback ({bound}bounded by "
                     "the force gain stability allows and the piston leakage)")
    if with_kv:
        at_edge = "grid's largest K_x" in imp["impedance.max_stable_stiffness_with_velocity_"
                                              "feedback"][0].note
        parts.append(f"{with_kv} with it" + (" (the map's largest K_x: a lower bound)"
                                            if at_edge else ""))
    if damping:
        parts.append(f"B down to {damping} (bounded by the natural damping and the force "
                     "gain)")
    if natural:
        parts.append(f"open-loop air spring {natural}")
    return "<p><b>Table 5-I reached</b>: " + "; ".join(parts) + ".</p>"


def _badge(count: int, label: str, css: str) -> str:
    return f'<span class="badge {css}"><b>{count}</b> {escape(label)}</span>'


def _status_line(summary: SetSummary) -> str:
    if not summary.compared:
        return (f"<p>No row of this set has a thesis number ({summary.without_thesis} rows "
                "of phact's own measurements).</p>")
    agrees = summary.statuses[AGREES]
    badges = [_badge(agrees, "agree", "st-agrees")]
    badges += [_badge(summary.statuses[s], s, f"st-{status_class(s)}")
               for s in (MISPRINT, EXPLAINED, UNEXPLAINED)]
    inputs = (f" · {_badge(summary.agreeing_inputs, 'inputs echoed back, not counted', 'st-input')}"
              if summary.agreeing_inputs else "")
    return (f"<p><b>{summary.compared}</b> rows with a thesis number: {' · '.join(badges)}"
            f"{inputs}; {summary.without_thesis} without one.</p>")


def _origin_line(summary: SetSummary) -> str:
    if not summary.compared:
        return ""
    known = [o for o in ORIGINS if summary.origins[o]]
    parts = [f"{summary.origins[o]} {escape(o)}" for o in known]
    missing = summary.origins[NO_ORIGIN]
    if missing:
        parts.append(f"{missing} {NO_ORIGIN}")
    return f'<p class="what">By origin: {" · ".join(parts)}.</p>'


FAILED_SHOWN = 5
"""How many of a set's observations not reproduced its card names (the rest are counted)."""


def _failed_line(summary: SetSummary) -> str:
    """"Not reproduced: 4.4.2 coasts at ten psig, ..." linked to each, or ""."""
    failed = summary.not_reproduced
    if not failed:
        return ""
    names = [f'<a href="#{escape(observation_anchor(o))}">{escape(observation_label(o))}</a>'
             for o in failed[:FAILED_SHOWN]]
    more = f" and {len(failed) - FAILED_SHOWN} more" if len(failed) > FAILED_SHOWN else ""
    return f'<p class="what">Not reproduced: {", ".join(names)}{more}.</p>'


def set_card(summary: SetSummary) -> str:
    """One set's card on the first screen."""
    board = set_anchor(summary.parameter_set, "scoreboard")
    counts = summary.verdicts if summary.verdicts else None
    return (
        f'<article class="set" id="{escape(set_anchor(summary.parameter_set))}">'
        f"<h2>{escape(summary.parameter_set)}</h2>"
        f"{_impedance_line(summary)}{_status_line(summary)}{_origin_line(summary)}"
        f"<p><b>The hardware's observations</b>: {verdict_line(counts, board)}</p>"
        f"{_failed_line(summary)}</article>"
    )
