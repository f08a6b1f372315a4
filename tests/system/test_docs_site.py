"""The documentation site: built with ``mkdocs build --strict`` and read in Chromium.

A broken link, a missing page or an API reference to a name that does not exist fails the
build, and so these tests. The built site is checked as files (the README is its start, every
chapter page has its figures, the tutorials carry their outputs, no test file is copied, the
API pages show no raw reST) and then page by page in a real headless browser (Debian's
``chromium`` through Playwright, as tests/system/test_app_browser.py drives it): no JavaScript
error, no request leaving the local server, a header that leaves the page readable on a laptop
(1280 x 800) and a phone (390 wide), every figure loaded. Without chromium the browser tests
are skipped, naming the fix, except where ``PHACT_REQUIRE_BROWSER=1`` (CI's ``.ci/run``)
makes them fail. The hooks of docs/hooks/ are tested on their own first, without a build.
"""

from __future__ import annotations

import functools
import http.server
import importlib.util
import json
import os
import re
import socketserver
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from conftest import chromium as _chromium

ROOT = Path(__file__).resolve().parents[2]
HOOKS = ROOT / "docs" / "hooks"

pytest.importorskip("mkdocs", reason='the docs extra: pip install -e ".[docs]"')
pytest.importorskip("mkdocstrings")
pytest.importorskip("material", reason='the docs extra (mkdocs-material): pip install -e ".[docs]"')
pytest.importorskip("mkdocs_jupyter", reason='the docs extra: pip install -e ".[docs]"')

BUILD_TIMEOUT = 1800
"""Seconds a build may take: from an empty cache it draws the figures and executes the
tutorials, minutes on a loaded 2-core machine (this bounds a hang, it is no speed claim)."""

CHAPTER_PAGES = ("model", "linear", "impedance", "rig", "chapter6", "chapter6-friction",
                 "chapter6-sensors")
"""The thesis's chapters, the rig and chapter 6: each shows figures from phact's runs."""

VIEWPORTS = {"laptop": (1280, 800), "phone": (390, 844)}

HEADER_SHARE = 0.10
"""The most of the window's height the header may cover while reading (the plain theme's
covered 57 % of an 800 px window)."""

HEADING_SHARE = 0.25
"""How far down the window a page's title may start when it opens."""


def _hook(name: str):
    spec = importlib.util.spec_from_file_location(f"phact_docs_{name}_hook", HOOKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _build(config: Path, site: Path, **environment: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", str(config),
         "--site-dir", str(site)],
        capture_output=True, text=True, timeout=BUILD_TIMEOUT, cwd=config.parent,
        env={**os.environ, "NO_MKDOCS_2_WARNING": "1", **environment},
    )


# --- the hooks, without a build ---------------------------------------------------------

def test_the_readme_goes_into_a_page_with_its_links_made_the_sites():
    readme = _hook("readme")
    text = ("# Title\n\nSee [the rig](docs/rig.md#the-position-loop), [a plot]"
            "(benchmarks/scaling.png) and [a site](https://example.org).\n\n"
            "## Simulate\n\n```bash\n# not a heading\nphact simulate x.toml\n```\n\n"
            "Its text.\n\n### Sweep\n\nMore.\n")
    page = readme.include("Before\n<!-- README -->\nAfter\n", "", text)
    assert "[the rig](rig.md#the-position-loop)" in page
    assert "(benchmarks/scaling.png)" in page and "(https://example.org)" in page
    assert page.startswith("Before\n# Title") and page.endswith("After\n")
    # From a page in a folder of docs/, the same links climb out of it.
    assert "(../rig.md#the-position-loop)" in readme.rewrite_links(text, "tutorials")
    # One section: its own text, up to the next heading (a comment in code is none).
    one = readme.include("<!-- README: Simulate -->\n", "", text)
    assert one.startswith("## Simulate") and "# not a heading" in one and "Its text." in one
    assert "Sweep" not in one
    with pytest.raises(LookupError, match=r"no heading 'Nothing'.*Simulate"):
        readme.section(text, "Nothing")


