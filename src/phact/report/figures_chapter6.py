"""The report's figures of chapter 6: the baseline's figures of merit, the Z-width maps, the
state-feedback impedance and the design studies' sweeps."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from phact.experiments.base import Reproduction
from phact.experiments.chapter6.merit import FIGURES, RIG_SET, parse_metric_name
from phact.experiments.chapter6.zwidth import ZWidthMaps
from phact.parameters import THESIS_SET
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import figure_title as _title
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["plot_figures_of_merit", "plot_sweeps", "plot_z_width_maps"]


def plot_figures_of_merit(rep: Reproduction, path: Path) -> Path:
    """One panel per figure of merit: its value on each set, in the thesis's unit."""
    fig = _canvas(_title(rep), (11.0, 5.5))
    axes = fig.subplots(2, 4).ravel()
    for ax, figure in zip(axes, FIGURES, strict=True):
        values = []
        for set_name in (THESIS_SET, RIG_SET):
            match = [m for m in rep.metrics if m.parameter_set == set_name
                     and (p := parse_metric_name(m.name)) is not None
                     and p.figure == figure.name]
            value = match[0].ours if match else math.nan
            values.append(convert(value, figure.unit, figure.thesis_unit)
                          if math.isfinite(value) else 0.0)
        ax.bar([0, 1], values, color=["C0", "C1"])
        ax.set_xticks([0, 1], ["thesis1983", "rig"])
        ax.set_title(f"{figure.title}\n({figure.thesis_unit})", fontsize=8)
        ax.tick_params(labelsize=7)
    return _save(fig, path)


def plot_z_width_maps(rep: Reproduction, path: Path) -> Path:
    """Each Z-width map (passive: green) over damping and stiffness in lbf-ft units."""
    data = rep.figure_data(ZWidthMaps)
    columns = 2
    rows = max(1, math.ceil(len(data.maps) / columns))
    fig = _canvas(_title(rep), (10.0, 4.0 * rows))
    axes = np.atleast_1d(fig.subplots(rows, columns)).ravel()
    for ax, (label, zw) in zip(axes, data.maps.items(), strict=False):
        stiffness = [convert(k, "N/m", "lbf/ft") for k in zw.stiffness]
        damping = [convert(b, "N*s/m", "lbf*s/ft") for b in zw.damping]
        positions = np.arange(len(damping))
        ax.pcolormesh(positions, stiffness, zw.passive.astype(float), cmap="Greens",
                      vmin=0.0, vmax=1.2, shading="nearest")
        ax.set_yscale("log")
        ax.set_xticks(positions, [f"{b:g}" for b in damping])
        ax.set_xlabel("damping K_v (lbf s/ft)")
        ax.set_ylabel("stiffness K_x (lbf/ft)")
        ax.set_title(f"{label}: {int(zw.passive.sum())} of {zw.passive.size} passive",
                     fontsize=9)
    for ax in axes[len(data.maps):]:
        ax.set_visible(False)
    return _save(fig, path)


def plot_sweeps(rep: Reproduction, path: Path) -> Path:
    """One panel per swept quantity of a design study (``Sweeps`` figure data): each figure
    measured along it, on each set, against the parameter's value."""
    from phact.experiments.chapter6.design import Sweeps

    data = rep.figure_data(Sweeps)
    panels = list(data.curves)
    columns = 2
    rows = max(1, math.ceil(len(panels) / columns))
    fig = _canvas(_title(rep), (11.0, 3.6 * rows))
    axes = np.atleast_1d(fig.subplots(rows, columns)).ravel()
    for ax, key in zip(axes, panels, strict=False):
        curve = data.curves[key]
        for index, (label, values) in enumerate(curve.values.items()):
            ax.plot(curve.x, values, "o-", color=f"C{index}", label=label, markersize=3)
        if curve.logx:
            ax.set_xscale("log")
        if curve.logy:
            ax.set_yscale("log")
        ax.set_xlabel(curve.x_label)
        ax.set_ylabel(curve.y_label)
        ax.set_title(curve.title, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    return _save(fig, path)
