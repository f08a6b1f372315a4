"""The page's wiring without a browser: a slider let go re-evaluates and redraws (Panel in
this process; tests/system/test_app_browser.py does the same through a real browser)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from phact.app.model import scenario_settings
from phact.app.page import CSS_CLASSES, RESPONSE_SOURCE, build_page, display_settings
from phact.units import convert

pn = pytest.importorskip("panel", reason='the page needs Panel: pip install -e ".[app]"')
param = pytest.importorskip("param")


def _widget(page, kind, starts: str):
    (found,) = [w for w in page.select(kind) if w.label.startswith(starts)]
    return found


def _pane(page, css: str):
    (found,) = [p for p in page.select(pn.pane.HTML) if css in p.css_classes]
    return found


def _response(page):
    from bokeh.models import ColumnDataSource

    for pane in page.select(pn.pane.Bokeh):
        for source in pane.object.select({"type": ColumnDataSource}):
            if source.name == RESPONSE_SOURCE:
                return source
    raise AssertionError("no response source on the page")


def _let_go(slider, value: float) -> None:
    slider.value = value
    with param.edit_constant(slider):
        slider.value_throttled = value  # what the browser sends when the handle is let go


@pytest.fixture
def page():
    return build_page()


def test_the_page_opens_on_holding_a_mass(page):
    numbers = _pane(page, CSS_CLASSES["numbers"]).object
    assert "300 lbf/ft" in numbers and "settled" in numbers
    position = np.asarray(_response(page).data["position"])
    assert position[0] == pytest.approx(1.0, rel=1e-9)  # released 1 in from the set-point


def test_a_slider_let_go_redraws_the_response_and_the_numbers(page):
    stiffness = _widget(page, pn.widgets.FloatSlider, "stiffness")
    before_numbers = _pane(page, CSS_CLASSES["numbers"]).object
    before = np.asarray(_response(page).data["position"]).copy()
    stiffness.value = 600.0  # dragging: value changes, nothing is recomputed yet
    assert _pane(page, CSS_CLASSES["numbers"]).object == before_numbers
    _let_go(stiffness, 600.0)
    after_numbers = _pane(page, CSS_CLASSES["numbers"]).object
    assert "600 lbf/ft" in after_numbers
    reached = re.search(r"static stiffness F/x reached</td><td>\S+ N/m</td><td>(\S+) lbf/ft",
                        after_numbers)
    # Eq. 5.13 at 1 mA/lbf: the port's static stiffness is K_x, within the 2 % of
    # tests/integration/test_app_model.py.
    assert reached is not None and float(reached.group(1)) == pytest.approx(600.0, rel=0.02)
    assert not np.array_equal(np.asarray(_response(page).data["position"]), before)


def test_choosing_a_scenario_sets_its_own_setting(page):
    scenario = _widget(page, pn.widgets.Select, "scenario")
    scenario.value = "track against a bungee"
    stiffness = _widget(page, pn.widgets.FloatSlider, "stiffness")
    gain = _widget(page, pn.widgets.FloatSlider, "force gain")
    assert stiffness.value == pytest.approx(2050.0)
    assert 10.0 ** gain.value == pytest.approx(0.0147, rel=1e-9)
    setpoint = np.asarray(_response(page).data["setpoint"])
    assert np.max(setpoint) == pytest.approx(2.0, rel=0.01)  # 2 in sin(2 pi 0.05 Hz t)


def test_display_settings_are_the_thesis_units():
    settings = scenario_settings("catch a mass", convert(125.0, "psi", "Pa"))
    shown = display_settings(settings)
    assert shown["stiffness"] == pytest.approx(518.0, rel=1e-12)
    assert shown["supply"] == pytest.approx(125.0, rel=1e-12)
    assert shown["force_gain"] == pytest.approx(np.log10(0.1), rel=1e-12)


def _source(page, name: str):
    from bokeh.models import ColumnDataSource

    for pane in page.select(pn.pane.Bokeh):
        for source in pane.object.select({"type": ColumnDataSource}):
            if source.name == name:
                return source
    raise AssertionError(f"no {name} source on the page")


def test_each_verdict_names_its_run_or_model_and_the_map_is_shaded_by_the_same_model(page):
    from phact.app.page import MAP_LIMIT_SOURCE, MAP_UNSTABLE_SOURCE

    numbers = _pane(page, CSS_CLASSES["numbers"]).object
    for said in ("the run shown (hold a mass, non-linear model)",
                 "step-force test (Section 5.5.1, the set's payload, non-linear model)",
                 "small-signal model at rest (the map's shading)"):
        assert said in numbers
    # K_x = 1430 lbf/ft at 1 mA/lbf: the small-signal row says unstable, and the point sits
    # in a shaded cell (a quad spans it), above the limit line at that stiffness.
    _let_go(_widget(page, pn.widgets.FloatSlider, "stiffness"), 1430.0)
    numbers = _pane(page, CSS_CLASSES["numbers"]).object
    assert "<b>unstable</b>" in numbers
    quads = _source(page, MAP_UNSTABLE_SOURCE).data
    inside = [left <= 1430.0 <= right and bottom <= 1.0 <= top
              for left, right, bottom, top in zip(quads["left"], quads["right"],
                                                  quads["bottom"], quads["top"], strict=True)]
    assert any(inside)
    line = _source(page, MAP_LIMIT_SOURCE).data
    below = np.interp(np.log(1430.0), np.log(line["stiffness"]), line["gain"])
    assert below < 1.0  # the first crossing at 1430 lbf/ft: 0.041 mA/lbf
    assert below == pytest.approx(0.0406, rel=0.15)  # interpolated between the map's cells


def test_the_export_buttons_are_named_after_what_they_write(page):
    downloads = {w.label: w for w in page.select(pn.widgets.FileDownload)}
    assert downloads["export as scenario"].filename == "hold_a_mass.toml"
    assert downloads["export as parameter set"].filename == "thesis1983_tuned.toml"
    scenario = _widget(page, pn.widgets.Select, "scenario")
    scenario.value = "catch a mass"
    assert downloads["export as scenario"].filename == "catch_a_mass.toml"
