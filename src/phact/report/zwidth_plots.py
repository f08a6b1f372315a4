"""The Z-width map the ``zwidth`` command draws: the passive (stiffness, damping) region."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from phact.report.canvas import write_figure

if TYPE_CHECKING:
    from phact.analysis.linear.passivity import ZWidth

__all__ = ["plot_z_width"]


def plot_z_width(path: Path, title: str, maps: list[tuple[str, ZWidth]]) -> Path:
    """Each map's passive region (filled where passive) over stiffness [N/m] and damping
    [N s/m], one panel per map, written whole to ``path`` (PNG)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0 * len(maps), 4.2))
    FigureCanvasAgg(fig)
    for index, (label, zw) in enumerate(maps):
        ax = fig.add_subplot(1, len(maps), index + 1)
        ax.pcolormesh(zw.damping, zw.stiffness, zw.passive.astype(float), cmap="Greens",
                      vmin=0.0, vmax=1.2, shading="nearest")
        ax.set_yscale("log")
        if np.all(zw.damping > 0):
            ax.set_xscale("log")
        ax.set_xlabel("damping B [N s/m]")
        ax.set_ylabel("stiffness K [N/m]")
        ax.set_title(f"{label}: passive (green)", fontsize=9)
    fig.suptitle(title, fontsize=10, parse_math=False)  # plain: a set's name
    fig.tight_layout()
    write_figure(fig, path)
    return Path(path)
