"""The datasheet as one self-contained HTML page: its table and its figures, embedded as PNG."""

from __future__ import annotations

import base64
import io
import math
from html import escape
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from phact.analysis.datasheet import Datasheet, Quantity
from phact.files import atomic_path
from phact.report.canvas import DPI

__all__ = ["FIGURES", "figure_pngs", "render_datasheet", "write_datasheet"]

FIGURES = ("natural_stiffness", "bandwidth", "z_width", "measured")
"""The page's figures, in order (``measured`` only where the non-linear tests ran)."""

GROUPS = {"natural": "Natural (open loop)", "controlled": "Controlled (impedance law, eq. 5.11)",
          "measured": "Measured on the non-linear model"}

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


def _natural_figure(sheet: Datasheet) -> Figure:
    fig = _figure((6.4, 4.0))
    ax = fig.add_subplot()
    rows = np.unique(np.linspace(0, sheet.stiffness_supplies.size - 1, 5).round().astype(int))
    for row in rows:
        ax.plot(1e3 * sheet.stiffness_positions, sheet.stiffness_grid[row],
                label=f"supply {sheet.stiffness_supplies[row] / 1e5:.3g} bar abs")
    ax.set_yscale("log")
    ax.set_xlabel("ram position x [mm] (0: centred)")
    ax.set_ylabel("stiffness K [N/m]")
    ax.set_title("Natural stiffness, eq. 5.3 (n = k, chambers at 80 % of supply)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _bandwidth_figure(sheet: Datasheet) -> Figure:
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
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("magnitude re DC gain [dB]")
    model = ("compiled system, linearized" if sheet.model == "compiled"
             else "linear model with the spool")
    ax.set_title(f"Closed-loop bandwidths ({model})", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _z_width_figure(sheet: Datasheet) -> Figure:
    fig = _figure((4.2 * max(len(sheet.z_widths), 1), 3.8))
    for index, (label, zw) in enumerate(sheet.z_widths):
        ax = fig.add_subplot(1, len(sheet.z_widths), index + 1)
        shown = np.where(zw.damping > 0, zw.damping, np.nan)
        keep = np.isfinite(shown)
        ax.pcolormesh(zw.damping[keep], zw.stiffness, zw.passive[:, keep].astype(float),
                      cmap="Greens", vmin=0.0, vmax=1.2, shading="nearest")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("damping B [N s/m]")
        ax.set_ylabel("stiffness K [N/m]")
        ax.set_title(f"Z-width, {label}: passive (green)", fontsize=9)
    gain = sheet.value("z_width_force_gain")
    fig.suptitle(f"at K_aK_F = {_number(gain)} A/N", fontsize=9)
    return fig


def _measured_figure(sheet: Datasheet) -> Figure:
    fig = _figure((6.4, 4.0))
    ax = fig.add_subplot()
    rows = [r for r in sheet.measured if r["settled"]]
    others = [r for r in sheet.measured if not r["settled"]]
    ax.loglog([r["stiffness"] for r in rows], [r["measured_stiffness"] for r in rows], "o",
              label="settled: static F/x")
    if others:
        ax.loglog([r["stiffness"] for r in others], [r["stiffness"] for r in others], "x",
                  color="tab:red", label="did not settle (drawn on F/x = K_x)")
    span = [min(r["stiffness"] for r in sheet.measured), max(r["stiffness"] for r in
                                                             sheet.measured)]
    ax.loglog(span, span, "k:", linewidth=0.8, label="F/x = K_x")
    ax.set_xlabel("controller stiffness K_x [N/m]")
    ax.set_ylabel("measured stiffness [N/m]")
    ax.set_title("Step-force tests of the non-linear model", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def figure_pngs(sheet: Datasheet) -> dict[str, bytes]:
    """Each figure of :data:`FIGURES` the sheet can draw, as PNG bytes."""
    drawn = {
        "natural_stiffness": _natural_figure(sheet),
        "bandwidth": _bandwidth_figure(sheet),
        "z_width": _z_width_figure(sheet),
    }
    if sheet.measured:
        drawn["measured"] = _measured_figure(sheet)
    return {name: _png(fig) for name, fig in drawn.items()}


def _row(q: Quantity) -> str:
    thesis = "" if q.thesis_unit in ("", q.unit) else (
        f"{_number(q.thesis_value)} {escape(q.thesis_unit)}")
    return (f"<tr><td>{escape(q.label)}</td><td class=\"num\">{_number(q.value)} "
            f"{escape(q.unit)}</td><td class=\"num\">{thesis}</td>"
            f"<td class=\"small\">{escape(q.method)}</td></tr>")


def _table(sheet: Datasheet) -> str:
    parts = []
    for group, title in GROUPS.items():
        rows = [q for q in sheet.quantities if q.group == group]
        if not rows:
            continue
        parts.append(f"<h2>{escape(title)}</h2>")
        parts.append("<table><thead><tr><th>quantity</th><th>SI</th><th>thesis units</th>"
                     "<th>how</th></tr></thead><tbody>")
        parts.extend(_row(q) for q in rows)
        parts.append("</tbody></table>")
    return "\n".join(parts)


def render_datasheet(sheet: Datasheet, pngs: dict[str, bytes] | None = None) -> str:
    """The page: a title, the table by group, and each figure as an embedded PNG."""
    pngs = figure_pngs(sheet) if pngs is None else pngs
    images = "\n".join(
        f'<figure id="{name}"><img alt="{name.replace("_", " ")}" '
        f'src="data:image/png;base64,{base64.b64encode(data).decode("ascii")}"></figure>'
        for name, data in pngs.items()
    )
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>Datasheet: {escape(sheet.actuator)}</title>\n<style>{_CSS}</style>\n"
        "</head>\n<body>\n"
        f"<h1>Datasheet: {escape(sheet.actuator)}</h1>\n"
        f"<p class=\"small\">phact datasheet, controller: {escape(sheet.controller)}. "
        "The quantities of a variable-impedance actuator's datasheet (Grioli et al., Int. J. "
        "Robotics Research, 2015), SI with the thesis's units beside; the method of each is "
        "in its last column. Controlled numbers from "
        + ("the compiled system, linearized numerically at rest (every part of the set)"
           if sheet.model == "compiled" else "the linear model of eqs. 4.3-4.5")
        + ".</p>\n"
        f"{_table(sheet)}\n<h2>Figures</h2>\n{images}\n</body>\n</html>\n"
    )


def write_datasheet(sheet: Datasheet, path: str | Path) -> Path:
    """Write the page to ``path``, whole or not at all."""
    with atomic_path(Path(path)) as partial:
        Path(partial).write_text(render_datasheet(sheet), encoding="utf-8")
    return Path(path)
