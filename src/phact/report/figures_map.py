"""The report's Table 5-I figure: the reachable impedance map, natural against controlled."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import NullFormatter

from phact.analysis.testbench import verdicts
from phact.analysis.testbench.impedance_map import ImpedanceMap, NaturalRange
from phact.analysis.testbench.impedance_test import FIT_TOLERANCE
from phact.experiments.base import Reproduction
from phact.experiments.chapter5_map import THESIS_RATIO, ReachableImpedance
from phact.report.canvas import REPORT_DPI, readable, write_figure
from phact.report.canvas import canvas as _canvas
from phact.report.canvas import figure_title as _title
from phact.units import convert

__all__ = ["SETTLED_CELL", "VERDICT_STYLE", "plot_impedance_map", "plot_map_grid"]

_LBF_FT = convert(1.0, "N/m", "lbf/ft")
_LBF_S_FT = convert(1.0, "N*s/m", "lbf*s/ft")
_MA_LBF = convert(1.0, "A/N", "mA/lbf")
_IN = convert(1.0, "m", "in")
_PSI = convert(1.0, "Pa", "psi")

_MARKERS: dict[str, dict[str, Any]] = {
    verdicts.SETTLED: {"marker": "o", "color": "tab:green"},
    verdicts.STILL_RINGING: {"marker": "o", "color": "tab:green", "fillstyle": "none"},
    verdicts.STILL_DRIFTING: {"marker": "o", "color": "tab:olive", "fillstyle": "none"},
    verdicts.NEVER_MOVED: {"marker": ".", "color": "0.5"},
    verdicts.LIMIT_CYCLE: {"marker": "^", "color": "tab:orange"},
    verdicts.GROWS: {"marker": "x", "color": "tab:red"},
    verdicts.END_STOP: {"marker": "s", "color": "k"},
    verdicts.CHAMBER_EMPTIED: {"marker": "D", "color": "tab:purple"},
    verdicts.DIVERGED: {"marker": "D", "color": "tab:purple", "fillstyle": "none"},
}

# The legend's label is the verdict word itself (phact.analysis.testbench.verdicts), the word
# the table, map.csv and the docs use.
VERDICT_STYLE: dict[str, dict[str, Any]] = {
    verdict: {**_MARKERS[verdict], "label": verdict} for verdict in verdicts.VERDICTS
}
"""Marker of each verdict in the stability maps."""

_DAMPING_MARKERS = ("o", "s", "^", "v", "D", "P")

_SYMLOG_THRESHOLD = 10.0
"""K_v (N s/m) below which the damping axis is linear, so that K_v = 0 has a place."""


def _log_axes(ax: Axes, xlabel: str, ylabel: str) -> None:
    """Both of ``ax``'s axes logarithmic, labelled."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def _secondary_y(ax: Axes, factor: float, label: str) -> None:
    axis = ax.secondary_yaxis("right", functions=(lambda v: v * factor, lambda v: v / factor))
    axis.set_ylabel(label)
    axis.yaxis.set_minor_formatter(NullFormatter())  # log minor labels collide


def _secondary_x(ax: Axes, factor: float, label: str) -> None:
    axis = ax.secondary_xaxis("top", functions=(lambda v: v * factor, lambda v: v / factor))
    axis.set_xlabel(label)
    axis.xaxis.set_minor_formatter(NullFormatter())


def _rows(grid: ImpedanceMap, supply: float) -> list[dict[str, Any]]:
    return [r for r in grid.rows if math.isclose(r["supply_pressure"], supply)]


def _gain_colours(rows: list[dict[str, Any]]) -> LogNorm:
    gains = [r["force_gain"] for r in rows if r["force_gain"] > 0.0]
    return LogNorm(min(gains) * _MA_LBF, max(gains) * _MA_LBF)


