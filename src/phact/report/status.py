"""What each metric's comparison with the thesis amounts to, and the statuses counted per chapter.

A metric with a number the thesis prints gets one of four statuses, decided in this order:

- ``agrees``: |ours - thesis| / |thesis| <= 10 %;
- ``misprint``: it departs, and its note cites an item of docs/thesis-errata.md that is a
  defect of the printed thesis (a misprint, a garbled or missing value, a wrong equation);
- ``explained``: it departs, and the metric carries an explanation: its note (the reason) and
  ``explained_by``, a link to the doc in docs/ that shows it;
- ``unexplained``: it departs, and nothing says why.

A metric without a thesis number (a measurement the thesis's lost figures held, or one set
against a number phact commands or derives, its ``expected``) gets ``no thesis number``
rather than no status at all: every record of metrics.json then carries a status, and the
report's first table says how many of the numbers are comparisons with the thesis at all.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field

from phact.experiments.base import Metric

__all__ = [
    "AGREEMENT",
    "AGREES",
    "DEPARTURE_ITEMS",
    "EXPLAINED",
    "MISPRINT",
    "NO_THESIS_NUMBER",
    "STATUSES",
    "THESIS_DEFECT_ITEMS",
    "UNEXPLAINED",
    "StatusCounts",
    "chapter_of",
    "errata_items",
    "metric_status",
    "status_counts",
]

AGREEMENT = 0.10
"""A metric agrees with the thesis when |relative difference| is at most this."""

AGREES, MISPRINT, EXPLAINED, UNEXPLAINED = "agrees", "misprint", "explained", "unexplained"
NO_THESIS_NUMBER = "no thesis number"
STATUSES = (AGREES, MISPRINT, EXPLAINED, UNEXPLAINED, NO_THESIS_NUMBER)
"""Every status, in the order the report's tables show them."""

THESIS_DEFECT_ITEMS = frozenset([
    1, 2, 3, 4, 5, 6, 7, 8, 9, 14,  # values misprinted, inconsistent or missing
    *range(17, 25),  # equations and symbols misprinted (chapters 3, 4, 6)
    33, 34, 35, 36, 37, 38, 39, 41, 43, 44,  # chapters 4 and 5: equations, captions, text
    46,  # chapter 6: the supply's maximum
])
"""docs/thesis-errata.md items that record a defect of the printed thesis: a citing metric
that departs is a ``misprint``."""

DEPARTURE_ITEMS = frozenset([10, 11, 12, 13, 15, 16, 25, 26, 27, 28, 29, 30, 31, 32, 40, 42, 45])
"""docs/thesis-errata.md items that are no defect of the thesis: values kept as printed
(11, 13, 15, 16), phact's choices where the text is silent (10, 12, 25-30), phact's model or
convention departing from the thesis's hardware or model (31, 32, 40, 42) and a reading of
the text (45). Citing one does not make a departure a misprint; a metric that departs for
such a reason says so with ``explained_by``."""

# "errata item 31", "thesis-errata.md item 8", "thesis-errata.md items 31 and 32",
# "errata items 8 and 9", "(errata 42)", "errata items 8, 9 and 31": the word errata, an
# optional "item(s)", then a list of numbers joined by commas, "and" or "&".
_ERRATA_REFERENCE = re.compile(
    r"errata(?:\.md)?,?\s+(?:items?\s+)?(\d+(?:\s*(?:,|and|&)\s*\d+)*)", re.IGNORECASE
)
_NUMBER = re.compile(r"\d+")


def errata_items(note: str) -> tuple[int, ...]:
    """Every docs/thesis-errata.md item that ``note`` cites, in order, without repeats."""
    found: list[int] = []
    for match in _ERRATA_REFERENCE.finditer(note):
        for number in _NUMBER.findall(match.group(1)):
            if int(number) not in found:
                found.append(int(number))
    return tuple(found)


