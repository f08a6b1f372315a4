"""The ``phact fmu`` command: a scenario file as an FMI 2.0 co-simulation FMU."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from phact.cli.common import app, stdout_console, user_errors

__all__ = ["fmu"]


@app.command()
def fmu(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="FMU to write (default: SCENARIO.fmu).",
                     show_default=False),
    ] = None,
) -> None:
    """Write an FMI 2.0 co-simulation FMU of the scenario's actuator, load and controller
    (inputs: the servo current or set-points and the external force, added to the
    scenario's own; outputs: position, velocity, both pressures, piston and sensor force).
    Run on its own it reproduces `phact simulate`; importing it needs a Python with phact
    installed (docs/fmu.md)."""
    from phact.fmu import build_fmu

    target = out if out is not None else scenario.with_suffix(".fmu")
    with user_errors():
        written = build_fmu(scenario, target)
    stdout_console().print(f"FMU: {written}")
