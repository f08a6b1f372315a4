"""MkDocs hook: the site loads nothing from outside itself.

The theme is set up for it (mkdocs.yml: ``font: false``, the ``offline`` plugin), but the
notebook pages come with nbconvert's script tags for MathJax and mermaid from a CDN, which no
tutorial uses (they have no formula in TeX and no diagram): those are dropped. Then every
page is checked, and a build whose page would still fetch an outside resource (a script, a
style sheet, an image, a frame, a font, an ``import()``) fails, naming the page and the
address; plain links to other sites are no fetch and stay.
"""

from __future__ import annotations

import re

from mkdocs.exceptions import PluginError

OUTSIDE = r"(?:https?:)?//"

CDN_SCRIPT = re.compile(rf"<script[^>]*\ssrc=[\"']{OUTSIDE}[^\"']*[\"'][^>]*>\s*</script>",
                        re.IGNORECASE)
"""A script tag that loads from outside (nbconvert's MathJax)."""

MATHJAX_CONFIG = re.compile(r"<!-- Load mathjax -->.*?<!-- End of mathjax configuration -->",
                            re.DOTALL)
MERMAID_LOADER = re.compile(
    r"<script type=\"module\">(?:(?!</script>).)*?mermaid(?:(?!</script>).)*</script>",
    re.DOTALL)
"""nbconvert's module that imports mermaid from a CDN when a page has a diagram."""

FETCHES = (
    re.compile(rf"<(?:script|img|iframe|source|audio|video|embed|track)\b[^>]*\ssrc=[\"']"
               rf"(?P<url>{OUTSIDE}[^\"']*)", re.IGNORECASE),
    re.compile(rf"<link\b[^>]*\shref=[\"'](?P<url>{OUTSIDE}[^\"']*)", re.IGNORECASE),
    re.compile(rf"<object\b[^>]*\sdata=[\"'](?P<url>{OUTSIDE}[^\"']*)", re.IGNORECASE),
    re.compile(rf"url\(\s*[\"']?(?P<url>{OUTSIDE}[^\"')]*)", re.IGNORECASE),
    re.compile(rf"@import\s+[\"'](?P<url>{OUTSIDE}[^\"']*)", re.IGNORECASE),
    re.compile(rf"import\(\s*[\"'](?P<url>{OUTSIDE}[^\"']*)", re.IGNORECASE),
)
"""What makes a browser fetch an address on its own, with the address."""


def strip_notebook_cdn(html: str) -> str:
    """A notebook page's HTML without nbconvert's MathJax and mermaid loaders."""
    html = MATHJAX_CONFIG.sub("", html)
    html = MERMAID_LOADER.sub("", html)
    return CDN_SCRIPT.sub("", html)


def outside_fetches(html: str) -> list[str]:
    """The outside addresses a page's HTML would fetch."""
    return sorted({match["url"] for pattern in FETCHES for match in pattern.finditer(html)})


def on_page_content(html, page, config, files):
    """Drop the notebook pages' CDN loaders."""
    if page.file.src_uri.endswith(".ipynb"):
        return strip_notebook_cdn(html)
    return html


def on_post_page(output, page, config):
    """Fail on a page that would still fetch from outside the site."""
    fetched = outside_fetches(output)
    if fetched:
        raise PluginError(f"{page.file.src_uri} would fetch from outside the site: "
                          f"{', '.join(fetched)}")
    return output
