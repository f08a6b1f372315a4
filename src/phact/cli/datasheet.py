"""The ``phact datasheet`` command: one actuator's datasheet (:mod:`phact.analysis.datasheet`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    fmt,
    optional_quantity,
    options_named,
    print_json,
    stderr_console,
    stdout_console,
    unit_text,
    user_errors,
)
from phact.cli.options import JsonOption

__all__ = ["datasheet"]


def _quantity_text(q, units: str) -> str:
    value, unit = q.shown(units)
    if value is None or value != value:
        return "none"
    if value in (float("inf"), float("-inf")):
        return "unbounded" if value > 0 else "none"  # as the page says it
    text = f"{fmt(value)} {unit_text(unit)}".strip()
    for other, other_unit in q.shown_also(units):
        text += f" ({fmt(other)} {other_unit})"
    return text


def _table(sheet, units: str) -> Table:
    """Two columns that fit 80: the quantity and its value in one unit system (the method of
    each is in ``--json`` and on the ``--out`` page)."""
    from phact.analysis.datasheet import GROUPS

    where = ("the compiled system, linearized numerically" if sheet.model == "compiled"
             else "the linear model, eqs. 4.3-4.5")
    system = "SI" if units == "si" else "the thesis's units"
    table = Table(title=f"Datasheet: {sheet.actuator} ({system})",
                  caption=f"controlled numbers from {where}")
    table.add_column("quantity", overflow="fold", max_width=40)
    table.add_column("value", no_wrap=True, justify="right")
    group = None
    for q in sheet.quantities:
        if q.group != group:
            group = q.group
            table.add_section()
            table.add_row(f"{GROUPS.get(group, group)}:", "")
        table.add_row(q.label, _quantity_text(q, units))
    return table


@app.command()
def datasheet(
    parameters: Annotated[
        str, typer.Argument(help="A named parameter set (thesis1983) or a parameter TOML file.")
    ],
    controller: Annotated[
        str, typer.Option("--controller", help="The controller of the controlled numbers: "
                          "impedance (eq. 5.11).")
    ] = "impedance",
    out: Annotated[
        Path | None, typer.Option("--out", help="Also write the page (table and figures) to "
                                  "this HTML file.")
    ] = None,
    force_gain: Annotated[
        str | None, typer.Option("--force-gain", help='Inner force-loop gain K_aK_F, e.g. '
                                 '"1 mA/lbf" (default: C_air/(G_o T), at most I*/F_stat).',
                                 show_default=False)
    ] = None,
    stiffness: Annotated[
        str | None, typer.Option("--stiffness", help="K_x of the setting the position "
                                 "bandwidth is read at (default: half the largest stable).",
                                 show_default=False)
    ] = None,
    damping: Annotated[
        str | None, typer.Option("--damping", help="K_v of that setting (default: zeta = 0.7 "
                                 "with K_x, if stable).", show_default=False)
    ] = None,
    rate: Annotated[
        str, typer.Option("--rate", help='Sample rate of the sampled Z-width, e.g. "1 kHz".')
    ] = "1 kHz",
    measure: Annotated[
        bool, typer.Option("--measure/--no-measure", help="Run the non-linear tests (impedance "
                           "map, coast tests) besides the linear model.")
    ] = True,
    thesis_parts: Annotated[
        bool, typer.Option("--thesis-parts", help="Draw the sheet of the set with the thesis's "
                           "parts (spool valve, no line ...) in place of its own.")
    ] = False,
    model: Annotated[
        str, typer.Option("--model", help="Where the controlled numbers come from: linear "
                          "(eqs. 4.3-4.5), compiled (the compiled system linearized "
                          "numerically) or auto (linear where it describes the set's parts).")
    ] = "auto",
    units: Annotated[
        str, typer.Option("--units", help="Units of the table, the page and its figures: si, "
                          "or thesis (lbf, ft, psi, mA/lbf, slug).")
    ] = "si",
    as_json: JsonOption = False,
) -> None:
    """One page for an actuator: stiffness, damping, force, velocity, bandwidth, backdrivability
    and Z-width, natural and controlled, and a VSA user's fields: force-deflection at presets,
    passive deflection, stored energy, peak and continuous force, air consumption, stiffness
    change time, reflected mass (Grioli et al., IJRR 2015)."""
    from phact.analysis.datasheet import check_units
    from phact.analysis.datasheet import datasheet as compute
    from phact.parameters import load_parameter_set, load_payload

    with user_errors():
        check_outputs(("--out", out))
        actuator = load_parameter_set(parameters)
        payload = load_payload(parameters)
        if thesis_parts:
            actuator = actuator.with_thesis_parts()
        with options_named({"force_gain": ("--force-gain", force_gain),
                            "stiffness": ("--stiffness", stiffness),
                            "damping": ("--damping", damping), "rate": ("--rate", rate),
                            "controller": ("--controller", controller),
                            "model": ("--model", model), "units": ("--units", units)}):
            check_units(units)
            sheet = compute(
                actuator, payload, controller=controller,
                force_gain=optional_quantity(force_gain, "[current]/[force]", "--force-gain"),
                stiffness=optional_quantity(stiffness, "[force]/[length]", "--stiffness"),
                damping=optional_quantity(damping, "[force]*[time]/[length]", "--damping"),
                rate=optional_quantity(rate, "1/[time]", "--rate"), measure=measure,
                model=model,
            )
        if out is not None:
            from phact.report.datasheet_page import write_datasheet

            write_datasheet(sheet, out, units)
    if as_json:
        document = sheet.as_json()
        document["page"] = None if out is None else str(out)
        print_json(document)
        return
    stdout_console().print(_table(sheet, units))
    if out is not None:
        stderr_console().print(f"Page: {out}")
