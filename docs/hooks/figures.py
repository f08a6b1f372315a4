"""MkDocs hook: the site's figures drawn from phact's own runs, and the tutorials executed, at
build time.

- **Figures.** A page shows a reproduction's figure as an image ``![...](figures/KEY.png)``,
  KEY one of ``phact.reproduce.REGISTRY``'s (the name ``phact reproduce`` gives the same PNG
  in its report). The build runs exactly the reproductions the pages link, with
  ``phact.reproduce.run_entry``, so a figure is always that of the code being documented; a
  KEY the registry does not have fails the build, naming the page. The pages link only cheap
  reproductions (about a second each on a warm kernel cache).
- **Tutorials.** Each notebook of docs/tutorials/ is executed top to bottom (``python -m
  nbconvert --execute``, in its own folder, as the test suite's nbmake runs it) and the site
  renders the executed copy with its outputs (mkdocs-jupyter, ``execute: false``). A cell
  that fails fails the build with the cell's error. The notebooks stay stored without
  outputs, so what the site shows cannot be stale and their diffs stay code.

Both are cached under ``PHACT_DOCS_CACHE`` (default ``.cache/docs`` of the repository), keyed
by a hash of everything that decides them: phact's source, ``examples/``, this file, the
notebook, and the versions of Python and of the libraries that compute and draw. A rebuild
with nothing changed (``mkdocs serve`` after a page edit) reuses them; any other change runs
them afresh. The notebooks run in a second process while this one draws the figures.
"""

from __future__ import annotations

import hashlib
import logging
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from importlib import metadata
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.plugins import event_priority
from mkdocs.structure.files import File

log = logging.getLogger("mkdocs.hooks.figures")

ROOT = Path(__file__).resolve().parents[2]
CACHE_ENV = "PHACT_DOCS_CACHE"
FIGURES = "figures"
TUTORIALS = "tutorials"
FIGURE_LINK = re.compile(r"(?:\]\(|src=[\"'])(?:\.\./)*figures/(?P<key>[A-Za-z0-9_]+)\.png")
"""A markdown image or link, or an HTML ``src``, to ``figures/KEY.png``."""

DECIDING = ("src/phact", "examples")
"""The repository's folders whose content decides a figure or a tutorial's outputs."""

VERSIONED = ("numpy", "scipy", "numba", "control", "pint", "matplotlib", "pandas")
"""The libraries whose version can change a number or a pixel."""

NOTEBOOK_TIMEOUT_S = 900
"""Seconds one notebook cell may take (a first kernel compile on a loaded 2-core machine takes
minutes; this bounds a hung kernel, it is no speed claim)."""


def cache_root() -> Path:
    """Where the built figures and executed notebooks are kept."""
    return Path(os.environ.get(CACHE_ENV) or ROOT / ".cache" / "docs")


def fingerprint() -> str:
    """A hash of phact's source, the examples, this hook and the deciding versions."""
    digest = hashlib.sha256()
    for folder in DECIDING:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts:
                digest.update(path.relative_to(ROOT).as_posix().encode())
                digest.update(path.read_bytes())
    digest.update(Path(__file__).read_bytes())
    digest.update(sys.version.encode())
    for name in VERSIONED:
        try:
            digest.update(f"{name}={metadata.version(name)}".encode())
        except metadata.PackageNotFoundError:
            digest.update(f"{name}=none".encode())
    return digest.hexdigest()[:16]


def linked_figures(docs_dir: Path) -> dict[str, list[str]]:
    """Each figure key the pages link, with the pages that link it."""
    linked: dict[str, list[str]] = {}
    for page in sorted(docs_dir.rglob("*.md")):
        for match in FIGURE_LINK.finditer(page.read_text(encoding="utf-8")):
            linked.setdefault(match["key"], []).append(page.relative_to(docs_dir).as_posix())
    return linked


