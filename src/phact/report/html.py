"""The report's index.html: one self-contained page (inline CSS) a person reads top to bottom."""

from __future__ import annotations

import datetime as dt
import platform
import re
from collections.abc import Sequence
from dataclasses import dataclass
from html import escape
from pathlib import Path

import phact
from phact.experiments.base import Reproduction
from phact.report.chapter6 import summary_html
from phact.report.metrics import (
    FLAG_THRESHOLD,
    MetricRow,
    format_percent,
    format_value,
    metric_row,
    pretty_unit,
)
from phact.report.status import (
    EXPLAINED,
    MISPRINT,
    STATUSES,
    UNEXPLAINED,
    StatusCounts,
    status_counts,
)

__all__ = [
    "ERRATA_PAGE", "Section", "counts_table", "errata_html", "errata_source", "render_index",
    "write_errata_page",
]

ERRATA_PAGE = "thesis-errata.html"
"""File name, in the report folder, of the copy of docs/thesis-errata.md."""

THESIS = (
    "Modeling and Performance of a Pneumatic/Hydraulic Hybrid Actuator with Tunable "
    "Mechanical Impedance"
)

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 72rem; padding: 1rem 2rem 3rem; color: #222; line-height: 1.45; }
h1 { margin-bottom: 0.2rem; } h2 { border-bottom: 2px solid #ccd; padding-bottom: 0.2rem;
     margin-top: 2.5rem; }
