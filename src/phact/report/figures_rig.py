"""The report's figure of the force loop's stability limit on the rig set and the thesis's model."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from phact.experiments.base import Reproduction
from phact.experiments.rig import ForceLoopLimits
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import figure_title as _title
from phact.report.canvas import growth_axes
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["plot_force_loop_limits"]

_STYLE = {"nominal": "-", "low_supply": "--", "damper_removed": ":"}


def plot_force_loop_limits(rep: Reproduction, path: Path) -> Path:
    """Top: the rest state's fastest growth rate along the force gain for each case; bottom:
    the sensor force of the runs past the rig's limit."""
    data = rep.figure_data(ForceLoopLimits)
    fig = _canvas(_title(rep), (8.0, 8.0))
    curves, trace = fig.subplots(2, 1)
    gains = convert(1.0, "A/N", "mA/lbf") * np.asarray(data.force_gains)
    colours = {}
    for (set_name, configuration), growth in data.growth.items():
        colour = colours.setdefault(set_name, f"C{len(colours)}")
        finite = np.isfinite(growth)
        curves.semilogx(gains[finite], growth[finite], _STYLE[configuration], color=colour,
                        label=f"{set_name}, {configuration.replace('_', ' ')}")
        limit = data.limits[(set_name, configuration)]
        if limit.found:
            curves.axvline(convert(limit.gain, "A/N", "mA/lbf"), color=colour,
                           linestyle=_STYLE[configuration], linewidth=0.6, alpha=0.6)
    growth_axes(curves, 60.0)
    curves.set_title("rest state at the compliant end: above zero it is unstable", fontsize=9)
    for index, (set_name, run) in enumerate(data.runs.items()):
        trace.plot(run.time, convert(1.0, "N", "lbf") * run["sensor_force"], linewidth=0.7,
                   color=f"C{index}", label=set_name)
    trace.set_xlabel("time (s)")
    trace.set_ylabel("sensor force (lbf)")
    trace.grid(True, alpha=0.3)
    trace.legend(fontsize=7)
    trace.set_title("backdriven by a 2 Hz push at 10 times the rig's limit", fontsize=9)
    return _save(fig, path)
