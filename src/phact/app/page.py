"""The page itself: Panel widgets and Bokeh plots wired to the page's model (phact.app.model).

One page per browser session (:func:`build_page`). The sliders are in the thesis's units
(lbf/ft, lbf s/ft, mA/lbf, psia), converted to SI for the model; a slider's change is acted
on when it is let go (``value_throttled``), so a drag costs one evaluation. The page reads
only the shipped parameter sets, by name, and files uploaded to it (a FileInput, validated by
phact's loader); no field takes a path. Its verdicts each name the run or the model they are
of (:mod:`phact.app.verdict_table`), the map is shaded by the same small-signal model as its
verdict row, and the tuned settings download as a scenario and as a parameter set
(:mod:`phact.app.export`). The layout is a wrapping flex box: controls beside the map and the
numbers on a wide screen, one column on a phone (the page's template sets the viewport).
"""

from __future__ import annotations

import html
import io
import math
from typing import Any

import numpy as np

from phact.app.export import (
    parameter_set_export,
    parameter_set_filename,
    scenario_export,
    scenario_filename,
)
from phact.app.model import SCENARIOS, Outcome, Settings, actuator_for, evaluate
from phact.app.sets import PageSet, load_page_set, page_sets, read_upload
from phact.app.verdict_table import VERDICT_COLOURS, numbers_html
from phact.errors import PhactError
from phact.extras import require
from phact.units import convert

__all__ = ["CSS_CLASSES", "PAGE_TEMPLATE", "build_page", "display_settings", "page_document"]

CSS_CLASSES = {
    "numbers": "phact-numbers",
    "error": "phact-error",
    "upload": "phact-upload",
    "upload_status": "phact-upload-status",
    "stiffness": "phact-stiffness",
    "damping": "phact-damping",
    "force_gain": "phact-force-gain",
    "supply": "phact-supply",
    "opening": "phact-opening",
    "controls": "phact-controls",
    "map": "phact-map",
    "export_scenario": "phact-export-scenario",
    "export_parameters": "phact-export-parameters",
}
"""The CSS class of each element a test (or a user's stylesheet) finds the page by."""

RESPONSE_SOURCE = "phact-response"
MAP_LIMIT_SOURCE = "phact-map-limit"
MAP_UNSTABLE_SOURCE = "phact-map-unstable"
MAP_POINT_SOURCE = "phact-map-point"
MAP_NATURAL_SOURCE = "phact-map-natural"
"""Names of the Bokeh data sources: the response, the map's force-gain limit, its unstable
cells, its point and the open-loop air column's stiffness."""

PAGE_TEMPLATE = """{% extends base %}
{% block preamble %}{{ super() }}
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>body { margin: 0; }</style>
{% endblock %}
{% block contents %}{{ embed(roots.page) }}{% endblock %}
"""
"""The page's HTML: Panel's own, with the viewport a phone needs to lay it out at its width
(without it a phone draws the page 980 px wide and zooms out)."""

_LBF_FT = convert(1.0, "N/m", "lbf/ft")
_LBF_S_FT = convert(1.0, "N*s/m", "lbf*s/ft")
_MA_LBF = convert(1.0, "A/N", "mA/lbf")
_PSI = convert(1.0, "Pa", "psi")
_IN = convert(1.0, "m", "in")
_LBF = convert(1.0, "N", "lbf")

GAIN_RANGE_MA_LBF = (1e-3, 10.0)
"""The force-gain slider's and the map's range, mA/lbf: Table 5-I's 0.001 to 3 and beyond."""


def display_settings(settings: Settings) -> dict[str, float]:
    """The sliders' values (thesis units; the force gain as log10 of mA/lbf) for ``settings``."""
    return {
        "stiffness": settings.stiffness * _LBF_FT,
        "damping": settings.damping * _LBF_S_FT,
        "force_gain": math.log10(settings.force_gain * _MA_LBF),
        "supply": settings.supply_pressure * _PSI,
        "opening": settings.damper_opening,
    }


