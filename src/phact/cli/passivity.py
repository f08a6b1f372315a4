"""The ``phact zwidth`` command: the passive region (Z-width) of the impedance law on SOURCE.

The inner force loop K_aK_F of eq. 5.11 closed around the linear model of SOURCE
(:mod:`phact.cli.source`), the outer stiffness and damping law continuous and sampled at
``--rate`` with a zero-order hold and one sample of computation delay
(:mod:`phact.analysis.linear.passivity`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.table import Table

from phact.cli.common import JsonOption, app, print_json, stdout_console, user_errors
from phact.cli.source import (
    CaseOption,
    DampingVelocityOption,
    PressureOption,
    Source,
    SpoolOption,
    VelocityOption,
    plot_title,
    resolve,
    source_lines,
)
from phact.errors import ParameterError

__all__ = ["zwidth"]

_POINTS = 13
_COLUMNS = 8


def _rate_hz(text: str) -> float:
    from phact.units import parse_quantity

    try:
        value = float(text)
    except ValueError:
        value = parse_quantity(text, "1/[time]", "--rate")
    if not np.isfinite(value) or value <= 0.0:
        raise ParameterError("--rate", text, 'must be a sample rate > 0, e.g. "1 kHz"')
    return value


def _force_gain(text: str | None, found) -> float:
    from phact.units import parse_quantity

    if text is not None:
        return parse_quantity(text, "[current]/[force]", "--force-gain")
    if found.gains is not None and found.gains.force > 0.0:
        return found.gains.force
    raise ParameterError(
        "--force-gain", None,
        'is needed: SOURCE has no force loop; give the inner loop\'s K_aK_F, e.g. "2e-6 A/N"',
    )


def _map_table(label: str, zw) -> Table:
    """Passive (x) or not (.) at each stiffness (rows) and damping (columns), narrow enough
    for an 80-column terminal: no vertical rules, numbers never cut (the values in full are
    in --json)."""
    from rich import box

    table = Table(title=f"Z-width, {label} (x: passive)", box=box.SIMPLE_HEAD,
                  pad_edge=False, show_edge=False)
    table.add_column("K [N/m]", justify="right", no_wrap=True)
    for b in zw.damping:
        table.add_column(f"{b:.2g}", justify="center", no_wrap=True)
    for k, row in zip(zw.stiffness, zw.passive, strict=True):
        table.add_row(f"{k:.3g}", *("x" if p else "." for p in row))
    table.caption = "columns: damping B [N s/m]"
    return table


@app.command()
def zwidth(
    source: Source,
    rate: Annotated[
        str, typer.Option("--rate", help='Sample rate of the outer law, e.g. "1 kHz".')
    ] = "1 kHz",
    force_gain: Annotated[
        str | None, typer.Option("--force-gain", help="Inner force-loop gain K_aK_F, e.g. "
                                 '"2e-6 A/N" (default: the source\'s).')
    ] = None,
    case: CaseOption = None,
    pressure: PressureOption = None,
    damping_velocity: DampingVelocityOption = None,
    velocity: VelocityOption = None,
    spool: SpoolOption = True,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Also draw both maps to this PNG.")
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """The Z-width of SOURCE: stiffness and damping rendered passively, continuous and sampled."""
    from phact.analysis.linear.passivity import actuator_port, z_width

    with user_errors():
        hz = _rate_hz(rate)
        found = resolve(source, case, pressure, damping_velocity, velocity)
        lp = found.parameters
        gain = _force_gain(force_gain, found)
        port = actuator_port(lp, gain, spool_dynamics=spool)
        # Grids about the actuator's own scales: its air spring A_p^2/C_air and damping B_o.
        stiffness = lp.air_stiffness * np.logspace(-2, 3, _POINTS)
        damping = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, _COLUMNS)])
        maps = [("continuous", z_width(port, stiffness, damping)),
                (f"sampled {hz:g} Hz, ZOH, 1 sample delay",
                 z_width(port, stiffness, damping, 1.0 / hz, 1))]
        if plot is not None:
            from phact.report.zwidth_plots import plot_z_width

            plot_z_width(plot, plot_title("Z-width", source, found), maps)
    if as_json:
        print_json({
            "source": found.description, "spool_dynamics": spool, "force_gain": gain,
            "rate": hz, "continuous": maps[0][1].as_dict(), "sampled": maps[1][1].as_dict(),
            "plot": None if plot is None else str(plot),
        })
        return
    console = stdout_console()
    for line in source_lines(found, spool):
        console.print(line)
    console.print(f"Inner force loop K_aK_F = {gain:g} A/N")
    for label, zw in maps:
        console.print(_map_table(label, zw))
        console.print(f"Largest passive stiffness, {label}: {zw.largest_stiffness():.4g} N/m")
    if plot is not None:
        console.print(f"Plot: {plot}")