def test_the_readmes_own_images_go_into_the_site():
    readme = _hook("readme")
    linked = readme.repository_files(readme.README.read_text(encoding="utf-8"))
    assert all((ROOT / path).is_file() and not path.startswith("docs/") for path in linked)
    assert "benchmarks/scaling.png" in linked


def test_rest_roles_become_cross_references_and_literal_openers_colons():
    griffe = pytest.importorskip("griffe")
    markup = _hook("rst_markup")
    module = griffe.Module("phact_example")
    module.set_member("run_entry", griffe.Function("run_entry"))
    text = ("Returns a :class:`~phact.result.SimulationResult` (see :func:`run_entry`, "
            ":mod:`phact.units` and :class:`the table <phact.report.Section>`).\n\n"
            "A file looks like this::\n\n    duration = \"1 s\"\n\nAnd\n\n::\n\n    x = 1\n")
    done = markup.markdown(text, module)
    assert ":class:" not in done and ":func:" not in done and "::" not in done
    assert ('<autoref identifier="phact.result.SimulationResult" optional>'
            "<code>SimulationResult</code></autoref>") in done
    # A bare name is looked up in the object's own module; a function's title says so.
    assert ('<autoref identifier="phact_example.run_entry" optional>'
            "<code>run_entry()</code></autoref>") in done
    assert '<code>phact.units</code>' in done and "<code>the table</code>" in done
    assert "A file looks like this:\n\n    duration" in done  # still an indented code block


def test_a_page_that_would_fetch_from_outside_is_named():
    offline = _hook("offline")
    page = ('<script src="https://cdn.example/x.js"></script><a href="https://example.org">'
            'a link, no fetch</a><link rel="stylesheet" href="//fonts.example/css">'
            '<img src="figures/fig3_12.png"><style>@import "https://e.example/s.css";</style>')
    assert offline.outside_fetches(page) == ["//fonts.example/css", "https://cdn.example/x.js",
                                             "https://e.example/s.css"]
    notebook = ('<!-- Load mathjax -->\n<script src="https://cdnjs.example/mathjax.js"> '
                '</script>\n<script type="text/x-mathjax-config">init()</script>\n<!-- End of '
                'mathjax configuration -->\n<script type="module">\nconst m = (await import('
                '"https://cdnjs.example/mermaid.esm.min.mjs")).default;\n</script><p>kept</p>')
    assert offline.strip_notebook_cdn(notebook).strip() == "<p>kept</p>"


@pytest.mark.slow  # imports phact's registry (or its command line): seconds
def test_a_figure_link_the_registry_does_not_have_fails_naming_the_page(tmp_path):
    from mkdocs.exceptions import PluginError

    figures = _hook("figures")
    (tmp_path / "page.md").write_text("![x](figures/fig3_12.png)\n![y](figures/fig9_99.png)\n"
                                      "named, not linked: `figures/fig4_8.png`\n")
    linked = figures.linked_figures(tmp_path)
    assert linked == {"fig3_12": ["page.md"], "fig9_99": ["page.md"]}
    with pytest.raises(PluginError, match=r"page\.md link figures/fig9_99\.png: no such "
                                          r"reproduction.*fig3_12"):
        figures.draw_figures({"fig9_99": ["page.md"]}, tmp_path / "figures")


def test_the_cache_key_moves_with_phacts_source(tmp_path, monkeypatch):
    figures = _hook("figures")
    (tmp_path / "src" / "phact").mkdir(parents=True)
    (tmp_path / "examples").mkdir()
    source = tmp_path / "src" / "phact" / "model.py"
    source.write_text("K = 1\n")
    monkeypatch.setattr(figures, "ROOT", tmp_path)
    before = figures.fingerprint()
    assert figures.fingerprint() == before
    source.write_text("K = 2\n")
    assert figures.fingerprint() != before


