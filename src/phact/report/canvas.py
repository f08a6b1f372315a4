"""The canvas every report figure is drawn on: its size, title, resolution, text size and file."""

from __future__ import annotations

import os
import textwrap
from collections.abc import Iterator
from pathlib import Path

import matplotlib
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.axis import Axis
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties
from matplotlib.text import Text

from phact.experiments.base import Reproduction
from phact.files import atomic_path

__all__ = [
    "CSS_DPI", "DENSITY", "DPI", "MIN_FONT_PT", "REPORT_DPI", "canvas", "complex_plane",
    "figure_title", "growth_axes", "readable", "save", "write_figure",
]

DPI = 110
"""Resolution of the PNG files the other commands draw (``phact linear --plot`` ...), dots
per inch."""

CSS_DPI = 96
"""CSS pixels per inch: a report figure shown at its native size has one figure inch in 96
CSS pixels, so that its text reads at its point size."""

DENSITY = 2
"""Pixels of a report PNG per CSS pixel at its native size: sharp on 2x screens and when the
report enlarges it to twice that."""

REPORT_DPI = CSS_DPI * DENSITY
"""Resolution of the report's PNG files, dots per inch."""

MIN_FONT_PT = 9.0
"""No text of a report figure is smaller than this (points): at its native size it reads as
that size."""


def canvas(title: str, size: tuple[float, float]) -> Figure:
    """A figure of ``size`` inches with its own Agg canvas (no pyplot state) and a title."""
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    # Plain text: a "$" in a scenario's or a set's name is a dollar, never mathtext (whose
    # parser raised on "x$\frac{$y").
    # Wrapped to the figure's width (about 9.5 characters an inch at 12 pt), so that a long
    # caption is not cut off at both edges.
    fig.suptitle(textwrap.fill(title, width=max(int(9.5 * size[0]), 20)), fontsize=12,
                 parse_math=False)
    return fig


def figure_title(rep: Reproduction) -> str:
    """"Figure 5-5: <what phact drew> (phact)": the thesis's number, our title."""
    return f"{rep.thesis_caption.split(':')[0]}: {rep.title} (phact)"


def _points(size: float | str | None, default: str) -> float:
    """A font size (points, or a name like "small") in points; ``default``: its rcParam."""
    chosen = matplotlib.rcParams[default] if size is None else size
    return FontProperties(size=chosen).get_size_in_points()


def readable(fig: Figure, smallest: float = MIN_FONT_PT) -> Figure:
    """Raise every text of ``fig`` smaller than ``smallest`` points to it (legends, insets'
    labels, tick labels); returns ``fig``. Nothing is drawn: the ticks' size is read from
    their axis's settings, which the ticks a layout makes later take too."""
    artists = list(_artists(fig))
    for ax in artists:
        if not isinstance(ax, Axes):
            continue
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            for which in ("major", "minor"):
                size = axis.get_tick_params(which=which).get("labelsize")
                if _points(size, f"{name}tick.labelsize") < smallest:
                    ax.tick_params(axis=name, which=which, labelsize=smallest)
    for text in artists:
        if isinstance(text, Text) and text.get_text() and text.get_fontsize() < smallest:
            text.set_fontsize(smallest)
    return fig


def _artists(artist: Artist) -> Iterator[Artist]:
    """``artist`` and every artist under it, as ``findobj`` finds them, but without making an
    axis's ticks: ``Axis.get_children`` creates a tick for every locator position (hundreds on
    a log axis: a second of a Table 5-I map's figure). Of an axis, its label, its offset text
    and the ticks made so far are read; those the layout makes later take the axis's settings
    (:func:`readable`)."""
    yield artist
    if isinstance(artist, Axis):
        yield from (artist.label, artist.offsetText)
        for ticks in ("majorTicks", "minorTicks"):
            # A lazy list until first read, and reading it would make a tick.
            for tick in vars(artist).get(ticks, ()):
                yield from (tick.label1, tick.label2)
        return
    for child in artist.get_children():
        yield from _artists(child)


def save(fig: Figure, path: Path) -> Path:
    """Write ``fig`` as a PNG at the report's resolution, its text readable; returns the path.

    Written under a temporary name and renamed: an interrupted run leaves whole figures only.
    """
    path = Path(path)
    partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        readable(fig).savefig(partial, dpi=REPORT_DPI, format="png")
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


def growth_axes(ax: Axes, limit: float) -> None:
    """Axes of a fastest-growth-rate plot along the force gain: the stability line at zero,
    rates shown within +-``limit`` 1/s, labelled, gridded and keyed."""
    ax.axhline(0.0, color="k", linewidth=0.8)
    ax.set_ylim(-limit, limit)
    ax.set_xlabel("force gain K_aK_F (mA/lbf)")
    ax.set_ylabel("fastest growth rate (1/s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def write_figure(fig: Figure, path: str | Path, dpi: float = DPI) -> None:
    """Write ``fig`` at ``dpi`` dots per inch (:data:`DPI`, a command's figures such as
    ``phact linear --plot``; :data:`REPORT_DPI` for the report's) in the format ``path``'s
    suffix names (PNG without one), under a temporary name first: an interrupted run leaves
    whole figures only."""
    with atomic_path(path) as partial:
        fig.savefig(partial, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
