"""The report's page: its first screen, the sections folded under it, the contents beside.

index.html is one page (its stylesheet and script inline, the figures beside it as files);
``phact.report.one_file`` writes the same page with the figures and the errata inlined.
"""

from __future__ import annotations

import datetime as dt
import platform
import re
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from html import escape
from importlib import resources
from pathlib import Path

import phact
from phact.experiments.base import Reproduction
from phact.report.agreement import MARKER_WORDS, MARKERS, Agreement, agreement_figure
from phact.report.chapter6 import summary_html
from phact.report.first_screen import SetSummary, set_anchor, set_card, set_summaries
from phact.report.metrics import FLAG_THRESHOLD, metric_row
from phact.report.metrics_table import RowIds, metrics_table, status_class
from phact.report.scoreboard import scoreboard_html
from phact.report.status import NO_THESIS_NUMBER, STATUSES, StatusCounts, status_counts

__all__ = [
    "ERRATA_PAGE", "FigureFile", "Section", "counts_table", "errata_body", "errata_html",
    "errata_source", "render_index", "write_errata_page",
]

ERRATA_PAGE = "thesis-errata.html"
"""File name, in the report folder, of the copy of docs/thesis-errata.md."""

THESIS = (
    "Modeling and Performance of a Pneumatic/Hydraulic Hybrid Actuator with Tunable "
    "Mechanical Impedance"
)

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


def errata_body(markdown_text: str) -> str:
    """The errata's markdown as HTML: tables rendered as tables, and each item's row anchored
    ``item-N`` so that a metric's note can link to it."""
    import markdown

    body = markdown.markdown(markdown_text, extensions=["tables"], output_format="html")
    # A table row whose first cell is an item number becomes that item's anchor.
    return re.sub(r"<tr>(\s*)<td>(\d+)</td>", r'<tr id="item-\2">\1<td>\2</td>', body)


def errata_html(markdown_text: str) -> str:
    """The errata page's markdown as an HTML page of its own (``errata_body``)."""
    body = errata_body(markdown_text)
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


@dataclass(frozen=True)
class FigureFile:
    """How the page shows one figure: its ``src`` (file name or data: URI), its size in
    pixels and its ``density`` (pixels per CSS pixel: 2 for the report's PNGs)."""

    src: str
    width: int
    height: int
    density: float = 1.0

    @property
    def css_size(self) -> tuple[int, int]:
        """Its native size on the page, CSS pixels (96 per figure inch at the report's DPI)."""
        return round(self.width / self.density), round(self.height / self.density)


def _asset(name: str) -> str:
    return (resources.files("phact.report") / name).read_text(encoding="utf-8")


def _text_link(href: str | None, text: str) -> str:
    if href is None:
        return f"<code>{escape(text)}</code>"
    # A data: URI (the one file's metrics.json) is downloaded: browsers do not open one.
    download = f' download="{escape(text)}"' if href.startswith("data:") else ""
    return f'<a href="{escape(href)}"{download}>{escape(text)}</a>'


def _settings_table(settings: dict[str, str]) -> str:
    if not settings:
        return ""
    rows = "".join(
        f"<tr><th>{escape(k)}</th><td>{escape(v)}</td></tr>" for k, v in settings.items()
    )
    return (f'<details class="settings"><summary>Settings ({len(settings)})</summary>'
            f'<div class="wide"><table class="settings">{rows}</table></div></details>')


def _figure_html(section: Section, figure: FigureFile | None) -> str:
    if section.figure is None:
        return ""
    rep = section.reproduction
    alt = escape(f"phact's reproduction of {rep.thesis_caption}")
    if figure is None:  # a figure whose file the writer could not read: shown as it comes
        figure = FigureFile(section.figure, 0, 0)
    width, height = figure.css_size
    size = f' width="{width}" height="{height}"' if width and height else ""
    return (
        f'<figure class="plot"><img src="{escape(figure.src)}"{size} loading="lazy" '
        f'decoding="async" data-density="{figure.density:g}" alt="{alt}">'
        f"<figcaption>phact's simulation ({escape(section.figure)}); click it to see it "
        "whole. The thesis's own figure, with its hardware traces, is lost; where the thesis "
        "prints a number the figure shows, it is drawn and labelled <i>thesis</i>."
        "</figcaption></figure>"
    )


def _tally(metrics: Sequence) -> str:
    """A section's statuses in a few characters: "5 agree · 1 explained · 12 without"."""
    counts = Counter(metric_row(m).status for m in metrics)
    parts = [f'<span class="st-{status_class(s)}">{counts[s]} {escape(s)}</span>'
             for s in STATUSES if counts[s] and s != NO_THESIS_NUMBER]
    if counts[NO_THESIS_NUMBER]:
        parts.append(f'<span class="st-no-thesis-number">{counts[NO_THESIS_NUMBER]} without '
                     "a thesis number</span>")
    return " · ".join(parts)


