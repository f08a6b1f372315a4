"""The page itself: Panel widgets and Bokeh plots wired to the page's model (phact.app.model).

One page per browser session (:func:`build_page`). The sliders are in the thesis's units
(lbf/ft, lbf s/ft, mA/lbf, psia), converted to SI for the model; a slider's change is acted
on when it is let go (``value_throttled``), so a drag costs one evaluation. The page reads
only the shipped parameter sets, by name, and files uploaded to it (a FileInput, validated by
phact's loader); no field takes a path.
"""

from __future__ import annotations

import html
import math
from typing import Any

import numpy as np

from phact.analysis.testbench.verdicts import SETTLED, STILL_DRIFTING, STILL_RINGING
from phact.app.model import SCENARIOS, Outcome, Settings, actuator_for, evaluate
from phact.app.sets import PageSet, load_page_set, page_sets, read_upload
from phact.errors import PhactError
from phact.extras import require
from phact.units import convert

__all__ = ["CSS_CLASSES", "build_page", "display_settings"]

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
}
"""The CSS class of each element a test (or a user's stylesheet) finds the page by."""

RESPONSE_SOURCE = "phact-response"
MAP_LIMIT_SOURCE = "phact-map-limit"
MAP_POINT_SOURCE = "phact-map-point"
MAP_NATURAL_SOURCE = "phact-map-natural"
"""Names of the Bokeh data sources: the response, the map's force-gain limit, its point and
the open-loop air column's stiffness."""

_LBF_FT = convert(1.0, "N/m", "lbf/ft")
_LBF_S_FT = convert(1.0, "N*s/m", "lbf*s/ft")
_MA_LBF = convert(1.0, "A/N", "mA/lbf")
_PSI = convert(1.0, "Pa", "psi")
_IN = convert(1.0, "m", "in")
_LBF = convert(1.0, "N", "lbf")

GAIN_RANGE_MA_LBF = (1e-3, 10.0)
"""The force-gain slider's and the map's range, mA/lbf: Table 5-I's 0.001 to 3 and beyond."""

_VERDICT_COLOURS = {SETTLED: "green", STILL_RINGING: "green", STILL_DRIFTING: "olive"}


def display_settings(settings: Settings) -> dict[str, float]:
    """The sliders' values (thesis units; the force gain as log10 of mA/lbf) for ``settings``."""
    return {
        "stiffness": settings.stiffness * _LBF_FT,
        "damping": settings.damping * _LBF_S_FT,
        "force_gain": math.log10(settings.force_gain * _MA_LBF),
        "supply": settings.supply_pressure * _PSI,
        "opening": settings.damper_opening,
    }


def _value(number: float, digits: int = 4) -> str:
    if math.isnan(number):
        return "—"
    if math.isinf(number):
        return "none"
    return f"{number:.{digits}g}"


def _numbers_html(outcome: Outcome, page_set: PageSet) -> str:
    """The numbers, as an HTML table: SI beside the thesis's units."""
    m = outcome.measurement
    s = outcome.settings
    linear = outcome.linear_stable
    linear_text = ("no linear model" if linear is None else
                   "stable" if linear else "unstable")
    limit = (f"{_value(outcome.critical_force_gain)} A/N",
             f"{_value(outcome.critical_force_gain * _MA_LBF)} mA/lbf")
    if math.isinf(outcome.critical_force_gain):
        limit = ("none: stable at every force gain", "")
    rows = [
        ("stability verdict (step-force test)",
         f"<b>{html.escape(m.verdict)}</b>: {html.escape(m.reason)}", ""),
        ("static stiffness F/x reached", f"{_value(m.static_stiffness)} N/m",
         f"{_value(m.static_stiffness * _LBF_FT)} lbf/ft"),
        ("fitted stiffness K", f"{_value(m.dynamic_stiffness)} N/m",
         f"{_value(m.dynamic_stiffness * _LBF_FT)} lbf/ft"),
        ("fitted damping B", f"{_value(m.damping)} N s/m",
         f"{_value(m.damping * _LBF_S_FT)} lbf s/ft"),
        ("asked: K_x, K_v", f"{_value(s.stiffness)} N/m, {_value(s.damping)} N s/m",
         f"{_value(s.stiffness * _LBF_FT)} lbf/ft, {_value(s.damping * _LBF_S_FT)} lbf s/ft"),
        ("linear model's force-gain limit", *limit),
        ("linear model's verdict", html.escape(linear_text), ""),
        ("air column's stiffness (eq. 5.3)", f"{_value(outcome.natural_stiffness)} N/m",
         f"{_value(outcome.natural_stiffness * _LBF_FT)} lbf/ft"),
        ("damper coefficient c (eq. 5.6)", f"{_value(outcome.damper_coefficient)} N s²/m²", ""),
    ]
    body = "".join(f"<tr><td>{name}</td><td>{si}</td><td>{thesis}</td></tr>"
                   for name, si, thesis in rows)
    notes = [f"payload: {html.escape(page_set.payload_source)}"]
    if s.scenario == "hold a mass" and outcome.position.size:
        notes.append(f"released {outcome.position[0] * _IN:.3g} in from the set-point (1 in, "
                     "or nearer where the chambers cannot hold K_x x)")
    if outcome.run_error:
        notes.append(f"the scenario's run failed: {html.escape(outcome.run_error)}")
    if outcome.end_stop:
        notes.append("the ram struck an end stop in the scenario's run")
    if outcome.linear_note:
        notes.append(html.escape(outcome.linear_note))
    return (f"<table class='phact-table'><tr><th></th><th>SI</th><th>thesis units</th></tr>"
            f"{body}</table><p>" + "<br>".join(notes) + "</p>")