def _response_data(outcome: Outcome) -> dict[str, Any]:
    return {"time": outcome.time, "position": outcome.position * _IN,
            "setpoint": outcome.setpoint * _IN, "force": outcome.sensor_force * _LBF}


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges (geometric midpoints, the ends half a step out) of log-spaced centres."""
    logs = np.log(centres)
    middle = 0.5 * (logs[1:] + logs[:-1])
    return np.exp(np.concatenate([[2 * logs[0] - middle[0]], middle,
                                  [2 * logs[-1] - middle[-1]]]))


def _crossing(gains: np.ndarray, growth: np.ndarray, i: int) -> float:
    """Where the growth changes sign between gains ``i`` and ``i + 1``, interpolated in log."""
    a, b = growth[i], growth[i + 1]
    share = a / (a - b)
    return float(np.exp(np.log(gains[i]) + share * (np.log(gains[i + 1]) - np.log(gains[i]))))


def _unstable_bands(gains: np.ndarray, growth: np.ndarray) -> list[tuple[float, float]]:
    """(bottom, top) of each run of unstable gains in one column of the map, A/N."""
    unstable = growth > 0.0
    bottom, top = gains[0] / 1.2, gains[-1] * 1.2
    bands, start = [], None
    for i, now in enumerate(unstable):
        if now and start is None:
            start = bottom if i == 0 else _crossing(gains, growth, i - 1)
        if not now and start is not None:
            bands.append((start, _crossing(gains, growth, i - 1)))
            start = None
    if start is not None:
        bands.append((start, top))
    return bands


def _map_data(outcome: Outcome) -> tuple[dict[str, Any], dict[str, Any]]:
    """The small-signal model's unstable cells (quads, one per run of unstable gains in a
    column) and its limit line (the first crossing at each K_x, a gap where none), in lbf/ft
    and mA/lbf."""
    model = outcome.small_signal
    quads: dict[str, list[float]] = {"left": [], "right": [], "bottom": [], "top": []}
    limit: dict[str, list[float]] = {"stiffness": [], "gain": []}
    if model is None:
        return quads, limit
    edges = _edges(model.map_stiffness) * _LBF_FT
    for j, stiffness in enumerate(model.map_stiffness):
        bands = _unstable_bands(model.map_force_gain, model.map_growth[:, j])
        for bottom, top in bands:
            quads["left"].append(edges[j])
            quads["right"].append(edges[j + 1])
            quads["bottom"].append(bottom * _MA_LBF)
            quads["top"].append(top * _MA_LBF)
        limit["stiffness"].append(stiffness * _LBF_FT)
        first = bands[0][0] * _MA_LBF if bands else math.nan
        limit["gain"].append(min(max(first, GAIN_RANGE_MA_LBF[0]), GAIN_RANGE_MA_LBF[1]))
    return quads, limit


def _point_data(outcome: Outcome) -> dict[str, Any]:
    s = outcome.settings
    colour = VERDICT_COLOURS.get(outcome.measurement.verdict, "red")
    return {"stiffness": [s.stiffness * _LBF_FT], "gain": [s.force_gain * _MA_LBF],
            "colour": [colour], "verdict": [outcome.measurement.verdict]}


def _figures(bokeh_models: Any, plotting: Any) -> tuple[Any, ...]:
    response = bokeh_models.ColumnDataSource(
        name=RESPONSE_SOURCE, data={"time": [], "position": [], "setpoint": [], "force": []})
    limit = bokeh_models.ColumnDataSource(name=MAP_LIMIT_SOURCE,
                                          data={"stiffness": [], "gain": []})
    unstable = bokeh_models.ColumnDataSource(
        name=MAP_UNSTABLE_SOURCE, data={"left": [], "right": [], "bottom": [], "top": []})
    point = bokeh_models.ColumnDataSource(
        name=MAP_POINT_SOURCE, data={"stiffness": [], "gain": [], "colour": [], "verdict": []})
    natural = bokeh_models.ColumnDataSource(name=MAP_NATURAL_SOURCE,
                                            data={"stiffness": [], "gain": []})
    position = plotting.figure(height=220, sizing_mode="stretch_width",
                               title="the run shown: position", x_axis_label="time, s",
                               y_axis_label="position, in")
    position.line("time", "setpoint", source=response, color="gray", line_dash="dashed",
                  legend_label="set-point")
    position.line("time", "position", source=response, color="navy", legend_label="ram")
    position.legend.location = "top_right"
    force = plotting.figure(height=170, sizing_mode="stretch_width", x_range=position.x_range,
                            title="the run shown: load cell force", x_axis_label="time, s",
                            y_axis_label="force, lbf")
    force.line("time", "force", source=response, color="firebrick")
    impedance_map = plotting.figure(
        height=320, sizing_mode="stretch_width", x_axis_type="log", y_axis_type="log",
        x_range=(10.0, 10_000.0), y_range=GAIN_RANGE_MA_LBF,
        title="impedance map, the set's payload",
        x_axis_label="stiffness K_x, lbf/ft", y_axis_label="force gain K_aK_F, mA/lbf")
    impedance_map.quad(left="left", right="right", bottom="bottom", top="top", source=unstable,
                       fill_color="red", fill_alpha=0.14, line_alpha=0.0,
                       legend_label="unstable, small-signal model")
    impedance_map.line("stiffness", "gain", source=limit, color="red",
                       legend_label="its force-gain limit")
    impedance_map.line("stiffness", "gain", source=natural, color="gray", line_dash="dotted",
                       legend_label="air column alone (eq. 5.3)")
    impedance_map.scatter("stiffness", "gain", source=point, size=12, color="colour",
                          line_color="black",
                          legend_label="this setting: step-force test's verdict")
    impedance_map.legend.location = "bottom_left"
    impedance_map.legend.label_text_font_size = "8pt"
    impedance_map.legend.background_fill_alpha = 0.7
    return response, limit, unstable, point, natural, position, force, impedance_map


def page_document(page: Any) -> Any:
    """``page`` (from :func:`build_page`) in the page's template (:data:`PAGE_TEMPLATE`)."""
    pn = require("app")
    template = pn.Template(PAGE_TEMPLATE)
    template.add_panel("page", page)
    return template


