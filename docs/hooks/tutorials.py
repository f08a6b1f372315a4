"""MkDocs hook: a Tutorials page listing the notebooks under docs/tutorials/, made at build time.

Each notebook is a page of the site, executed with its outputs (mkdocs-jupyter renders the
copy docs/hooks/figures.py executed); when docs/ has no tutorials.md of its own, this makes
one that links each notebook by its title (its first markdown heading). Without notebooks
the page says where they go.
"""

from __future__ import annotations

import json
from pathlib import Path

from mkdocs.structure.files import File

PAGE = "tutorials.md"


def _title(notebook: Path) -> str:
    """The notebook's first markdown heading, else its file name."""
    try:
        cells = json.loads(notebook.read_text(encoding="utf-8")).get("cells", [])
    except (OSError, ValueError):
        return notebook.stem
    for cell in cells:
        if cell.get("cell_type") != "markdown":
            continue
        source = cell.get("source", "")
        for line in (source if isinstance(source, list) else source.splitlines()):
            if line.startswith("#"):
                return line.lstrip("#").strip()
    return notebook.stem


def tutorials_page(docs_dir: Path) -> str:
    """The markdown of the Tutorials page for the notebooks under ``docs_dir``/tutorials."""
    notebooks = sorted((docs_dir / "tutorials").glob("*.ipynb"))
    lines = ["# Tutorials", ""]
    if not notebooks:
        lines.append("No tutorial notebooks yet: they go in `docs/tutorials/` as `.ipynb` "
                     "files, and each is listed here by its first heading.")
    else:
        lines.append("Jupyter notebooks, each runnable on its own (`jupyter lab "
                     "docs/tutorials/NAME.ipynb`); the test suite executes them.")
        lines.append("")
        for notebook in notebooks:
            lines.append(f"- [{_title(notebook)}](tutorials/{notebook.name})")
    return "\n".join(lines) + "\n"


def on_files(files, config):
    """Add the generated Tutorials page (unless docs/ has one of its own)."""
    if files.get_file_from_path(PAGE) is None:
        files.append(File.generated(config, PAGE,
                                    content=tutorials_page(Path(config["docs_dir"]))))
    return files
