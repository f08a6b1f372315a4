"""The report as one file to share: the page with its figures, the errata and metrics.json inlined.

``index.html`` keeps its figures as files beside it, so that a browser decodes each only as
it scrolls into view; ``phact-report.html`` carries the same page with every figure as a
``data:`` URI, the errata as a section of its own (the misprints' links stay in the page)
and metrics.json as a download, so that it can be mailed or archived alone. Written with the
standard library only: no browser.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from pathlib import Path

from PIL import Image

from phact.files import write_text_atomic
from phact.report.agreement import Agreement
from phact.report.canvas import CSS_DPI
from phact.report.html import FigureFile, Section, errata_body, errata_source, render_index

__all__ = ["ONE_FILE", "figure_files", "write_one_file"]

ONE_FILE = "phact-report.html"
"""File name, in the report folder, of the one-file report."""


def _data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(data).decode("ascii")


def figure_file(path: Path, inline: bool = False) -> FigureFile:
    """How the page shows the PNG at ``path``: its pixels and density (read from the PNG's
    own resolution, pixels per CSS pixel at 96 per inch), its name or, ``inline``, its
    bytes as a data: URI."""
    with Image.open(path) as image:
        width, height = image.size
        dpi = image.info.get("dpi", (CSS_DPI, CSS_DPI))[0]
    density = max(1.0, round(float(dpi) / CSS_DPI, 3))
    src = _data_uri(path.read_bytes(), "image/png") if inline else path.name
    return FigureFile(src, width, height, density)


def figure_files(out_dir: Path, sections: Sequence[Section],
                 inline: bool = False) -> dict[str, FigureFile]:
    """Every section's figure in ``out_dir`` by its file name (those missing are left out)."""
    found = {}
    for section in sections:
        if section.figure is not None and (Path(out_dir) / section.figure).is_file():
            found[section.figure] = figure_file(Path(out_dir) / section.figure, inline)
    return found


def _errata_section() -> tuple[str | None, str]:
    """(the errata's href in the one file, its section), or (None, "") without a checkout."""
    source = errata_source()
    if source is None:
        return None, ""
    body = errata_body(source.read_text(encoding="utf-8"))
    return "", (
        '<section id="errata"><details class="block"><summary>Thesis errata '
        "(docs/thesis-errata.md)</summary>"
        f'<div class="errata">{body}</div></details></section>'
    )


def write_one_file(out_dir: str | Path, sections: Sequence[Section],
                   metrics_json: Path | None = None, agreement: Agreement | None = None
                   ) -> Path:
    """Write ``phact-report.html`` into ``out_dir``: the report page with every figure of
    ``sections`` (already in ``out_dir``) inlined, the errata and ``metrics_json``
    (``agreement``: the page's agreement figure, drawn here if not given)."""
    out = Path(out_dir)
    errata_href, appendix = _errata_section()
    metrics_href = "metrics.json"
    if metrics_json is not None and metrics_json.is_file():
        metrics_href = _data_uri(metrics_json.read_bytes(), "application/json")
    page = render_index(sections, errata_href, figures=figure_files(out, sections, inline=True),
                        metrics_href=metrics_href, appendix=appendix, agreement=agreement)
    path = out / ONE_FILE
    write_text_atomic(path, page)
    return path
