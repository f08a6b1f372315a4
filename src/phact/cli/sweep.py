"""The ``phact sweep`` command: one scenario run many times with values varied, one row each."""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.table import Table

from phact.cli.common import (
    app,
    fmt,
    interruptible,
    stderr_console,
    stdout_console,
    user_errors,
    warn,
)
from phact.cli.options import ScenarioArgument, WorkLimits, cluster_option, with_option_groups
from phact.errors import ParameterError, ScenarioError

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["sweep_command"]

_OPTIONS = {"vary": "--vary", "n": "-n", "seed": "--seed", "chunk": "--chunk",
            "cluster": "--cluster", "out": "--out"}
_VARY_FIELD = re.compile(r"^vary\[(?P<name>.*)\]$")

VARY_HELP = (
    "NAME=SPEC, repeatable. NAME: a parameter of the set (supply_pressure) or a scenario key "
    "(load.mass, control.gain, control.kx, control.command.amplitude, initial.pressure_left). "
    "SPEC, with units: uniform(a, b), normal(mean, sd), grid(a, b, n) or values(a, b, ...), "
    'e.g. --vary "supply_pressure=uniform(90 psi, 110 psi)".'
)
DRAWS_HELP = (
    "Random draws of the uniform() and normal() variations (required with them). Grids and "
    "values() combine as a product; with both, the same N draws run at every grid point: N x "
    "(grid points) runs, those of one grid point together."
)


@contextmanager
def _as_options() -> Iterator[None]:
    """Re-raise the library's ParameterError about a sweep argument under its option."""
    try:
        yield
    except ScenarioError:
        raise
    except ParameterError as exc:
        named = _VARY_FIELD.match(exc.field)
        option = f"--vary {named['name']}" if named else _OPTIONS.get(exc.field)
        if option is None:
            raise
        raise ParameterError(option, exc.value, exc.allowed) from exc


def _status_table(frame: pd.DataFrame, title: str) -> Table:
    from phact.sweeps.output import status_counts

    table = Table(title=title)
    table.add_column("status", overflow="fold")
    table.add_column("runs", justify="right")
    table.add_column("share", justify="right")
    for status, count in status_counts(frame).items():
        style = None if status in ("ok", "end stop") else "red"
        table.add_row(status, str(count), f"{100.0 * count / len(frame):.1f} %", style=style)
    return table


def _figure_table(frame: pd.DataFrame) -> Table:
    from phact.sweeps.output import figure_ranges

    table = Table(title="figures of merit over the completed runs (SI)")
    for column, justify in (("figure", "left"), ("runs", "right"), ("min", "right"),
                            ("median", "right"), ("max", "right")):
        table.add_column(column, justify=justify)
    for found in figure_ranges(frame):
        table.add_row(found.name, str(found.count), fmt(found.minimum), fmt(found.median),
                      fmt(found.maximum))
    return table


def _run(scenario: Path, vary: list[str], draws: int | None, seed: int, cluster: str | None,
         chunk: int, checkpoint: Path, resume: bool) -> pd.DataFrame:
    """The sweep under a progress bar on stderr (builds, then runs)."""
    from phact.simulation import cluster_executor
    from phact.sweeps import sweep, sweep_plan
    from phact.validation import whole_number

    with _as_options():
        plan, _ = sweep_plan(scenario, vary, draws, seed)  # every argument checked first
        whole_number("chunk", chunk, 1, "must be a whole number of runs >= 1, e.g. 4096")
        connected = cluster_executor(cluster) if cluster is not None else nullcontext()
    columns = (TextColumn("{task.description:<8}"), BarColumn(), MofNCompleteColumn(),
               TimeElapsedColumn(), TimeRemainingColumn())
    with connected as executor, Progress(*columns, console=stderr_console()) as bar:
        tasks = {stage: bar.add_task(stage, total=len(plan)) for stage in ("build", "run")}

        def advance(stage: str, done: int, total: int) -> None:
            bar.update(tasks[stage], completed=done, total=total)

        with _as_options():
            return sweep(scenario, vary, draws, seed, executor=executor, chunk=chunk,
                         progress=advance, checkpoint=checkpoint, resume=resume)


SweepCluster = cluster_option("Run", scheduler=" (a running scheduler)")


@app.command("sweep")
@with_option_groups
def sweep_command(
    scenario: ScenarioArgument,
    vary: Annotated[list[str], typer.Option("--vary", help=VARY_HELP)],
    out: Annotated[Path, typer.Option("--out", "-o", help="Table to write: .csv or .parquet.")],
    draws: Annotated[int | None, typer.Option("-n", help=DRAWS_HELP)] = None,
    seed: Annotated[
        int, typer.Option("--seed", help="Seed of the random draws (numpy Generator).")
    ] = 0,
    cluster: SweepCluster = None,
    chunk: Annotated[
        int, typer.Option("--chunk", help="Runs per chunk handed to a worker.")
    ] = 4096,
    resume: Annotated[
        bool, typer.Option("--resume", help="Continue an interrupted sweep of the same "
                           "arguments from its checkpoint (OUT.resume) instead of afresh.")
    ] = False,
    *,
    limits: WorkLimits,
) -> None:
    """Run a scenario many times with values varied (grids, random draws); write one row of
    figures of merit per run (the varied values in SI, peaks, settling time, status).

    Finished chunks are kept in OUT.resume as the sweep goes: after Ctrl-C, the same command
    with --resume runs only the rest. The table is written whole or not at all."""
    from phact.sweeps.checkpoint import Checkpoint, checkpoint_folder
    from phact.sweeps.output import check_destination, write_table

    start = time.perf_counter()
    folder = checkpoint_folder(out)
    if resume and not folder.exists():
        warn(f"no checkpoint at {folder}: the sweep starts from the beginning")

    def kept() -> str:
        done = Checkpoint(folder, "", 0).done_count() if folder.exists() else 0
        return (f"{out} not written; {done} finished runs kept in {folder}. Run the same "
                "command with --resume to continue.")

    with interruptible(kept), user_errors(), limits.applied():
        with _as_options():
            check_destination(out)
            Checkpoint(folder, "", 0).check()  # before the work: afresh, it is deleted
        frame = _run(scenario, vary, draws, seed, cluster, chunk, folder, resume)
        write_table(frame, out)
    Checkpoint(folder, "", 0).clear()
    elapsed = time.perf_counter() - start
    console = stdout_console()
    console.print(_status_table(frame, f"phact sweep {scenario.name}: {len(frame)} runs"))
    console.print(_figure_table(frame))
    where = f" on {cluster}" if cluster else ""
    console.print(f"Done in {elapsed:.1f} s{where} ({len(frame) / elapsed:.0f} runs/s): "
                  f"{len(frame)} rows, {len(frame.columns)} columns.")
    # The path last and alone: a long one folds at 80 columns and nothing reads on after it.
    console.print(f"Written: {out}")
