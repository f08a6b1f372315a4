"""The canvas every report figure is drawn on: its size, title, resolution and file."""

from __future__ import annotations

import os
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from phact.experiments.base import Reproduction

__all__ = ["DPI", "canvas", "complex_plane", "figure_title", "save"]

DPI = 110
"""Resolution of the report's PNG files, dots per inch."""


def canvas(title: str, size: tuple[float, float]) -> Figure:
    """A figure of ``size`` inches with its own Agg canvas (no pyplot state) and a title."""
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    # Plain text: a "$" in a scenario's or a set's name is a dollar, never mathtext (whose
    # parser raised on "x$\frac{$y").
    fig.suptitle(title, fontsize=12, parse_math=False)
    return fig


def figure_title(rep: Reproduction) -> str:
    """"Figure 5-5: <what phact drew> (phact)": the thesis's number, our title."""
    return f"{rep.thesis_caption.split(':')[0]}: {rep.title} (phact)"


def save(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as a PNG at the report's resolution; returns the path.

    Written under a temporary name and renamed: an interrupted run leaves whole figures only.
    """
    path = Path(path)
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        fig.savefig(partial, dpi=DPI, format="png")
        partial.replace(path)
    finally:
        partial.unlink(missing_ok=True)
    return path


def complex_plane(ax: Axes) -> None:
    """Axes of an s-plane plot: both axes drawn, labelled in 1/s and rad/s, gridded."""
    ax.axhline(0.0, color="k", linewidth=0.6)
    ax.axvline(0.0, color="k", linewidth=0.6)
    ax.set_xlabel("real part σ (1/s)")
    ax.set_ylabel("imaginary part ω (rad/s)")
    ax.grid(True, alpha=0.3)
