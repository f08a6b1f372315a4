"""The ``phact reproduce`` command: every reproduction of the thesis, its report and a summary."""

from __future__ import annotations

import time
from collections.abc import Sequence
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich import box
from rich.console import Console, Group
from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table
from rich.text import Text

from phact.cli.common import (
    app,
    check_outputs,
    fail,
    fmt,
    interruptible,
    stdout_console,
    user_errors,
)
from phact.cli.options import WorkLimits, with_option_groups

if TYPE_CHECKING:
    from multiprocessing.pool import Pool

    from phact.experiments.base import Reproduction
    from phact.report import ReportFiles, Section
    from phact.reproduce import Entry

__all__ = ["reproduce", "status_table", "summary_lines", "summary_table"]


def _run_with_progress(
    console: Console, entries: Sequence[Entry], out: Path, jobs: int, workers: Pool | None
) -> tuple[list[Section], ReportFiles]:
    """Run the entries under a rich progress bar, one task per reproduction."""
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

        return run_all(out, entries, on_start=started, on_done=done, jobs=jobs, workers=workers)


_STATUS_STYLE = {"misprint": "yellow", "explained": "cyan", "unexplained": "bold red"}


def summary_table(reproductions: Sequence[Reproduction]) -> Table:
    """The rich table of every metric: name, thesis, ours, unit, difference, status."""
    from phact.report.metrics import format_percent, metric_row, pretty_unit

    metrics = [metric for rep in reproductions for metric in rep.metrics]
    # A terminal is narrow: the expected column only where some metric has one.
    expected = any(metric.expected is not None for metric in metrics)
    table = Table(title="phact reproduce: ours against the thesis")
    table.add_column("metric", overflow="fold")
    columns = [("thesis", "right"), ("ours", "right"), ("unit", "left"), ("diff %", "right"),
               ("status", "left")] + ([("expected", "right")] if expected else [])
    for column, justify in columns:
        table.add_column(column, justify=justify, no_wrap=True)
    for metric in metrics:
        row = metric_row(metric)
        status = row.status if row.status != "no thesis number" else ""
        if row.status == "misprint" and row.erratum is not None:
            status = f"misprint {row.erratum}"
        cells = [metric.name, fmt(metric.thesis), fmt(metric.ours), pretty_unit(metric.unit),
                 format_percent(row.relative_difference), status]
        table.add_row(*cells, *([fmt(metric.expected)] if expected else []),
                      style=_STATUS_STYLE.get(row.status))
    return table


WIDE_CONSOLE = 120
"""From this many columns every metric is a row of one table; below, two lines each, so that
no metric name (the key a user looks up in metrics.json) is ever broken."""


def summary_lines(reproductions: Sequence[Reproduction]) -> Group:
    """Every metric in two lines for a narrow terminal: its name, then thesis, ours with the
    unit, the difference, the status and (where there is one) phact's expected number."""
    from phact.report.metrics import format_percent, metric_row, pretty_unit

    lines = [Text("phact reproduce: ours against the thesis", style="bold")]
    for rep in reproductions:
        for metric in rep.metrics:
            row = metric_row(metric)
            style = _STATUS_STYLE.get(row.status)
            status = row.status
            if row.status == "misprint" and row.erratum is not None:
                status = f"misprint {row.erratum}"
            unit = pretty_unit(metric.unit)
            unit = "" if unit in ("", "–") else f" {unit}"
            parts = [f"thesis {fmt(metric.thesis)}", f"ours {fmt(metric.ours)}{unit}"]
            if metric.thesis is not None:
                parts.append(f"diff {format_percent(row.relative_difference)} %")
            if metric.expected is not None:
                parts.append(f"expected {fmt(metric.expected)}")
            parts.append(status)
            lines.append(Text(metric.name, style=style or "bold"))
            lines.append(Text("    " + ", ".join(parts), style=style))
    return Group(*lines)


def status_table(reproductions: Sequence[Reproduction]) -> Table:
    """The rich table of the statuses counted per chapter, a block of rows per parameter set
    (the HTML report puts the sets side by side; a terminal is too narrow for that)."""
    from phact.report.status import STATUSES, status_counts

    counts = status_counts(m for rep in reproductions for m in rep.metrics)
    # No vertical rules: eight columns fit an 80-column terminal.
    table = Table(title="Status of every number, per chapter and parameter set",
                  box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False,
                  collapse_padding=True)
    # A long set name ("thesis1983 with delta_h = 0.76 (printed)") wraps at its spaces.
    table.add_column("parameter set", max_width=18, overflow="fold")
    table.add_column("chapter")
    for status in (*STATUSES, "all"):
        header = status.replace("no thesis number", "no\nthesis\nno.")
        # a header wraps at its spaces, never inside a word
        table.add_column(header, justify="right",
                         min_width=max(len(word) for word in header.split()))
    for parameter_set in counts.parameter_sets:
        label = parameter_set  # on the set's first row only
        for chapter in (*counts.chapters, None):
            numbers = [counts.count(parameter_set, chapter, st) for st in STATUSES]
            if chapter is not None and not any(numbers):
                continue
            table.add_row(label, "all" if chapter is None else chapter,
                          *(str(n) for n in (*numbers, sum(numbers))),
                          style="bold" if chapter is None else None,
                          end_section=chapter is None)
            label = ""
    return table


@app.command()
@with_option_groups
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
    *,
    limits: WorkLimits,
) -> None:
    """Reproduce the thesis's tables and figures: write index.html, PNGs and metrics.json.

    Every run, in this process and in its workers, is held to the work limits (10^8 steps,
    1 GB of samples); Ctrl-C keeps the figures written whole so far."""
    from phact.engine.limits import limits_environment
    from phact.workers import default_jobs, start_workers

    start = time.perf_counter()
    jobs = default_jobs() if jobs is None else jobs
    # The whole report is worth its workers: start them first, so that they import phact
    # while this process does; they are given the limits checked here.
    early = jobs > 1 and not only
    with user_errors():
        check_outputs(("--out", out), folders=True)
    with user_errors(), limits.applied(), (
        start_workers(jobs - 1, "phact.reproduce", limits_environment()) if early
        else nullcontext()
    ) as workers:
        from phact.reproduce import select

        try:
            entries = select(only)
        except KeyError as exc:
            raise fail(exc.args[0]) from None
        console = stdout_console()

        def kept() -> str:
            figures = sorted(p.name for p in out.glob("*.png")) if out.is_dir() else []
            return (f"{len(figures)} whole figures kept in {out}; index.html and metrics.json "
                    "are written only when every reproduction has run")

        with interruptible(kept), user_errors():
            sections, files = _run_with_progress(console, entries, out, jobs, workers)
    reproductions = [s.reproduction for s in sections]
    wide = console.width >= WIDE_CONSOLE
    console.print(summary_table(reproductions) if wide else summary_lines(reproductions))
    console.print(
        "Agrees: within 10 % of the thesis; yellow: a known misprint of the thesis (errata item, "
        "see thesis-errata.html); cyan: a departure explained in the doc the metric links; "
        "red: unexplained. 'expected' is phact's own commanded or derived number, not the "
        "thesis's."
    )
    console.print(status_table(reproductions))
    console.print(f"Done in {time.perf_counter() - start:.0f} s. Report: {files.index}")
    if files.one_file is not None:
        console.print(f"The same report as one file to share: {files.one_file}")