def _response_data(outcome: Outcome) -> dict[str, Any]:
    return {"time": outcome.time, "position": outcome.position * _IN,
            "setpoint": outcome.setpoint * _IN, "force": outcome.sensor_force * _LBF}


def _limit_data(outcome: Outcome) -> dict[str, Any]:
    top = GAIN_RANGE_MA_LBF[1]
    # No limit (stable at every gain) is drawn at the top of the map, NaN leaves a gap.
    gains = np.minimum(outcome.map_critical * _MA_LBF, top)
    return {"stiffness": outcome.map_stiffness * _LBF_FT, "gain": gains}


def _point_data(outcome: Outcome) -> dict[str, Any]:
    s = outcome.settings
    colour = _VERDICT_COLOURS.get(outcome.measurement.verdict, "red")
    return {"stiffness": [s.stiffness * _LBF_FT], "gain": [s.force_gain * _MA_LBF],
            "colour": [colour], "verdict": [outcome.measurement.verdict]}


def _figures(bokeh_models: Any, plotting: Any) -> tuple[Any, ...]:
    response = bokeh_models.ColumnDataSource(
        name=RESPONSE_SOURCE, data={"time": [], "position": [], "setpoint": [], "force": []})
    limit = bokeh_models.ColumnDataSource(name=MAP_LIMIT_SOURCE,
                                          data={"stiffness": [], "gain": []})
    point = bokeh_models.ColumnDataSource(
        name=MAP_POINT_SOURCE, data={"stiffness": [], "gain": [], "colour": [], "verdict": []})
    position = plotting.figure(height=260, sizing_mode="stretch_width",
                               title="response: position", x_axis_label="time, s",
                               y_axis_label="position, in")
    position.line("time", "setpoint", source=response, color="gray", line_dash="dashed",
                  legend_label="set-point")
    position.line("time", "position", source=response, color="navy", legend_label="ram")
    position.legend.location = "top_right"
    force = plotting.figure(height=200, sizing_mode="stretch_width", x_range=position.x_range,
                            title="load cell force", x_axis_label="time, s",
                            y_axis_label="force, lbf")
    force.line("time", "force", source=response, color="firebrick")
    impedance_map = plotting.figure(
        height=360, width=420, x_axis_type="log", y_axis_type="log",
        x_range=(10.0, 10_000.0), y_range=GAIN_RANGE_MA_LBF,
        title="impedance map: K_x against K_aK_F", x_axis_label="stiffness K_x, lbf/ft",
        y_axis_label="force gain K_aK_F, mA/lbf")
    impedance_map.varea(x="stiffness", y1="gain", y2=GAIN_RANGE_MA_LBF[1], source=limit,
                        fill_color="red", fill_alpha=0.12,
                        legend_label="unstable (linear model)")
    impedance_map.line("stiffness", "gain", source=limit, color="red",
                       legend_label="force-gain limit")
    natural = bokeh_models.ColumnDataSource(name=MAP_NATURAL_SOURCE,
                                            data={"stiffness": [], "gain": []})
    impedance_map.line("stiffness", "gain", source=natural, color="gray", line_dash="dotted",
                       legend_label="air column alone (eq. 5.3)")
    impedance_map.scatter("stiffness", "gain", source=point, size=12, color="colour",
                          legend_label="this setting (colour: the test's verdict)")
    impedance_map.legend.location = "bottom_left"
    impedance_map.legend.label_text_font_size = "8pt"
    return response, limit, point, natural, position, force, impedance_map


