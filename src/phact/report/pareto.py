"""The plot of a two-figure optimization: its Pareto front among every feasible design read."""

from __future__ import annotations

import io
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from phact.errors import ParameterError
from phact.files import atomic_path
from phact.optimization import Optimization
from phact.optimization.figures import resolve
from phact.report.canvas import DPI

__all__ = ["pareto_png", "write_pareto"]


def _axis(found: Optimization, index: int) -> tuple[str, str, str]:
    goal = found.problem.goals[index]
    unit = found.as_json()["figure_units"].get(goal.figure, "")
    return goal.figure, unit, goal.kind


def pareto_png(found: Optimization) -> bytes:
    """The front (line and points) over every feasible design read (grey), the design
    ``found.best`` ringed, axes the two figures in SI; PNG bytes."""
    if found.front is None:
        raise ParameterError("front", None, "the optimization has one objective: a Pareto "
                             "front needs two (e.g. --minimize A --maximize B)")
    (x_name, x_unit, x_kind), (y_name, y_unit, y_kind) = _axis(found, 0), _axis(found, 1)
    x_own, y_own = resolve(x_name), resolve(y_name)
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot([e.figures[x_own] for e in found.explored],
            [e.figures[y_own] for e in found.explored], ".", color="0.75", markersize=3,
            label=f"feasible designs read ({len(found.explored)})")
    ax.plot([e.figures[x_own] for e in found.front], [e.figures[y_own] for e in found.front],
            "o-", color="tab:blue", markersize=4, label=f"Pareto front ({len(found.front)})")
    ax.plot([found.best.figures[x_own]], [found.best.figures[y_own]], "o", markersize=11,
            markerfacecolor="none", markeredgecolor="tab:red", label="balanced (written)")
    ax.set_xlabel(f"{x_name} [{x_unit}] ({x_kind}d)")
    ax.set_ylabel(f"{y_name} [{y_unit}] ({y_kind}d)")
    ax.set_title(f"phact optimize {found.source.text}: freed "
                 + ", ".join(r.name for r in found.problem.ranges), fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=DPI, format="png")
    return buffer.getvalue()


def write_pareto(found: Optimization, path: str | Path) -> Path:
    """Write :func:`pareto_png` to ``path`` (.png), whole or not at all.

    Parameters
    ----------
    found : Optimization
        What :func:`optimize` found, with two figures (a front).
    path : str or Path
        A ``.png`` file.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    ParameterError
        For a path that is no ``.png`` file, or an optimization of one objective (no front).
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ParameterError("--plot", str(path), "must be a .png file, e.g. --plot front.png")
    data = pareto_png(found)
    with atomic_path(path) as partial:
        Path(partial).write_bytes(data)
    return path