def _draw_stiffness(ax: Axes, rep: Reproduction, supply: float) -> None:
    """(a) Measured static stiffness against the commanded K_x, coloured by K_aK_F."""
    data = rep.figure_data(ReachableImpedance)
    grid = data.grid
    rows = _rows(grid, supply)
    norm = _gain_colours(rows)
    dampings = sorted({r["damping"] for r in rows})
    scatter = None
    for index, damping in enumerate(dampings):
        chosen = [r for r in rows if r["damping"] == damping and r["settled"]]
        if not chosen:
            continue
        scatter = ax.scatter(
            [r["stiffness"] for r in chosen], [r["measured_stiffness"] for r in chosen],
            c=[r["force_gain"] * _MA_LBF for r in chosen], norm=norm, cmap="viridis",
            marker=_DAMPING_MARKERS[index % len(_DAMPING_MARKERS)], s=30,
            label=f"{verdicts.SETTLED}, K_v = {damping * _LBF_S_FT:g} lbf s/ft",
        )
    unstable = [r for r in rows if not r["stable"] and r["verdict"] != verdicts.NEVER_MOVED]
    ax.scatter([r["stiffness"] for r in unstable], [r["stiffness"] for r in unstable],
               marker="x", color="tab:red", alpha=0.35, s=18,
               label="unstable (drawn at K = K_x)")
    span = np.array([min(r["stiffness"] for r in rows), max(r["stiffness"] for r in rows)])
    ax.plot(span, span, "k-", linewidth=0.8, label="K = K_x (eq. 5.13)")
    _natural_band(ax, data.natural, supply, data.natural_eq_5_3)
    ax.axhline(data.thesis_max_stiffness, color="k", linestyle=":",
               label="thesis: 2050 lbf/ft")
    ax.axhline(THESIS_RATIO * data.natural_eq_5_3, color="k", linestyle="--", linewidth=0.7,
               label=f"thesis: more than {THESIS_RATIO:g} × eq. 5.3")
    _log_axes(ax, "commanded stiffness K_x (N/m)", "measured static stiffness F/x (N/m)")
    _secondary_y(ax, _LBF_FT, "(lbf/ft)")
    _secondary_x(ax, _LBF_FT, "K_x (lbf/ft)")
    if scatter is not None:
        ax.figure.colorbar(scatter, ax=ax, label="force gain K_aK_F (mA/lbf)",
                           location="bottom", shrink=0.8)
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.set_title(f"(a) stiffness at {supply * _PSI:.3g} psia", fontsize=10)


def _natural_band(ax: Axes, natural: NaturalRange, supply: float, eq_5_3: float) -> None:
    values = [r["dynamic_stiffness"] for r in natural.rows
              if math.isclose(r["supply_pressure"], supply)
              and math.isfinite(r["dynamic_stiffness"])]
    if values:
        ax.axhspan(min(values), max(values), color="tab:blue", alpha=0.12,
                   label="natural (open loop), x = ±0.8 stroke")
    ax.axhline(eq_5_3, color="tab:blue", linestyle="--", linewidth=0.9,
               label="eq. 5.3, centred, 80 % of supply")


def _draw_damping(ax: Axes, rep: Reproduction, supply: float) -> None:
    """(b) Fitted damping against the commanded K_v, coloured by K_aK_F."""
    data = rep.figure_data(ReachableImpedance)
    grid = data.grid
    rows = [r for r in _rows(grid, supply)
            if r["stable"] and r["fit_error"] <= FIT_TOLERANCE]
    if rows:
        norm = _gain_colours(_rows(grid, supply))
        jitter = np.array([r["stiffness"] for r in rows])
        spread = 1.0 + 0.08 * (np.log10(jitter) - np.log10(jitter).mean())
        ax.scatter([r["damping"] * s for r, s in zip(rows, spread, strict=True)],
                   [r["measured_damping"] for r in rows],
                   c=[r["force_gain"] * _MA_LBF for r in rows], norm=norm, cmap="viridis", s=22)
        top = max(r["damping"] for r in rows)
        if top > _SYMLOG_THRESHOLD:
            line = np.geomspace(_SYMLOG_THRESHOLD, top, 50)
            ax.plot(line, line, "k-", linewidth=0.8, label="B = K_v + b_L (eq. 5.13, b_L = 0)")
    natural = data.natural
    values = [r["measured_damping"] for r in natural.rows
              if math.isclose(r["supply_pressure"], supply) and r["position"] == 0.0
              and math.isfinite(r["measured_damping"])]
    if values:
        ax.axhspan(min(values), max(values), color="tab:blue", alpha=0.15,
                   label="natural, centred (damper removed to a_d = 0.63)")
    ax.axhline(convert(7.0, "lbf*s/ft", "N*s/m"), color="k", linestyle=":",
               label="thesis: natural ≈ 7 lbf s/ft")
    ax.set_xscale("symlog", linthresh=_SYMLOG_THRESHOLD)
    ax.set_yscale("log")
    ax.set_xlabel("commanded damping K_v (N s/m)")
    ax.set_ylabel("fitted damping B (N s/m)")
    _secondary_y(ax, _LBF_S_FT, "(lbf s/ft)")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=6.5, loc="upper left")
    ax.set_title(f"(b) damping (fits within {FIT_TOLERANCE:.0%}), colour: K_aK_F",
                 fontsize=10)


