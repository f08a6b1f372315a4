"""The report's chapter 4 figures: pole maps, root loci with step responses, Bode plots."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes

from phact.analysis.linear.frf_fit import FrequencyResponseFit
from phact.experiments.base import Metric, Reproduction
from phact.experiments.chapter4_frequency import BodeFamily
from phact.experiments.chapter4_loci import LocusFigure, ParameterLoci
from phact.experiments.poles import PoleMap, RootLocus
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import complex_plane as _complex_plane
from phact.report.canvas import figure_title as _title
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = [
    "plot_bode_family",
    "plot_locus_with_steps",
    "plot_parameter_loci",
    "plot_pole_map",
]


def _draw_locus(ax: Axes, locus: RootLocus, colour: str, label: str) -> None:
    poles = np.asarray(locus.poles)
    for branch in range(poles.shape[1]):
        ax.plot(poles[:, branch].real, poles[:, branch].imag, color=colour, linewidth=1.0,
                label=label if branch == 0 else None)
    start = np.asarray(locus.open_loop_poles)
    ax.plot(start.real, start.imag, "x", color=colour, markersize=8)
    zeros = np.asarray(locus.zeros)
    if zeros.size:
        ax.plot(zeros.real, zeros.imag, "o", color=colour, fillstyle="none", markersize=8)


def _view(ax: Axes, loci: dict[str, RootLocus]) -> None:
    """Frame the interesting part: the open-loop poles and the imaginary-axis crossings."""
    points = np.concatenate([np.asarray(lc.open_loop_poles) for lc in loci.values()])
    reach = max(60.0, 2.5 * float(np.max(np.abs(points))))
    ax.set_xlim(-reach, 0.4 * reach)
    ax.set_ylim(-reach, reach)


def plot_pole_map(rep: Reproduction, path: Path) -> Path:
    """Open-loop poles of each case, with and without spool dynamics (Table 4-I, Fig. 4-6)."""
    fig = _canvas(_title(rep), (8.0, 6.0))
    ax = fig.subplots()
    _complex_plane(ax)
    data = rep.figure_data(PoleMap)
    for index, (case, sets) in enumerate(data.poles.items()):
        for marker, (which, poles) in zip(("x", "+"), sets.items(), strict=False):
            poles = np.asarray(poles)
            ax.plot(poles.real, poles.imag, marker, color=f"C{index}", markersize=9,
                    label=f"{case}, {which}")
    for name, poles in data.fitted.items():
        poles = np.asarray(poles)
        ax.plot(poles.real, poles.imag, "o", fillstyle="none", markersize=9, label=name)
    ax.legend(fontsize=8)
    return _save(fig, path)



def plot_locus_with_steps(rep: Reproduction, path: Path) -> Path:
    """A root locus (with the step points marked) over the step responses at those points."""
    has_steps = bool(rep.runs)
    fig = _canvas(_title(rep), (8.0, 9.0 if has_steps else 6.0))
    axes = fig.subplots(2 if has_steps else 1, 1)
    locus_ax = axes[0] if has_steps else axes
    _complex_plane(locus_ax)
    data = rep.figure_data(LocusFigure)
    loci = data.loci
    for index, (label, locus) in enumerate(loci.items()):
        _draw_locus(locus_ax, locus, f"C{index}", label)
    for index, (label, poles) in enumerate(data.marks):
        locus_ax.plot(poles.real, poles.imag, "s", color=f"C{index + 3}", markersize=6,
                      label=label)
    _view(locus_ax, loci)
    locus_ax.legend(fontsize=8, loc="upper left")
    locus_ax.set_title(f"root locus against the gain ({data.gain_unit})", fontsize=10)
    if has_steps:
        _draw_steps(axes[1], rep, data.linear_steps)
    return _save(fig, path)


def _draw_steps(ax: Axes, rep: Reproduction,
                linear: dict[str, tuple[np.ndarray, np.ndarray]]) -> None:
    for index, (label, run) in enumerate(rep.runs.items()):
        colour = f"C{index + 3}"
        ax.plot(run.time, np.asarray(run["position"]) * 1e3, color=colour,
                label=f"{label}, non-linear")
        if label in linear:
            times, position = linear[label]
            ax.plot(times, np.clip(position * 1e3, -200, 200), color=colour, linestyle="--",
                    linewidth=0.9, label=f"{label}, linear")
    first = next(iter(rep.runs.values()))
    ax.plot(first.time, np.asarray(first["command"]) * 1e3, color="k", linestyle=":",
            label="command")
    half = 1e3 * first.simulation.actuator.half_stroke
    ax.set_ylim(-half, half)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("ram position x (mm)")
    secondary = ax.secondary_yaxis("right", functions=(lambda v: v / 25.4, lambda v: v * 25.4))
    secondary.set_ylabel("ram position (in)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="lower right")


def plot_parameter_loci(rep: Reproduction, path: Path) -> Path:
    """Closed-loop poles against each physical parameter, and the critical gain against it."""
    data = rep.figure_data(ParameterLoci)
    sweeps = data.sweeps
    fig = _canvas(_title(rep), (11.0, 7.5))
    grid = fig.subplots(2, len(sweeps))
    for column, (name, sweep) in enumerate(sweeps.items()):
        values, poles = np.asarray(sweep.values), np.asarray(sweep.poles)
        shown, unit = _display(values, sweep.unit)
        ax = grid[0][column]
        _complex_plane(ax)
        colours = ax.scatter(poles.real.ravel(), poles.imag.ravel(),
                             c=np.repeat(shown, poles.shape[1]), s=12, cmap="viridis")
        fig.colorbar(colours, ax=ax, label=f"{name} ({unit})")
        ax.set_title(f"poles at k_x = {data.kx:g}", fontsize=10)
        reach = 1.3 * float(np.max(np.abs(poles[np.abs(poles) < 1e3]), initial=100.0))
        ax.set_xlim(-reach, 0.3 * reach)
        ax.set_ylim(-reach, reach)
        limit = grid[1][column]
        limit.plot(shown, convert(1.0, "A/m", "mA/ft") * np.asarray(sweep.critical_gain),
                   "o-")
        limit.set_xlabel(f"{name} ({unit})")
        limit.set_ylabel("critical K_aK_x (mA/ft)")
        limit.grid(True, alpha=0.3)
    return _save(fig, path)


def _display(values: np.ndarray, unit: str) -> tuple[np.ndarray, str]:
    if unit == "Pa":
        return convert(1.0, "Pa", "psi") * values, "psia"
    if unit == "kg":
        return convert(1.0, "kg", "slug") * values, "slug"
    return values, "-"


def plot_bode_family(rep: Reproduction, path: Path) -> Path:
    """Measured (simulated) frequency responses as points, linear models as lines."""
    fig = _canvas(_title(rep), (8.0, 8.0))
    magnitude, phase = fig.subplots(2, 1, sharex=True)
    factor = convert(1.0, "m/s/A", "ft/s/mA")
    data = rep.figure_data(BodeFamily)
    highest, drew_thesis = 0.0, False  # the thesis's curves in view too
    for index, (label, response) in enumerate(data.responses.items()):
        colour = f"C{index}"
        valid = np.asarray(response.usable())
        touched = np.asarray(response.end_stop)
        f, h = np.asarray(response.frequency), np.asarray(response.response)
        magnitude.loglog(f[valid], factor * np.abs(h[valid]), "o", color=colour, label=label)
        if touched.any():
            magnitude.loglog(f[touched], factor * np.abs(h[touched]), "o", color=colour,
                             fillstyle="none")
        phase.semilogx(f[valid], np.asarray(response.phase_deg())[valid], "o", color=colour)
        magnitude.set_ylim(bottom=1e-3)
        model = data.models.get(label)
        if model is not None:
            grid, values = model
            magnitude.loglog(grid, factor * np.abs(values), "-", color=colour, linewidth=0.9)
            phase.semilogx(grid, np.unwrap(np.angle(values)) * 180 / np.pi, "-", color=colour,
                           linewidth=0.9)
            printed = _thesis_fit(rep.metrics, label, data.fits.get((label, 2)))
            if printed is not None:
                thesis = printed.response(grid)
                highest = max(highest, 1.25 * factor * float(np.max(np.abs(thesis))))
                drew_thesis = True
                magnitude.loglog(grid, factor * np.abs(thesis), ":", color=colour,
                                 linewidth=1.4, label=f"thesis: {label}, Table 4-I G_o, B_o")
                phase.semilogx(grid, np.unwrap(np.angle(thesis)) * 180 / np.pi, ":",
                               color=colour, linewidth=1.4)
    if highest > magnitude.get_ylim()[1]:
        magnitude.set_ylim(top=highest)
    magnitude.set_ylabel("|v/I| ((ft/s)/mA)")
    magnitude.grid(True, which="both", alpha=0.3)
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("frequency (Hz)")
    phase.grid(True, which="both", alpha=0.3)
    for metric in _printed_halting(rep.metrics):
        for ax in (magnitude, phase):
            ax.axvline(metric.thesis, color="k", linestyle="-.", linewidth=0.9,
                       label=(f"thesis: friction halts the ram above ≈ {metric.thesis:g} Hz "
                              "(Sec. 4.3)"
                              if ax is magnitude else None))
    magnitude.legend(fontsize=8)
    dotted = "; dotted: the thesis's" if drew_thesis else ""
    magnitude.set_title("points: non-linear model (hollow: end stop; halted ram not drawn); "
                        f"lines: eq. 4.7 fitted{dotted}", fontsize=9)
    return _save(fig, path)


def _tags(label: str) -> tuple[str, ...]:
    """How a family's curve label appears in its metrics' names ("a_d = 1.0" -> "a_d_1.0")."""
    return label, label.replace(" ", "").replace("=", "_").replace(",", ".")


def _thesis_fit(metrics: list[Metric], label: str,
                fit: FrequencyResponseFit | None) -> FrequencyResponseFit | None:
    """Eq. 4.7 with the thesis's G_o and B_o (Table 4-I) where the curve's metrics carry
    them, and the fit's own piston area, mass, compliance and leakage; else None."""
    if fit is None:
        return None
    printed: dict[str, float] = {}
    for metric in metrics:
        for tag in _tags(label):
            for name in ("flow_gain", "damping"):
                if metric.name.endswith(f".{tag}.fitted_{name}") and metric.thesis is not None:
                    printed[name] = metric.thesis
    if set(printed) != {"flow_gain", "damping"}:
        return None
    return replace(fit, flow_gain=printed["flow_gain"], damping=printed["damping"])


def _printed_halting(metrics: list[Metric]) -> list[Metric]:
    """The metrics that set a friction-halting frequency against the thesis's (Sec. 4.3)."""
    return [m for m in metrics if m.unit == "Hz" and m.thesis is not None
            and "halt" in m.name and math.isfinite(m.thesis)]