@pytest.mark.slow  # imports phact's registry (or its command line): seconds
def test_a_tool_page_not_written_yet_says_what_there_is():
    pages = _hook("pages")
    assert "coming" in pages.coming_page("nothing.md", "no-such-command")
    page = pages.coming_page("simulate.md", "simulate")  # a command that exists: its --help
    assert "coming" not in page and "--plot" in page


def test_a_navigation_pattern_stands_for_the_pages_it_matches():
    pages = _hook("pages")
    nav = [{"Home": "index.md"}, {"Tutorials": ["tutorials.md", "tutorials/*.ipynb"]}]
    found = ["index.md", "tutorials.md", "tutorials/02_b.ipynb", "tutorials/01_a.ipynb",
             "model.md"]
    assert pages.expand_patterns(nav, found) == [
        {"Home": "index.md"},
        {"Tutorials": ["tutorials.md", "tutorials/01_a.ipynb", "tutorials/02_b.ipynb"]}]


def test_the_tutorials_page_lists_each_notebook_by_its_heading(tmp_path):
    tutorials = _hook("tutorials")
    assert "No tutorial notebooks yet" in tutorials.tutorials_page(tmp_path)
    (tmp_path / "tutorials").mkdir()
    notebook = {"cells": [{"cell_type": "code", "source": ["1"]},
                          {"cell_type": "markdown", "source": ["# Your own actuator\n", "x"]}]}
    (tmp_path / "tutorials" / "own.ipynb").write_text(json.dumps(notebook))
    page = tutorials.tutorials_page(tmp_path)
    assert "- [Your own actuator](tutorials/own.ipynb)" in page


# --- small sites, built -----------------------------------------------------------------

def _tiny_site(tmp_path: Path, pages: dict[str, str], nav: list | None = None) -> Path:
    """A site of ``pages`` with the project's configuration (its theme, plugins and hooks)."""
    import yaml

    docs = tmp_path / "docs"
    docs.mkdir()
    for name, text in pages.items():
        (docs / name).write_text(text)
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    config["nav"] = nav
    config["hooks"] = [str(ROOT / hook) for hook in config["hooks"]]
    python = config["plugins"][-1]["mkdocstrings"]["handlers"]["python"]
    python["paths"] = [str(ROOT / "src")]
    python["options"]["extensions"] = [str(ROOT / e) for e in python["options"]["extensions"]]
    path = tmp_path / "mkdocs.yml"
    path.write_text(yaml.safe_dump(config))
    return path


@pytest.mark.slow
@pytest.mark.parametrize("page", [
    "# A page\n\nSee [the model](nosuchpage.md).\n",
    "# A page\n\n::: phact.parameters.no_such_function\n",
    "# A page\n\n![a figure](figures/no_such_reproduction.png)\n",
], ids=["broken link", "unknown API name", "unknown figure"])
def test_a_broken_reference_fails_the_build(tmp_path, page):
    done = _build(_tiny_site(tmp_path, {"index.md": page}), tmp_path / "site",
                  PHACT_DOCS_CACHE=str(tmp_path / "cache"))
    assert done.returncode != 0
    assert re.search(r"nosuchpage\.md|no_such_function|no_such_reproduction", done.stderr)


@pytest.mark.slow
def test_a_page_the_navigation_does_not_list_goes_under_more(tmp_path):
    config = _tiny_site(tmp_path, {"index.md": "# Home\n", "extra.md": "# An extra page\n"},
                        nav=[{"Home": "index.md"}])
    done = _build(config, tmp_path / "site", PHACT_DOCS_CACHE=str(tmp_path / "cache"))
    assert done.returncode == 0, done.stderr[-4000:]
    home = (tmp_path / "site" / "index.html").read_text()
    assert "More" in home and 'href="extra.html"' in home


# --- the project's site -----------------------------------------------------------------

@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The project's site, built once with ``--strict`` (figures and executed tutorials from
    the build's cache, .cache/docs, where nothing they depend on has changed)."""
    site = tmp_path_factory.mktemp("docs") / "site"
    done = _build(ROOT / "mkdocs.yml", site)
    assert done.returncode == 0, done.stderr[-6000:]
    return site