def _section_html(section: Section, ids: RowIds, errata_href: str | None,
                  figure: FigureFile | None) -> str:
    rep = section.reproduction
    return "\n".join(
        [
            f'<section class="repro" id="{escape(rep.key)}"><details open>',
            f"<summary><h2>{escape(rep.title)}</h2> <span class=\"small\">"
            f"({escape(rep.key)})</span> <span class=\"tally\">{_tally(rep.metrics)}</span>"
            "</summary>",
            f"<blockquote>Thesis caption: {escape(rep.thesis_caption)}</blockquote>",
            f'<p class="note">{escape(rep.note)}</p>',
            _settings_table(rep.settings),
            _figure_html(section, figure),
            "<h3>Comparison with the thesis</h3>",
            metrics_table(rep.key, rep.metrics, ids, errata_href),
            "</details></section>",
        ]
    )


def counts_table(counts: StatusCounts) -> str:
    """The table of the metrics of each status, per chapter, one column group per parameter
    set (a set's metrics say which set they were computed with)."""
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


def _block(anchor: str, title: str, body: str, is_open: bool = False) -> str:
    """A collapsible part of the page below the first screen."""
    return (f'<section id="{anchor}"><details class="block"{" open" * is_open}>'
            f"<summary>{title}</summary>{body}</details></section>")


def _counts_block(metrics: Sequence) -> str:
    return _block(
        "counts", "Status of every number, per chapter",
        f"<p>{len(metrics)} metrics. A metric set against a number the thesis prints "
        f"<b>agrees</b> within {FLAG_THRESHOLD:.0%}, or departs as a known <b>misprint</b> of "
        "the thesis (the errata item it cites), as <b>explained</b> (the doc that shows why), "
        "or <b>unexplained</b>. A metric without a thesis number is a measurement the lost "
        "figures held, or a comparison with phact's own <i>expected</i> value (a commanded "
        "or derived number, never counted as agreement with the thesis). This table counts "
        "every row; the first screen's cards count the inputs apart.</p>"
        f'<div class="wide">{counts_table(status_counts(metrics))}</div>')


def _intro(errata_href: str | None, metrics_href: str) -> str:
    errata = _text_link(None if errata_href is None else errata_href or "#errata",
                        "docs/thesis-errata.md")
    return _block("about", "How to read this report", f"""
<p><b>phact</b> is a Python toolkit that models, simulates and designs the impedance control
of pneumatic/hydraulic hybrid actuators. It reproduces the 1983 MIT S.M. thesis
<i>{escape(THESIS)}</i> (Department of Mechanical Engineering, supervisor Neville Hogan):
its fifth-order non-linear model, its parameter tables, and its experiments.</p>
<p>Each section below is one of the thesis's tables or figures. The thesis's figures are lost
(only their captions survive), so each figure section shows phact's simulation and compares
the numbers and trends the thesis's <i>text</i> states; where a figure shows a quantity the
thesis prints a number for, that number is drawn on it, labelled <i>thesis</i>. Each table
has six columns: the metric, the thesis's number, ours, the SI unit, the relative difference
(ours &minus; thesis)/|thesis| in percent, and the status; a click on a row unfolds its
notes (the drive conditions, the reason for a departure), the values in lbf-ft-slug, phact's
expected value with its formula, the origin of the number, and its source. Rows beyond
{FLAG_THRESHOLD:.0%} are flagged, and those explained by a misprint in the thesis link to
{errata}. The <i>thesis</i> column holds only numbers the thesis prints (or a statement it
makes, as 1 for "holds"); a number phact commands or derives is <i>expected</i> and is
compared apart. Rows without a thesis number are folded under a count in each section. An em
dash means there is no such number. Every metric and every observation of the hardware, with
its status, is also in {_text_link(metrics_href, "metrics.json")}.</p>
""")


def _first_screen(summaries: Sequence[SetSummary], agreement: Agreement) -> str:
    cards = "".join(set_card(s) for s in summaries) or (
        '<p class="plain-empty">This report has no metrics.</p>')
    shapes = ", ".join(f"{MARKER_WORDS[MARKERS[i % len(MARKERS)]]} {escape(s)}"
                       for i, s in enumerate(agreement.sets))
    if agreement.svg:
        figure = (
            f'<figure class="agreement" id="agreement">{agreement.svg}<figcaption>Every row '
            f"with a thesis number ({agreement.drawn} of {agreement.points} drawn: "
            "the others have no finite number of ours or a thesis zero), ours against the "
            "thesis's on log axes, magnitudes; the band is ±10 %. Colour: "
            '<span class="st-agrees">agrees</span>, <span class="st-misprint">misprint</span>, '
            '<span class="st-explained">explained</span>, '
            '<span class="st-unexplained">unexplained</span>; hollow grey: an input echoed '
            f"back (not counted). Shape: {shapes}. A point links to its row. "
            '<button type="button" class="enlarge">enlarge</button></figcaption></figure>')
    else:
        figure = ('<figure class="agreement" id="agreement"><p class="plain-empty">No row '
                  "of this report has a thesis number to draw.</p></figure>")
    return (f'<section id="first-screen" class="first"><div class="sets">{cards}</div>'
            f"{figure}</section>")