def draw_figures(keys: dict[str, list[str]], folder: Path) -> None:
    """Run each reproduction of ``keys`` not yet drawn into ``folder`` and draw its figure."""
    if all((folder / f"{key}.png").is_file() for key in keys):
        return  # each was drawn (so known) before: phact need not even be imported
    from phact.reproduce import REGISTRY, run_entry

    entries = {entry.key: entry for entry in REGISTRY}
    unknown = {key: pages for key, pages in keys.items() if key not in entries}
    if unknown:
        named = "; ".join(f"{', '.join(pages)} link figures/{key}.png"
                          for key, pages in sorted(unknown.items()))
        raise PluginError(f"{named}: no such reproduction in phact.reproduce.REGISTRY "
                          f"(known: {', '.join(entries)})")
    folder.mkdir(parents=True, exist_ok=True)
    for key in sorted(keys):
        if (folder / f"{key}.png").is_file():
            continue
        log.info("drawing figures/%s.png (phact.reproduce %s)", key, key)
        with tempfile.TemporaryDirectory(dir=folder) as scratch:
            run_entry(entries[key], scratch)
            drawn = Path(scratch) / f"{key}.png"
            if not drawn.is_file():
                raise PluginError(f"reproduction {key} draws no figure; link another")
            os.replace(drawn, folder / f"{key}.png")  # whole or absent, never half a PNG


def _notebook_folder(root: Path, notebook: Path) -> Path:
    return root / f"nb-{hashlib.sha256(notebook.read_bytes()).hexdigest()[:16]}"


def execute_notebooks(notebooks: list[Path], root: Path, failures: list[str]) -> None:
    """Execute each notebook not yet executed into its folder under ``root``; what failed
    goes into ``failures``."""
    for notebook in notebooks:
        folder = _notebook_folder(root, notebook) / TUTORIALS
        if (folder / notebook.name).is_file():
            continue
        log.info("executing %s/%s", TUTORIALS, notebook.name)
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as scratch:
            done = subprocess.run(
                [sys.executable, "-m", "nbconvert", "--to", "notebook", "--execute",
                 f"--ExecutePreprocessor.timeout={NOTEBOOK_TIMEOUT_S}",
                 "--output-dir", scratch, str(notebook)],
                capture_output=True, text=True, cwd=notebook.parent,
            )
            if done.returncode != 0:
                failures.append(f"{TUTORIALS}/{notebook.name} failed when executed:\n"
                                f"{done.stderr[-3000:]}")
                continue
            os.replace(Path(scratch) / notebook.name, folder / notebook.name)


def _prune(root: Path, keep: Path) -> None:
    """Remove the cache's folders of other fingerprints."""
    if root.is_dir():
        for other in root.iterdir():
            if other.is_dir() and other != keep:
                shutil.rmtree(other, ignore_errors=True)


@event_priority(50)  # before mkdocs-jupyter wraps the notebooks, so that it wraps the executed
def on_files(files, config):
    """Draw the linked figures and execute the tutorials; give the site both."""
    docs_dir = Path(config["docs_dir"])
    root = cache_root()
    here = root / fingerprint()
    _prune(root, here)
    notebooks = [Path(f.abs_src_path) for f in files
                 if f.src_uri.startswith(f"{TUTORIALS}/") and f.src_uri.endswith(".ipynb")]
    failures: list[str] = []
    runner = threading.Thread(target=execute_notebooks, args=(notebooks, here, failures),
                              daemon=True)
    runner.start()
    linked = linked_figures(docs_dir)
    try:
        draw_figures(linked, here / FIGURES)
    finally:
        runner.join()
    if failures:
        raise PluginError("\n".join(failures))
    for key in sorted(linked):
        files.append(File(f"{FIGURES}/{key}.png", src_dir=str(here),
                          dest_dir=config["site_dir"],
                          use_directory_urls=config["use_directory_urls"]))
    for notebook in notebooks:
        uri = f"{TUTORIALS}/{notebook.name}"
        files.remove(files.get_file_from_path(uri))
        files.append(File(uri, src_dir=str(_notebook_folder(here, notebook)),
                          dest_dir=config["site_dir"],
                          use_directory_urls=config["use_directory_urls"]))
    return files
