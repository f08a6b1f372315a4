"""The ``phact`` command line: reproduce the thesis, simulate a scenario, show parameters."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table
from rich.text import Text

from phact.errors import PhactError

if TYPE_CHECKING:
    from phact.experiments.base import Reproduction
    from phact.report import ReportFiles, Section
    from phact.reproduce import Entry
    from phact.result import SimulationResult

app = typer.Typer(
    name="phact",
    help="Model and simulate the pneumatic/hydraulic hybrid actuator of the 1983 MIT thesis.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_USER_ERROR = 2
"""Exit status for bad input (any PhactError): the message is printed, never a traceback."""


def _out() -> Console:
    # Built per call so that test runners that swap sys.stdout see the output.
    return Console(highlight=False)


def _err() -> Console:
    return Console(stderr=True, highlight=False)


def fail(message: str) -> typer.Exit:
    """Print ``message`` in red on stderr and return the Exit(2) to raise."""
    # Text, not markup: messages quote TOML tables like [parameters], which rich would eat.
    _err().print(Text(f"error: {message}", style="bold red"))
    return typer.Exit(EXIT_USER_ERROR)


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn PhactError and unreadable or unwritable files into a red message and exit 2."""
    try:
        yield
    except PhactError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        raise fail(f"{where}{exc.strerror or exc}") from None


def _fmt(value: float | None, digits: int = 4) -> str:
    """``value`` to ``digits`` figures; a number that does not exist (None, NaN) is a dash."""
    if value is None or math.isnan(value):
        return "—"
    return f"{value:.{digits}g}"


# ----- reproduce ------------------------------------------------------------------------------


def _run_with_progress(
    console: Console, entries: Sequence[Entry], out: Path, jobs: int | None = None
) -> tuple[list[Section], ReportFiles]:
    """Run the entries under a rich progress bar, one task per reproduction."""
    from phact.reproduce import default_jobs
    from phact.reproduce import reproduce as run_all

    columns = (
        SpinnerColumn(), TextColumn("{task.description:<10}"), BarColumn(),
        TextColumn("{task.fields[status]}"), TimeElapsedColumn(),
    )
    with Progress(*columns, console=console) as progress:
        tasks = {
            e.key: progress.add_task(e.key, total=1, start=False, status="waiting")
            for e in entries
        }

        def started(entry: Entry) -> None:
            progress.start_task(tasks[entry.key])
            progress.update(tasks[entry.key], status="running")

        def done(entry: Entry, section: Section) -> None:
            count = len(section.reproduction.metrics)
            progress.update(tasks[entry.key], completed=1, status=f"{count} metrics")

        return run_all(
            out, entries, on_start=started, on_done=done,
            jobs=default_jobs() if jobs is None else jobs,
        )


def summary_table(reproductions: Sequence[Reproduction]) -> Table:
    """The rich table of every metric: name, thesis, ours, unit, difference (flagged red)."""
    from phact.report.metrics import format_percent, metric_row, pretty_unit

    table = Table(title="phact reproduce: ours against the thesis")
    table.add_column("metric", overflow="fold")
    for column, justify in (("thesis", "right"), ("ours", "right"), ("unit", "left"),
                            ("diff %", "right")):
        table.add_column(column, justify=justify, no_wrap=True)
    for rep in reproductions:
        for metric in rep.metrics:
            row = metric_row(metric)
            style = ("yellow" if row.erratum else "bold red") if row.flagged else None
            table.add_row(
                metric.name, _fmt(metric.thesis), _fmt(metric.ours), pretty_unit(metric.unit),
                format_percent(row.relative_difference), style=style,
            )
    return table


@app.command()
def reproduce(
    out: Annotated[Path, typer.Option("--out", "-o", help="Report folder.")] = Path(
        "phact-report"
    ),
    only: Annotated[
        list[str] | None,
        typer.Option("--only", help="Run only this reproduction (repeatable), e.g. fig3_12."),
    ] = None,
    jobs: Annotated[
        int | None,
        typer.Option(
            "--jobs", "-j", min=1,
            help="Worker processes (default: one per core); the numbers do not depend on it.",
        ),
    ] = None,
) -> None:
    """Reproduce the thesis's tables and figures: write index.html, PNGs and metrics.json."""
    from phact.reproduce import select

    try:
        entries = select(only)
    except KeyError as exc:
        raise fail(exc.args[0]) from None
    console = _out()
    start = time.perf_counter()
    with user_errors():
        sections, files = _run_with_progress(console, entries, out, jobs)
    console.print(summary_table([s.reproduction for s in sections]))
    console.print(
        "Yellow: known thesis misprint (see thesis-errata.html); red: unexplained, over 10 %."
    )
    console.print(f"Done in {time.perf_counter() - start:.0f} s. Report: {files.index}")


# ----- simulate -------------------------------------------------------------------------------


def _step_text(result: SimulationResult) -> str:
    step = getattr(result.solver, "step", None)
    name = type(result.solver).__name__ if result.solver is not None else "solver"
    return f"{step * 1e3:.4g} ms ({name})" if step else f"adaptive ({name})"


