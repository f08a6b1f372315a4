"""The reproduction report: index.html, one PNG per figure, metrics.json and the one-file copy."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from phact.files import write_text_atomic
from phact.report.agreement import agreement_figure
from phact.report.html import Section, render_index, write_errata_page
from phact.report.metrics import write_metrics_json
from phact.report.one_file import ONE_FILE, figure_files, write_one_file
from phact.report.origins import origin_of

__all__ = ["ReportFiles", "Section", "write_report"]


@dataclass(frozen=True)
class ReportFiles:
    """What ``write_report`` wrote."""

    index: Path
    metrics: Path
    figures: list[Path]
    errata: Path | None
    one_file: Path | None = None
    """``phact-report.html``: the page with its figures, errata and metrics inlined."""


def with_origins(section: Section) -> Section:
    """``section`` with each thesis-number metric's origin filled in (``origins.origin_of``:
    its own, else its family's rule), as the page and metrics.json count them."""
    reproduction = section.reproduction
    metrics = [replace(m, origin=origin_of(m)) if m.thesis is not None and not m.origin else m
               for m in reproduction.metrics]
    return replace(section, reproduction=replace(reproduction, metrics=metrics))


def write_report(out_dir: str | Path, sections: Sequence[Section]) -> ReportFiles:
    """Write ``index.html``, ``metrics.json``, the errata page and the one-file copy
    (``phact-report.html``) for ``sections``.

    The sections' figures must already be in ``out_dir`` (their names are relative to it);
    the folder is created if needed.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sections = [with_origins(section) for section in sections]
    errata = write_errata_page(out)
    metrics = write_metrics_json(out / "metrics.json", [s.reproduction for s in sections])
    index = out / "index.html"
    agreement = agreement_figure([s.reproduction for s in sections])  # once, for both pages
    write_text_atomic(index, render_index(sections, errata, figures=figure_files(out, sections),
                                          one_file_href=ONE_FILE, agreement=agreement))
    one_file = write_one_file(out, sections, metrics, agreement)
    figures = [out / s.figure for s in sections if s.figure is not None]
    return ReportFiles(index, metrics, figures, None if errata is None else out / errata,
                       one_file)
