"""The agreement figure: every row with a thesis number, ours against the thesis's, as inline SVG.

Two panels on log axes drawn with matplotlib: ours against the thesis's number (the diagonal
and the 10 % band about it), and their ratio (the band 0.9-1.1). Colour is the row's status,
shape its parameter set; a row whose number is a parameter echoed back (origin ``input``) is
drawn hollow and grey, being no agreement. Every point is a link to its row of the report,
with a tooltip naming it. Magnitudes are drawn (a pole's real part is negative); a point
whose sign departs from the thesis's sits on the ratio panel's floor as a cross.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from html import escape

import matplotlib
from matplotlib.backends.backend_svg import FigureCanvasSVG
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, NullLocator

from phact.experiments.base import Reproduction
from phact.report.metrics import format_percent, format_value, metric_row, pretty_unit
from phact.report.metrics_table import RowIds
from phact.report.status import (
    AGREEMENT,
    AGREES,
    EXPLAINED,
    MISPRINT,
    NO_THESIS_NUMBER,
    UNEXPLAINED,
)

__all__ = [
    "MARKERS", "MARKER_WORDS", "RATIO_LIMIT", "STATUS_COLOURS", "Agreement", "AgreementPoint",
    "agreement_figure", "agreement_svg",
]

STATUS_COLOURS = {AGREES: "#1b7f3b", MISPRINT: "#d08300", EXPLAINED: "#1f5fa8",
                  UNEXPLAINED: "#c0262d"}
"""Each status's colour, the same as the report's text."""

INPUT_COLOUR = "#8a8a8a"

MARKERS = ("o", "s", "^", "D", "v", "P")
"""The parameter sets' shapes, in order of appearance."""

MARKER_WORDS = {"o": "circles", "s": "squares", "^": "triangles", "D": "diamonds",
                "v": "down-triangles", "P": "pluses"}
"""Each shape as the figure's caption names it."""

RATIO_LIMIT = 10.0
"""The ratio panel spans 1/RATIO_LIMIT to RATIO_LIMIT; a point beyond sits on its edge."""

SIZE_IN = (4.5, 5.0)
"""The figure's size, inches; shown at 96 CSS px per inch, its text at its point size."""


@dataclass(frozen=True)
class AgreementPoint:
    """One row with a thesis number: where it links and what it compares (SI ``unit``)."""

    anchor: str
    name: str
    parameter_set: str
    thesis: float
    ours: float
    unit: str
    status: str
    origin: str = ""

    @property
    def drawable(self) -> bool:
        """Both numbers finite and non-zero: a point on log axes."""
        return all(math.isfinite(v) and v != 0.0 for v in (self.thesis, self.ours))

    @property
    def ratio(self) -> float:
        """ours / thesis (negative where the signs differ)."""
        return self.ours / self.thesis

    @property
    def tooltip(self) -> str:
        """What hovering the point says."""
        difference = format_percent((self.ours - self.thesis) / abs(self.thesis))
        counted = " (an input: not counted)" if self.origin == "input" else ""
        return (f"{self.name} [{self.parameter_set}]: ours {format_value(self.ours)}, thesis "
                f"{format_value(self.thesis)} {pretty_unit(self.unit)} ({difference} %), "
                f"{self.status}{counted}")


_LINK = re.compile(r'<a xlink:href="#([^"]+)" target="_blank">')
_PROLOGUE = re.compile(r"^.*?(?=<svg)", re.DOTALL)
_SIZE = re.compile(r'<svg([^>]*?) width="[^"]*" height="[^"]*"')


def _inline(svg: str, tooltips: dict[str, str], native_width: float) -> str:
    """matplotlib's SVG file as an element of the page: no XML prologue, sized by the page,
    each point's link in this page (not a new tab) with its tooltip."""
    svg = _PROLOGUE.sub("", svg, count=1)
    svg = _SIZE.sub(
        lambda m: f'<svg{m.group(1)} data-native-width="{native_width:.0f}" role="img" '
                  'aria-label="ours against the thesis for every row with a thesis number"',
        svg, count=1)

    def link(match: re.Match) -> str:
        anchor = match.group(1)
        return f'<a href="#{anchor}"><title>{escape(tooltips.get(anchor, anchor))}</title>'

    return _LINK.sub(link, svg)


def _shape(points: Sequence[AgreementPoint]) -> dict[str, str]:
    sets: list[str] = []
    for point in points:
        if point.parameter_set not in sets:
            sets.append(point.parameter_set)
    return {s: MARKERS[i % len(MARKERS)] for i, s in enumerate(sets)}


def _groups(points: Sequence[AgreementPoint]):
    """(status, set, is input) -> the points of that look, in a stable order."""
    groups: dict[tuple[str, str, bool], list[AgreementPoint]] = {}
    for point in points:
        groups.setdefault((point.status, point.parameter_set, point.origin == "input"),
                          []).append(point)
    return groups


def _scatter(ax, xs, ys, marker, colour, hollow, urls, size=30.0):
    if marker == "x":  # a line marker: its colour is its face
        drawn = ax.scatter(xs, ys, s=size, marker=marker, linewidths=1.4, c=colour, zorder=3)
    else:
        drawn = ax.scatter(xs, ys, s=size, marker=marker, linewidths=1.1,
                           facecolors="none" if hollow else colour,
                           edgecolors=colour, alpha=0.9, zorder=3)
    drawn.set_urls(urls)