def _pages(site: Path) -> list[str]:
    return sorted(p.relative_to(site).as_posix() for p in site.rglob("*.html")
                  if p.name != "404.html")


@pytest.mark.slow
def test_the_site_builds_strictly_with_every_page_and_the_api_reference(site):
    for page in sorted((ROOT / "docs").rglob("*.md")):
        relative = page.relative_to(ROOT / "docs").with_suffix(".html")
        assert (site / relative).is_file(), page.name
    errata = (site / "thesis-errata.html").read_text()
    assert errata.count("<table>") >= 3  # rendered tables, not pipes
    reference = (site / "reference" / "parameters.html").read_text()
    # The reference is the docstrings: load_parameter_set's own first line.
    assert 'id="phact.parameters.load_parameter_set"' in reference
    assert "Load a parameter set into validated SI" in reference
    assert not (site / "hooks").exists()  # the build's hooks are no pages


@pytest.mark.slow
def test_the_start_is_the_readme(site):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    start = (site / "index.html").read_text()
    headings = re.findall(r"^## (.+)$", readme, re.MULTILINE)
    assert len(headings) > 5
    for heading in headings:
        assert re.search(rf"<h2 id=\"[^\"]+\">{re.escape(_html(heading))}", start), heading
    # Its links are the site's: no page link left pointing into docs/.
    assert 'href="docs/' not in start
    assert (site / "benchmarks" / "scaling.png").is_file()


def _html(markdown: str) -> str:
    """A heading's markdown as python-markdown writes it (code spans, escaped)."""
    import markdown as md

    return re.sub(r"^<p>|</p>$", "", md.markdown(markdown))


@pytest.mark.slow
def test_every_chapter_page_shows_figures_drawn_by_the_build(site):
    figures = _hook("figures")
    linked = figures.linked_figures(ROOT / "docs")
    for page in CHAPTER_PAGES:
        html = (site / f"{page}.html").read_text()
        shown = re.findall(r'<img [^>]*src="figures/(\w+)\.png"', html)
        assert shown, f"{page}.html shows no figure"
        assert set(shown) <= set(linked)
    for key in linked:
        png = (site / "figures" / f"{key}.png").read_bytes()
        assert png.startswith(b"\x89PNG") and len(png) > 10_000  # a drawn figure, not a stub


@pytest.mark.slow
def test_the_tutorials_are_pages_with_their_outputs_and_no_test_file_is_copied(site):
    notebooks = sorted((ROOT / "docs" / "tutorials").glob("*.ipynb"))
    assert notebooks
    for notebook in notebooks:
        page = (site / "tutorials" / f"{notebook.stem}.html").read_text()
        assert "jp-OutputArea-output" in page  # executed: its outputs are there
        assert page.count('src="data:image/png;base64,') >= 1  # with its figures
        assert "Traceback" not in page
    copied = {p.name for p in (site / "tutorials").iterdir()}
    assert not copied & {"conftest.py", "__init__.py"}
    assert not list(site.rglob("*.py"))


@pytest.mark.slow
def test_the_api_pages_show_no_raw_rest_markup(site):
    for page in sorted((site / "reference").glob("*.html")):
        html = page.read_text()
        text = re.sub(r"<[^>]+>", "", html)
        assert not re.search(r":(class|func|meth|mod|attr|data|exc):`", text), page.name
        assert not re.search(r"\S::\s*$", text, re.MULTILINE), page.name
        assert "<autoref" not in html, page.name  # every cross-reference resolved or plain


# --- in a browser -----------------------------------------------------------------------


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:
        pass


