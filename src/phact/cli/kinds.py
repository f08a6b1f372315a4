"""The ``phact kinds`` command: the registered component kinds of each scenario table."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.table import Table

from phact.cli.common import app, stdout_console

__all__ = ["kinds"]


def _slot_table(slot) -> Table:
    """One row per scenario key of each kind of ``slot``: how it is written, default, meaning."""
    from phact.components import component_class, key_cells
    from phact.components import public_kinds as kinds_of

    table = Table(title=f"[{slot.name}]: {slot.description}", title_justify="left")
    for column in ("kind", "key", "written as", "default", "meaning"):
        table.add_column(column, overflow="fold")
    for kind in kinds_of(slot.name):
        cls = component_class(slot.name, kind)
        keys = cls.scenario_keys()
        if not keys:
            table.add_row(kind, "", "no keys besides kind", "", "")
        for index, key in enumerate(keys):
            name, written, default, meaning = key_cells(key)
            table.add_row(kind if index == 0 else "", name, written.replace("`", ""), default,
                          meaning)
        table.add_section()
    return table


@app.command()
def kinds(
    markdown: Annotated[
        bool, typer.Option("--markdown", help="Print it as markdown instead, for the docs.")
    ] = False,
) -> None:
    """The component kinds of \\[load], \\[control] and \\[signal]: keys, units and defaults."""
    import phact.system  # noqa: F401  (registers the built-in components)
    from phact.components import kinds_table, slots

    if markdown:
        typer.echo(kinds_table())
        return
    console = stdout_console()
    for slot in slots():
        console.print(_slot_table(slot))
