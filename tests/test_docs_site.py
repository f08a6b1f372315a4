"""The documentation site builds with ``mkdocs build --strict``: a broken link, a missing page
or an API reference to a name that does not exist fails the build, and so this test."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytest.importorskip("mkdocs", reason='the docs extra: pip install -e ".[docs]"')
pytest.importorskip("mkdocstrings")


def _build(config: Path, site: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", str(config),
         "--site-dir", str(site)],
        capture_output=True, text=True, timeout=600, cwd=config.parent,
    )


@pytest.mark.slow
def test_the_site_builds_strictly_with_every_page_and_the_api_reference(tmp_path):
    site = tmp_path / "site"
    done = _build(ROOT / "mkdocs.yml", site)
    assert done.returncode == 0, done.stderr[-4000:]
    for page in sorted((ROOT / "docs").glob("*.md")):
        built = site / ("index.html" if page.stem == "index" else f"{page.stem}/index.html")
        assert built.is_file(), page.name
    errata = (site / "thesis-errata" / "index.html").read_text()
    assert errata.count("<table>") >= 3  # rendered tables, not pipes
    reference = (site / "reference" / "parameters" / "index.html").read_text()
    # The reference is the docstrings: load_parameter_set's own first line.
    assert 'id="phact.parameters.load_parameter_set"' in reference
    assert "Load a parameter set into validated SI" in reference
    assert (site / "tutorials" / "index.html").is_file()
    assert not (site / "hooks").exists()  # the build's hook is no page


def _tiny_site(tmp_path: Path, page: str) -> Path:
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text(page)
    config = tmp_path / "mkdocs.yml"
    config.write_text((ROOT / "mkdocs.yml").read_text()
                      .replace("paths: [src]", f"paths: [{ROOT / 'src'}]")
                      .replace("docs/hooks/tutorials.py", str(ROOT / "docs/hooks/tutorials.py")))
    return config


@pytest.mark.parametrize("page", [
    "# A page\n\nSee [the model](nosuchpage.md).\n",
    "# A page\n\n::: phact.parameters.no_such_function\n",
], ids=["broken link", "unknown API name"])
def test_a_broken_reference_fails_the_build(tmp_path, page):
    done = _build(_tiny_site(tmp_path, page), tmp_path / "site")
    assert done.returncode != 0
    assert "nosuchpage.md" in done.stderr or "no_such_function" in done.stderr


def test_the_tutorials_page_lists_each_notebook_by_its_heading(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("phact_docs_tutorials_hook",
                                                  ROOT / "docs" / "hooks" / "tutorials.py")
    tutorials = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tutorials)
    assert "No tutorial notebooks yet" in tutorials.tutorials_page(tmp_path)
    (tmp_path / "tutorials").mkdir()
    notebook = {"cells": [{"cell_type": "code", "source": ["1"]},
                          {"cell_type": "markdown", "source": ["# Your own actuator\n", "x"]}]}
    (tmp_path / "tutorials" / "own.ipynb").write_text(json.dumps(notebook))
    page = tutorials.tutorials_page(tmp_path)
    assert "- [Your own actuator](tutorials/own.ipynb)" in page
