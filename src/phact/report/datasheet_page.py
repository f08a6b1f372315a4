"""The datasheet as one self-contained HTML page: its table and its figures, embedded as PNG."""

from __future__ import annotations

import base64
import io
import math
from html import escape
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from phact.analysis.datasheet import GROUPS, Datasheet, Quantity, check_units
from phact.files import atomic_path
from phact.report.canvas import DPI
from phact.units import convert

__all__ = ["FIGURES", "figure_pngs", "render_datasheet", "write_datasheet"]

FIGURES = ("natural_stiffness", "force_deflection", "bandwidth", "z_width", "measured")
"""The page's figures, in order (``measured`` only where the non-linear tests ran)."""

_AXIS_UNITS = {  # quantity -> (SI unit, thesis unit) of the figures' axes
    "stiffness": ("N/m", "lbf/ft"), "damping": ("N*s/m", "lbf*s/ft"), "force": ("N", "lbf"),
    "position": ("mm", "in"), "pressure": ("bar", "psi"),
}


def _axis(quantity: str, units: str) -> str:
    """The unit an axis of ``quantity`` is drawn in, in the unit system ``units``."""
    return _AXIS_UNITS[quantity][0 if units == "si" else 1]


def _to(values, si_unit: str, unit: str):
    """``values`` (SI ``si_unit``) in ``unit``, arrays too."""
    factor = convert(1.0, si_unit, unit)
    return np.asarray(values, float) * factor

_CSS = """
body { font-family: system-ui, sans-serif; margin: 0 auto; max-width: 64rem;
       padding: 1rem 2rem 3rem; color: #222; line-height: 1.4; }
h2 { border-bottom: 2px solid #ccd; padding-bottom: 0.2rem; margin-top: 2rem; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.9rem; }
th, td { border: 1px solid #ccd; padding: 0.25rem 0.5rem; vertical-align: top; }
th { background: #eef; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
img { max-width: 100%; border: 1px solid #ddd; }
.small { font-size: 0.85rem; color: #555; }
"""


def _number(value: float | None) -> str:
    if value is None:
        return "none"
    if not math.isfinite(value):
        return "unbounded" if value > 0 else "none"
    return f"{value:.4g}"


def _png(fig: Figure) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=DPI, format="png")
    return buffer.getvalue()


