"""The report's figures: one PNG per reproduction, drawn from its runs with matplotlib Agg."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from phact.experiments.base import Reproduction
from phact.parameters.reference import ReferenceVariables, reference_variables
from phact.report.canvas import REPORT_DPI, readable, write_figure
from phact.result import SimulationResult
from phact.units import convert

__all__ = [
    "RUN_PANELS", "Plotter", "plot_fig3_12", "plot_fig3_13", "plot_fig3_14", "plot_run",
    "plot_runs", "run_figure",
]

Plotter = Callable[[Reproduction, Path], Path]
"""Draws a reproduction's figure into the PNG at the given path and returns the path."""

_SIZE = (8.0, 7.5)


def _figure(
    title: str, panels: int = 2, size: tuple[float, float] = _SIZE
) -> tuple[Figure, list[Axes]]:
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(panels, 1, sharex=True)
    fig.suptitle(title, fontsize=12, parse_math=False)  # plain: a scenario's name
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig, list(axes)


def _save(fig: Figure, path: Path) -> Path:
    path = Path(path)
    write_figure(readable(fig), path, REPORT_DPI)
    return path


def _scale_axis(ax: Axes, factor: float, label: str) -> None:
    """A right-hand axis showing the left one's values times ``factor`` (another unit)."""
    secondary = ax.secondary_yaxis("right", functions=(lambda v: v * factor, lambda v: v / factor))
    secondary.set_ylabel(label)


def _factor(si_unit: str, unit: str) -> float:
    return convert(1.0, si_unit, unit)


def _tau_axis(ax: Axes, result: SimulationResult) -> None:
    """A top axis of dimensionless time tau = omega_n* t (Table 3-I) over the time in s."""
    omega = reference_variables(result.simulation.actuator).natural_frequency
    top = ax.secondary_xaxis("top", functions=(lambda t: t * omega, lambda tau: tau / omega))
    top.set_xlabel("dimensionless time τ = ω_n* t")


def _first(rep: Reproduction) -> SimulationResult:
    return next(iter(rep.runs.values()))


def _coloured_runs(rep: Reproduction) -> list[tuple[str, str, SimulationResult]]:
    """(colour, label, run) of each of the reproduction's runs, in order: C0, C1, ..."""
    return [(f"C{i}", label, run) for i, (label, run) in enumerate(rep.runs.items())]


def _title(rep: Reproduction) -> str:
    return f"{rep.thesis_caption.rstrip('.')} (phact)"


def _chapter3_figure(
    rep: Reproduction,
) -> tuple[Figure, list[Axes], SimulationResult, ReferenceVariables]:
    """A chapter 3 figure's two panels over time, its first run and that run's Table 3-II
    reference variables."""
    fig, axes = _figure(_title(rep))
    first = _first(rep)
    return fig, axes, first, reference_variables(first.simulation.actuator)


def _chapter3_save(fig: Figure, top: Axes, first: SimulationResult, path: Path) -> Path:
    """The dimensionless time axis over ``top`` (the first run's), then the figure's file."""
    _tau_axis(top, first)
    return _save(fig, path)


def plot_fig3_12(rep: Reproduction, path: Path) -> Path:
    """Fig. 3-12: f_out (eq. 3.31) and chamber pressures p_L, p_R vs time, per ram position."""
    fig, (force, pressure), first, ref = _chapter3_figure(rep)
    actuator = first.simulation.actuator
    for colour, label, run in _coloured_runs(rep):
        d = run.dimensionless()
        force.plot(run.time, d["f_sensor"], color=colour, label=label)
        if "no leakage" in label:
            continue  # its pressures only repeat the centred run's ends
        pressure.plot(run.time, d["p_L"], color=colour, label=f"p_L, {label}")
        pressure.plot(run.time, d["p_R"], color=colour, linestyle="--", label=f"p_R, {label}")
    f_max = (ref.pressure - actuator.atmospheric_pressure) / ref.pressure
    force.axhline(0.82, color="k", linestyle=":", label="thesis steady f_out = 0.82")
    force.axhline(f_max, color="grey", linestyle="-.",
                  label=f"f_max = {f_max:.2f} (thesis: 0.88 without leakage or friction)")
    force.set_ylabel("sensor force f_out = F/(A_p P*)")
    _scale_axis(force, convert(ref.force, "N", "lbf"), "sensor force (lbf)")
    force.legend(loc="lower right", fontsize=8)
    pressure.set_ylabel("chamber pressure p = P/P*")
    _scale_axis(pressure, convert(ref.pressure, "Pa", "psi"), "pressure (psia)")
    pressure.set_xlabel("time t (s)")
    pressure.legend(loc="center right", fontsize=7, ncol=2)
    return _chapter3_save(fig, force, first, path)


