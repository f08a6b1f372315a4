"""Chapter 6's summary table: each recommendation, what the thesis expected, what it bought.

Built from the metrics alone: every recommendation of
``phact.experiments.chapter6.RECOMMENDATIONS`` whose metrics ``ch6.<key>.<figure>`` are in the
report gets a row per parameter set, each figure of merit (``merit.FIGURES``) its change
against ``ch6.baseline.<figure>`` of the same set, and a verdict; an item merged later appears
without a change here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from html import escape

from phact.experiments.base import Metric
from phact.experiments.chapter6 import RECOMMENDATIONS, Recommendation
from phact.experiments.chapter6.merit import FIGURES, ITEM_FIGURES, RIG_SET, parse_metric_name
from phact.parameters import THESIS_SET

__all__ = ["CHANGE_THRESHOLD", "SUMMARY_FIGURES", "SummaryRow", "summary_html", "summary_rows"]

SUMMARY_FIGURES = FIGURES + ITEM_FIGURES
"""The summary's columns: the shared figures of merit, then those only some items measure."""

CHANGE_THRESHOLD = 0.05
"""A figure moved when it changed by more than this fraction of the baseline (5 %): below it,
the change is within what the figures' own grids and bisections resolve."""

BETTER, WORSE, MIXED, UNCHANGED = "better", "worse", "mixed", "no change"


@dataclass(frozen=True)
class SummaryRow:
    """One recommendation on one set: per figure (name -> (ours, baseline), SI), and the
    verdict (better, worse, mixed, no change)."""

    recommendation: Recommendation
    parameter_set: str
    figures: dict[str, tuple[float, float]]
    band: dict[str, float] | None = None
    """Figure -> how far the unchanged actuator's figure moves over the rig's line band
    (``rig.line_band.<figure>.high - low``), for the rig's rows; None where not measured."""
    zero_reasons: dict[str, str] | None = None
    """Figure -> why it came out 0 (its metric's note), shown in its cell."""

    @property
    def survives_line(self) -> str:
        """Whether the verdict outlasts the line's uncertainty: "yes" where every figure that
        moved changed by more than its band, "no" where one did not, "" where nothing moved
        or no band was measured (the thesis's model has no line)."""
        moved = [f for f in self.figures if self.direction(f) != 0]
        if not self.band or not moved:
            return ""
        spread = [self.band.get(f) for f in moved]
        if any(width is None or not math.isfinite(width) for width in spread):
            return ""
        changes = [abs(self.figures[f][0] - self.figures[f][1]) for f in moved]
        return "yes" if all(c > w for c, w in zip(changes, spread, strict=True)) else "no"

    def change(self, figure: str) -> float | None:
        """(ours - baseline)/|baseline| of ``figure``; inf for a figure that appeared from a
        zero baseline; None where the row does not have it."""
        if figure not in self.figures:
            return None
        ours, base = self.figures[figure]
        if not (math.isfinite(ours) and math.isfinite(base)):
            return None
        if base == 0.0:
            return 0.0 if ours == 0.0 else math.copysign(math.inf, ours)
        return (ours - base) / abs(base)

    def direction(self, figure: str) -> int:
        """+1 improved, -1 worsened (or past the figure's floor), 0 unchanged (within
        ``CHANGE_THRESHOLD``) or unknown."""
        change = self.change(figure)
        if change is None or abs(change) <= CHANGE_THRESHOLD:
            return 0
        known = next(f for f in SUMMARY_FIGURES if f.name == figure)
        if known.floor is not None and self.figures[figure][0] < known.floor:
            return -1  # past the floor: a negative damping is an active port, not a low one
        return 1 if change * known.better > 0 else -1

    @property
    def verdict(self) -> str:
        """better (every figure that moved improved), worse, mixed, or no change."""
        moves = {self.direction(f) for f in self.figures} - {0}
        if not moves:
            return UNCHANGED
        if moves == {1}:
            return BETTER
        return WORSE if moves == {-1} else MIXED


def _set_of(metric: Metric) -> str:
    return metric.parameter_set or THESIS_SET


