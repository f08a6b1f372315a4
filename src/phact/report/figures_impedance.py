"""The report's chapter 5 figures: impedance-control loci (Figs. 5-5, 6-1), section 5.3's runs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes

from phact.experiments.base import Reproduction
from phact.experiments.chapter5_loci import CriticalGainCurve, ImpedanceLoci
from phact.experiments.chapter5_position import PositionStiffness
from phact.experiments.poles import RootLocus
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import complex_plane as _complex_plane
from phact.report.canvas import figure_title as _title
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["plot_impedance_loci", "plot_position_stiffness"]

_VIEW = 130.0
"""rad/s: half-width of the zoomed locus, enough for the dominant poles of 2050 lbf/ft."""


def _draw_locus(ax: Axes, locus: RootLocus, colour: str, label: str) -> None:
    poles = np.asarray(locus.poles)
    for branch in range(poles.shape[1]):
        ax.plot(poles[:, branch].real, poles[:, branch].imag, ".", color=colour,
                markersize=1.5, label=label if branch == 0 else None)
    start = np.asarray(locus.open_loop_poles)
    ax.plot(start.real, start.imag, "x", color=colour, markersize=8)
    zeros = np.asarray(locus.zeros)
    if zeros.size:
        ax.plot(zeros.real, zeros.imag, "o", color=colour, fillstyle="none", markersize=8)
    limit = locus.limit
    if limit is not None and limit.finite:
        ax.plot([0.0, 0.0], [limit.frequency, -limit.frequency], "D", color=colour,
                markersize=5)


def plot_impedance_loci(rep: Reproduction, path: Path) -> Path:
    """Root loci against the force gain for each desired stiffness, zoomed on the dominant
    poles (x: open-loop poles, o: zeros = eq. 5.13's limit, diamond: crossing at the
    critical gain); with Fig. 5-5's data also the critical gain against stiffness and the
    static stiffness against force gain."""
    data = rep.figure_data(ImpedanceLoci)
    curve = data.curve
    fig = _canvas(_title(rep), (12.0, 6.0) if curve else (8.0, 7.0))
    if curve:
        grid = fig.subplots(1, 2, width_ratios=[1.3, 1.0])
        ax, side = grid
    else:
        ax, side = fig.subplots(), None
    _complex_plane(ax)
    for index, (label, locus) in enumerate(data.loci.items()):
        _draw_locus(ax, locus, f"C{index}", label)
    ax.set_xlim(-1.6 * _VIEW, 0.4 * _VIEW)
    ax.set_ylim(-_VIEW, _VIEW)
    ax.legend(fontsize=8, loc="lower left", markerscale=6)
    top = convert(float(np.max(next(iter(data.loci.values())).gains)), "A/N", "mA/lbf")
    ax.set_title(f"K_aK_F from 0 to {top:.3g} mA/lbf (poles beyond the view go to infinity)",
                 fontsize=9)
    if side is not None and curve is not None:
        _draw_stiffness_curve(side, curve)
    return _save(fig, path)


def _draw_stiffness_curve(ax: Axes, curve: CriticalGainCurve) -> None:
    stiffness = convert(1.0, "N/m", "lbf/ft") * np.asarray(curve.stiffness)
    to_thesis = convert(1.0, "A/N", "mA/lbf")
    ax.semilogy(stiffness, to_thesis * np.asarray(curve.critical_without_spool), "-",
                label="critical K_aK_F, no spool dynamics")
    ax.semilogy(stiffness, to_thesis * np.asarray(curve.critical_with_spool), "--",
                label="critical K_aK_F, spool lag T = 8 ms")
    ax.axvline(convert(curve.marginal_stiffness, "N/m", "lbf/ft"), color="k", linestyle=":",
               label="marginal stiffness M_L A_p²/(C_air M_T)")
    ax.set_xlabel("desired stiffness K_x (lbf/ft)")
    ax.set_ylabel("force gain K_aK_F (mA/lbf)")
    secondary = ax.secondary_xaxis(
        "top", functions=(lambda k: convert(1.0, "lbf/ft", "N/m") * k / 1e3,
                          lambda k: k * 1e3 / convert(1.0, "lbf/ft", "N/m")))
    secondary.set_xlabel("desired stiffness K_x (kN/m)")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Table 4-I, damper removed (unstable above the lines)", fontsize=9)
    inset = ax.inset_axes([0.45, 0.5, 0.5, 0.3])
    inset.semilogx(to_thesis * np.asarray(curve.gains), np.asarray(curve.static_ratio))
    inset.set_xlabel("K_aK_F (mA/lbf)", fontsize=7)
    inset.set_ylabel("(F/x)/K_x at s = 0", fontsize=7)
    inset.set_title("phact linearization, C_1 = R_al", fontsize=7)
    inset.tick_params(labelsize=6)
    inset.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")


def plot_position_stiffness(rep: Reproduction, path: Path) -> Path:
    """Sec. 5.3: (a) ram position under steady loads against the leakage-balance prediction,
    (b) the held ram's restoring force against the leakage balance and A_p (P_s - P_atm)."""
    fig = _canvas(_title(rep), (9.0, 9.0))
    loads, holds = fig.subplots(2, 1)
    data = rep.figure_data(PositionStiffness)
    _draw_loads(loads, rep, data)
    _draw_holds(holds, rep, data)
    return _save(fig, path)


def _draw_loads(ax: Axes, rep: Reproduction, data: PositionStiffness) -> None:
    predicted = data.balance_displacements
    runs = [(label, run) for label, run in rep.runs.items() if label.startswith("load")]
    for index, (label, run) in enumerate(runs):
        colour = f"C{index}"
        ax.plot(run.time, np.asarray(run["position"]) * 1e3, color=colour, linewidth=1.0,
                label=label.removeprefix("load "))
        if label in predicted:
            ax.axhline(predicted[label] * 1e3, color=colour, linestyle="--", linewidth=0.8)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("ram position x (mm), x_set = 0")
    secondary = ax.secondary_yaxis("right", functions=(lambda v: v / 25.4, lambda v: v * 25.4))
    secondary.set_ylabel("ram position (in)")
    ax.set_title("(a) steady force on the payload; dashed: leakage balance (friction off)",
                 fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)


def _draw_holds(ax: Axes, rep: Reproduction, data: PositionStiffness) -> None:
    predicted = data.balance_forces
    runs = [(label, run) for label, run in rep.runs.items() if label.startswith("hold")]
    for index, (label, run) in enumerate(runs):
        colour = f"C{index}"
        ax.plot(run.time, -np.asarray(run["piston_force"]), color=colour,
                label=f"{label.removeprefix('hold ')}: piston force")
        ax.plot(run.time, -np.asarray(run["sensor_force"]), color=colour, linestyle=":",
                linewidth=0.9)
        if label in predicted:
            ax.axhline(predicted[label], color=colour, linestyle="--", linewidth=0.8)
    ax.axhline(data.maximum_force, color="k", linewidth=1.0, label="A_p (P_s - P_atm)")
    thesis = data.thesis_force
    if thesis is not None and math.isfinite(thesis):
        ax.axhline(thesis, color="k", linestyle="-.", linewidth=0.8,
                   label="thesis: 120 lbf (sec. 5.3)")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("restoring force (N)")
    secondary = ax.secondary_yaxis(
        "right", functions=(lambda f: convert(1.0, "N", "lbf") * f,
                            lambda f: f / convert(1.0, "N", "lbf")))
    secondary.set_ylabel("restoring force (lbf)")
    ax.set_title("(b) ram held off its set-point; dotted: at the sensor (less stiction); "
                 "dashed: leakage balance", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