def _figure(size: tuple[float, float]) -> Figure:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _finish(ax: Axes, xlabel: str, ylabel: str, title: str, *, which: str = "both",
            legend_size: float = 8) -> None:
    """A one-panel figure's labels, small title, light grid (``which`` ticks) and legend."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, which=which, alpha=0.3)
    ax.legend(fontsize=legend_size)


def _natural_figure(sheet: Datasheet, units: str) -> Figure:
    fig = _figure((6.4, 4.0))
    ax = fig.add_subplot()
    rows = np.unique(np.linspace(0, sheet.stiffness_supplies.size - 1, 5).round().astype(int))
    length, stiffness, pressure = (_axis(q, units) for q in ("position", "stiffness",
                                                             "pressure"))
    for row in rows:
        supply = float(_to(sheet.stiffness_supplies[row], "Pa", pressure))
        ax.plot(_to(sheet.stiffness_positions, "m", length),
                _to(sheet.stiffness_grid[row], "N/m", stiffness),
                label=f"supply {supply:.3g} {pressure} abs")
    ax.set_yscale("log")
    _finish(ax, f"ram position x [{length}] (0: centred)", f"stiffness K [{stiffness}]",
            "Natural stiffness, eq. 5.3 (n = k, chambers at 80 % of supply)")
    return fig


def _force_deflection_figure(sheet: Datasheet, units: str) -> Figure:
    fig = _figure((6.4, 4.0))
    ax = fig.add_subplot()
    length, force, pressure = (_axis(q, units) for q in ("position", "force", "pressure"))
    stiffness = _axis("stiffness", units)
    for curve in sheet.force_deflection:
        supply = float(_to(curve.supply_pressure, "Pa", pressure))
        k = float(_to(curve.stiffness, "N/m", stiffness))
        ax.plot(_to(curve.deflection, "m", length), _to(curve.force, "N", force),
                label=f"{supply:.3g} {pressure} abs: K = {k:.3g} {stiffness}")
    ax.axhline(0.0, color="k", linewidth=0.6)
    _finish(ax, f"deflection from centre [{length}]", f"force [{force}]",
            "Force-deflection at the stiffness presets (eq. 5.2, sealed, n = k), "
            "to the peak force", which="major", legend_size=7)
    return fig


def _bandwidth_figure(sheet: Datasheet, units: str) -> Figure:
    fig = _figure((6.4, 4.0))
    ax = fig.add_subplot()
    for magnitude, name, label in (
        (sheet.force_magnitude, "force_bandwidth", "force, ram blocked: F_td/F_d"),
        (sheet.position_magnitude, "position_bandwidth", "position: x/x_set"),
    ):
        if np.all(np.isnan(magnitude)):
            continue
        (line,) = ax.semilogx(sheet.frequency, 20.0 * np.log10(magnitude), label=label)
        value = sheet.value(name)
        if value is not None and math.isfinite(value):
            ax.axvline(value, color=line.get_color(), linestyle=":", linewidth=1.0)
    ax.axhline(-3.0, color="k", linewidth=0.8, linestyle="--", label="-3 dB")
    model = ("compiled system, linearized" if sheet.model == "compiled"
             else "linear model with the spool")
    _finish(ax, "frequency [Hz]", "magnitude re DC gain [dB]",
            f"Closed-loop bandwidths ({model})")
    return fig


def _z_width_figure(sheet: Datasheet, units: str) -> Figure:
    fig = _figure((4.2 * max(len(sheet.z_widths), 1), 3.8))
    damping_unit, stiffness_unit = _axis("damping", units), _axis("stiffness", units)
    for index, (label, zw) in enumerate(sheet.z_widths):
        ax = fig.add_subplot(1, len(sheet.z_widths), index + 1)
        shown = np.where(zw.damping > 0, zw.damping, np.nan)
        keep = np.isfinite(shown)
        ax.pcolormesh(_to(zw.damping[keep], "N*s/m", damping_unit),
                      _to(zw.stiffness, "N/m", stiffness_unit),
                      zw.passive[:, keep].astype(float),
                      cmap="Greens", vmin=0.0, vmax=1.2, shading="nearest")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"damping B [{damping_unit}]")
        ax.set_ylabel(f"stiffness K [{stiffness_unit}]")
        ax.set_title(f"Z-width, {label}: passive (green)", fontsize=9)
    gain = sheet.quantity("z_width_force_gain") if any(
        q.name == "z_width_force_gain" for q in sheet.quantities) else None
    if gain is not None:
        value, unit = gain.shown(units)
        fig.suptitle(f"at K_aK_F = {_number(value)} {unit}", fontsize=9)
    return fig


def _measured_figure(sheet: Datasheet, units: str) -> Figure:
    fig = _figure((6.4, 4.0))
    ax = fig.add_subplot()
    unit = _axis("stiffness", units)
    rows = [r for r in sheet.measured if r["settled"]]
    others = [r for r in sheet.measured if not r["settled"]]

    def k(values):
        return _to(values, "N/m", unit)

    ax.loglog(k([r["stiffness"] for r in rows]), k([r["measured_stiffness"] for r in rows]),
              "o", label="settled: static F/x")
    if others:
        ax.loglog(k([r["stiffness"] for r in others]), k([r["stiffness"] for r in others]),
                  "x", color="tab:red", label="did not settle (drawn on F/x = K_x)")
    span = k([min(r["stiffness"] for r in sheet.measured),
              max(r["stiffness"] for r in sheet.measured)])
    ax.loglog(span, span, "k:", linewidth=0.8, label="F/x = K_x")
    _finish(ax, f"controller stiffness K_x [{unit}]", f"measured stiffness [{unit}]",
            "Step-force tests of the non-linear model")
    return fig


def figure_pngs(sheet: Datasheet, units: str = "si") -> dict[str, bytes]:
    """Each figure of :data:`FIGURES` the sheet can draw, as PNG bytes, its axes in the unit
    system ``units`` ("si" or "thesis")."""
    check_units(units)
    drawn = {
        "natural_stiffness": _natural_figure(sheet, units),
        "force_deflection": _force_deflection_figure(sheet, units),
        "bandwidth": _bandwidth_figure(sheet, units),
        "z_width": _z_width_figure(sheet, units),
    }
    if not sheet.force_deflection:
        del drawn["force_deflection"]
    if sheet.measured:
        drawn["measured"] = _measured_figure(sheet, units)
    return {name: _png(fig) for name, fig in drawn.items()}


def _row(q: Quantity, units: str) -> str:
    value, unit = q.shown(units)
    also = "".join(f" ({_number(v)} {escape(u)})" for v, u in q.shown_also(units))
    return (f"<tr><td>{escape(q.label)}</td><td class=\"num\">{_number(value)} "
            f"{escape(unit)}{also}</td><td class=\"small\">{escape(q.method)}</td></tr>")


def _table(sheet: Datasheet, units: str) -> str:
    parts = []
    heading = "SI" if units == "si" else "thesis units"
    for group, title in GROUPS.items():
        rows = [q for q in sheet.quantities if q.group == group]
        if not rows:
            continue
        parts.append(f"<h2>{escape(title)}</h2>")
        parts.append(f"<table><thead><tr><th>quantity</th><th>{heading}</th><th>how</th>"
                     "</tr></thead><tbody>")
        parts.extend(_row(q, units) for q in rows)
        parts.append("</tbody></table>")
    return "\n".join(parts)


def render_datasheet(sheet: Datasheet, pngs: dict[str, bytes] | None = None,
                     units: str = "si") -> str:
    """The page: a title, the table by group and each figure as an embedded PNG, all in the
    unit system ``units`` ("si" or "thesis")."""
    check_units(units)
    pngs = figure_pngs(sheet, units) if pngs is None else pngs
    images = "\n".join(
        f'<figure id="{name}"><img alt="{name.replace("_", " ")}" '
        f'src="data:image/png;base64,{base64.b64encode(data).decode("ascii")}"></figure>'
        for name, data in pngs.items()
    )
    system = ("SI" if units == "si" else
              "the thesis's units (lbf, ft, in, psi, slug, mA/lbf)")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>Datasheet: {escape(sheet.actuator)}</title>\n<style>{_CSS}</style>\n"
        "</head>\n<body>\n"
        f"<h1>Datasheet: {escape(sheet.actuator)}</h1>\n"
        f"<p class=\"small\">phact datasheet, controller: {escape(sheet.controller)}. "
        "The quantities of a variable-impedance actuator's datasheet (Grioli et al., Int. J. "
        f"Robotics Research, 2015), in {system} throughout; the method of each is in its "
        "last column. Controlled numbers from "
        + ("the compiled system, linearized numerically at rest (every part of the set)"
           if sheet.model == "compiled" else "the linear model of eqs. 4.3-4.5")
        + ".</p>\n"
        f"{_table(sheet, units)}\n<h2>Figures</h2>\n{images}\n</body>\n</html>\n"
    )


def write_datasheet(sheet: Datasheet, path: str | Path, units: str = "si") -> Path:
    """Write the page to ``path`` in the unit system ``units``, whole or not at all."""
    check_units(units)
    with atomic_path(Path(path)) as partial:
        Path(partial).write_text(render_datasheet(sheet, units=units), encoding="utf-8")
    return Path(path)