def _draw_natural(ax: Axes, rep: Reproduction) -> None:
    """(c) The open-loop air spring against position, per supply (Fig. 5-3's axes)."""
    natural = rep.figure_data(ReachableImpedance).natural
    supplies = sorted({r["supply_pressure"] for r in natural.rows})
    for index, supply in enumerate(supplies):
        rows = sorted((r for r in natural.rows if r["supply_pressure"] == supply
                       and r["damper_opening"] == 1.0), key=lambda r: r["position"])
        x = np.array([r["position"] for r in rows])
        colour = f"C{index}"
        ax.plot(x, [r["model_stiffness"] for r in rows], "--", color=colour, linewidth=0.9)
        ax.plot(x, [r["dynamic_stiffness"] for r in rows], "o", color=colour,
                label=f"{supply * _PSI:.3g} psia: measured (o), k P_av A_p² ΣV⁻¹ (--)")
    ax.set_yscale("log")
    ax.set_xlabel("ram position x (m)")
    ax.set_ylabel("natural stiffness (N/m)")
    _secondary_y(ax, _LBF_FT, "(lbf/ft)")
    _secondary_x(ax, _IN, "x (in)")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=6.5, loc="upper center")
    ax.set_title("(c) natural air spring, damper full open", fontsize=10)


DENSE = 400
"""A panel of at least this many tests on a full (K_x, K_aK_F) grid is drawn as an image."""

def _as_image(rows: list[dict[str, Any]]):
    """(K_x axis, K_aK_F axis, verdict codes, static stiffness) on the grid's axes, or None
    unless ``rows`` are every combination of their K_x and K_aK_F values, densely."""
    stiffnesses = np.unique([r["stiffness"] for r in rows])
    gains = np.unique([r["force_gain"] for r in rows])
    if len(rows) < DENSE or stiffnesses.size * gains.size != len(rows):
        return None
    codes = {verdict: index for index, verdict in enumerate(VERDICT_STYLE)}
    verdict_codes = np.full((gains.size, stiffnesses.size), np.nan)
    stiffness = np.full_like(verdict_codes, np.nan)
    for row in rows:
        i = np.searchsorted(gains, row["force_gain"])
        j = np.searchsorted(stiffnesses, row["stiffness"])
        verdict_codes[i, j] = codes[row["verdict"]]
        if row["settled"]:
            stiffness[i, j] = row["measured_stiffness"]
    return stiffnesses, gains, verdict_codes, stiffness


def _draw_image(ax: Axes, image) -> None:
    """A dense panel: each test a cell, coloured by its measured static stiffness where it
    settled and by its verdict elsewhere."""
    stiffnesses, gains, verdict_codes, stiffness = image
    colours = ListedColormap([style["color"] for style in VERDICT_STYLE.values()])
    ax.pcolormesh(stiffnesses, gains, np.where(np.isfinite(stiffness), np.nan, verdict_codes),
                  cmap=colours, vmin=-0.5, vmax=len(VERDICT_STYLE) - 0.5, shading="nearest",
                  rasterized=True)
    settled = stiffness * _LBF_FT
    if np.isfinite(settled).any():
        # Blues: no verdict colour is a blue, and the softest cells stay off white.
        cells = ax.pcolormesh(stiffnesses, gains, settled, cmap="Blues", shading="nearest",
                              norm=LogNorm(np.nanmin(settled) / 3.0, np.nanmax(settled)),
                              rasterized=True)
        ax.figure.colorbar(cells, ax=ax, label=f"{verdicts.SETTLED}: static stiffness (lbf/ft)",
                           location="bottom", shrink=0.8)


def _draw_markers(ax: Axes, rows: list[dict[str, Any]]) -> None:
    """A sparse panel: each test a marker of its verdict."""
    for verdict, style in VERDICT_STYLE.items():
        chosen = [r for r in rows if r["verdict"] == verdict]
        if not chosen:
            continue
        options = {k: v for k, v in style.items() if k != "label"}
        ax.plot([r["stiffness"] for r in chosen], [r["force_gain"] for r in chosen],
                linestyle="none", markersize=6, **options)


def _draw_region(ax: Axes, rows: list[dict[str, Any]], title: str) -> bool:
    """Verdicts in the (K_x, K_aK_F) plane: markers, or cells for a dense grid (True)."""
    image = _as_image(rows)
    if image is None:
        _draw_markers(ax, rows)
    else:
        _draw_image(ax, image)
        title = f"{title}\n{len(rows)} tests"
    _log_axes(ax, "K_x (N/m)", "K_aK_F (A/N)")
    _secondary_x(ax, _LBF_FT, "K_x (lbf/ft)")
    _secondary_y(ax, _MA_LBF, "(mA/lbf)")
    ax.grid(True, which="both", alpha=0.25)
    ax.set_title(title, fontsize=9)
    return image is not None


SETTLED_CELL = colormaps["Blues"](0.6)
"""The legend's colour for a settled cell: a mid shade of the Blues its static stiffness is
drawn in (the colour bar under the panel gives the shade's stiffness)."""