def _relative_difference(metric: Metric) -> float | None:
    ours, thesis = metric.ours, metric.thesis
    if thesis is None or thesis == 0.0 or not (math.isfinite(ours) and math.isfinite(thesis)):
        return None
    return (ours - thesis) / abs(thesis)


def metric_status(metric: Metric) -> str:
    """The metric's status against the thesis: one of ``STATUSES``.

    A thesis number with no finite relative difference (ours NaN or infinite, or a thesis
    zero) is no agreement: it is a misprint, explained or unexplained like any departure.
    """
    if metric.thesis is None or not math.isfinite(metric.thesis):
        return NO_THESIS_NUMBER
    difference = _relative_difference(metric)
    # Inclusive to the rounding of the subtraction: 1.1 against 1.0 is 10 %, not 10.0000001.
    if difference is not None and abs(difference) <= AGREEMENT * (1.0 + 1e-12):
        return AGREES
    if any(item in THESIS_DEFECT_ITEMS for item in errata_items(metric.note)):
        return MISPRINT
    if metric.explained_by and metric.note:
        return EXPLAINED
    return UNEXPLAINED


_FIGURE_OR_TABLE = re.compile(r"^(?:fig|table)(\d+)_\d+")
_SECTION_SUFFIX = re.compile(r"_(\d+)(?:_\d+)*$")  # damping_5_2_2, position_stiffness_5_3
_CHAPTER_OF_WORD = {
    "parameter_loci": 4,  # the root loci against the parameters of sec. 4.4
    "stiffness": 5,  # sec. 5.2.1 and 5.5.1
    "damping": 5,  # sec. 5.2.2
    "impedance": 5,  # sec. 5.5.1, Table 5-I
    "ch6": 6,  # chapter 6's recommendations and their figures of merit
}


def chapter_of(name: str) -> str:
    """The thesis chapter of a metric from its name: "fig3_12.x" and "table3_4.x" -> "3",
    "damping_5_2_2.x" -> "5", "damping.x" -> "5"; "other" where the name says none.

    The dotted parts are read in order, so a prefix naming the parameter set is skipped
    ("rig.fig3_12.x" -> "3").
    """
    for part in name.split("."):
        match = _FIGURE_OR_TABLE.match(part) or _SECTION_SUFFIX.search(part)
        if match:
            return match.group(1)
        if part in _CHAPTER_OF_WORD:
            return str(_CHAPTER_OF_WORD[part])
    return "other"


def _chapter_key(chapter: str) -> tuple[int, str]:
    return (int(chapter), "") if chapter.isdigit() else (10**6, chapter)


@dataclass(frozen=True)
class StatusCounts:
    """How many metrics have each status, per parameter set and chapter."""

    counts: Counter = field(default_factory=Counter)
    """(parameter set, chapter, status) -> number of metrics."""
    parameter_sets: tuple[str, ...] = ()
    """The sets in the order their first metric came."""

    @property
    def chapters(self) -> tuple[str, ...]:
        """Every chapter with a metric, in chapter order ("other" last)."""
        return tuple(sorted({chapter for _, chapter, _ in self.counts}, key=_chapter_key))

    def count(self, parameter_set: str, chapter: str | None, status: str) -> int:
        """Metrics of ``parameter_set`` with ``status`` in ``chapter`` (None: every chapter)."""
        if chapter is not None:
            return self.counts[(parameter_set, chapter, status)]
        return sum(n for (s, _, st), n in self.counts.items() if s == parameter_set
                   and st == status)


def status_counts(metrics: Iterable[Metric]) -> StatusCounts:
    """Count the statuses of ``metrics`` by each metric's parameter set and chapter."""
    counts: Counter = Counter()
    sets: list[str] = []
    for metric in metrics:
        if metric.parameter_set not in sets:
            sets.append(metric.parameter_set)
        counts[(metric.parameter_set, chapter_of(metric.name), metric_status(metric))] += 1
    return StatusCounts(counts, tuple(sets))
