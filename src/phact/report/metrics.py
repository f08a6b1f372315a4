"""Metrics as the report shows them: relative differences, thesis units, statuses and JSON."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from phact.experiments.base import Metric, Observation, Reproduction
from phact.files import write_text_atomic
from phact.report.origins import origin_of
from phact.report.status import (
    AGREEMENT,
    EXPLAINED,
    MISPRINT,
    THESIS_DEFECT_ITEMS,
    UNEXPLAINED,
    chapter_of,
    errata_items,
    metric_status,
)
from phact.units import convert, pretty_unit

__all__ = [
    "FLAG_THRESHOLD",
    "MetricRow",
    "errata_item",
    "format_percent",
    "format_value",
    "metric_records",
    "metric_row",
    "observation_record",
    "pretty_unit",
    "relative_difference",
    "write_metrics_json",
]

FLAG_THRESHOLD = AGREEMENT
"""A comparison whose |relative difference| exceeds this is flagged in the report (it does
not agree: see ``phact.report.status``)."""

# The thesis works in lbf-ft-slug; these are the units it would have printed an SI metric in.
_THESIS_UNIT_OF_SI = {
    "m": "ft",
    "m/s": "ft/s",
    "m**2": "ft**2",
    "m**3": "ft**3",
    "Pa": "lbf/ft**2",
    "N": "lbf",
    "kg": "slug",
    "kg/m**3": "slug/ft**3",
    "N/m": "lbf/ft",
    "N*s/m": "lbf*s/ft",
    "A": "mA",
    "K": "degR",
}

def relative_difference(ours: float | None, thesis: float | None) -> float | None:
    """(ours - thesis) / |thesis|; None without a finite, non-zero thesis number or ours."""
    if ours is None or thesis is None or thesis == 0.0:
        return None
    if not (math.isfinite(ours) and math.isfinite(thesis)):
        return None
    return (ours - thesis) / abs(thesis)


def errata_item(metric: Metric) -> int | None:
    """The first docs/thesis-errata.md item a metric's note cites ("errata item 8",
    "thesis-errata.md items 31 and 32", "(errata 42)"); a thesis defect before any other."""
    items = errata_items(metric.note)
    defects = [item for item in items if item in THESIS_DEFECT_ITEMS]
    return (defects or list(items) or [None])[0]


def _finite(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None


def in_thesis_units(metric: Metric) -> tuple[float | None, float | None, str]:
    """(thesis, ours, unit) in the thesis's lbf-ft-slug unit; unit "" where none applies."""
    if metric.thesis_unit:
        return metric.thesis_in_thesis_unit, metric.ours_in_thesis_unit, metric.thesis_unit
    unit = _THESIS_UNIT_OF_SI.get(metric.unit, "")
    if not unit:
        return None, None, ""
    thesis = None if metric.thesis is None else convert(metric.thesis, metric.unit, unit)
    ours = _finite(metric.ours)
    return thesis, None if ours is None else convert(ours, metric.unit, unit), unit


def format_value(value: float | None, digits: int = 4) -> str:
    """A number to ``digits`` significant figures; an em dash for None, "NaN" for NaN."""
    if value is None:
        return "—"
    if math.isnan(value):
        return "NaN"
    return f"{value:.{digits}g}"


def format_percent(ratio: float | None) -> str:
    """A relative difference as a signed percentage ("+3.6"), or an em dash for None."""
    if ratio is None:
        return "—"
    # Rounding noise (-1e-16) must not print as "-0.0".
    percent = 100.0 * ratio
    return "0.0" if abs(percent) < 0.05 else f"{percent:+.1f}"


@dataclass(frozen=True)
class MetricRow:
    """One metric, ready to print: SI values, thesis-unit values, difference, status, flag."""

    metric: Metric
    relative_difference: float | None
    thesis_unit_thesis: float | None
    thesis_unit_ours: float | None
    thesis_unit: str
    status: str
    """Its status against the thesis (``phact.report.status.STATUSES``)."""

    @property
    def flagged(self) -> bool:
        """True when the metric departs from its thesis number (|relative difference| over
        FLAG_THRESHOLD, or no finite number of ours to compare)."""
        return self.status in (MISPRINT, EXPLAINED, UNEXPLAINED)

    @property
    def erratum(self) -> int | None:
        """The thesis-errata item that explains this metric's difference, if any."""
        return errata_item(self.metric)


def metric_row(metric: Metric) -> MetricRow:
    """Compute what the report shows for ``metric``."""
    thesis_t, ours_t, unit_t = in_thesis_units(metric)
    return MetricRow(
        metric, relative_difference(_finite(metric.ours), metric.thesis), thesis_t, ours_t, unit_t,
        metric_status(metric),
    )


def _json_safe(value: object) -> object:
    """Replace every non-finite float (NaN, inf) by None, recursively: JSON has no NaN."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def metric_record(metric: Metric, reproduction: str) -> dict:
    """The metrics.json record of one metric: name, thesis, ours, unit, source, and extras,
    among them its ``status`` against the thesis and its ``chapter``."""
    record = metric.as_json()
    record["kind"] = "metric"
    record["reproduction"] = reproduction
    record["status"] = metric_status(metric)
    if metric.thesis is not None:
        record["origin"] = origin_of(metric)
    record["chapter"] = chapter_of(metric.name)
    thesis_t, ours_t, unit_t = in_thesis_units(metric)
    if unit_t:
        record["thesis_unit"] = unit_t
        record["thesis_in_thesis_unit"] = thesis_t
        record["ours_in_thesis_unit"] = ours_t
    return _json_safe(record)


def observation_record(observation: Observation, reproduction: str) -> dict:
    """The metrics.json record of one observation of the hardware (``kind`` "observation")."""
    record = observation.as_json()
    record["reproduction"] = reproduction
    record["chapter"] = chapter_of(observation.name)
    return record


def metric_records(reproductions: Iterable[Reproduction]) -> list[dict]:
    """Every metric of every reproduction, in order, as JSON-safe records (``kind``
    "metric"), then every observation of the hardware (``kind`` "observation")."""
    reproductions = list(reproductions)
    metrics = [metric_record(m, rep.key) for rep in reproductions for m in rep.metrics]
    observations = [observation_record(o, rep.key) for rep in reproductions
                    for o in rep.observations]
    return metrics + observations


def write_metrics_json(path: str | Path, reproductions: Iterable[Reproduction]) -> Path:
    """Write ``metrics.json`` (a JSON list of records; ``null`` where a number is missing)."""
    path = Path(path)
    text = json.dumps(metric_records(reproductions), indent=2, allow_nan=False)
    write_text_atomic(path, text + "\n")
    return path
