"""The interactive page in a real headless browser: `phact app` served, a slider moved.

Debian's ``chromium`` driven by Playwright through ``executable_path`` (Playwright's own
browser download needs a network this project does not assume). Without chromium the test is
skipped, naming the fix, except where ``PHACT_REQUIRE_BROWSER=1`` (CI's ``.ci/run`` sets it
after installing chromium), where it fails instead.
"""

from __future__ import annotations

import re
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from conftest import chromium as _chromium
from typer.testing import CliRunner

from phact.app.page import CSS_CLASSES, RESPONSE_SOURCE
from phact.app.server import DEFAULT_HOST, origins
from phact.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]

STARTUP_TIMEOUT = 600.0
"""Seconds the server may take to warm its kernels: a first compile on a busy 2-core machine
takes minutes; from the kernel cache it is seconds."""

UPDATE_TIMEOUT = 60.0
"""Seconds the page may take to show a change (it takes under one warm; this only bounds a
broken page, it is no speed claim)."""


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """`phact app` on a free loopback port, in its own process; its URL."""
    chromium = _chromium()
    port = _free_port()
    log = tmp_path_factory.mktemp("app") / "server.log"
    with log.open("w") as sink:
        server = subprocess.Popen(
            [sys.executable, "-c", "from phact.cli import app; app()", "app", "--port",
             str(port)], stdout=sink, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + STARTUP_TIMEOUT
        while True:
            if server.poll() is not None:
                pytest.fail(f"phact app exited {server.returncode}:\n{log.read_text()}")
            try:
                with urllib.request.urlopen(url, timeout=5) as answer:
                    if answer.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"phact app did not serve {url} in {STARTUP_TIMEOUT} s:\n"
                            f"{log.read_text()}")
            time.sleep(0.5)
        yield url, chromium, log
    finally:
        server.terminate()
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


_DATA = f"Bokeh.documents[0].get_model_by_name('{RESPONSE_SOURCE}').data"
_READY = ("() => window.Bokeh && Bokeh.documents.length > 0 && "
          f"Bokeh.documents[0].get_model_by_name('{RESPONSE_SOURCE}') !== null && "
          f"{_DATA}.position.length > 0")


def _numbers(page) -> str:
    return page.locator(f".{CSS_CLASSES['numbers']} table").inner_text()


@pytest.mark.slow
def test_moving_a_slider_changes_the_plot_and_the_numbers(served):
    from playwright.sync_api import sync_playwright

    url, chromium, log = served
    problems: list[str] = []
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium,
                                             args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.on("console", lambda message: problems.append(message.text)
                    if message.type == "error" else None)
            page.on("pageerror", lambda error: problems.append(str(error)))
            page.goto(url)
            page.wait_for_function(_READY, timeout=UPDATE_TIMEOUT * 1000)
            page.locator(f".{CSS_CLASSES['numbers']} table").wait_for(
                timeout=UPDATE_TIMEOUT * 1000)
            # No field takes a path: the only inputs are the sliders, the selects, the
            # damper's checkbox and the FileInput.
            assert page.locator("input[type=text]").count() == 0
            assert page.locator("input[type=file]").count() == 1
            before = _numbers(page)
            position = page.evaluate(f"() => Array.from({_DATA}.position)")
            # The page opens on holding a mass (Fig. 5-6): released 1 in from the set-point
            # at K_x = 300 lbf/ft, which the step-force test reads back within 2 %.
            assert position[0] == pytest.approx(1.0, rel=1e-9)
            assert "300 lbf/ft" in before
            reached = re.search(r"static stiffness F/x reached\s+\S+ N/m\s+(\S+) lbf/ft", before)
            assert reached is not None and float(reached.group(1)) == pytest.approx(300, rel=0.02)

            # Drag the stiffness slider's handle to the right and let it go.
            handle = page.locator(f".{CSS_CLASSES['stiffness']} .noUi-handle")
            box = handle.bounding_box()
            assert box is not None
            x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            page.mouse.move(x, y)
            page.mouse.down()
            page.mouse.move(x + 30, y, steps=6)
            page.mouse.up()
            page.wait_for_function(
                f"(old) => {_DATA}.position.length > 0 && {_DATA}.position[5] !== old",
                arg=position[5], timeout=UPDATE_TIMEOUT * 1000)
            deadline = time.monotonic() + UPDATE_TIMEOUT
            after = _numbers(page)
            while after == before and time.monotonic() < deadline:
                time.sleep(0.2)
                after = _numbers(page)
            moved = page.evaluate(f"() => Array.from({_DATA}.position)")
        finally:
            browser.close()
    assert after != before, "the numbers did not change after the slider moved"
    assert moved != position, "the plot's data did not change after the slider moved"
    asked = re.search(r"asked: K_x, K_v\s+\S+ N/m, \S+ N s/m\s+(\S+) lbf/ft", after)
    assert asked is not None and float(asked.group(1)) > 300.0  # dragged to the right
    assert problems == [], f"errors in the browser console: {problems}\n{log.read_text()}"


