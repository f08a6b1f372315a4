"""The report's figures of Section 5.5.2: released payloads, bungee tracking, catching a mass."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from phact.experiments.base import Reproduction
from phact.experiments.chapter5_catch import Catches
from phact.experiments.chapter5_dynamics import ReleaseResponses, Tracking
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["plot_bungee_tracking", "plot_catch", "plot_initial_condition_responses"]

_MM_PER_IN = 25.4
_N_PER_LBF = convert(1.0, "lbf", "N")


def _canvas(rep: Reproduction, size: tuple[float, float]) -> Figure:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    fig.suptitle(f"{rep.thesis_caption.split(':')[0]}: {rep.title} (phact)", fontsize=12)
    return fig


def _inches_beside(ax: Axes, label: str) -> None:
    """A right-hand axis in inches beside a left one in mm."""
    right = ax.secondary_yaxis("right", functions=(lambda v: v / _MM_PER_IN,
                                                   lambda v: v * _MM_PER_IN))
    right.set_ylabel(f"{label} (in)")


def _lbf_beside(ax: Axes, label: str) -> None:
    """A right-hand axis in lbf beside a left one in N."""
    right = ax.secondary_yaxis("right", functions=(lambda v: v / _N_PER_LBF,
                                                   lambda v: v * _N_PER_LBF))
    right.set_ylabel(f"{label} (lbf)")


def _position_axis(ax: Axes, label: str = "ram position x") -> None:
    ax.set_ylabel(f"{label} (mm)")
    _inches_beside(ax, label)
    ax.grid(True, alpha=0.3)


def _force_axis(ax: Axes, label: str = "interaction force F_td") -> None:
    ax.set_ylabel(f"{label} (N)")
    _lbf_beside(ax, label)
    ax.grid(True, alpha=0.3)


def plot_initial_condition_responses(rep: Reproduction, path: Path) -> Path:
    """Fig. 5-6: released-payload positions with their fitted second orders, by family, and
    the interaction forces."""
    data = rep.figure_data(ReleaseResponses)
    families = data.families or {"responses": list(rep.runs)}
    fig = _canvas(rep, (8.5, 3.2 * (len(families) + 1)))
    axes = fig.subplots(len(families) + 1, 1, sharex=True)
    fits = data.fits
    colours = {label: f"C{i}" for i, label in enumerate(rep.runs)}
    for ax, (family, labels) in zip(axes, families.items(), strict=False):
        for label in labels:
            run = rep.runs[label]
            ax.plot(run.time, 1e3 * np.asarray(run["position"]), color=colours[label],
                    label=label)
            if label in fits:
                fit = fits[label]
                ax.plot(run.time, 1e3 * fit.response(run.time), color="k", linestyle="--",
                        linewidth=0.8)
        _position_axis(ax)
        ax.set_title(f"{family}; dashed: fitted mass-spring-damper", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    force = axes[-1]
    for label, run in rep.runs.items():
        force.plot(run.time, np.asarray(run["sensor_force"]), color=colours[label],
                   linewidth=0.9, label=label)
    _force_axis(force)
    force.set_xlabel("time t (s)")
    return _save(fig, path)


def plot_bungee_tracking(rep: Reproduction, path: Path) -> Path:
    """Tracking against a bungee: set-point and position over time, then for each setting the
    position error against the interaction force beside the lines of slope 1/K_x and of the
    linear model's static stiffness."""
    fig = _canvas(rep, (8.5, 3.3 * (len(rep.runs) + 1)))
    motion, *panels = fig.subplots(len(rep.runs) + 1, 1)
    static = rep.figure_data(Tracking).static_stiffness
    for index, ((label, run), panel) in enumerate(zip(rep.runs.items(), panels, strict=True)):
        colour = f"C{index}"
        motion.plot(run.time, 1e3 * np.asarray(run["position"]), color=colour, label=label)
        motion.plot(run.time, 1e3 * np.asarray(run["command"]), color="k", linestyle=":",
                    linewidth=0.9)
        error = np.asarray(run["command"]) - np.asarray(run["position"])
        force = np.asarray(run["sensor_force"])
        panel.plot(force, 1e3 * error, ".", color=colour, markersize=2, label=label)
        span = np.array([force.min(), force.max()])
        panel.plot(span, 1e3 * span / run.simulation.controller.stiffness, color="k",
                   linestyle="--", linewidth=0.9, label="slope 1/K_x")
        if label in static:
            panel.plot(span, 1e3 * span / static[label], color="k", linestyle=":",
                       linewidth=1.2, label="slope 1/K_static (eq. 5.12 at s = 0)")
        panel.set_xlabel("interaction force F_td (N)")
        top = panel.secondary_xaxis("top", functions=(lambda v: v / _N_PER_LBF,
                                                      lambda v: v * _N_PER_LBF))
        top.set_xlabel("F_td (lbf)")
        _position_axis(panel, "error x_set - x")
        panel.legend(fontsize=7, loc="upper left")
    motion.set_xlabel("time t (s)")
    motion.set_title("dotted: set-point x_set", fontsize=9)
    _position_axis(motion)
    motion.legend(fontsize=7, loc="lower left")
    return _save(fig, path)


def plot_catch(rep: Reproduction, path: Path) -> Path:
    """Figs. 5-7, 5-8: ram and mass positions, the interaction force, and the impact(s)."""
    fig = _canvas(rep, (8.5, 10.0))
    positions, forces, spike = fig.subplots(3, 1)
    summaries = rep.figure_data(Catches).summaries
    for index, (label, run) in enumerate(rep.runs.items()):
        colour = f"C{index}"
        t = np.asarray(run.time)
        positions.plot(t, 1e3 * np.asarray(run["position"]), color=colour,
                       label=f"ram, {label}")
        positions.plot(t, 1e3 * np.asarray(run["mass_position"]), color=colour,
                       linestyle="--", linewidth=0.9, label=f"mass, {label}")
        force = np.asarray(run["sensor_force"])
        forces.plot(t, force, color=colour, linewidth=0.9, label=label)
        early = t <= 0.03
        spike.plot(1e3 * t[early], force[early], color=colour, linewidth=0.9, label=label)
        summary = summaries.get(label)
        if summary is not None:
            onsets = np.asarray(summary.impact_times)
            spike.plot(1e3 * onsets[onsets <= 0.03], np.zeros(np.count_nonzero(onsets <= 0.03)),
                       "v", color=colour, markersize=6)
    # The departing mass would stretch the axis without end: frame the ram's travel.
    ram = np.concatenate([1e3 * np.asarray(r["position"]) for r in rep.runs.values()])
    margin = 0.1 * max(float(np.ptp(ram)), 5.0)
    positions.set_ylim(float(ram.min()) - margin, max(float(ram.max()), 5.0) + margin)
    positions.set_xlabel("time t (s)")
    positions.set_title("solid: ram (load-cell face); dashed: the free mass", fontsize=9)
    _position_axis(positions, "position")
    positions.legend(fontsize=7, loc="lower right", ncol=2)
    peak = max(float(np.max(np.asarray(r["sensor_force"]))) for r in rep.runs.values())
    forces.set_ylim(-0.05 * peak, 0.15 * peak)
    forces.set_xlabel("time t (s)")
    forces.set_title("after the impact (the spike is off the scale: see below)", fontsize=9)
    _force_axis(forces)
    forces.legend(fontsize=7, loc="upper right")
    spike.set_xlabel("time t (ms)")
    spike.set_title("the first 30 ms: the spike at impact (triangles: contact onsets)",
                    fontsize=9)
    _force_axis(spike)
    return _save(fig, path)
