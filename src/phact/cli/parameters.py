"""The ``phact parameters`` command: a parameter set in SI and thesis units, with its sources."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from phact.cli.common import app, check_outputs, fmt, stdout_console, unit_text, user_errors

# phact.parameters.THESIS_SET written out: importing phact.parameters for a default would cost
# every command, `phact --help` too, the parameter stack's start (pint, numba);
# tests/system/test_cli_imports.py checks that the two agree.
THESIS_SET = "thesis1983"

__all__ = ["parameters"]

WIDE_CONSOLE = 120
"""From this many columns the sources sit beside the values; below, in a table of their own."""

_THESIS_VIEW = {"lbf/ft**2": "psi"}
"""Units the thesis-unit column shows otherwise: pressures in psi, as the thesis's text gives
them (125 psia), not in the lbf/ft^2 its foot columns print (1.8e4)."""


def _thesis_view(unit: str) -> str:
    return _THESIS_VIEW.get(unit, unit)


def _quantity(value: float, unit: str) -> str:
    return f"{fmt(value)} {unit_text(unit) if unit else ''}".strip()


def _field_rows(specs, record) -> list[tuple[str, str, str, str, str]]:
    """(field, symbol, SI, thesis units, source) for each spec of a parameter record."""
    from phact.units import convert

    rows = []
    for spec in specs:
        value = getattr(record, spec.name)
        if spec.dimension is None:
            si, thesis = str(value).lower(), ""
        else:
            si = _quantity(value, spec.si_unit)
            shown = _thesis_view(spec.thesis_unit)
            same = shown == spec.si_unit
            thesis = "" if same else _quantity(convert(value, spec.si_unit, shown), shown)
        rows.append((spec.name, spec.symbol, si, thesis, record.sources.get(spec.name, "")))
    return rows


def _field_tables(title: str, rows, wide: bool) -> list[Table]:
    """The values with their sources beside them (wide console) or in a second table."""
    values = Table(title=title)
    # A field name is an identifier: never broken (the numbers wrap at their spaces instead).
    values.add_column("field", no_wrap=True)
    values.add_column("symbol", no_wrap=True)
    # Room for the longest unit whole (ft·lbf/(slug·degR)): a number wraps above its unit.
    values.add_column("SI", overflow="fold", max_width=14)
    values.add_column("thesis units", overflow="fold", min_width=18)
    if wide:
        values.add_column("source", ratio=1, min_width=24)
    for row in rows:
        values.add_row(*(row if wide else row[:4]))
    if wide:
        return [values]
    sources = Table(title=f"{title}: sources")
    sources.add_column("field", no_wrap=True)
    sources.add_column("source", ratio=1)
    for row in rows:
        sources.add_row(row[0], row[4])
    return [values, sources]


def _rows_table(title: str, rows) -> Table:
    from phact.units import convert

    table = Table(title=title)
    table.add_column("name", no_wrap=True)
    for column in ("symbol", "SI", "thesis units"):
        table.add_column(column)
    for name, symbol, si, si_unit, thesis, thesis_unit in rows:
        # The same number twice says nothing: show the thesis column only where units differ.
        shown = _thesis_view(thesis_unit)
        if shown != thesis_unit:
            thesis = convert(si, si_unit, shown)
        other = _quantity(thesis, shown) if thesis_unit != si_unit else ""
        table.add_row(name, symbol, _quantity(si, si_unit), other)
    return table


def _groups_table(rows, with_payload: bool) -> Table:
    payload = "with the payload" if with_payload else "no payload"
    table = Table(title=f"Dimensionless groups (Tables 3-III/3-IV), {payload}")
    for column in ("name", "symbol", "value"):
        table.add_column(column)
    for name, symbol, value, *_ in rows:
        table.add_row(name, symbol, fmt(value))
    return table


@app.command()
def parameters(
    name_or_path: Annotated[
        str, typer.Argument(help="A shipped set (e.g. thesis1983) or a path to a .toml file.")
    ] = THESIS_SET,
    export: Annotated[
        Path | None,
        typer.Option(
            "--export",
            help="Write the set to this TOML file instead of showing it, named after the "
            "file: a starting point for your own actuator.",
        ),
    ] = None,
) -> None:
    """Show a parameter set (SI and thesis units, sources), its reference variables and
    groups; with --export, write it to a file named after it (and print only where)."""
    from phact.parameters import (
        ACTUATOR_FIELDS,
        PAYLOAD_FIELDS,
        dimensionless_parameters,
        load_parameter_set,
        load_payload,
    )
    from phact.parameters.reference import reference_variables

    with user_errors():
        check_outputs(("--export", export))
        params = load_parameter_set(name_or_path)
        payload = load_payload(name_or_path)
        mass, damping = (0.0, 0.0) if payload is None else (payload.mass, payload.damping)
        groups = dimensionless_parameters(params, mass, damping)
        if export is not None:
            from phact.parameters.export import write_parameter_set

            write_parameter_set(params, export, payload)
    console = stdout_console()
    if export is not None:
        # Quiet: the tables are `phact parameters FILE`'s; an export says what it wrote.
        console.print(f"Written: {export} (parameter set {export.stem!r}, from {params.name})",
                      soft_wrap=True)
        return
    wide = console.width >= WIDE_CONSOLE
    tables = _field_tables(
        f"Parameter set {params.name}", _field_rows(ACTUATOR_FIELDS, params), wide
    )
    if payload is not None:
        tables += _field_tables("Payload", _field_rows(PAYLOAD_FIELDS, payload), wide)
    for table in tables:
        console.print(table)
    reference = reference_variables(params).as_rows()
    console.print(_rows_table("Reference variables (Table 3-II)", reference))
    console.print(_groups_table(groups.as_rows(), payload is not None))
