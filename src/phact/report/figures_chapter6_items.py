"""The report's figures of chapter 6's items 2-7: each item against the unchanged actuator,
valve choices, friction laws, lead-lag loop."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from phact.experiments.base import Metric, Reproduction
from phact.experiments.chapter6.friction import FrictionLaws
from phact.experiments.chapter6.lead_lag import LeadLagLimits
from phact.experiments.chapter6.valves import ValveChoices
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import figure_title as _title
from phact.report.canvas import growth_axes
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["changes_against_unchanged", "plot_against_unchanged", "plot_friction_laws",
           "plot_lead_lag_limits", "plot_valve_choices"]

_LAW_COLOUR = {"coulomb": "k", "stribeck": "C0", "lugre": "C3"}


def plot_friction_laws(rep: Reproduction, path: Path) -> Path:
    """Fig. 3-14 per friction law: ram position vs time, one panel per (set, k_x)."""
    data = rep.figure_data(FrictionLaws)
    panels = sorted({(s, kx) for s, _, kx in data.runs})
    fig = _canvas(_title(rep), (10.0, 7.5))
    axes = np.atleast_1d(fig.subplots(2, max(1, len(panels) // 2), squeeze=False)).ravel()
    inch = convert(1.0, "m", "in")
    for ax, (set_name, kx) in zip(axes, panels, strict=False):
        for (s, law, k), run in data.runs.items():
            if (s, k) != (set_name, kx):
                continue
            amplitude = data.amplitude[(s, law, k)]
            ax.plot(run.time, inch * np.asarray(run["position"]), color=_LAW_COLOUR[law],
                    linewidth=0.8, label=f"{law} (cycle {amplitude * 1e3:.2f} mm p-p)")
        ax.set_title(f"{set_name}, k_x = {kx:g}", fontsize=9)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("ram position (in)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    return _save(fig, path)


def plot_lead_lag_limits(rep: Reproduction, path: Path) -> Path:
    """The force loop's fastest growth rate along the force gain, per filter and set."""
    data = rep.figure_data(LeadLagLimits)
    fig = _canvas(_title(rep), (8.0, 5.5))
    ax = fig.subplots(1, 1)
    gains = convert(1.0, "A/N", "mA/lbf") * np.asarray(data.force_gains)
    styles = {}
    for (set_name, filter_name), growth in data.growth.items():
        style = styles.setdefault(set_name, ["-", "--"][len(styles) % 2])
        finite = np.isfinite(growth)
        ax.semilogx(gains[finite], growth[finite], style, label=f"{set_name}, {filter_name}")
    growth_axes(ax, 80.0)
    return _save(fig, path)


def plot_valve_choices(rep: Reproduction, path: Path) -> Path:
    """Each valve's figures of merit over the set's own valve's, one panel per set (a bar at
    0 is a figure that vanished: no stable stiffness, or no limit cycle); the pilot's pair,
    compared with each other at the low supply, is in the metrics."""
    data = rep.figure_data(ValveChoices)
    sets = list(dict.fromkeys(s for s, _, _ in data.values))
    valves = [v for v in dict.fromkeys(v for _, v, _ in data.values)
              if not v.startswith("pilot")]
    figures = [f for f in dict.fromkeys(f for _, _, f in data.values)
               if all((s, f) in data.baseline for s in sets)]
    fig = _canvas(_title(rep), (9.0, 7.5))
    axes = np.atleast_1d(fig.subplots(len(sets), 1, squeeze=False)).ravel()
    width = 0.8 / max(1, len(valves))
    for ax, set_name in zip(axes, sets, strict=True):
        for i, valve in enumerate(valves):
            ratios = []
            for figure in figures:
                value = data.values.get((set_name, valve, figure), np.nan)
                base = data.baseline[(set_name, figure)]
                ratios.append(value / base if base else np.nan)
            ax.bar(np.arange(len(figures)) + i * width, ratios, width,
                   label=valve.replace("_", " "))
        ax.axhline(1.0, color="k", linewidth=0.8)
        ax.set_xticks(np.arange(len(figures)) + 0.4 - width / 2)
        ax.set_xticklabels([f.replace("_", " ") for f in figures], fontsize=8)
        ax.set_ylabel("over the set's own valve")
        ax.set_title(f"{set_name} (its own valve: 1)", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def changes_against_unchanged(metrics: list[Metric]) -> dict[str, list[tuple[str, float]]]:
    """Per parameter set, each metric's (figure: its name after ``ch6.<item>.``, (ours - expected) /
    |expected|): the change against the item's run of the unchanged actuator, which chapter
    6's metrics carry as ``expected``; metrics without a finite, non-zero one are left out."""
    changes: dict[str, list[tuple[str, float]]] = {}
    for metric in metrics:
        change = metric.expected_difference
        if change is None or not math.isfinite(change):
            continue
        # the item is the figure's title: the label is the figure (and its variant)
        label = metric.name.removeprefix("rig.").removeprefix("ch6.").partition(".")[2]
        changes.setdefault(metric.parameter_set, []).append((label, change))
    return changes


def plot_against_unchanged(rep: Reproduction, path: Path) -> Path:
    """An item's figures against the unchanged actuator's, in per cent, one panel per set
    (items 2-4: pressure feedback, the semi-active damper, the damper beyond the sensor)."""
    changes = changes_against_unchanged(rep.metrics)
    fig = _canvas(_title(rep), (9.0, 2.0 + 2.6 * max(1, len(changes))))
    axes = np.atleast_1d(fig.subplots(max(1, len(changes)), 1, squeeze=False)).ravel()
    for ax, (set_name, rows) in zip(axes, changes.items(), strict=False):
        labels = [label.replace("_", " ") for label, _ in rows]
        values = [100.0 * change for _, change in rows]
        ax.barh(np.arange(len(rows)), values, color="C0")  # better is up or down by figure
        ax.set_yticks(np.arange(len(rows)))
        ax.set_yticklabels(labels, fontsize=7)
        ax.axvline(0.0, color="k", linewidth=0.8)
        ax.set_xlabel("change against the unchanged actuator (%)")
        ax.set_title(set_name, fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
    return _save(fig, path)