def _cell_handle(verdict: str, style: dict[str, Any]) -> Line2D:
    """A square of the colour a dense panel's cell of ``verdict`` is drawn in."""
    if verdict == verdicts.SETTLED:
        return Line2D([], [], linestyle="none", marker="s", markersize=8,
                      color=SETTLED_CELL,
                      label=f"{verdicts.SETTLED} (cell: shade of its stiffness)")
    return Line2D([], [], linestyle="none", marker="s", markersize=8, color=style["color"],
                  label=f"{style['label']} (cell)")


def _region_legend(fig: Figure, rows: list[dict[str, Any]], width: float,
                   cells: bool = False, markers: bool = True) -> None:
    """The verdicts under the panels, as many to a line as ``width`` (in) holds: the
    markers of sparse panels, and the cells' colours where a panel is dense (a settled cell
    is blue, shaded by its stiffness, not the settled marker's green)."""
    seen = {r["verdict"] for r in rows}
    handles = []
    for verdict, style in VERDICT_STYLE.items():
        if verdict not in seen:
            continue
        if markers:
            options = {k: v for k, v in style.items() if k != "label"}
            handles.append(Line2D([], [], linestyle="none", **options, label=style["label"]))
        if cells:
            handles.append(_cell_handle(verdict, style))
    columns = max(1, min(len(handles), int(width / 1.7)))
    fig.legend(handles=handles, loc="outside lower center", ncol=columns, fontsize=8)


def plot_map_grid(grid: ImpedanceMap, path: Path, title: str = "Impedance map") -> Path:
    """Stability regions of any sweep: one panel per (supply, K_v), verdicts in (K_x, K_aK_F)."""
    supplies = sorted({r["supply_pressure"] for r in grid.rows}, reverse=True)
    dampings = sorted({r["damping"] for r in grid.rows})
    panels = {(supply, damping): [r for r in grid.rows if r["supply_pressure"] == supply
                                  and r["damping"] == damping]
              for supply in supplies for damping in dampings}
    dense = any(_as_image(rows) is not None for rows in panels.values())
    # A dense panel is drawn larger: its cells and its colour bar need the room.
    width, height = (6.0, 5.6) if dense else (3.6, 3.3)
    size = (width * len(dampings) + 1.0, height * len(supplies) + 0.8)
    fig = _canvas(title, size)
    axes = np.atleast_2d(fig.subplots(len(supplies), len(dampings), squeeze=False))
    drawn = [_draw_region(axes[i][j], panels[(supply, damping)],
                          f"{supply * _PSI:.3g} psia, K_v = {damping * _LBF_S_FT:g} lbf s/ft")
             for i, supply in enumerate(supplies) for j, damping in enumerate(dampings)]
    _region_legend(fig, grid.rows, size[0], cells=any(drawn), markers=not all(drawn))
    write_figure(fig, path)
    return Path(path)


def plot_impedance_map(rep: Reproduction, path: Path) -> Path:
    """Table 5-I as a figure: (a) stiffness, (b) damping, (c) natural air spring; below, the
    stable region in the (K_x, K_aK_F) plane for each K_v at each supply (the fine plane
    where there is one, as cells with contours of the static stiffness)."""
    data = rep.figure_data(ReachableImpedance)
    grid, plane = data.grid, data.plane
    supplies = sorted({r["supply_pressure"] for r in grid.rows}, reverse=True)
    dampings = sorted({r["damping"] for r in grid.rows})
    columns = max(3, len(dampings))
    fig = _canvas(_title(rep), (4.6 * columns, 4.2 * (1 + len(supplies)) + 0.6))
    panels = fig.subfigures(2, 1, height_ratios=[1.25, len(supplies)])
    top = panels[0].subplots(1, 3)
    _draw_stiffness(top[0], rep, supplies[0])
    _draw_damping(top[1], rep, supplies[0])
    _draw_natural(top[2], rep)
    below = np.atleast_2d(panels[1].subplots(len(supplies), columns, squeeze=False))
    drawn = []
    for i, supply in enumerate(supplies):
        for j in range(columns):
            ax = below[i][j]
            if j >= len(dampings):
                ax.set_visible(False)
                continue
            rows = [r for r in grid.rows if r["supply_pressure"] == supply
                    and r["damping"] == dampings[j]]
            fine = [r for r in plane.rows if math.isclose(r["supply_pressure"], supply)
                    and r["damping"] == dampings[j]]
            drawn.append(_draw_region(ax, fine or rows, f"stable region, {supply * _PSI:.3g} "
                                      f"psia, K_v = {dampings[j] * _LBF_S_FT:g} lbf s/ft"))
    _region_legend(panels[1], grid.rows + plane.rows, 4.6 * columns, cells=any(drawn),
                   markers=not all(drawn))
    write_figure(readable(fig), path, REPORT_DPI)
    return Path(path)
