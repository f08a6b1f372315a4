"""Griffe extension: the docstrings' reStructuredText markup read as the API pages' Markdown.

phact's docstrings are written for Python's ``help()`` and for Sphinx alike: cross-references
as roles (``:class:`~phact.result.SimulationResult```, ``:func:`run_entry```) and literal
blocks opened by ``::``. mkdocstrings renders docstrings as Markdown, where both would show
raw. Before rendering, this extension (mkdocs.yml: mkdocstrings' ``extensions``) rewrites,
in each object's docstring and nowhere in the source:

- a role ``:kind:`target``` as a cross-reference to ``target`` (autorefs' ``<autoref>``,
  marked optional: a link where the site documents ``target``, else the same name as code).
  ``~`` shows only the last component, as Sphinx does; a bare name is looked up first in the
  object's own module. ``!`` (no link) and a title (``title <target>``) are honoured.
- ``text::`` at the end of a paragraph as ``text:`` and a ``::`` alone as nothing; the
  indented block after it is a code block in Markdown already.
"""

from __future__ import annotations

import html
import re

import griffe

ROLE = re.compile(r":(?:py:)?(?P<kind>class|func|meth|mod|attr|data|exc|obj|const|type):"
                  r"`(?P<body>[^`]+)`")
TITLED = re.compile(r"^(?P<title>.+?)\s*<(?P<target>[^<>]+)>$")
LITERAL_OPENER = re.compile(r"(?m)^(?P<text>.*?\S)?(?P<space>\s*)::[ \t]*$")
FENCE = re.compile(r"^\s*(```|~~~)")


def _identifier(target: str, obj: griffe.Object) -> str:
    """The dotted path a role's target names, a bare name resolved in the object's module."""
    if target.startswith("."):  # relative to the object's own module (Sphinx's leading dot)
        return f"{obj.module.path}{target}"
    if "." in target:
        return target
    module = obj.module
    return f"{module.path}.{target}" if target in module.members else target


def cross_reference(match: re.Match, obj: griffe.Object) -> str:
    """One role as an optional autorefs cross-reference (or plain code for ``!target``)."""
    body = match["body"].strip()
    titled = TITLED.match(body)
    title, target = (titled["title"], titled["target"]) if titled else (None, body)
    if target.startswith("!"):
        return f"<code>{html.escape(title or target[1:])}</code>"
    short = target.startswith("~")
    target = target.lstrip("~")
    if title is None:
        title = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        if match["kind"] in ("func", "meth"):
            title += "()"
    identifier = _identifier(target.rstrip("()"), obj)
    return (f'<autoref identifier="{html.escape(identifier)}" optional>'
            f"<code>{html.escape(title)}</code></autoref>")


def literal_openers(text: str) -> str:
    """``text::`` as ``text:``, a lone ``::`` removed, outside fenced code."""
    lines, fenced = [], False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced:
            line = LITERAL_OPENER.sub(
                lambda m: f"{m['text']}:" if m["text"] else "", line)
        lines.append(line)
    return "\n".join(lines)


def markdown(text: str, obj: griffe.Object) -> str:
    """A docstring's reST markup in Markdown."""
    return literal_openers(ROLE.sub(lambda match: cross_reference(match, obj), text))


class ReSTMarkup(griffe.Extension):
    """Rewrite every docstring's reST roles and literal openers once the tree is built."""

    def on_object(self, *, obj: griffe.Object, loader: griffe.GriffeLoader, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown(obj.docstring.value, obj)