def plot_fig3_13(rep: Reproduction, path: Path) -> Path:
    """Fig. 3-13: ram velocity and piston pressure difference vs time, per damper case."""
    fig, (velocity, difference), first, ref = _chapter3_figure(rep)
    for colour, label, run in _coloured_runs(rep):
        d = run.dimensionless()
        velocity.plot(run.time, run["velocity"], color=colour, label=label)
        difference.plot(run.time, d["p_L"] - d["p_R"], color=colour, label=label)
    velocity.axhline(0.0, color="k", linewidth=0.6)
    velocity.set_ylabel("ram velocity v (m/s)")
    _scale_axis(velocity, _factor("m/s", "ft/s"), "ram velocity (ft/s)")
    velocity.legend(loc="upper right", fontsize=8)
    difference.axhline(0.0, color="k", linewidth=0.6)
    difference.set_ylabel("piston pressure difference p_L − p_R")
    _scale_axis(difference, convert(ref.pressure, "Pa", "psi"), "P_L − P_R (psid)")
    difference.set_xlabel("time t (s)")
    difference.legend(loc="upper right", fontsize=8)
    return _chapter3_save(fig, velocity, first, path)


def plot_fig3_14(rep: Reproduction, path: Path) -> Path:
    """Fig. 3-14: ram position with its command, and the servo current, vs time, per run."""
    fig, (position, current), first, ref = _chapter3_figure(rep)
    for colour, label, run in _coloured_runs(rep):
        position.plot(run.time, run["position"] * 1e3, color=colour, label=label)
        current.plot(run.time, run["current"] * 1e3, color=colour, linewidth=0.8, label=label)
    if first.units.get("command") == "m":
        position.plot(
            first.time, first["command"] * 1e3, color="k", linestyle="--", label="command"
        )
    position.set_ylabel("ram position x (mm)")
    _scale_axis(position, _factor("mm", "in"), "ram position (in)")
    position.legend(loc="lower right", fontsize=8)
    current.axhline(0.0, color="k", linewidth=0.6)
    current.set_ylabel("servo current I (mA)")
    _scale_axis(current, 1e-3 / ref.current, "i_s = I/I*")
    current.set_xlabel("time t (s)")
    return _chapter3_save(fig, position, first, path)


def plot_runs(rep: Reproduction, path: Path) -> Path:
    """Any reproduction with runs: position and velocity vs time (for entries with no plot)."""
    fig, (position, velocity) = _figure(_title(rep))
    for colour, label, run in _coloured_runs(rep):
        position.plot(run.time, run["position"] * 1e3, color=colour, label=label)
        velocity.plot(run.time, run["velocity"], color=colour, label=label)
    position.set_ylabel("ram position x (mm)")
    velocity.set_ylabel("ram velocity v (m/s)")
    velocity.set_xlabel("time t (s)")
    position.legend(fontsize=8)
    if all(r.simulation is not None for r in rep.runs.values()):
        _tau_axis(position, _first(rep))
    return _save(fig, path)


RUN_PANELS = ("position", "velocity", "pressure", "current", "force")
"""The quantity of each of ``plot_run``'s panels, top to bottom (``phact simulate --plot``'s
help names them)."""


def plot_run(result: SimulationResult, path: Path, title: str) -> Path:
    """Draw ``run_figure`` of ``result`` to the PNG ``path``; return the path."""
    return _save(run_figure(result, title), path)


def run_figure(result: SimulationResult, title: str) -> Figure:
    """One run's channels vs time in five panels (``RUN_PANELS``): position with the
    command or set-point and a free mass's face, velocity, pressures, current, forces."""
    fig, (x, v, p, i, f) = _figure(f"{title} (phact)", panels=5, size=(8.0, 11.0))
    t = result.time
    x.plot(t, result["position"] * 1e3, label="ram x")
    command_unit = result.units.get("command")
    if command_unit == "m":  # a position command: the set-point the ram should follow
        x.plot(t, result["command"] * 1e3, color="k", linestyle="--", label="command (set-point)")
    if "mass_position" in result.channels:  # a free mass (the catch): where its face is
        x.plot(t, result["mass_position"] * 1e3, color="tab:red", linestyle=":",
               label="free mass's face")
        v.plot(t, result["mass_velocity"], color="tab:red", linestyle=":", label="free mass")
    x.set_ylabel("position x (mm)")
    x.legend(fontsize=8)
    v.plot(t, result["velocity"], label="ram v")
    v.set_ylabel("velocity v (m/s)")
    v.legend(fontsize=8)
    p.plot(t, result["pressure_left"] * 1e-3, label="P_L (left)")
    p.plot(t, result["pressure_right"] * 1e-3, label="P_R (right)")
    p.set_ylabel("pressure (kPa abs.)")
    _scale_axis(p, _factor("kPa", "psi"), "psia")
    p.legend(fontsize=8)
    i.plot(t, result["current"] * 1e3)
    i.set_ylabel("servo current (mA)")
    for name, label in (("piston_force", "piston"), ("sensor_force", "sensor"),
                        ("friction_force", "friction")):
        f.plot(t, result[name], label=label)
    if command_unit == "N":  # a force command: the force the loop should hold
        f.plot(t, result["command"], color="k", linestyle="--", label="command")
    f.set_ylabel("force (N)")
    _scale_axis(f, _factor("N", "lbf"), "lbf")
    f.legend(fontsize=8)
    f.set_xlabel("time t (s)")
    return fig
