"""The report's Section 5.2.1 figures: air stiffness curves, its pressure and position sweeps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes

from phact.experiments.base import Reproduction
from phact.experiments.chapter5_stiffness import (
    LeakageDemonstration,
    StiffnessAgainstPosition,
    StiffnessAgainstPressure,
    StiffnessCurves,
)
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import figure_title as _title
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["plot_fig5_1", "plot_fig5_2", "plot_fig5_3"]

_LBF_PER_FT = convert(1.0, "N/m", "lbf/ft")
_PSI_PER_KPA = convert(1.0, "kPa", "psi")
_IN_PER_MM = convert(1.0, "mm", "in")


def _stiffness_axis(ax: Axes) -> None:
    """Stiffness in kN/m on the left, lbf/ft on the right."""
    ax.set_ylabel("stiffness K (kN/m)")
    factor = 1e3 * _LBF_PER_FT
    right = ax.secondary_yaxis("right", functions=(lambda k: k * factor, lambda k: k / factor))
    right.set_ylabel("stiffness K (lbf/ft)")
    ax.grid(True, alpha=0.3)


def _exponent_label(n: float) -> str:
    return {1.0: "n = 1 (isothermal)"}.get(n, f"n = {n:g} (isentropic)")


def plot_fig5_1(rep: Reproduction, path: Path) -> Path:
    """f = F/(A_p P*) against s_x: eq. 5.4 (solid), eq. 5.5 (dashed), the model's law."""
    fig = _canvas(_title(rep), (8.0, 6.0))
    ax = fig.subplots()
    data = rep.figure_data(StiffnessCurves)
    s_x = np.asarray(data.s_x)
    for index, (n, non_linear) in enumerate(data.non_linear.items()):
        colour = f"C{index}"
        ax.plot(s_x, non_linear, color=colour,
                label=f"non-linear, eq. 5.4, {_exponent_label(n)}")
        ax.plot(s_x, data.linear[n], color=colour, linestyle="--",
                label=f"linear, eq. 5.5, {_exponent_label(n)}")
    ax.plot(s_x, data.model_law, color="k", linestyle=":",
            label=f"phact's chamber law, dP = -k P_av dV/V, P_av = P* "
            f"(k = {data.model_exponent:g})")
    ax.set_xlabel("dimensionless displacement s_x = x/x*")
    ax.set_ylabel("dimensionless force f = F/(A_p P*)")
    ax.set_ylim(-10.0, 10.0)
    ax.axhline(0.0, color="k", linewidth=0.6)
    ax.axvline(0.0, color="k", linewidth=0.6)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return _save(fig, path)


def _draw_ideal(ax: Axes, x: np.ndarray, ideal: dict[float, np.ndarray]) -> None:
    for n, values in ideal.items():
        ax.plot(x, np.asarray(values) / 1e3, color="k",
                linestyle="-" if n != 1.0 else "--", linewidth=1.0,
                label=f"eq. 5.3, {_exponent_label(n)}")


def _draw_measured(ax: Axes, x: np.ndarray,
                   data: StiffnessAgainstPressure | StiffnessAgainstPosition) -> None:
    ax.plot(x, np.asarray(data.measured) / 1e3, "o", color="C0",
            label="measured on the model, compliance about P_i")
    ax.plot(x, np.asarray(data.measured_own_average_pressure) / 1e3, "s", color="C1",
            fillstyle="none", label="measured on the model, the set's own P_av")
    ax.plot(x, np.asarray(data.expected) / 1e3, "+", color="C2", markersize=9,
            label="linear model with leakage (eqs. 4.3-4.5)")


