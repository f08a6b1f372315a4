"""The page's numbers: each verdict beside the run or the model it is of, then the impedance.

Three verdicts, never one standing for another: the run shown (the scenario on the screen, the
non-linear model), the step-force test of Section 5.5.1 with the set's payload (the map's plane,
Table 5-I's test, whose numbers are the reached stiffness and damping) and the small-signal
model at rest (the map's shading and its force-gain limit, the spool's lag included). Where
two of them disagree the page says why they may. SI beside the thesis's units; plain HTML.
"""

from __future__ import annotations

import html
import math

from phact.analysis.testbench.verdicts import (
    SETTLED,
    STABLE_VERDICTS,
    STILL_DRIFTING,
    STILL_RINGING,
)
from phact.app.model import SCENARIOS, Outcome
from phact.app.sets import PageSet
from phact.app.small_signal import MAP_FORCE_GAINS
from phact.units import convert

__all__ = ["VERDICT_COLOURS", "numbers_html"]

VERDICT_COLOURS = {SETTLED: "green", STILL_RINGING: "green", STILL_DRIFTING: "olive"}
"""The map point's colour by the step-force test's verdict (red for every unstable one)."""

_LBF_FT = convert(1.0, "N/m", "lbf/ft")
_LBF_S_FT = convert(1.0, "N*s/m", "lbf*s/ft")
_MA_LBF = convert(1.0, "A/N", "mA/lbf")
_IN = convert(1.0, "m", "in")

_DIFFERENT_RUNS = (
    "The run shown and the step-force test differ: they are different runs (the run carries "
    "its scenario's load, the test the set's payload pushed by a step force), so a setting "
    "can hold one and not the other; the map's point is the test's.")
_DIFFERENT_MODELS = (
    "The small-signal model and the step-force test differ: the small-signal model is the "
    "actuator linearized at rest, without friction and without the valve's saturation, which "
    "the non-linear test has (a limit cycle it does not predict is theirs; a growth it "
    "predicts may be held back by them).")


def _value(number: float, digits: int = 4) -> str:
    if math.isnan(number):
        return "—"
    if math.isinf(number):
        return "none"
    return f"{number:.{digits}g}"


def _run_row(outcome: Outcome) -> tuple[str, str, str]:
    name = (f"the run shown ({html.escape(outcome.settings.scenario)}, non-linear model)")
    run = outcome.run
    if run is None:
        return name, "<b>not run</b>: see below", ""
    text = f"<b>{html.escape(run.verdict)}</b>: {html.escape(run.reason)}"
    if math.isfinite(run.late_amplitude) and run.scale > 0.0:
        text += (f" (late swing ±{run.late_amplitude * _IN:.2g} in, "
                 f"{100 * run.late_amplitude / run.scale:.2g} % of "
                 f"{'the travel' if run.tracking else 'its peak'})")
    return name, text, ""


def _small_signal_rows(outcome: Outcome) -> list[tuple[str, str, str]]:
    model = outcome.small_signal
    name = "small-signal model at rest (the map's shading)"
    if model is None:
        return [(name, "no model for this set: see below", "")]
    word = "stable" if model.stable else "unstable"
    pair = f", a pair at {model.frequency:.3g} Hz" if model.frequency > 0.0 else ", a real pole"
    rows = [(name, f"<b>{word}</b>: largest pole real part {model.growth:.3g} 1/s{pair}; "
             f"{html.escape(model.model)}", "")]
    gain = model.critical_force_gain
    top = MAP_FORCE_GAINS[-1]
    if math.isinf(gain):
        limit = (f"none up to {_value(top)} A/N", f"{_value(top * _MA_LBF)} mA/lbf")
    elif model.unstable_below:
        limit = (f"unstable from {_value(gain)} A/N up", f"{_value(gain * _MA_LBF)} mA/lbf")
    else:
        limit = (f"{_value(gain)} A/N", f"{_value(gain * _MA_LBF)} mA/lbf")
    rows.append(("its force-gain limit at this K_x, K_v", *limit))
    return rows


def _notes(outcome: Outcome, page_set: PageSet) -> list[str]:
    s = outcome.settings
    notes = [f"payload: {html.escape(page_set.payload_source)}",
             f"the run shown: {html.escape(SCENARIOS[s.scenario].description)}"]
    if s.scenario == "hold a mass" and outcome.position.size:
        notes.append(f"released {outcome.position[0] * _IN:.3g} in from the set-point (1 in, "
                     "or nearer where the chambers cannot hold K_x x)")
    if outcome.run_error:
        notes.append(f"the scenario's run failed: {html.escape(outcome.run_error)}")
    if outcome.end_stop:
        notes.append("the ram struck an end stop in the scenario's run")
    if outcome.linear_note:
        notes.append(html.escape(outcome.linear_note))
    tested = outcome.measurement.verdict in STABLE_VERDICTS
    if outcome.run is not None and (outcome.run.verdict in STABLE_VERDICTS) != tested:
        notes.append(_DIFFERENT_RUNS)
    if outcome.small_signal is not None and outcome.small_signal.stable != tested:
        notes.append(_DIFFERENT_MODELS)
    return notes


def numbers_html(outcome: Outcome, page_set: PageSet) -> str:
    """The verdicts and numbers of ``outcome`` as an HTML table (SI beside thesis units)."""
    m = outcome.measurement
    s = outcome.settings
    rows = [
        _run_row(outcome),
        ("step-force test (Section 5.5.1, the set's payload, non-linear model)",
         f"<b>{html.escape(m.verdict)}</b>: {html.escape(m.reason)}", ""),
        *_small_signal_rows(outcome),
        ("static stiffness F/x reached", f"{_value(m.static_stiffness)} N/m",
         f"{_value(m.static_stiffness * _LBF_FT)} lbf/ft"),
        ("fitted stiffness K", f"{_value(m.dynamic_stiffness)} N/m",
         f"{_value(m.dynamic_stiffness * _LBF_FT)} lbf/ft"),
        ("fitted damping B", f"{_value(m.damping)} N s/m",
         f"{_value(m.damping * _LBF_S_FT)} lbf s/ft"),
        ("asked: K_x, K_v", f"{_value(s.stiffness)} N/m, {_value(s.damping)} N s/m",
         f"{_value(s.stiffness * _LBF_FT)} lbf/ft, {_value(s.damping * _LBF_S_FT)} lbf s/ft"),
        ("air column's stiffness (eq. 5.3)", f"{_value(outcome.natural_stiffness)} N/m",
         f"{_value(outcome.natural_stiffness * _LBF_FT)} lbf/ft"),
        ("damper coefficient c (eq. 5.6)", f"{_value(outcome.damper_coefficient)} N s²/m²", ""),
    ]
    body = "".join(
        f"<tr><td>{name}</td><td colspan='2'>{si}</td></tr>" if not thesis and "<b>" in si
        else f"<tr><td>{name}</td><td>{si}</td><td>{thesis}</td></tr>"
        for name, si, thesis in rows)
    return ("<table class='phact-table' style='font-size:90%;border-collapse:collapse'>"
            "<tr><th></th><th>SI</th><th>thesis units</th></tr>"
            f"{body}</table><p style='font-size:85%'>" + "<br>".join(_notes(outcome, page_set))
            + "</p>")