def build_page() -> Any:
    """The page for one browser session: controls on the left, plots and numbers beside."""
    pn = require("app")
    from bokeh import models as bokeh_models
    from bokeh import plotting

    names = page_sets()
    sets: dict[str, PageSet] = {}
    first = load_page_set(names[0])
    sets[names[0]] = first
    scenario_name = next(iter(SCENARIOS))
    scenario = SCENARIOS[scenario_name]

    set_select = pn.widgets.Select(label="parameter set", options=list(names), value=names[0])
    upload = pn.widgets.FileInput(accept=".toml", multiple=False,
                                  css_classes=[CSS_CLASSES["upload"]])
    upload_status = pn.pane.HTML("upload a parameter set (TOML, as `phact parameters "
                                 "--export` writes it)",
                                 css_classes=[CSS_CLASSES["upload_status"]])
    scenario_select = pn.widgets.Select(label="scenario", options=list(SCENARIOS),
                                        value=scenario_name)
    description = pn.pane.HTML(html.escape(scenario.description))
    gain_format = bokeh_models.CustomJSTickFormatter(code="return (10 ** tick).toPrecision(3)")
    stiffness = pn.widgets.FloatSlider(
        label="stiffness K_x, lbf/ft", start=10.0, end=3000.0, step=10.0,
        css_classes=[CSS_CLASSES["stiffness"]])
    damping = pn.widgets.FloatSlider(label="damping K_v, lbf s/ft", start=0.0, end=20.0,
                                     step=0.5, css_classes=[CSS_CLASSES["damping"]])
    force_gain = pn.widgets.FloatSlider(
        label="force gain K_aK_F, mA/lbf (log scale)", start=math.log10(GAIN_RANGE_MA_LBF[0]),
        end=math.log10(GAIN_RANGE_MA_LBF[1]), step=0.01, format=gain_format,
        css_classes=[CSS_CLASSES["force_gain"]])
    supply = pn.widgets.FloatSlider(label="supply pressure P_s, psia", start=30.0, end=150.0,
                                    step=1.0, css_classes=[CSS_CLASSES["supply"]])
    damper = pn.widgets.Checkbox(label="hydraulic damper fitted", value=False)
    opening = pn.widgets.FloatSlider(label="damper opening a_d, fraction of A_d*", start=0.05,
                                     end=1.0, step=0.01, css_classes=[CSS_CLASSES["opening"]])
    numbers = pn.pane.HTML("", css_classes=[CSS_CLASSES["numbers"]], sizing_mode="stretch_width")
    error = pn.pane.HTML("", css_classes=[CSS_CLASSES["error"]], styles={"color": "#b00"})
    response, limit, point, natural, position_plot, force_plot, map_plot = _figures(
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

    def refresh(*_: Any) -> None:
        page_set = current()
        try:
            outcome = evaluate(page_set, settings_now())
        except PhactError as exc:
            error.object = html.escape(f"error: {exc}")
            return
        error.object = ""
        response.data = _response_data(outcome)
        limit.data = _limit_data(outcome)
        point.data = _point_data(outcome)
        natural.data = {"stiffness": [outcome.natural_stiffness * _LBF_FT] * 2,
                        "gain": list(GAIN_RANGE_MA_LBF)}
        numbers.object = _numbers_html(outcome, page_set)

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
        "## phact: tune the impedance controller",
        set_select, upload, upload_status, scenario_select, description,
        stiffness, damping, force_gain, supply, damper, opening, error, width=340)
    plots = pn.Column(
        pn.pane.Bokeh(position_plot, sizing_mode="stretch_width"),
        pn.pane.Bokeh(force_plot, sizing_mode="stretch_width"),
        pn.Row(pn.pane.Bokeh(map_plot), numbers, sizing_mode="stretch_width"),
        sizing_mode="stretch_width")
    return pn.Row(controls, plots, sizing_mode="stretch_width")