def _ratio_shown(ratio: float) -> tuple[float, str | None]:
    """Where a ratio sits on the ratio panel, and the marker that says it was clipped."""
    if ratio <= 0.0:
        return 1.0 / RATIO_LIMIT, "x"
    if ratio > RATIO_LIMIT:
        return RATIO_LIMIT, "^"
    if ratio < 1.0 / RATIO_LIMIT:
        return 1.0 / RATIO_LIMIT, "v"
    return ratio, None


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _decade(value: float, _position: int | None = None) -> str:
    """A decade tick as plain text, 10⁻³ (no mathtext to parse: the page draws it fast)."""
    exponent = round(math.log10(value)) if value > 0 else 0
    if not math.isclose(value, 10.0**exponent, rel_tol=1e-6):
        return ""
    return "1" if exponent == 0 else "10" + str(exponent).translate(_SUPERSCRIPT)


def _draw(fig: Figure, points: Sequence[AgreementPoint]) -> None:
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[3, 2])
    shapes = _shape(points)
    magnitudes = [abs(v) for p in points for v in (p.thesis, p.ours)]
    low, high = min(magnitudes) / 3.0, max(magnitudes) * 3.0
    line = [low, high]
    top.fill_between(line, [v * (1 - AGREEMENT) for v in line],
                     [v * (1 + AGREEMENT) for v in line], color="#1b7f3b", alpha=0.18,
                     linewidth=0)
    top.plot(line, line, color="#1b7f3b", linewidth=0.8, label="ours = thesis ± 10 %")
    bottom.axhspan(1 - AGREEMENT, 1 + AGREEMENT, color="#1b7f3b", alpha=0.18, linewidth=0)
    bottom.axhline(1.0, color="#1b7f3b", linewidth=0.8)
    for (status, parameter_set, is_input), group in _groups(points).items():
        colour = INPUT_COLOUR if is_input else STATUS_COLOURS.get(status, INPUT_COLOUR)
        marker = shapes[parameter_set]
        urls = [f"#{p.anchor}" for p in group]
        _scatter(top, [abs(p.thesis) for p in group], [abs(p.ours) for p in group],
                 marker, colour, is_input, urls)
        for p in group:
            shown, clipped = _ratio_shown(p.ratio)
            _scatter(bottom, [abs(p.thesis)], [shown], clipped or marker, colour,
                     is_input and clipped != "x", [f"#{p.anchor}"])
    for ax in (top, bottom):
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(FuncFormatter(_decade))
            axis.set_minor_locator(NullLocator())  # decades suffice over 20 of them
        ax.grid(True, which="major", alpha=0.3)
        ax.tick_params(labelsize=9)
    top.set_xlim(low, high)
    top.set_ylim(low, high)
    top.set_ylabel("|ours| (SI)", fontsize=10)
    top.legend(loc="upper left", fontsize=9, frameon=False)
    bottom.set_ylim(1.0 / (1.3 * RATIO_LIMIT), 1.3 * RATIO_LIMIT)
    bottom.set_ylabel("ours / thesis", fontsize=10)
    bottom.set_xlabel("|thesis| (SI)", fontsize=10)


def agreement_svg(points: Sequence[AgreementPoint]) -> str:
    """The figure as an ``<svg>`` element for the page, or "" when no point can be drawn."""
    drawn = [p for p in points if p.drawable]
    if not drawn:
        return ""
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "phact-agreement",
                                "font.size": 10}):
        fig = Figure(figsize=SIZE_IN, layout="constrained")
        FigureCanvasSVG(fig)
        _draw(fig, drawn)
        buffer = io.StringIO()
        fig.savefig(buffer, format="svg", metadata={"Date": None})
    return _inline(buffer.getvalue(), {p.anchor: p.tooltip for p in drawn}, SIZE_IN[0] * 96)


@dataclass(frozen=True)
class Agreement:
    """The figure as the page shows it: its SVG ("" when nothing can be drawn), how many
    rows have a thesis number, how many are drawn, and the sets drawn, in order."""

    svg: str
    points: int
    drawn: int
    sets: tuple[str, ...]


def agreement_figure(reproductions: Sequence[Reproduction]) -> Agreement:
    """The figure of every row with a thesis number of ``reproductions``, each point linking
    to its row's anchor on the page (``RowIds``, in page order)."""
    ids = RowIds()
    points = []
    for rep in reproductions:
        for index, metric in enumerate(rep.metrics):
            anchor = ids.of(rep.key, index, metric)  # every row takes its anchor, in order
            status = metric_row(metric).status
            if status == NO_THESIS_NUMBER or metric.thesis is None:
                continue
            points.append(AgreementPoint(anchor, metric.name, metric.parameter_set,
                                         metric.thesis, metric.ours, metric.unit, status,
                                         metric.origin))
    sets = tuple(dict.fromkeys(p.parameter_set for p in points if p.drawable))
    return Agreement(agreement_svg(points), len(points), sum(p.drawable for p in points), sets)
