"""MkDocs hook: every page has a place in the navigation, and a tool's page exists when its
entry does.

mkdocs.yml's ``nav`` groups the pages. Two things could break it while pages and commands are
written in parallel, and this hook keeps each to a page that says so:

- a tool named in the navigation whose page is not written yet (``COMING``): while the
  command does not exist either, a generated page says it is coming; once the command
  exists, the generated page is its ``--help`` (until docs/ has a page of its own);
- a page under docs/ that the navigation does not list: it goes in a last group, ``More``,
  instead of being left out of the menus (or failing ``--strict``).

A ``nav`` entry may also be a pattern (``tutorials/*.ipynb``): it stands for the pages it
matches, in the order of their names, so that a new tutorial is listed where the others are.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from fnmatch import fnmatchcase

from mkdocs.plugins import CombinedEvent, event_priority
from mkdocs.structure.files import File

log = logging.getLogger("mkdocs.hooks.pages")

COMING: dict[str, str] = {"optimize.md": "optimize"}
"""Navigation pages a command's developer writes: page -> the ``phact`` command it is of."""

MORE = "More"
"""The navigation group of pages that mkdocs.yml's ``nav`` does not list."""


def _command_help(command: str) -> str | None:
    """``phact COMMAND --help`` as text, or None while phact has no such command."""
    from typer.testing import CliRunner

    from phact.cli import app

    done = CliRunner().invoke(app, [command, "--help"], terminal_width=88)
    return done.output if done.exit_code == 0 else None


def coming_page(page: str, command: str) -> str:
    """The markdown of a tool's page that is not written yet."""
    usage = _command_help(command)
    if usage is None:
        return (f"# `phact {command}`: coming\n\n`phact {command}` is being built; this page "
                f"will describe it (`docs/{page}`). Until then the other tools of this "
                "section, and [the sweeps](scale.md), are what there is.\n")
    return (f"# `phact {command}`\n\nIts page (`docs/{page}`) is not written yet; here is "
            f"what `phact {command} --help` says.\n\n```text\n{usage.rstrip()}\n```\n")


def _listed(nav: object) -> Iterable[str]:
    """The page paths of a ``nav`` configuration, at any depth."""
    if isinstance(nav, str):
        yield nav
    elif isinstance(nav, dict):
        for value in nav.values():
            yield from _listed(value)
    elif isinstance(nav, list):
        for item in nav:
            yield from _listed(item)


def expand_patterns(nav: object, pages: list[str]) -> object:
    """``nav`` with each entry that is a pattern replaced by the ``pages`` it matches."""
    if isinstance(nav, dict):
        return {title: expand_patterns(value, pages) for title, value in nav.items()}
    if isinstance(nav, list):
        expanded: list = []
        for item in nav:
            if isinstance(item, str) and any(mark in item for mark in "*?["):
                expanded.extend(sorted(page for page in pages if fnmatchcase(page, item)))
            else:
                expanded.append(expand_patterns(item, pages))
        return expanded
    return nav


@event_priority(-50)  # once mkdocs-jupyter has made the notebooks pages
def _expand_nav_patterns(files, config):
    """Replace the navigation's patterns by the pages they match."""
    if config["nav"]:
        pages = [f.src_uri for f in files.documentation_pages()]
        config["nav"] = expand_patterns(config["nav"], pages)
    return files


def _add_coming_pages(files, config):
    """Generate the missing tools' pages."""
    listed = set(_listed(config["nav"] or []))
    for page, command in COMING.items():
        if page in listed and files.get_file_from_path(page) is None:
            files.append(File.generated(config, page, content=coming_page(page, command)))
    return files


@event_priority(-100)  # after every other hook and plugin has added its pages
def _file_unlisted_pages(files, config):
    """Put the pages the navigation does not list into its last group."""
    if not config["nav"]:
        return files
    listed = set(_listed(config["nav"]))
    unlisted = sorted(f.src_uri for f in files.documentation_pages()
                      if f.src_uri not in listed)
    if unlisted:
        log.info("pages not in mkdocs.yml's nav, put under %r: %s", MORE, ", ".join(unlisted))
        config["nav"].append({MORE: unlisted})
    return files


on_files = CombinedEvent(_expand_nav_patterns, _add_coming_pages, _file_unlisted_pages)
