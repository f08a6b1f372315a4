"""The report's damping figures: passive damping measured (sec. 5.2.2) and Fig. 6-3's chart."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes

from phact.elements.damper import (
    DESCRIBING_FUNCTION_FACTOR,
    coulomb_describing_function_damping,
    damper_driving_force,
)
from phact.experiments.base import Reproduction
from phact.experiments.chapter5_damping import PassiveDamping, ValveChart
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import save as _save
from phact.units import convert

__all__ = ["plot_passive_damping", "plot_valve_selection_chart"]

_DAMPING = convert(1.0, "N*s/m", "lbf*s/ft")
_VELOCITY = convert(1.0, "m/s", "ft/s")
_FORCE = convert(1.0, "N", "lbf")
_GPM = convert(1.0, "m**3/s", "gallon/minute")
_LPM_PER_GPM = convert(1.0, "gallon/minute", "L/min")


def _right(ax: Axes, factor: float, label: str) -> None:
    """A right-hand axis with the left one's values times ``factor`` (the thesis's unit)."""
    ax.secondary_yaxis("right", functions=(lambda v: v * factor, lambda v: v / factor)
                       ).set_ylabel(label)


def _top(ax: Axes, factor: float, label: str) -> None:
    ax.secondary_xaxis("top", functions=(lambda v: v * factor, lambda v: v / factor)
                       ).set_xlabel(label)


def _draw_loops(ax: Axes, data: PassiveDamping) -> None:
    for index, (label, loop) in enumerate(data.loops.items()):
        colour = f"C{index}"
        ax.plot(loop.velocity, loop.force, color=colour, linewidth=1.2, label=label)
        span = np.linspace(loop.velocity.min(), loop.velocity.max(), 101)
        ax.plot(span, damper_driving_force(loop.force_coefficient, span), color=colour,
                linestyle="--", linewidth=0.8)
    ax.set_xlabel("ram velocity v (m/s)")
    ax.set_ylabel("force into the damper F_d (N)")
    _right(ax, _FORCE, "F_d (lbf)")
    _top(ax, _VELOCITY, "v (ft/s)")
    ax.set_title("last period, rebuilt from the force balance; dashed: eq. 5.6", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


def _draw_sweep(ax: Axes, data: PassiveDamping) -> None:
    sweep = sorted(data.sweep, key=lambda m: m.velocity_amplitude)
    speed = np.array([m.velocity_amplitude for m in sweep])
    c, seal = sweep[0].force_coefficient, sweep[0].seal_friction
    grid = np.linspace(0.5 * speed.min(), 1.1 * speed.max(), 200)
    ax.plot(speed, [m.load_cell_damping for m in sweep], "s", color="C0",
            label="measured: orifice + damper seals (load cell)")
    ax.plot(speed, [m.damping for m in sweep], "o", color="C1", label="measured: orifice alone")
    ax.plot(grid, DESCRIBING_FUNCTION_FACTOR * c * grid, color="C1", linewidth=1.0,
            label="describing function 8cV/(3π)")
    with_seals = DESCRIBING_FUNCTION_FACTOR * c * grid + np.array(
        [coulomb_describing_function_damping(seal, v) for v in grid])
    ax.plot(grid, with_seals, color="C0", linewidth=1.0, label="8cV/(3π) + 4F_seal/(πV)")
    ax.plot(grid, 2.0 * c * grid, color="C2", linestyle="--", linewidth=1.0,
            label="eq. 5.7 at v_ss = V")
    ax.axhline(data.thesis_minimum, color="k", linestyle=":", label="thesis: ≈ 7 lbf s/ft")
    ax.set_ylim(0.0, 1.3 * max(data.thesis_minimum,
                               max(m.load_cell_damping for m in sweep[1:])))
    ax.set_xlabel("velocity amplitude V (m/s)")
    ax.set_ylabel("damping b (N s/m)")
    _right(ax, _DAMPING, "b (lbf s/ft)")
    _top(ax, _VELOCITY, "V (ft/s)")
    ax.set_title(f"valve full open, current swept at {sweep[0].frequency:g} Hz", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


def _draw_openings(ax: Axes, data: PassiveDamping) -> None:
    fitted = [m for m in data.openings if m.opening is not None]
    opening = np.array([m.opening for m in fitted])
    ax.loglog(opening, [m.load_cell_damping for m in fitted], "s-", color="C0",
              label="measured: orifice + damper seals")
    ax.loglog(opening, [m.damping for m in fitted], "o-", color="C1",
              label="measured: orifice alone")
    ax.loglog(opening, [m.describing_function for m in fitted], "x", color="k",
              label="describing function at the measured V")
    ax.loglog(opening, [m.total_damping for m in fitted], "^-", color="C2",
              label="total (viscous, all seals, damper)")
    ax.plot([1.0], [data.thesis_minimum], "*", color="k", markersize=10,
            label="thesis: ≈ 7 lbf s/ft full open")
    removed = [m for m in data.openings if m.opening is None]
    if removed:
        ax.axhline(removed[0].total_damping, color="C2", linestyle=":", linewidth=0.9,
                   label="total, damper removed")
    ax.set_xlabel("damper opening a_d = A_d/A_d*")
    ax.set_ylabel("damping b (N s/m)")
    _right(ax, _DAMPING, "b (lbf s/ft)")
    first = fitted[0]
    ax.set_title(f"{first.current_amplitude * 1e3:g} mA at {first.frequency:g} Hz "
                 "(velocity falls as the valve closes)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


def _draw_table(ax: Axes, rep: Reproduction) -> None:
    rows = [m for m in rep.metrics if m.name.startswith("damping.total.")]
    labels = [m.name.removeprefix("damping.total.").replace("a_d_", "a_d = ")
              .replace("damper_removed", "damper removed") for m in rows]
    place = np.arange(len(rows))
    ax.bar(place - 0.2, [m.ours_in_thesis_unit for m in rows], 0.4, color="C2",
           label="phact: total first-harmonic damping")
    ax.bar(place + 0.2, [m.thesis_in_thesis_unit for m in rows], 0.4, color="0.6",
           label="thesis: Table 4-I B_o (hardware fit)")
    ax.set_xticks(place, labels)
    ax.set_ylabel("damping (lbf s/ft)")
    _right(ax, 1.0 / _DAMPING, "damping (N s/m)")
    ax.set_title("the actuator's whole damping beside Table 4-I", fontsize=9)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


def plot_passive_damping(rep: Reproduction, path: Path) -> Path:
    """Sec. 5.2.2: force-velocity loops, damping against velocity and against opening."""
    fig = _canvas("Section 5.2.2: passive hydraulic damping (phact)", (12.0, 9.0))
    grid = fig.subplots(2, 2)
    data = rep.figure_data(PassiveDamping)
    _draw_loops(grid[0][0], data)
    _draw_sweep(grid[0][1], data)
    _draw_openings(grid[1][0], data)
    _draw_table(grid[1][1], rep)
    return _save(fig, path)


def plot_valve_selection_chart(rep: Reproduction, path: Path) -> Path:
    """Fig. 6-3: b_h against the rated flow at 1000 psi, one line per steady velocity."""
    fig = _canvas("Figure 6-3: Damper valve selection chart (phact)", (8.0, 6.5))
    ax = fig.subplots()
    data = rep.figure_data(ValveChart)
    flows = _GPM * np.asarray(data.rated_flows)
    for index, (velocity, row) in enumerate(zip(data.steady_velocities, data.damping,
                                                strict=True)):
        ax.loglog(flows, row, color=f"C{index}",
                  label=f"v_ss = {velocity * _VELOCITY:g} ft/s ({velocity:.3g} m/s)")
    valve = _GPM * data.thesis_valve_flow
    ax.axvline(valve, color="k", linestyle="--", linewidth=0.9,
               label=f"thesis damper valve full open ≈ {valve:.2g} gpm")
    ax.axhline(data.thesis_minimum, color="k", linestyle=":", linewidth=0.9,
               label="7 lbf s/ft (thesis, sec. 5.2.2)")
    ax.set_xlabel("rated flow Q_rated at 1000 psi (gpm)")
    ax.set_ylabel("linearized damping b_h (N s/m)")
    _right(ax, _DAMPING, "b_h (lbf s/ft)")
    _top(ax, _LPM_PER_GPM, "Q_rated at 1000 psi (L/min)")
    area = convert(data.hydraulic_piston_area, "m**2", "ft**2")
    ax.set_title(f"b_h = 2 A_h³ v_ss ΔP_rated / Q_rated² (eqs. 6.1-6.2), A_h = {area:.2g} ft²",
                 fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    return _save(fig, path)