def _short_caption(rep: Reproduction) -> str:
    return rep.thesis_caption.split(":")[0]


def _contents(sections: Sequence[Section], one_file_href: str | None) -> str:
    items = "".join(
        f'<li><a href="#{escape(s.reproduction.key)}">{escape(_short_caption(s.reproduction))}'
        f"</a> <span class=\"small\">{escape(s.reproduction.title)}</span></li>"
        for s in sections
    )
    one_file = (f'<p><a href="{escape(one_file_href)}">the report as one file</a></p>'
                if one_file_href else "")
    return (
        '<nav id="contents" aria-label="contents"><p class="group">Contents</p><ol>'
        '<li><a href="#top">First screen</a></li>'
        '<li><a href="#scoreboard">The hardware\'s observations</a></li>'
        '<li><a href="#counts">Status per chapter</a></li>'
        '<li><a href="#chapter6-summary">Chapter 6 summary</a></li>'
        '<li><a href="#about">How to read this report</a></li></ol>'
        f'<p class="group">The thesis\'s tables and figures</p><ol>{items}</ol>'
        '<p class="tools"><button type="button" data-fold="close">fold all</button>'
        f'<button type="button" data-fold="open">unfold all</button></p>{one_file}</nav>'
    )


def _footer() -> str:
    stamp = dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")
    return (
        f'<hr><p class="small">Generated by <code>phact reproduce</code> (phact '
        f"{escape(phact.__version__)}, Python {escape(platform.python_version())}) on "
        f"{escape(stamp)}.</p>"
    )


def _chapter6_block(metrics: Sequence) -> str:
    table = summary_html(metrics)
    body = (f'<div class="wide">{table}</div>' if table else
            '<p class="plain-empty">No chapter 6 recommendation is in this report.</p>')
    return _block("chapter6-summary", "Chapter 6: what each recommendation buys", body)


def render_index(
    sections: Sequence[Section],
    errata_href: str | None = None,
    *,
    figures: Mapping[str, FigureFile] | None = None,
    metrics_href: str = "metrics.json",
    one_file_href: str | None = None,
    appendix: str = "",
    agreement: Agreement | None = None,
) -> str:
    """The whole page for ``sections``.

    ``errata_href`` links the errata ("" for the page's own ``#item-N`` anchors, None for
    plain text); ``figures`` says how to show each section's figure file (by its name);
    ``one_file_href`` links the one-file copy; ``appendix`` goes before the footer (the
    one-file copy's errata); ``agreement`` is ``agreement_figure`` of the sections'
    reproductions where the caller has it already (it is drawn otherwise).
    """
    figures = figures or {}
    ids = RowIds()
    metrics = [m for s in sections for m in s.reproduction.metrics]
    observations = [o for s in sections for o in s.reproduction.observations]
    rows = [(m, ids.of(s.reproduction.key, i, m))
            for s in sections for i, m in enumerate(s.reproduction.metrics)]
    summaries = set_summaries(rows, observations)
    sets = [s.parameter_set for s in summaries]
    if agreement is None:
        agreement = agreement_figure([s.reproduction for s in sections])
    board = scoreboard_html(observations, sets,
                            {s: set_anchor(s, "scoreboard") for s in sets})
    body = "\n".join(
        _section_html(s, ids, errata_href, figures.get(s.figure or ""))
        for s in sections)
    total = len(metrics)
    one_file = (f' · <a href="{escape(one_file_href)}">the report as one file</a>'
                if one_file_href else "")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>phact: reproduction of the 1983 MIT hybrid-actuator thesis</title>
<style>{_asset("page.css")}</style>
</head>
<body>
<div class="layout">
<main id="top">
<header>
<h1>phact: the 1983 MIT hybrid-actuator thesis reproduced</h1>
<p class="subtitle"><i>{escape(THESIS)}</i> (MIT, 1983) · {len(sections)} reproductions,
{total} metrics, {len(observations)} observations of the hardware ·
<a href="#about">how to read it</a>{one_file}<span class="to-contents"> ·
<a href="#contents">contents</a></span></p>
</header>
{_first_screen(summaries, agreement)}
{_block("scoreboard", "The hardware's observations, per parameter set", board)}
{_counts_block(metrics)}
{_chapter6_block(metrics)}
{_intro(errata_href, metrics_href)}
{body}
{appendix}
{_footer()}
</main>
{_contents(sections, one_file_href)}
</div>
<dialog id="enlarged" aria-label="enlarged figure"><button type="button" class="close">close
</button><div class="frame"></div></dialog>
<script>{_asset("page.js")}</script>
</body>
</html>
"""