def build_page() -> Any:
    """The page for one browser session: controls, then the map and the numbers, then the
    run's plots, wrapping into one column on a narrow screen."""
    pn = require("app")
    from bokeh import models as bokeh_models
    from bokeh import plotting

    names = page_sets()
    sets: dict[str, PageSet] = {}
    first = load_page_set(names[0])
    sets[names[0]] = first
    scenario_name = next(iter(SCENARIOS))
    scenario = SCENARIOS[scenario_name]
    wide = {"sizing_mode": "stretch_width"}

    set_select = pn.widgets.Select(label="parameter set", options=list(names), value=names[0],
                                   **wide)
    upload = pn.widgets.FileInput(accept=".toml", multiple=False,
                                  css_classes=[CSS_CLASSES["upload"]], **wide)
    upload_status = pn.pane.HTML("upload a parameter set (TOML, as `phact parameters "
                                 "--export` writes it)",
                                 css_classes=[CSS_CLASSES["upload_status"]], **wide)
    scenario_select = pn.widgets.Select(label="scenario", options=list(SCENARIOS),
                                        value=scenario_name, **wide)
    description = pn.pane.HTML(html.escape(scenario.description), **wide)
    gain_format = bokeh_models.CustomJSTickFormatter(code="return (10 ** tick).toPrecision(3)")
    stiffness = pn.widgets.FloatSlider(
        label="stiffness K_x, lbf/ft", start=10.0, end=3000.0, step=10.0,
        css_classes=[CSS_CLASSES["stiffness"]], **wide)
    damping = pn.widgets.FloatSlider(label="damping K_v, lbf s/ft", start=0.0, end=20.0,
                                     step=0.5, css_classes=[CSS_CLASSES["damping"]], **wide)
    force_gain = pn.widgets.FloatSlider(
        label="force gain K_aK_F, mA/lbf (log scale)", start=math.log10(GAIN_RANGE_MA_LBF[0]),
        end=math.log10(GAIN_RANGE_MA_LBF[1]), step=0.01, format=gain_format,
        css_classes=[CSS_CLASSES["force_gain"]], **wide)
    supply = pn.widgets.FloatSlider(label="supply pressure P_s, psia", start=30.0, end=150.0,
                                    step=1.0, css_classes=[CSS_CLASSES["supply"]], **wide)
    damper = pn.widgets.Checkbox(label="hydraulic damper fitted", value=False)
    opening = pn.widgets.FloatSlider(label="damper opening a_d, fraction of A_d*", start=0.05,
                                     end=1.0, step=0.01, css_classes=[CSS_CLASSES["opening"]],
                                     **wide)
    numbers = pn.pane.HTML("", css_classes=[CSS_CLASSES["numbers"]], **wide)
    error = pn.pane.HTML("", css_classes=[CSS_CLASSES["error"]], styles={"color": "#b00"},
                         **wide)
    response, limit, unstable, point, natural, position_plot, force_plot, map_plot = _figures(
        bokeh_models, plotting)

    def current() -> PageSet:
        return sets[set_select.value]

    def set_sliders(settings: Settings) -> None:
        shown = display_settings(settings)
        stiffness.value = min(max(shown["stiffness"], stiffness.start), stiffness.end)
        damping.value = min(max(shown["damping"], damping.start), damping.end)
        force_gain.value = min(max(shown["force_gain"], force_gain.start), force_gain.end)
        supply.value = round(shown["supply"])
        opening.value = shown["opening"]

    def settings_now() -> Settings:
        return Settings(
            scenario=scenario_select.value,
            stiffness=stiffness.value / _LBF_FT, damping=damping.value / _LBF_S_FT,
            force_gain=10.0 ** force_gain.value / _MA_LBF, supply_pressure=supply.value / _PSI,
            damper_installed=damper.value, damper_opening=opening.value)

    def exported(make: Any) -> io.StringIO:
        try:
            _, text = make()
        except PhactError as exc:
            # A run that cannot be built (a held state beyond the supply) is no file.
            error.object = html.escape(f"not exported: {exc}")
            return io.StringIO(f"# not exported: {exc}\n")
        return io.StringIO(text)

    def export_scenario() -> io.StringIO:
        return exported(lambda: scenario_export(current(), settings_now(),
                                                set_select.value in names))

    def export_parameters() -> io.StringIO:
        return exported(lambda: parameter_set_export(current(), settings_now()))

    scenario_download = pn.widgets.FileDownload(
        callback=export_scenario, filename="hold_a_mass.toml", label="export as scenario",
        css_classes=[CSS_CLASSES["export_scenario"]], **wide)
    parameters_download = pn.widgets.FileDownload(
        callback=export_parameters, filename=f"{names[0]}_tuned.toml",
        label="export as parameter set", css_classes=[CSS_CLASSES["export_parameters"]],
        **wide)

    def refresh(*_: Any) -> None:
        page_set = current()
        settings = settings_now()
        scenario_download.filename = scenario_filename(settings)
        parameters_download.filename = parameter_set_filename(page_set)
        try:
            outcome = evaluate(page_set, settings)
        except PhactError as exc:
            error.object = html.escape(f"error: {exc}")
            return
        error.object = ""
        response.data = _response_data(outcome)
        quads, line = _map_data(outcome)
        unstable.data = quads
        limit.data = line
        point.data = _point_data(outcome)
        natural.data = {"stiffness": [outcome.natural_stiffness * _LBF_FT] * 2,
                        "gain": list(GAIN_RANGE_MA_LBF)}
        numbers.object = numbers_html(outcome, page_set)

    def scenario_defaults(*_: Any) -> None:
        chosen = SCENARIOS[scenario_select.value]
        description.object = html.escape(chosen.description)
        stiffness.value = chosen.stiffness * _LBF_FT
        damping.value = chosen.damping * _LBF_S_FT
        force_gain.value = math.log10(chosen.force_gain * _MA_LBF)
        refresh()

    def set_defaults(*_: Any) -> None:
        page_set = current()
        lowest = math.ceil(page_set.actuator.atmospheric_pressure
                           * page_set.actuator.supply_pressure
                           / page_set.actuator.average_pressure * _PSI)
        supply.start = float(lowest)
        supply.end = float(max(150.0, math.ceil(page_set.actuator.supply_pressure * _PSI)))
        supply.value = float(round(page_set.actuator.supply_pressure * _PSI))
        opening.value = page_set.actuator.damper_opening
        refresh()

    async def uploaded(*_: Any) -> None:
        if not upload.value:
            return
        try:
            # Parsed off the server's thread: another session's sliders go on meanwhile.
            page_set = await read_upload(upload.value, upload.filename or "uploaded.toml")
            actuator_for(page_set, settings_now())
        except PhactError as exc:
            upload_status.object = html.escape(f"not loaded: {exc}")
            return
        label = f"uploaded: {page_set.label}"
        sets[label] = page_set
        if label not in set_select.options:
            set_select.options = [*set_select.options, label]
        upload_status.object = html.escape(f"loaded {page_set.label}: {page_set.actuator.name}")
        if set_select.value == label:
            set_defaults()
        else:
            set_select.value = label  # its watcher sets the defaults and refreshes

    def selected(*_: Any) -> None:
        if set_select.value not in sets:
            sets[set_select.value] = load_page_set(set_select.value)
        set_defaults()

    set_sliders(Settings(scenario_name, scenario.stiffness, scenario.damping,
                         scenario.force_gain, first.actuator.supply_pressure, False,
                         first.actuator.damper_opening))
    for slider in (stiffness, damping, force_gain, supply, opening):
        slider.param.watch(refresh, "value_throttled")
    damper.param.watch(refresh, "value")
    scenario_select.param.watch(scenario_defaults, "value")
    set_select.param.watch(selected, "value")
    upload.param.watch(uploaded, "value")
    refresh()

    controls = pn.Column(
        pn.pane.HTML("<h3 style='margin:4px 0'>phact: tune the impedance controller</h3>",
                     **wide),
        set_select, upload, upload_status, scenario_select, description,
        stiffness, damping, force_gain, supply, damper, opening,
        pn.Row(scenario_download, parameters_download, **wide), error,
        css_classes=[CSS_CLASSES["controls"]], min_width=280, max_width=400,
        sizing_mode="stretch_width", styles={"flex": "1 1 300px"})
    plot_map = pn.Column(pn.pane.Bokeh(map_plot, sizing_mode="stretch_width"),
                         css_classes=[CSS_CLASSES["map"]], min_width=300,
                         sizing_mode="stretch_width", styles={"flex": "1 1 380px"})
    numbers.styles = {"flex": "1 1 340px"}
    numbers.min_width = 300
    main = pn.Column(
        pn.FlexBox(plot_map, numbers, flex_wrap="wrap", sizing_mode="stretch_width"),
        pn.pane.Bokeh(position_plot, sizing_mode="stretch_width"),
        pn.pane.Bokeh(force_plot, sizing_mode="stretch_width"),
        min_width=300, sizing_mode="stretch_width", styles={"flex": "999 1 600px"})
    return pn.FlexBox(controls, main, flex_wrap="wrap", sizing_mode="stretch_width")