.subtitle { color: #555; margin-top: 0; }
blockquote { margin: 0.5rem 0; padding: 0.4rem 1rem; border-left: 4px solid #99a;
             background: #f4f4f8; font-style: italic; }
.note { background: #fffbea; border: 1px solid #eadf9c; padding: 0.5rem 1rem; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.9rem; }
th, td { border: 1px solid #ccd; padding: 0.25rem 0.5rem; vertical-align: top; }
th { background: #eef; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.flag td { background: #fde8e8; } tr.flag td.diff { font-weight: bold; color: #a00; }
tr.erratum td { background: #fff3dc; } tr.erratum td.diff { color: #a60; }
tr.explained td { background: #eaf3fb; } tr.explained td.diff { color: #246; }
table.counts td.num { min-width: 2.5rem; } table.counts td.zero { color: #bbb; }
table.settings th { background: #f4f4f8; font-weight: normal; }
img { max-width: 100%; border: 1px solid #ddd; }
.small { font-size: 0.85rem; color: #555; }
code { background: #f2f2f2; padding: 0 0.2rem; }
table.summary td.better { background: #e8f6e8; } table.summary td.worse { background: #fbeaea; }
"""


@dataclass(frozen=True)
class Section:
    """One reproduction in the report and the file name of its figure (None: no figure)."""

    reproduction: Reproduction
    figure: str | None = None


def errata_source() -> Path | None:
    """The thesis errata, docs/thesis-errata.md, as the package ships it
    (``phact/report/thesis-errata.md``: in a checkout a link to the docs' page, in a wheel a
    copy of it); None if it is missing."""
    candidate = Path(__file__).resolve().with_name("thesis-errata.md")
    if not candidate.is_file():
        return None
    # A checkout made without symbolic links holds the link's target as text instead.
    text = candidate.read_text(encoding="utf-8", errors="replace").strip()
    if text.endswith(".md") and "\n" not in text and len(text) < 200:
        linked = (candidate.parent / text).resolve()
        return linked if linked.is_file() else None
    return candidate


_ERRATA_CSS = (
    "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:0 auto;"
    "max-width:90rem;padding:1rem 2rem 3rem;color:#222;line-height:1.45;}"
    "table{border-collapse:collapse;margin:0.8rem 0;font-size:0.9rem;}"
    "th,td{border:1px solid #ccd;padding:0.25rem 0.5rem;vertical-align:top;}"
    "th{background:#eef;text-align:left;} code{background:#f2f2f2;padding:0 0.2rem;}"
    "tr:target td{background:#ffe58a;}"
)


def errata_html(markdown_text: str) -> str:
    """The errata page's markdown as an HTML page: tables rendered as tables, and each item's
    row anchored ``item-N`` so that a metric's note can link to it."""
    import markdown

    body = markdown.markdown(markdown_text, extensions=["tables"], output_format="html")
    # A table row whose first cell is an item number becomes that item's anchor.
    body = re.sub(r"<tr>(\s*)<td>(\d+)</td>", r'<tr id="item-\2">\1<td>\2</td>', body)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>Thesis errata</title><style>{_ERRATA_CSS}</style></head><body>\n"
        f"{body}\n</body></html>\n"
    )


def write_errata_page(out_dir: Path) -> str | None:
    """Write the errata (docs/thesis-errata.md) into ``out_dir`` as HTML, its tables rendered
    and its items anchored ``item-N``; return its file name, or None if phact was installed
    without it."""
    source = errata_source()
    if source is None:
        return None
    page = errata_html(source.read_text(encoding="utf-8"))
    (Path(out_dir) / ERRATA_PAGE).write_text(page, encoding="utf-8")
    return ERRATA_PAGE


def _errata_link(errata_href: str | None, item: int | None = None, text: str = "") -> str:
    label = text or ("docs/thesis-errata.md" + (f" item {item}" if item else ""))
    if errata_href is None:
        return f"<code>{escape(label)}</code>"
    anchor = f"#item-{item}" if item else ""
    return f'<a href="{escape(errata_href)}{anchor}">{escape(label)}</a>'


def _status_cell(row: MetricRow, errata_href: str | None) -> str:
    """The status, with what explains a departure: the errata item or the doc."""
    status = row.status
    if status == MISPRINT and row.erratum is not None:
        link = _errata_link(errata_href, row.erratum, f"errata item {row.erratum}")
        return f'<td>⚠ misprint<br><span class="small">{link}</span></td>'
    if status == EXPLAINED:
        doc = escape(row.metric.explained_by)
        return f'<td>explained<br><span class="small"><code>{doc}</code></span></td>'
    if status == UNEXPLAINED:
        return "<td>⚠ unexplained</td>"
    return f"<td>{escape(status)}</td>"


_ROW_CLASS = {MISPRINT: ' class="erratum"', EXPLAINED: ' class="explained"',
              UNEXPLAINED: ' class="flag"'}


def _thesis_unit_cell(value: float | None, unit: str) -> str:
    if not unit or value is None:
        return f'<td class="num">{"—" if unit else ""}</td>'
    return f'<td class="num">{escape(format_value(value))} {escape(pretty_unit(unit))}</td>'


def _expected_cells(row: MetricRow) -> list[str]:
    m = row.metric
    if m.expected is None:
        return ['<td class="num">—</td>', '<td class="num">—</td>']
    formula = f'<br><span class="small">{escape(m.expected_formula)}</span>'
    return [
        f'<td class="num">{escape(format_value(m.expected))}{formula}</td>',
        f'<td class="num">{escape(format_percent(m.expected_difference))}</td>',
    ]


def _metric_tr(row: MetricRow, errata_href: str | None) -> str:
    m = row.metric
    note = f'<br><span class="small">{escape(m.note)}</span>' if m.note else ""
    cells = [
        f"<td><code>{escape(m.name)}</code>{note}</td>",
        f'<td class="num">{escape(format_value(m.thesis))}</td>',
        f'<td class="num">{escape(format_value(m.ours))}</td>',
        f"<td>{escape(pretty_unit(m.unit))}</td>",
        _thesis_unit_cell(row.thesis_unit_thesis, row.thesis_unit),
        _thesis_unit_cell(row.thesis_unit_ours, row.thesis_unit),
        f'<td class="num diff">{escape(format_percent(row.relative_difference))}</td>',
        _status_cell(row, errata_href),
        *_expected_cells(row),
        f"<td>{escape(m.source)}</td>",
    ]
    return f"<tr{_ROW_CLASS.get(row.status, '')}>" + "".join(cells) + "</tr>"


def _metrics_table(rep: Reproduction, errata_href: str | None) -> str:
    if not rep.metrics:
        return "<p>No metrics.</p>"
    head = (
        "<tr><th>metric</th><th>thesis</th><th>ours</th><th>unit (SI)</th>"
        "<th>thesis (lbf-ft-slug)</th><th>ours (lbf-ft-slug)</th>"
        "<th>relative difference (%)</th><th>status</th>"
        "<th>expected (phact's, not the thesis's)</th><th>ours vs expected (%)</th>"
        "<th>source</th></tr>"
    )
    rows = "\n".join(_metric_tr(metric_row(m), errata_href) for m in rep.metrics)
    return f'<table class="metrics">\n{head}\n{rows}\n</table>'


def _settings_table(settings: dict[str, str]) -> str:
    if not settings:
        return ""
    rows = "".join(
        f"<tr><th>{escape(k)}</th><td>{escape(v)}</td></tr>" for k, v in settings.items()
    )
    return f'<h3>Settings</h3>\n<table class="settings">{rows}</table>'


def _figure_html(section: Section) -> str:
    if section.figure is None:
        return ""
    rep = section.reproduction
    alt = escape(f"phact's reproduction of {rep.thesis_caption}")
    return (
        f'<figure><img src="{escape(section.figure)}" alt="{alt}">'
        f"<figcaption class=\"small\">phact's simulation ({escape(section.figure)}). "
        "The thesis's own figure, with its hardware traces, is lost.</figcaption></figure>"
    )


def _section_html(section: Section, errata_href: str | None) -> str:
    rep = section.reproduction
    return "\n".join(
        [
            f'<section id="{escape(rep.key)}">',
            f"<h2>{escape(rep.title)} <span class=\"small\">({escape(rep.key)})</span></h2>",
            f"<blockquote>Thesis caption: {escape(rep.thesis_caption)}</blockquote>",
            f'<p class="note">{escape(rep.note)}</p>',
            _settings_table(rep.settings),
            _figure_html(section),
            "<h3>Comparison with the thesis</h3>",
            _metrics_table(rep, errata_href),
            "</section>",
        ]
    )


def counts_table(counts: StatusCounts) -> str:
    """The first screen's table: the metrics of each status, per chapter, one column group
    per parameter set (a set's metrics say which set they were computed with)."""
    sets = counts.parameter_sets
    top = "".join(f'<th colspan="{len(STATUSES) + 1}">{escape(s)}</th>' for s in sets)
    names = "".join(f"<th>{escape(st)}</th>" for st in STATUSES) + "<th>all</th>"
    head = f"<tr><th rowspan=\"2\">chapter</th>{top}</tr><tr>{names * len(sets)}</tr>"

    def cells(chapter: str | None) -> str:
        out = []
        for parameter_set in sets:
            numbers = [counts.count(parameter_set, chapter, st) for st in STATUSES]
            out += [f'<td class="num{" zero" if n == 0 else ""}">{n}</td>'
                    for n in [*numbers, sum(numbers)]]
        return "".join(out)

    rows = [f"<tr><td>{escape(c)}</td>{cells(c)}</tr>" for c in counts.chapters]
    rows.append(f"<tr><th>all</th>{cells(None)}</tr>")
    return f'<table class="counts">{head}{"".join(rows)}</table>'


def _summary(sections: Sequence[Section]) -> str:
    metrics = [m for s in sections for m in s.reproduction.metrics]
    return (
        f"<h2>Status of every number</h2><p>{len(sections)} reproductions, {len(metrics)} "
        f"metrics. A metric set against a number the thesis prints <b>agrees</b> within "
        f"{FLAG_THRESHOLD:.0%}, or departs as a known <b>misprint</b> of the thesis (the "
        "errata item it cites), as <b>explained</b> (the doc that shows why), or "
        "<b>unexplained</b>. A metric without a thesis number is a measurement the lost "
        "figures held, or a comparison with phact's own <i>expected</i> value (a commanded "
        "or derived number, never counted as agreement with the thesis).</p>"
        f"{counts_table(status_counts(metrics))}"
    )


def _intro(errata_href: str | None) -> str:
    return f"""
<p><b>phact</b> is a Python toolkit that models, simulates and designs the impedance control
of pneumatic/hydraulic hybrid actuators. It reproduces the 1983 MIT S.M. thesis
<i>{escape(THESIS)}</i> (Department of Mechanical Engineering, supervisor Neville Hogan):
its fifth-order non-linear model, its parameter tables, and its experiments.</p>
<p>Each section below is one of the thesis's tables or figures. The thesis's figures are lost
(only their captions survive), so each figure section shows phact's simulation and compares
the numbers and trends the thesis's <i>text</i> states. Values are SI; where a metric is
dimensional the thesis's lbf-ft-slug values stand beside it. The relative difference is
(ours &minus; thesis)/|thesis|; rows beyond {FLAG_THRESHOLD:.0%} are flagged, and those
explained by a misprint in the thesis link to {_errata_link(errata_href)}. The
<i>thesis</i> column holds only numbers the thesis prints (or a statement it makes, as 1 for
"holds"); a number phact commands or derives stands in the <i>expected</i> column with its
formula and is compared apart. An em dash means there is no such number. Every metric, with
its status, is also in <a href="metrics.json">metrics.json</a>.</p>
"""


def _contents(sections: Sequence[Section]) -> str:
    items = "".join(
        f'<li><a href="#{escape(s.reproduction.key)}">{escape(s.reproduction.thesis_caption)}'
        "</a></li>"
        for s in sections
    )
    return f"<h2>Contents</h2><ol>{items}</ol>"


def _footer() -> str:
    stamp = dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    return (
        f'<hr><p class="small">Generated by <code>phact reproduce</code> (phact '
        f"{escape(phact.__version__)}, Python {escape(platform.python_version())}) on "
        f"{escape(stamp)}.</p>"
    )


def render_index(sections: Sequence[Section], errata_href: str | None = None) -> str:
    """The whole index.html for ``sections``; ``errata_href`` links the errata (None: text)."""
    body = "\n".join(_section_html(s, errata_href) for s in sections)
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>phact: reproduction of the 1983 MIT hybrid-actuator thesis</title>
<style>{_CSS}</style>
</head>
<body>
<h1>phact: reproduction of the 1983 MIT hybrid-actuator thesis</h1>
<p class="subtitle">{escape(THESIS)} (MIT, 1983)</p>
{_summary(sections)}
{summary_html(m for s in sections for m in s.reproduction.metrics)}
{_intro(errata_href)}
{_contents(sections)}
{body}
{_footer()}
</body>
</html>
"""
