"""The reproduction report: index.html, one PNG per figure and metrics.json in one folder."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from phact.files import write_text_atomic
from phact.report.html import Section, render_index, write_errata_page
from phact.report.metrics import write_metrics_json

__all__ = ["ReportFiles", "Section", "write_report"]


@dataclass(frozen=True)
class ReportFiles:
    """What ``write_report`` wrote."""

    index: Path
    metrics: Path
    figures: list[Path]
    errata: Path | None


def write_report(out_dir: str | Path, sections: Sequence[Section]) -> ReportFiles:
    """Write ``index.html``, ``metrics.json`` and the errata page for ``sections``.

    The sections' figures must already be in ``out_dir`` (their names are relative to it);
    the folder is created if needed.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    errata = write_errata_page(out)
    index = out / "index.html"
    write_text_atomic(index, render_index(sections, errata))
    metrics = write_metrics_json(out / "metrics.json", [s.reproduction for s in sections])
    figures = [out / s.figure for s in sections if s.figure is not None]
    return ReportFiles(index, metrics, figures, None if errata is None else out / errata)
