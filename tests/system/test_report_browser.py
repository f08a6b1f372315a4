"""The report in a real headless browser, at 1280 x 800 and at 390 px wide: nothing runs off
the right edge, the first screen shows the cards and the agreement figure, every figure
loads and enlarges, every contents link and every point of the figure finds its target,
and the page raises no error.

Debian's ``chromium`` driven by Playwright (tests/conftest.py's ``chromium``: skipped without
it, failed where ``PHACT_REQUIRE_BROWSER=1``), opening the fabricated report of
tests/fabricated_report.py from its files (index.html) and as one file (phact-report.html).
"""

from __future__ import annotations

import pytest
from conftest import CHROMIUM_ARGS, chromium
from fabricated_report import fabricated_report

WIDE, NARROW = (1280, 800), (390, 844)
"""The windows: a laptop's, and a phone's (CSS px)."""

@pytest.fixture(scope="module")
def report(tmp_path_factory):
    executable = chromium()
    _, files = fabricated_report(tmp_path_factory.mktemp("browser"))
    return executable, files


def _overflow(page) -> int:
    """How far the page runs past the window's right edge, CSS px (0: it does not)."""
    return page.evaluate(
        "() => document.documentElement.scrollWidth - document.documentElement.clientWidth")


_FIGURES = """async () => {
  const found = [];
  for (const img of document.querySelectorAll("figure.plot img")) {
    img.scrollIntoView();
    await img.decode();
    const shown = img.getBoundingClientRect().width;
    const native = img.naturalWidth / Number(img.dataset.density);
    img.click();
    const dialog = document.querySelector("dialog#enlarged");
    const big = dialog.querySelector("img");
    await big.decode();
    found.push({lazy: img.loading, loaded: img.complete && img.naturalWidth > 0, native,
                shown, open: dialog.open, enlarged: big.getBoundingClientRect().width,
                enlargedLoaded: big.complete && big.naturalWidth > 0,
                overflow: document.documentElement.scrollWidth
                          - document.documentElement.clientWidth});
    dialog.close();
  }
  return found;
}"""
"""Each report figure scrolled into view and decoded, then clicked: its native and shown
widths (CSS px) and its enlarged copy's, with the page's overflow while the copy is open."""

_LINKS = """() => {
  const missed = [];
  const links = [...document.querySelectorAll("nav#contents a[href^='#']")];
  for (const link of links) {
    const id = decodeURIComponent(link.getAttribute("href").slice(1));
    const target = document.getElementById(id);
    link.click();  // the page's own handler opens the folds; the browser scrolls
    const box = target ? target.getBoundingClientRect() : null;
    if (!box || box.height <= 0 || box.top < -2 || box.top >= window.innerHeight
        || location.hash !== "#" + id) { missed.push(id); }
  }
  return {count: links.length, missed};
}"""
"""Every contents link clicked in turn: the ids whose target is missing or not in view."""


def _in_view(page, anchor: str) -> bool:
    return page.evaluate(
        "id => { const e = document.getElementById(id); const r = e.getBoundingClientRect();"
        " return r.height > 0 && r.top >= -2 && r.top < window.innerHeight; }", anchor)


def _check(page, url: str, width: int, links: bool = True, figures: int = 2) -> None:
    """Every check of the page at ``url`` in a window ``width`` wide (``figures``: how many
    figures it has; ``links``: follow the contents links and a point of the figure)."""
    problems: list[str] = []

    def error(message) -> None:
        if message.type == "error":
            problems.append(message.text)

    def failure(exception) -> None:
        problems.append(str(exception))

    page.on("pageerror", failure)
    page.on("console", error)
    page.goto(url)
    assert _overflow(page) <= 0, f"the page runs {_overflow(page)} px off the right edge"
    if width == WIDE[0]:
        # The first screen: every set's card and the whole agreement figure in the window.
        tops = page.evaluate("() => [...document.querySelectorAll('#first-screen .set')]"
                             ".map(e => e.getBoundingClientRect().top)")
        assert tops and max(tops) < WIDE[1]
        bottom = page.evaluate(
            "() => document.querySelector('#agreement svg').getBoundingClientRect().bottom")
        assert bottom <= WIDE[1]
    shown = page.evaluate(_FIGURES)
    assert len(shown) == figures
    for figure in shown:
        assert figure["lazy"] == "lazy" and figure["loaded"] and figure["open"]
        assert figure["shown"] <= figure["native"] + 0.5  # never drawn larger than native
        # Shown whole at its native size at least, and larger than in the page.
        assert figure["enlargedLoaded"] and figure["enlarged"] >= figure["native"] - 0.5
        assert figure["enlarged"] >= figure["shown"]
        assert figure["overflow"] <= 0  # the dialog scrolls, not the page
    # The agreement figure enlarges too: a copy at its native width at least.
    enlarged = page.evaluate("""() => {
      document.querySelector("#agreement button.enlarge").click();
      const dialog = document.querySelector("dialog#enlarged");
      const copy = dialog.querySelector("svg").getBoundingClientRect().width;
      const overflow = document.documentElement.scrollWidth
                       - document.documentElement.clientWidth;
      dialog.close();
      return {copy, overflow,
              native: Number(document.querySelector("#agreement svg").dataset.nativeWidth)};
    }""")
    assert enlarged["copy"] >= enlarged["native"] - 0.5 and enlarged["overflow"] <= 0
    if links:
        followed = page.evaluate(_LINKS)
        assert followed["count"] >= 8 and followed["missed"] == []
        # A point of the agreement figure opens the folded section and shows its row.
        page.evaluate("() => document.querySelectorAll('section.repro > details')"
                      ".forEach(d => { d.open = false; })")
        point = page.locator("#agreement svg a").first
        anchor = point.get_attribute("href")[1:]
        point.scroll_into_view_if_needed()
        point.click()
        page.wait_for_function("id => location.hash === '#' + id", arg=anchor, timeout=5000)
        assert _in_view(page, anchor) and page.evaluate(
            "id => document.getElementById(id).open", anchor)
    assert _overflow(page) <= 0
    page.remove_listener("console", error)
    page.remove_listener("pageerror", failure)
    assert problems == [], problems


@pytest.mark.slow
def test_the_report_fits_loads_enlarges_and_links_at_both_widths(report):
    from playwright.sync_api import sync_playwright

    executable, files = report
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page()
            # index.html, and the one file (the same page, its figures inlined) for its
            # figures and its width.
            for name, links in ((files.index, True), (files.one_file, False)):
                for width, height in (WIDE, NARROW):
                    page.set_viewport_size({"width": width, "height": height})
                    _check(page, name.as_uri(), width, links)
                    if links:
                        _check_sidebar(page, width)
        finally:
            browser.close()


def _check_sidebar(page, width: int) -> None:
    """The contents stay in view beside the page on a wide screen; on a narrow one they
    follow the page (the header links them)."""
    page.evaluate("() => window.scrollTo(0, 1500)")
    top = page.evaluate(
        "() => document.querySelector('nav#contents').getBoundingClientRect().top")
    if width == WIDE[0]:
        assert top == pytest.approx(0.0, abs=1.0)
    else:
        assert top > NARROW[1]
        assert page.locator(".to-contents a[href='#contents']").is_visible()
