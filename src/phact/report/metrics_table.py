"""A section's metrics as six fixed columns, each row's notes, formulas and sources folded under it.

Each metric is a ``<details>`` whose summary is one row of the table (name, thesis, ours,
unit, difference, status) and whose body holds the rest: the note (drive conditions, the
reason for a departure), the lbf-ft-slug values, phact's expected value and its formula, the
origin, the errata item or doc that explains the status, and the source. Rows with a thesis
number come first; those without one are folded together under a count. The columns never
grow with the notes, so the table fits the page at any width.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from html import escape

from phact.experiments.base import Metric
from phact.report.metrics import (
    MetricRow,
    format_percent,
    format_value,
    metric_row,
    pretty_unit,
)
from phact.report.status import EXPLAINED, MISPRINT, NO_THESIS_NUMBER, UNEXPLAINED

__all__ = ["RowIds", "metrics_table", "status_class"]

_UNSAFE = re.compile(r"[^A-Za-z0-9_.+-]")


def status_class(status: str) -> str:
    """A status as a CSS class name ("no thesis number" -> "no-thesis-number")."""
    return status.replace(" ", "-")


class RowIds:
    """The page's anchor of each metric row, ``m-<reproduction>-<metric name>``, made unique
    in page order (the agreement figure links its points to them)."""

    def __init__(self) -> None:
        self._taken: set[str] = set()
        self._of: dict[tuple[str, int], str] = {}

    def of(self, reproduction: str, index: int, metric: Metric) -> str:
        """The anchor of the ``index``-th metric of ``reproduction`` (the same on each call)."""
        key = (reproduction, index)
        if key not in self._of:
            base = "m-" + _UNSAFE.sub("_", f"{reproduction}-{metric.name}")
            anchor, n = base, 1
            while anchor in self._taken:
                n += 1
                anchor = f"{base}-{n}"
            self._taken.add(anchor)
            self._of[key] = anchor
        return self._of[key]


def _errata_link(errata_href: str | None, item: int) -> str:
    label = f"errata item {item}"
    if errata_href is None:
        return f"<code>docs/thesis-errata.md item {item}</code>"
    return f'<a href="{escape(errata_href)}#item-{item}">{escape(label)}</a>'


_STATUS_TEXT = {MISPRINT: "⚠ misprint", UNEXPLAINED: "⚠ unexplained"}


def _status_summary(row: MetricRow) -> str:
    text = _STATUS_TEXT.get(row.status, row.status)
    if row.status == MISPRINT and row.erratum is not None:
        text += f" ({row.erratum})"
    return escape(text)


def _status_detail(row: MetricRow, errata_href: str | None) -> str:
    """Why the row has its status: the errata item of a misprint, the doc of a departure."""
    if row.status == MISPRINT and row.erratum is not None:
        return f"misprint of the thesis: {_errata_link(errata_href, row.erratum)}"
    if row.status == EXPLAINED:
        return f"explained in <code>{escape(row.metric.explained_by)}</code>"
    if row.status == UNEXPLAINED:
        return "departs from the thesis, and nothing says why"
    return escape(row.status)


def _in_thesis_units(row: MetricRow) -> str:
    if not row.thesis_unit:
        return ""
    unit = escape(pretty_unit(row.thesis_unit))
    thesis = ("" if row.thesis_unit_thesis is None
              else f"thesis {escape(format_value(row.thesis_unit_thesis))} {unit}; ")
    return f"{thesis}ours {escape(format_value(row.thesis_unit_ours))} {unit}"


def _details(row: MetricRow, errata_href: str | None) -> str:
    m = row.metric
    items: list[tuple[str, str]] = []
    if row.thesis_unit:
        items.append(("lbf-ft-slug", _in_thesis_units(row)))
    if m.expected is not None:
        items.append(("expected (phact's, not the thesis's)",
                      f"{escape(format_value(m.expected))} {escape(pretty_unit(m.unit))}: "
                      f"{escape(m.expected_formula)}"))
        items.append(("ours vs expected", f"{escape(format_percent(m.expected_difference))} %"))
    if m.origin:
        items.append(("origin", escape(m.origin)))
    items.append(("status", _status_detail(row, errata_href)))
    items.append(("source", escape(m.source)))
    items.append(("parameter set", escape(m.parameter_set)))
    note = f"<p>{escape(m.note)}</p>" if m.note else ""
    rows = "".join(f"<dt>{name}</dt><dd>{value}</dd>" for name, value in items)
    return f'<div class="more">{note}<dl>{rows}</dl></div>'


def _row(row: MetricRow, anchor: str, errata_href: str | None) -> str:
    m = row.metric
    diff = format_percent(row.relative_difference)
    cells = (
        f'<span class="c-name"><code>{escape(m.name)}</code></span>'
        f'<span class="c-thesis num">{escape(format_value(m.thesis))}</span>'
        f'<span class="c-ours num">{escape(format_value(m.ours))}</span>'
        f'<span class="c-unit">{escape(pretty_unit(m.unit))}</span>'
        f'<span class="c-diff num">{escape(diff)}</span>'
        f'<span class="c-status st-{status_class(row.status)}">{_status_summary(row)}</span>'
    )
    return (f'<details class="mrow {status_class(row.status)}" id="{escape(anchor)}">'
            f"<summary>{cells}</summary>{_details(row, errata_href)}</details>")


_HEAD = (
    '<div class="mhead"><span class="c-name">metric (click a row for its notes)</span>'
    '<span class="c-thesis num">thesis</span><span class="c-ours num">ours</span>'
    '<span class="c-unit">unit (SI)</span><span class="c-diff num">diff. (%)</span>'
    '<span class="c-status">status</span></div>'
)


def metrics_table(reproduction: str, metrics: Sequence[Metric], ids: RowIds,
                  errata_href: str | None = None) -> str:
    """The metrics of one reproduction: thesis-number rows in view, the others folded under
    a count; each row anchored by ``ids``."""
    if not metrics:
        return "<p>No metrics.</p>"
    rows = [(metric_row(m), ids.of(reproduction, i, m)) for i, m in enumerate(metrics)]
    compared = [_row(r, a, errata_href) for r, a in rows if r.status != NO_THESIS_NUMBER]
    others = [_row(r, a, errata_href) for r, a in rows if r.status == NO_THESIS_NUMBER]
    parts = ['<div class="mt">', _HEAD, *compared]
    if others:
        expected = sum(1 for r, _ in rows
                       if r.status == NO_THESIS_NUMBER and r.metric.expected is not None)
        against = f", {expected} of them against phact's expected value" if expected else ""
        parts.append(
            f'<details class="rest"><summary>{len(others)} row{"s" * (len(others) != 1)} '
            f"without a thesis number{against}</summary>{''.join(others)}</details>")
    parts.append("</div>")
    return "\n".join(parts)

