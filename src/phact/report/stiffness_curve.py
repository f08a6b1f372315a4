"""The sealed cylinder's force against displacement: eq. 5.2's curve beside eq. 5.3's line.

The figure the ``stiffness`` command draws for a parameter set, position and charge pressure;
the report's chapter 5 stiffness figures are :mod:`phact.report.figures_stiffness`.
"""

from __future__ import annotations

from pathlib import Path

from phact.analysis.laws.air_spring import static_force_curve
from phact.parameters import ActuatorParameters
from phact.report.canvas import write_figure

__all__ = ["plot_stiffness_curve"]


def plot_stiffness_curve(
    path: Path, actuator: ActuatorParameters, position: float, pressure: float,
    exponent: float, stiffness: float,
) -> Path:
    """Eq. 5.2's force (polytropic ``exponent``) about the equilibrium ``position`` [m] with
    both chambers charged to ``pressure`` [Pa, absolute], and eq. 5.3's line of ``stiffness``
    [N/m]; mm and N, with in and lbf on the opposite axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from phact.units import convert

    displacement, force = static_force_curve(actuator, position, pressure, exponent)
    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    ax.plot(displacement * 1e3, force, label=f"eq. 5.2 (n = {exponent:g})")
    ax.plot(displacement * 1e3, stiffness * displacement, "--",
            label=f"eq. 5.3: {stiffness:.4g} N/m = {convert(stiffness, 'N/m', 'lbf/ft'):.4g} "
            "lbf/ft")
    ax.set_xlabel("displacement from equilibrium x (mm)")
    ax.set_ylabel("external force F (N)")
    ax.secondary_xaxis("top", functions=(lambda v: v / 25.4, lambda v: v * 25.4)).set_xlabel(
        "x (in)")
    to_lbf = convert(1.0, "N", "lbf")
    ax.secondary_yaxis("right", functions=(lambda v: v * to_lbf, lambda v: v / to_lbf)) \
        .set_ylabel("F (lbf)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{actuator.name}: sealed cylinder at x = {position * 1e3:.3g} mm, "
                 f"P_i = {convert(pressure, 'Pa', 'psi'):.4g} psia", fontsize=10,
                 parse_math=False)  # plain: the set's name
    write_figure(fig, path)
    return path
