"""MkDocs hook: the repository's README.md, or one of its sections, put into a page at build
time, so that the site's start is the README itself and never a copy made by hand.

A page asks for it with a comment on a line of its own:

- ``<!-- README -->``: the whole README;
- ``<!-- README: Simulate your own scenario -->``: the section under that heading, its own
  text only (up to the next heading of any level), the heading included.

The README's links are relative to the repository's root: ``docs/x.md`` becomes the site's
page ``x.md``; a link to another file of the repository (``benchmarks/scaling.png``) puts that
file into the site at the same path. A heading asked for that the README does not have
fails the build, naming it.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"

MARKER = re.compile(r"^<!--\s*README(?::\s*(?P<heading>.+?))?\s*-->\s*$", re.MULTILINE)
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")
LINK = re.compile(r"(\]\()(?P<target>[^)\s]+)(\))")


def _lines_outside_fences(text: str) -> list[tuple[str, bool]]:
    """Each line with whether it is prose (outside fenced code, where ``#`` is a comment)."""
    lines, fenced = [], False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
            lines.append((line, False))
        else:
            lines.append((line, not fenced))
    return lines


def section(text: str, heading: str) -> str:
    """The section of markdown ``text`` under ``heading``: the heading and its own text.

    Raises LookupError naming the heading and the ones there are, if there is none.
    """
    lines = _lines_outside_fences(text)
    headings = [(i, HEADING.match(line)) for i, (line, prose) in enumerate(lines) if prose]
    headings = [(i, match) for i, match in headings if match]
    for n, (start, match) in enumerate(headings):
        if match.group(2) == heading:
            end = headings[n + 1][0] if n + 1 < len(headings) else len(lines)
            return "\n".join(line for line, _ in lines[start:end]).rstrip() + "\n"
    known = "; ".join(match.group(2) for _, match in headings)
    raise LookupError(f"README.md has no heading {heading!r}; its headings: {known}")


def _repository_target(target: str) -> str | None:
    """A README link's repository path, or None for a URL or an anchor of the page."""
    if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.IGNORECASE) or target.startswith(("#", "/")):
        return None
    return target


def rewrite_links(text: str, page_dir: str) -> str:
    """The README's repository-relative links as the site's, seen from a page in ``page_dir``
    (a folder of docs/, ``""`` for its top)."""

    def one(match: re.Match) -> str:
        target = _repository_target(match["target"])
        if target is None:
            return match.group(0)
        path, _, anchor = target.partition("#")
        site_path = path.removeprefix("docs/") if path.startswith("docs/") else path
        relative = posixpath.relpath(site_path, page_dir or ".")
        return f"{match.group(1)}{relative}{'#' + anchor if anchor else ''}{match.group(3)}"

    return LINK.sub(one, text)


def repository_files(text: str) -> list[str]:
    """The files outside docs/ that the README links to (they go into the site)."""
    found = []
    for match in LINK.finditer(text):
        target = _repository_target(match["target"])
        if target is None:
            continue
        path = target.partition("#")[0]
        if path and not path.startswith("docs/") and (ROOT / path).is_file():
            found.append(path)
    return sorted(set(found))


def include(markdown: str, page_dir: str, readme: str) -> str:
    """``markdown`` with each README marker replaced by the README or its section."""

    def one(match: re.Match) -> str:
        heading = match["heading"]
        text = readme if heading is None else section(readme, heading.strip())
        return rewrite_links(text, page_dir)

    return MARKER.sub(one, markdown)


def on_config(config):
    """Rebuild on a README edit under ``mkdocs serve``."""
    config["watch"].append(str(README))
    return config


def on_files(files, config):
    """Put the README's linked repository files (its images) into the site."""
    for path in repository_files(README.read_text(encoding="utf-8")):
        if files.get_file_from_path(path) is None:
            files.append(File(path, src_dir=str(ROOT), dest_dir=config["site_dir"],
                              use_directory_urls=config["use_directory_urls"]))
    return files


def on_page_markdown(markdown, page, config, files):
    """Replace the page's README markers."""
    if not MARKER.search(markdown):
        return markdown
    try:
        return include(markdown, posixpath.dirname(page.file.src_uri),
                       README.read_text(encoding="utf-8"))
    except LookupError as error:
        raise PluginError(f"{page.file.src_uri}: {error}") from None