@pytest.fixture(scope="module")
def served(site):
    """The built site on a free loopback port, and chromium; yields (base URL, chromium)."""
    chromium = _chromium()
    server = socketserver.ThreadingTCPServer(
        ("127.0.0.1", 0), functools.partial(_Quiet, directory=str(site)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/", chromium
    finally:
        server.shutdown()
        server.server_close()


_MEASURE = """() => {
  const header = document.querySelector("header.md-header").getBoundingClientRect();
  const title = document.querySelector("article h1");
  const images = [...document.querySelectorAll("article img")];
  return {
    header: header.height,
    title: title ? title.getBoundingClientRect().top : null,
    width: document.documentElement.scrollWidth,
    scrollable: document.documentElement.scrollHeight - innerHeight,
    images: images.map(i => [i.getAttribute("src").slice(0, 60), i.complete && i.naturalWidth > 0]),
  };
}"""

_COVERED = """() => {
  // Scrolled into the page: how far down the reading column does something cover it?
  scrollTo(0, Math.min(1500, document.documentElement.scrollHeight - innerHeight));
  const column = document.querySelector(".md-content").getBoundingClientRect();
  const x = column.left + column.width / 2;
  for (let y = 0; y < innerHeight; y += 2) {
    const element = document.elementFromPoint(x, y);
    if (element && element.closest(".md-content")) return y;
  }
  return innerHeight;
}"""


@pytest.mark.slow
@pytest.mark.parametrize("viewport", sorted(VIEWPORTS))
def test_every_page_reads_in_chromium_offline_without_errors(served, site, viewport):
    from playwright.sync_api import sync_playwright

    base, chromium = served
    width, height = VIEWPORTS[viewport]
    problems: list[str] = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium,
                                             args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            current = {"url": ""}
            page.on("console", lambda message: problems.append(
                f"{current['url']}: console {message.type}: {message.text}")
                if message.type in ("error", "warning") else None)
            page.on("pageerror", lambda error: problems.append(f"{current['url']}: {error}"))
            page.on("request", lambda request: problems.append(
                f"{current['url']}: fetched {request.url}")
                if not request.url.startswith((base, "data:", "blob:")) else None)
            for path in _pages(site):
                current["url"] = path
                page.goto(base + path, wait_until="load")
                seen = page.evaluate(_MEASURE)
                broken = [src for src, loaded in seen["images"] if not loaded]
                assert not broken, f"{path}: figures that did not load: {broken}"
                assert seen["header"] <= HEADER_SHARE * height, (path, seen["header"])
                assert seen["title"] is not None and seen["title"] < HEADING_SHARE * height, \
                    (path, "the title starts below", seen["title"])
                assert seen["width"] <= width, (path, "scrolls sideways", seen["width"])
                if seen["scrollable"] > height:
                    covered = page.evaluate(_COVERED)
                    assert covered <= HEADER_SHARE * height, (path, "covered", covered)
                if path.removesuffix(".html") in CHAPTER_PAGES:
                    assert any(src.startswith("figures/") for src, _ in seen["images"]), path
        finally:
            browser.close()
    assert problems == [], "\n".join(problems)


@pytest.mark.slow
def test_a_heading_id_that_starts_with_a_digit_is_followed_without_error(served, site):
    from playwright.sync_api import sync_playwright

    base, chromium = served
    html = (site / "impedance.html").read_text()
    anchor = re.search(r'<h2 id="(\d[^"]*)"', html)
    assert anchor, "impedance.md's numbered sections give ids that start with a digit"
    problems: list[str] = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium,
                                             args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.on("pageerror", lambda error: problems.append(str(error)))
            page.on("console", lambda message: problems.append(message.text)
                    if message.type == "error" else None)
            page.goto(f"{base}impedance.html#{anchor.group(1)}")
            page.mouse.wheel(0, 4000)
            page.locator(f'.md-sidebar--secondary a[href="#{anchor.group(1)}"]').click()
            top = page.evaluate(f"document.getElementById('{anchor.group(1)}')"
                                ".getBoundingClientRect().top")
            header = page.evaluate("document.querySelector('header.md-header')"
                                   ".getBoundingClientRect().height")
            page.focus("input.md-search__input")
            page.keyboard.type("stiffness")
            page.locator(".md-search-result__item").first.wait_for(timeout=30_000)
        finally:
            browser.close()
    assert header <= top < 800 / 2  # the section is shown just below the header
    assert problems == []
