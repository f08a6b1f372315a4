"""The ``phact fmu`` command: a scenario file as an FMU, native code (FMI 2.0 or 3.0) or Python."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from phact.cli.common import app, stdout_console, user_errors
from phact.cli.options import ScenarioArgument

__all__ = ["fmu"]


@app.command()
def fmu(
    scenario: ScenarioArgument,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="FMU to write (default: SCENARIO.fmu).",
                     show_default=False),
    ] = None,
    fmi_version: Annotated[
        int,
        typer.Option("--fmi-version", help="FMI version of the native FMU: 2 or 3.",
                     min=2, max=3),
    ] = 2,
    python: Annotated[
        bool,
        typer.Option("--python",
                     help="Write the Python-embedding FMU instead (FMI 2.0 co-simulation, "
                          "pythonfmu: the importer needs a Python with phact; the [fmu] "
                          "extra)."),
    ] = False,
) -> None:
    """Write an FMU of the scenario's actuator, load and controller: by default native code
    (FMI 2.0, or 3.0 with --fmi-version 3; co-simulation and model exchange) that runs in
    any FMI importer with no Python (compiled with this machine's C compiler). Inputs: the
    servo current or set-points and the external force, added to the scenario's own;
    tunable parameters: the controller's gains, the set-points, the payload; outputs:
    position, velocity, both pressures, piston and sensor force. Run on its own it
    reproduces `phact simulate` (docs/fmu.md)."""
    target = out if out is not None else scenario.with_suffix(".fmu")
    with user_errors():
        if python:
            if fmi_version != 2:
                from phact.errors import ParameterError

                raise ParameterError("--fmi-version", fmi_version,
                                     "the Python-embedding FMU is FMI 2.0 only: leave out "
                                     "--python for an FMI 3.0 FMU")
            from phact.fmu import build_fmu

            written = build_fmu(scenario, target)
        else:
            from phact.fmu.native import build_native_fmu

            written = build_native_fmu(scenario, target, fmi_version)
    stdout_console().print(f"FMU: {written}")