def summary_rows(metrics: Iterable[Metric],
                 recommendations: Sequence[Recommendation] = RECOMMENDATIONS
                 ) -> list[SummaryRow]:
    """The rows: each recommendation with metrics, per set (the thesis's model first).

    A shared figure is set against ``ch6.baseline``; an item's own figure (``ITEM_FIGURES``)
    against the item's run of the unchanged actuator, its metric's ``expected``."""
    names = {f.name for f in SUMMARY_FIGURES}
    own = {f.name for f in ITEM_FIGURES}
    values: dict[tuple[str, str, str], float] = {}
    unchanged_runs: dict[tuple[str, str, str], float] = {}  # an item's own, for ITEM_FIGURES
    notes: dict[tuple[str, str, str], str] = {}
    metrics = list(metrics)
    band = _line_band(metrics)
    for metric in metrics:
        parsed = parse_metric_name(metric.name)
        if parsed is None or parsed.figure not in names:
            continue
        key = (parsed.item, _set_of(metric), parsed.figure)
        values[key] = metric.ours
        notes[key] = metric.note
        if parsed.figure in own and metric.expected is not None:
            unchanged_runs[key] = metric.expected
    rows = []
    for rec in recommendations:
        for set_name in (THESIS_SET, RIG_SET):
            figures = {}
            for f in SUMMARY_FIGURES:
                key = (rec.key, set_name, f.name)
                base = (unchanged_runs.get(key) if f.name in own
                        else values.get(("baseline", set_name, f.name)))
                if key in values and base is not None:
                    figures[f.name] = (values[key], base)
            if figures:
                zeros = {f: notes.get((rec.key, set_name, f), "") for f, (ours, _) in
                         figures.items() if ours == 0.0}
                rows.append(SummaryRow(rec, set_name, figures,
                                       band if set_name == RIG_SET and band else None,
                                       zeros or None))
    return rows


def _line_band(metrics: list[Metric]) -> dict[str, float]:
    """Figure -> the width of its band over the rig's line corners (``rig_line_band``)."""
    ends: dict[str, dict[str, float]] = {}
    for metric in metrics:
        parts = metric.name.split(".")
        if metric.name.startswith("rig.line_band.") and parts[-1] in ("low", "high"):
            ends.setdefault(parts[2], {})[parts[-1]] = metric.ours
    return {figure: e["high"] - e["low"] for figure, e in ends.items()
            if {"low", "high"} <= set(e)}


def _cell(row: SummaryRow, figure: str) -> str:
    change = row.change(figure)
    if change is None:
        return "<td>&mdash;</td>"
    mark = {1: "better", -1: "worse", 0: ""}[row.direction(figure)]
    text = "new" if math.isinf(change) else f"{change:+.0%}"
    why = (row.zero_reasons or {}).get(figure)
    if why is not None:
        # A figure of merit of 0 (no stable stiffness at all, say) says why in words.
        return (f'<td class="{mark}">{escape(text)}<br><span class="small">0: '
                f"{escape(why or 'the item measured none')}</span></td>")
    return f'<td class="{mark}">{escape(text)}</td>'


def summary_html(metrics: Iterable[Metric]) -> str:
    """The report's chapter 6 table (an empty string when no recommendation has metrics)."""
    rows = summary_rows(list(metrics))
    if not rows:
        return ""
    used = [f for f in SUMMARY_FIGURES if any(f.name in r.figures for r in rows)]
    head = ("<tr><th>recommendation</th><th>the thesis expects</th><th>set</th>"
            + "".join(f"<th>{escape(f.title)}</th>" for f in used)
            + "<th>verdict</th><th>survives the line's band</th></tr>")
    body = []
    for row in rows:
        rec = row.recommendation
        body.append(
            f"<tr><td>{escape(rec.title)} (Sec. {escape(rec.section)})</td>"
            f"<td class=\"small\">{escape(rec.thesis_expects)}</td>"
            f"<td>{escape(row.parameter_set)}</td>"
            + "".join(_cell(row, f.name) for f in used)
            + f"<td><b>{escape(row.verdict)}</b></td>"
            f"<td>{escape(row.survives_line or '—')}</td></tr>")
    return (
        "<h2>Chapter 6: what each recommendation buys</h2><p>Each of the thesis's design "
        "recommendations built and measured on the same figures of merit as the unchanged "
        "actuator (<code>ch6.baseline.*</code>, docs/chapter6.md): the change against it on "
        f"the same set, better or worse by more than {CHANGE_THRESHOLD:.0%} marked; the "
        "verdict is <i>better</i> when every figure that moved improved. On the rig set, "
        "whose lines the thesis does not give, a verdict <i>survives the line's band</i> "
        "where every figure that moved changed by more than the unchanged actuator's figure "
        "moves over 0.3-3 m and 3-6 mm of line (<code>rig.line_band.*</code>).</p>"
        f'<table class="summary">{head}{"".join(body)}</table>'
    )