def _final_state_rows(result: SimulationResult) -> list[tuple[str, str, str]]:
    """(quantity, SI, thesis units) of the last sample."""
    from phact.units import convert

    def last(name: str) -> float:
        return float(result[name][-1])

    rows = [("time", f"{last('time'):.4g} s", "")]
    for name, si, scale, unit_si, thesis in (
        ("position", "mm", 1e3, "m", "in"),
        ("velocity", "m/s", 1.0, "m/s", "ft/s"),
        ("pressure_left", "kPa", 1e-3, "Pa", "psia"),
        ("pressure_right", "kPa", 1e-3, "Pa", "psia"),
        ("current", "mA", 1e3, "A", "mA"),
        ("sensor_force", "N", 1.0, "N", "lbf"),
    ):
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
    table.add_section()
    table.add_row("CSV", str(csv), "")
    return table


@app.command()
def simulate(
    scenario: Annotated[Path, typer.Argument(help="Scenario TOML file.")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="CSV to write [default: SCENARIO.csv].")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Also draw position and velocity to this PNG.")
    ] = None,
    dimensionless: Annotated[
        bool,
        typer.Option(
            "--dimensionless", help="Add the Table 3-I dimensionless variables as columns."
        ),
    ] = False,
) -> None:
    """Run one scenario file and write every recorded channel to CSV (SI units)."""
    from phact.analysis.linear.simulation_stability import predicted_instability
    from phact.scenario import load_scenario

    csv = out if out is not None else scenario.with_suffix(".csv")
    with user_errors():
        loaded = load_scenario(scenario)
        warning = predicted_instability(loaded.simulation)
        if warning is not None:
            _err().print(Text(f"warning: {warning}", style="yellow"))
        result = loaded.run()
        result.to_csv(csv, dimensionless=dimensionless)
        if plot is not None:
            from phact.report.figures import plot_run

            plot_run(result, plot, scenario.stem)
    _out().print(_simulation_summary(scenario, result, csv))
    if plot is not None:
        _out().print(f"Plot: {plot}")


# ----- parameters -----------------------------------------------------------------------------


WIDE_CONSOLE = 120
"""From this many columns the sources sit beside the values; below, in a table of their own."""


def _quantity(value: float, unit: str) -> str:
    from phact.report.metrics import pretty_unit

    return f"{_fmt(value)} {pretty_unit(unit) if unit else ''}".strip()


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
            same = spec.thesis_unit == spec.si_unit
            thesis = "" if same else _quantity(
                convert(value, spec.si_unit, spec.thesis_unit), spec.thesis_unit
            )
        rows.append((spec.name, spec.symbol, si, thesis, record.sources.get(spec.name, "")))
    return rows


def _field_tables(title: str, rows, wide: bool) -> list[Table]:
    """The values with their sources beside them (wide console) or in a second table."""
    values = Table(title=title)
    values.add_column("field", overflow="fold")
    for column in ("symbol", "SI", "thesis units"):
        values.add_column(column, no_wrap=True)
    if wide:
        values.add_column("source", ratio=1, min_width=24)
    for row in rows:
        values.add_row(*(row if wide else row[:4]))
    if wide:
        return [values]
    sources = Table(title=f"{title}: sources")
    sources.add_column("field", overflow="fold")
    sources.add_column("source", ratio=1)
    for row in rows:
        sources.add_row(row[0], row[4])
    return [values, sources]


def _rows_table(title: str, rows) -> Table:
    table = Table(title=title)
    for column in ("name", "symbol", "SI", "thesis units"):
        table.add_column(column)
    for name, symbol, si, si_unit, thesis, thesis_unit in rows:
        # The same number twice says nothing: show the thesis column only where units differ.
        other = _quantity(thesis, thesis_unit) if thesis_unit != si_unit else ""
        table.add_row(name, symbol, _quantity(si, si_unit), other)
    return table


def _groups_table(rows, with_payload: bool) -> Table:
    payload = "with the payload" if with_payload else "no payload"
    table = Table(title=f"Dimensionless groups (Tables 3-III/3-IV), {payload}")
    for column in ("name", "symbol", "value"):
        table.add_column(column)
    for name, symbol, value, *_ in rows:
        table.add_row(name, symbol, _fmt(value))
    return table


@app.command()
def parameters(
    name_or_path: Annotated[
        str, typer.Argument(help="A shipped set (e.g. thesis1983) or a path to a .toml file.")
    ] = "thesis1983",
    export: Annotated[
        Path | None,
        typer.Option(
            "--export",
            help="Also write the set to this TOML file: a starting point for your own actuator.",
        ),
    ] = None,
) -> None:
    """Show a parameter set (SI and thesis units, sources), its reference variables and groups."""
    from phact.parameters import (
        ACTUATOR_FIELDS,
        PAYLOAD_FIELDS,
        dimensionless_parameters,
        load_parameter_set,
        load_payload,
    )
    from phact.parameters.reference import reference_variables

    with user_errors():
        params = load_parameter_set(name_or_path)
        payload = load_payload(name_or_path)
        mass, damping = (0.0, 0.0) if payload is None else (payload.mass, payload.damping)
        groups = dimensionless_parameters(params, mass, damping)
        if export is not None:
            from phact.parameters.export import write_parameter_set

            write_parameter_set(params, export, payload)
    console = _out()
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
    if export is not None:
        console.print(f"Written: {export}")


# ----- linearize, bode, rlocus, fit-frf (chapter 4) ---------------------------------------------

# Imported last: the module registers its commands on ``app`` with the helpers above.
import phact.cli_impedance  # noqa: E402
import phact.cli_linear  # noqa: E402, F401