def plot_fig5_2(rep: Reproduction, path: Path) -> Path:
    """Stiffness against chamber pressure (top); leakage relaxing the held and pushed ram."""
    fig = _canvas(_title(rep), (9.0, 9.0))
    grid = fig.subplot_mosaic([["sweep", "sweep"], ["held", "creep"]],
                              height_ratios=[1.3, 1.0])
    ax = grid["sweep"]
    data = rep.figure_data(StiffnessAgainstPressure)
    pressures = np.asarray(data.pressures) / 1e3
    line = np.linspace(0.0, pressures.max() * 1.05, 2)
    ideal = {n: line / pressures[-1] * np.asarray(v)[-1] for n, v in data.ideal.items()}
    _draw_ideal(ax, line, ideal)
    _draw_measured(ax, pressures, data)
    ax.plot([data.friction_pressure / 1e3], [data.friction_stiffness / 1e3], "^", color="C3",
            label="measured with the set's Coulomb friction")
    ax.set_xlabel("initial chamber pressure P_i (kPa, absolute)")
    upper = ax.secondary_xaxis("top", functions=(lambda p: p * _PSI_PER_KPA,
                                                 lambda p: p / _PSI_PER_KPA))
    upper.set_xlabel("P_i (psia)")
    _stiffness_axis(ax)
    ax.set_xlim(0.0, line[-1])
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=8, loc="upper left")
    _draw_held(grid["held"], data.leakage)
    _draw_creep(grid["creep"], data.leakage)
    return _save(fig, path)


def _draw_held(ax: Axes, leakage: LeakageDemonstration) -> None:
    held = leakage.held
    run = held.result
    force = np.abs(np.asarray(run["piston_force"]))
    ax.semilogy(run.time, force, color="C0", label="model: held ram, ports at null")
    ax.semilogy(run.time, force[0] * np.exp(-run.time / held.derived), "k--", linewidth=0.9,
                label=f"exp(-t/τ), τ = C_air/R_al = {held.derived:.3f} s")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("restoring force |A_p (P_L - P_R)| (N)")
    factor = convert(1.0, "N", "lbf")
    right = ax.secondary_yaxis("right", functions=(lambda f: f * factor, lambda f: f / factor))
    right.set_ylabel("(lbf)")
    ax.set_title(f"held {held.displacement * 1e3:.1f} mm off centre: fitted τ = "
                 f"{held.time_constant:.3f} s", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def _draw_creep(ax: Axes, leakage: LeakageDemonstration) -> None:
    creep = leakage.creep
    stiffness = leakage.stiffness
    tau = leakage.held.derived
    time = np.asarray(creep.time)
    shown = time > 0.05 * time[-1]
    ax.plot(time[shown], np.asarray(creep.apparent_stiffness)[shown] / 1e3, color="C0",
            label="model: F/x(t) under a constant force")
    ax.plot(time, stiffness / (1.0 + time / tau) / 1e3, "k--", linewidth=0.9,
            label="K/(1 + t/τ)")
    ax.set_xlabel("time t (s)")
    _stiffness_axis(ax)
    ax.set_ylabel("apparent static stiffness F/x (kN/m)")
    ax.set_title(f"pushed with {creep.force:.0f} N: creeps at "
                 f"{creep.creep_velocity * 1e3:.2f} mm/s", fontsize=9)
    ax.legend(fontsize=7)


def plot_fig5_3(rep: Reproduction, path: Path) -> Path:
    """Stiffness against equilibrium position: eq. 5.3 lines, measured points."""
    fig = _canvas(_title(rep), (8.0, 6.0))
    ax = fig.subplots()
    data = rep.figure_data(StiffnessAgainstPosition)
    _draw_ideal(ax, np.asarray(data.line_positions) * 1e3, data.ideal)
    _draw_measured(ax, np.asarray(data.positions) * 1e3, data)
    ax.set_xlabel("equilibrium position x (mm from centre)")
    upper = ax.secondary_xaxis("top", functions=(lambda x: x * _IN_PER_MM,
                                                 lambda x: x / _IN_PER_MM))
    upper.set_xlabel("x (in)")
    _stiffness_axis(ax)
    ax.set_ylim(0.0, 1.1 * float(np.max(data.measured)) / 1e3)
    ax.legend(fontsize=8, loc="upper center",
              title=f"chambers at {data.chamber_pressure * _PSI_PER_KPA / 1e3:.0f} psia",
              title_fontsize=8)
    return _save(fig, path)
