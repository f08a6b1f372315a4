"""The report's figure of the force loop's stability limit on the rig set and the thesis's model."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from phact.experiments.base import Reproduction
from phact.experiments.rig import ForceLoopLimits
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import figure_title as _title
from phact.report.canvas import save as _save
from phact.report.figures_map import VERDICT_STYLE
from phact.units import convert

__all__ = ["plot_force_loop_limits"]


def plot_force_loop_limits(rep: Reproduction, path: Path) -> Path:
    """Top: each case's verdict along the force gain; bottom: the ram's velocity at the first
    unstable gain of each case that has one."""
    data = rep.figure_data(ForceLoopLimits)
    fig = _canvas(_title(rep), (8.0, 8.0))
    strip, trace = fig.subplots(2, 1)
    gains = np.array([convert(g, "A/N", "mA/lbf") for g in data.force_gains])
    labels, shown = [], set()
    for row, ((set_name, configuration), verdicts) in enumerate(data.verdicts.items()):
        labels.append(f"{set_name}\n{configuration.replace('_', ' ')}")
        for gain, verdict in zip(gains, verdicts, strict=True):
            style = dict(VERDICT_STYLE.get(verdict, {"marker": "s", "color": "grey",
                                                     "label": verdict}))
            label = style.pop("label")
            strip.semilogx([gain], [row], linestyle="none", markersize=6,
                           label=None if label in shown else label, **style)
            shown.add(label)
    strip.set_yticks(range(len(labels)), labels, fontsize=7)
    strip.invert_yaxis()
    strip.set_xlabel("force gain K_aK_F (mA/lbf)")
    strip.grid(True, which="both", axis="x", alpha=0.3)
    strip.legend(fontsize=7, loc="lower left", ncol=3)
    strip.set_title("step-force test at the compliant end: verdict along the force gain",
                    fontsize=9)
    for (set_name, configuration), run in data.onset_runs.items():
        trace.plot(run.time, convert(1.0, "m/s", "in/s") * run["velocity"], linewidth=0.8,
                   label=f"{set_name}, {configuration.replace('_', ' ')}")
    trace.set_xlabel("time (s)")
    trace.set_ylabel("ram velocity (in/s)")
    trace.grid(True, alpha=0.3)
    trace.legend(fontsize=7)
    trace.set_title("at the first unstable force gain of each case", fontsize=9)
    return _save(fig, path)
