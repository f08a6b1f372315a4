"""The ``phact simulate`` command: one scenario file run, its channels written to CSV."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    stdout_console,
    user_errors,
    warn,
)
from phact.cli.options import ScenarioArgument, WorkLimits, plot_option, with_option_groups

if TYPE_CHECKING:
    from phact.result import SimulationResult

__all__ = ["simulate"]


def _step_text(result: SimulationResult) -> str:
    step = getattr(result.solver, "step", None)
    name = type(result.solver).__name__ if result.solver is not None else "solver"
    return f"{step * 1e3:.4g} ms ({name})" if step else f"adaptive ({name})"


_FINAL_STATE = (  # channel, printed SI unit, factor to it, SI unit, thesis unit
    ("position", "mm", 1e3, "m", "in"),
    ("velocity", "m/s", 1.0, "m/s", "ft/s"),
    ("pressure_left", "kPa", 1e-3, "Pa", "psia"),
    ("pressure_right", "kPa", 1e-3, "Pa", "psia"),
    ("current", "mA", 1e3, "A", "mA"),
    ("sensor_force", "N", 1.0, "N", "lbf"),
)


def _final_state_rows(result: SimulationResult) -> list[tuple[str, str, str]]:
    """(quantity, SI, thesis units) of the last sample."""
    from phact.units import convert

    def last(name: str) -> float:
        return float(result[name][-1])

    rows = [("time", f"{last('time'):.4g} s", "")]
    for name, si, scale, unit_si, thesis in _FINAL_STATE:
        value = last(name)
        rows.append((name.replace("_", " "), f"{value * scale:.4g} {si}",
                     f"{convert(value, unit_si, thesis):.4g} {thesis}"))
    return rows


def _simulation_summary(scenario: Path, result: SimulationResult, csv: Path) -> Table:
    table = Table(title=f"phact simulate {scenario.name}")
    table.add_column("")
    table.add_column("SI", justify="right")
    table.add_column("thesis units", justify="right")
    table.add_row("duration", f"{float(result.time[-1]):.4g} s", "")
    table.add_row("step", _step_text(result), "")
    table.add_row("samples", str(len(result.time)), "")
    table.add_section()
    for row in _final_state_rows(result):
        table.add_row(*row)
    return table


RunPlot = plot_option(
    "the run", ", five panels against time: position with the command or set-point (and a free "
    "mass's face); velocity; chamber pressures; servo current; forces")


@app.command()
@with_option_groups
def simulate(
    scenario: ScenarioArgument,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="CSV to write [default: SCENARIO's name "
                                  "with .csv, in the working directory].")
    ] = None,
    plot: RunPlot = None,
    dimensionless: Annotated[
        bool,
        typer.Option(
            "--dimensionless", help="Add the Table 3-I dimensionless variables as columns."
        ),
    ] = False,
    *,
    limits: WorkLimits,
) -> None:
    """Run one scenario file and write every recorded channel to CSV (SI units); a run past
    the work limits (10^8 steps, 1 GB of samples) is refused before it starts."""
    from phact.analysis.linear.simulation_stability import predicted_instability
    from phact.scenario import load_scenario

    # By default in the working directory, never beside the scenario (a shipped example's
    # folder is the repository's, or the installed package's).
    csv = out if out is not None else Path(f"{scenario.stem}.csv")
    with user_errors(), limits.applied():
        check_outputs(("--out", csv), ("--plot", plot))
        loaded = load_scenario(scenario)
        warning = predicted_instability(loaded.simulation)
        if warning is not None:
            warn(warning)
        result = loaded.run()
        if plot is not None:  # the figure first: it is what fails, if anything does
            from phact.report.figures import plot_run

            plot_run(result, plot, scenario.stem)
        try:
            result.to_csv(csv, dimensionless=dimensionless)
        except BaseException:
            if plot is not None:  # a command that fails on an output writes none of them
                plot.unlink(missing_ok=True)
            raise
    console = stdout_console()
    console.print(_simulation_summary(scenario, result, csv))
    # Under the table, not in it: a long path would squeeze the table's columns.
    console.print(f"CSV: {csv}")
    if plot is not None:
        console.print(f"Plot: {plot}")
