"""The ``phact kinds`` command: the registered component kinds of each scenario table."""

from __future__ import annotations

from typing import Annotated

import typer
from rich.table import Table

from phact.cli.common import app, stdout_console, user_errors

__all__ = ["kinds"]


def _slot_table(slot) -> Table:
    """Each kind of ``slot`` as a heading row, then one row per scenario key: how it is
    written, its default, its meaning. Narrow enough for an 80-column terminal: the keys
    (identifiers a user types) are never broken; the prose columns wrap at spaces."""
    from rich import box

    from phact.components import component_class, key_cells, origin
    from phact.components import public_kinds as kinds_of

    table = Table(title=f"[{slot.name}]: {slot.description}", title_justify="left",
                  box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False, expand=True)
    table.add_column("kind / key", no_wrap=True)
    table.add_column("written as", ratio=2)
    table.add_column("default")
    # expand: the ratios share 80 columns; an identifier longer than the meaning column
    # (`measured_pressure_left`,) folds rather than being cut with an ellipsis
    table.add_column("meaning", ratio=3, min_width=22, overflow="fold")
    for kind in kinds_of(slot.name):
        cls = component_class(slot.name, kind)
        keys = cls.scenario_keys()
        source = origin(cls)
        table.add_row(kind, "" if keys else "no keys besides kind", "",
                      "" if source == "phact" else f"from {source}", style="bold")
        for key in keys:
            name, written, default, meaning = key_cells(key)
            table.add_row(f"  {name}", written.replace("`", ""), default, meaning)
        table.add_section()
    return table


@app.command()
def kinds(
    markdown: Annotated[
        bool, typer.Option("--markdown", help="Print it as markdown instead, for the docs.")
    ] = False,
    plugin: Annotated[
        list[str] | None,
        typer.Option("--plugin", help="A module or .py file of components to load first, as "
                     "a scenario's plugins = [...] names it (repeat for more)."),
    ] = None,
) -> None:
    """The component kinds of [load], [control] and [signal]: keys, units and defaults.

    Kinds from plugins (installed packages' phact.components entry points, and those
    --plugin names) say where they came from."""
    import phact.system  # noqa: F401  (registers the built-in components)
    from phact.components import kinds_table, slots
    from phact.plugins import load_plugin

    with user_errors():
        for entry in plugin or []:
            load_plugin(entry, field="--plugin")
        slots()  # the installed plugins, reported as errors here rather than mid-table

    if markdown:
        typer.echo(kinds_table())
        return
    console = stdout_console()
    for slot in slots():
        console.print(_slot_table(slot))