@pytest.mark.slow
def test_server_says_it_listens_on_loopback(served):
    # Without --host the server binds 127.0.0.1 alone (phact.app.server.DEFAULT_HOST).
    url, _, log = served
    assert url in log.read_text()
    assert f"serving {url}" in log.read_text().replace("\n", "")
    # Bound to 127.0.0.1 alone: another loopback address of this machine finds no server.
    port = int(url.rsplit(":", 1)[1].strip("/"))
    with socket.socket() as probe:
        probe.settimeout(5)
        assert probe.connect_ex(("127.0.0.2", port)) != 0


@pytest.mark.slow
def test_an_uploaded_set_is_checked_on_the_page(served):
    from playwright.sync_api import sync_playwright

    from phact.parameters import load_parameter_set
    from phact.parameters.export import parameter_set_toml

    url, chromium, _ = served
    good = parameter_set_toml(load_parameter_set("thesis1983"))
    bad = good.replace('discharge_coefficient = {value = "0.65"',
                       'discharge_coefficient = {value = "1.5"')
    assert bad != good
    status = f".{CSS_CLASSES['upload_status']}"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium,
                                             args=["--no-sandbox", "--disable-gpu"])
        try:
            page = browser.new_page()
            page.goto(url)
            page.wait_for_function(_READY, timeout=UPDATE_TIMEOUT * 1000)
            chooser = page.locator("input[type=file]")
            chooser.set_input_files(files=[{"name": "mine.toml", "mimeType": "text/plain",
                                            "buffer": bad.encode()}])
            refused = page.locator(status, has_text="not loaded")
            refused.wait_for(timeout=UPDATE_TIMEOUT * 1000)
            # phact's loader's own message: the field, the value and what is allowed.
            said = refused.evaluate("e => (e.shadowRoot || e).textContent")
            assert "discharge_coefficient" in said
            assert "(0, 1]" in said
            chooser.set_input_files(files=[{"name": "mine.toml", "mimeType": "text/plain",
                                            "buffer": good.encode()}])
            page.locator(status, has_text="loaded mine.toml").wait_for(
                timeout=UPDATE_TIMEOUT * 1000)
            options = page.locator("select option").all_inner_texts()
        finally:
            browser.close()
    assert "uploaded: mine.toml" in options


def _open(playwright, chromium: str, url: str, **context):
    """A page of a fresh headless chromium at ``url``, loaded; (browser, page, problems)."""
    browser = playwright.chromium.launch(executable_path=chromium,
                                         args=["--no-sandbox", "--disable-gpu"])
    page = browser.new_page(**context)
    problems: list[str] = []
    page.on("console", lambda message: problems.append(message.text)
            if message.type == "error" else None)
    page.on("pageerror", lambda error: problems.append(str(error)))
    page.goto(url)
    page.wait_for_function(_READY, timeout=UPDATE_TIMEOUT * 1000)
    page.locator(f".{CSS_CLASSES['numbers']} table").wait_for(timeout=UPDATE_TIMEOUT * 1000)
    return browser, page, problems


def _box(page, css: str) -> dict:
    box = page.locator(f".{CSS_CLASSES[css]}").first.bounding_box()
    assert box is not None, css
    return box


@pytest.mark.slow
def test_the_page_fits_a_phone(served):
    """390 px wide, as a phone lays it out (is_mobile honours the page's viewport): no
    zoomed-out desktop page, no sideways scrolling, sliders the width of the screen."""
    from playwright.sync_api import sync_playwright

    url, chromium, _ = served
    with sync_playwright() as playwright:
        browser, page, problems = _open(
            playwright, chromium, url, viewport={"width": 390, "height": 844},
            is_mobile=True, has_touch=True, device_scale_factor=2)
        try:
            shown = page.evaluate("() => ({inner: window.innerWidth, scale: "
                                  "window.visualViewport.scale, wide: "
                                  "document.documentElement.scrollWidth})")
            slider = _box(page, "stiffness")
            boxes = {css: _box(page, css) for css in ("controls", "map", "numbers")}
            button = page.locator(f".{CSS_CLASSES['export_parameters']} button").bounding_box()
        finally:
            browser.close()
    # Without the viewport a phone lays the page out 980 px wide and zooms out to fit.
    assert shown == {"inner": 390, "scale": 1, "wide": 390}
    assert slider["width"] >= 300  # most of the screen: a thumb can move it
    for css, box in boxes.items():
        assert box["x"] >= 0 and box["x"] + box["width"] <= 390 + 0.5, (css, box)
    # One column: the map and the numbers under the controls.
    assert boxes["map"]["y"] >= boxes["controls"]["y"] + boxes["controls"]["height"] - 1
    assert button is not None and button["x"] + button["width"] <= 390
    assert problems == [], problems


@pytest.mark.slow
def test_at_1280_by_800_the_numbers_and_the_maps_axis_are_above_the_fold(served):
    from playwright.sync_api import sync_playwright

    url, chromium, _ = served
    with sync_playwright() as playwright:
        browser, page, problems = _open(playwright, chromium, url,
                                        viewport={"width": 1280, "height": 800})
        try:
            table = page.locator(f".{CSS_CLASSES['numbers']} table").bounding_box()
            plot = _box(page, "map")
            wide = page.evaluate("() => document.documentElement.scrollWidth")
        finally:
            browser.close()
    assert table is not None
    assert table["y"] + table["height"] <= 800, table  # every verdict and number in view
    assert plot["y"] + plot["height"] <= 800, plot  # the map with its K_x axis
    assert wide <= 1280
    assert problems == [], problems


@pytest.mark.slow
def test_the_verdict_shown_is_that_of_the_run_shown_in_the_browser(served):
    """Catching a mass (Fig. 5-8): the run on the screen settles while the step-force test
    with the set's payload ends in a limit cycle; the page says each of its own run."""
    from playwright.sync_api import sync_playwright

    url, chromium, _ = served
    with sync_playwright() as playwright:
        browser, page, problems = _open(playwright, chromium, url,
                                        viewport={"width": 1280, "height": 800})
        try:
            before = _numbers(page)
            page.locator("select").nth(1).select_option("catch a mass")
            deadline = time.monotonic() + UPDATE_TIMEOUT
            numbers = _numbers(page)
            while "catch a mass" not in numbers and time.monotonic() < deadline:
                time.sleep(0.2)
                numbers = _numbers(page)
        finally:
            browser.close()
    assert "hold a mass" in before
    flat = " ".join(numbers.split())
    assert re.search(r"the run shown \(catch a mass, non-linear model\) settled", flat), flat
    assert re.search(r"step-force test \(Section 5.5.1, the set's payload, non-linear "
                     r"model\) limit cycle", flat), flat
    assert "small-signal model at rest (the map's shading)" in flat
    assert problems == [], problems


@pytest.mark.slow
def test_the_tuned_settings_download_and_load(served, tmp_path):
    """Both exports of the page as it opens (holding a mass), downloaded in the browser and
    read back by the commands a user would run on them."""
    from playwright.sync_api import sync_playwright

    from phact.parameters import load_parameter_set
    from phact.scenario import load_scenario

    url, chromium, _ = served
    saved = {}
    with sync_playwright() as playwright:
        browser, page, problems = _open(playwright, chromium, url,
                                        viewport={"width": 1280, "height": 800})
        try:
            position = page.evaluate(f"() => Array.from({_DATA}.position)")
            for css in ("export_scenario", "export_parameters"):
                with page.expect_download(timeout=UPDATE_TIMEOUT * 1000) as download:
                    page.locator(f".{CSS_CLASSES[css]} button").click()
                target = tmp_path / download.value.suggested_filename
                download.value.save_as(target)
                saved[css] = target
        finally:
            browser.close()
    assert saved["export_scenario"].name == "hold_a_mass.toml"
    assert saved["export_parameters"].name == "thesis1983_tuned.toml"
    run = runner.invoke(app, ["simulate", str(saved["export_scenario"]), "--out",
                              str(tmp_path / "run.csv")])
    assert run.exit_code == 0, run.output
    again = load_scenario(saved["export_scenario"]).run()
    # The page's response is in inches; the file reruns the very run.
    assert list(again["position"] * 39.37007874015748) == pytest.approx(position, rel=1e-12,
                                                                     abs=1e-12)
    shown = runner.invoke(app, ["parameters", str(saved["export_parameters"])])
    assert shown.exit_code == 0, shown.output
    assert load_parameter_set(saved["export_parameters"]).name == "thesis1983_tuned"
    assert problems == [], problems


def test_ci_installs_chromium_then_runs_the_readmes_test_command():
    script = (ROOT / ".ci" / "run").read_text()
    assert "apt-get install -y -qq chromium" in script
    assert "export PHACT_REQUIRE_BROWSER=1" in script
    commands = [line.strip() for line in script.splitlines()
                if line.strip() and not line.strip().startswith("#")]
    assert commands[-1] == "exec ./phact-dev test"  # the README's `./phact-dev test`
    assert "./phact-dev test" in (ROOT / "README.md").read_text()


def test_the_server_takes_only_its_own_origins():
    assert DEFAULT_HOST == "127.0.0.1"
    assert origins("127.0.0.1", 5006) == ["127.0.0.1:5006", "localhost:5006"]
    assert origins("0.0.0.0", 8000, ["lab-pc:8000"]) == ["0.0.0.0:8000", "lab-pc:8000"]


@pytest.mark.parametrize("port", ["0", "70000"])
def test_a_bad_port_is_refused_before_anything_starts(port, assert_user_error):
    result = CliRunner().invoke(app, ["app", "--port", port])
    assert_user_error(result, f"port = {port}", "TCP port from 1 to 65535")
