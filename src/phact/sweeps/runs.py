"""Running a sweep: its runs built, packed and summarized as one batch, one row each.

The runs are built one after the other (``phact.sweeps.build``) and kept only as the arrays
the compiled batch reads (``phact.simulation.PackedRuns``), so that 100,000 runs take some tens
of MB; ``summarize_batch`` then runs them in chunks on an executor (this process, or a Dask
cluster's workers) at one step, the smallest default step of the runs (or the scenario's
``step``), and keeps only each run's figures of merit. A run the scenario refuses (a mass
drawn negative) is not simulated: its row says why.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from phact.engine import RK4, Executor, Summary
from phact.engine.limits import check_memory
from phact.errors import ScenarioError
from phact.scenario import Scenario, load_scenario, parse_scenario, read_scenario_document
from phact.simulation import CHUNK, PackedRuns, Simulation, summarize_batch
from phact.system import SystemKernels
from phact.validation import whole_number

from .build import RunBuilder
from .checkpoint import Checkpoint, fingerprint
from .output import INVALID
from .plan import SweepPlan, plan_sweep

if TYPE_CHECKING:
    from phact.result import SummaryTable

__all__ = ["BUILD_REPORT_EVERY", "Progress", "sweep", "sweep_plan"]

Progress = Callable[[str, int, int], None]
"""progress(stage, done, total): ``stage`` is "build" (runs built) or "run" (runs done)."""

BUILD_REPORT_EVERY = 1024
"""Runs built between two progress reports of the build."""


def _base(scenario: str | Path | Mapping[str, Any]) -> tuple[dict[str, Any], Path | None,
                                                            Scenario]:
    """(document, the folder its parameter paths are read from, its own run)."""
    if isinstance(scenario, Mapping):
        document = dict(scenario)
        return document, None, parse_scenario(document)
    if not isinstance(scenario, str | Path):
        raise ScenarioError("scenario", scenario, "must be a scenario file or its document")
    base = load_scenario(scenario)
    return read_scenario_document(scenario), Path(scenario).expanduser().resolve().parent, base


def sweep_plan(
    scenario: str | Path | Mapping[str, Any],
    vary: Mapping[str, str] | Sequence[str],
    n: int | None = None,
    seed: int = 0,
) -> tuple[SweepPlan, RunBuilder]:
    """The plan of a sweep and the builder of its runs, checked before anything runs."""
    document, base_dir, base = _base(scenario)
    plan = plan_sweep(document, vary, n, seed)
    # Sized before any value is made: the runs' values, packed arrays, figures and table.
    each = PackedRuns.summarized_bytes(base.simulation) + 8 * 2 * len(plan.targets)
    check_memory(f"this sweep's {plan.runs:,} runs", plan.runs, each,
                 "Make fewer runs (a smaller -n, fewer grid points; or split the sweep with a "
                 "--seed per part)")
    return plan, RunBuilder(document, base_dir, plan.targets, base)


def _built(builder: RunBuilder, values: np.ndarray, problems: dict[int, str],
           progress: Progress | None) -> Iterator[Simulation]:
    total = values.shape[0]
    for index, row in enumerate(values):
        run = builder.build(row)
        if isinstance(run, str):
            problems[index] = INVALID + run
        else:
            yield run
        if progress is not None and ((index + 1) % BUILD_REPORT_EVERY == 0 or index + 1 == total):
            progress("build", index + 1, total)


def _table(plan: SweepPlan, values: np.ndarray, problems: dict[int, str],
           table: SummaryTable) -> pd.DataFrame:
    """One row per run: the swept values (SI), then every figure, then the status."""
    total = values.shape[0]
    ran = np.ones(total, dtype=bool)
    ran[list(problems)] = False
    columns: dict[str, Any] = {t.column: values[:, i] for i, t in enumerate(plan.targets)}
    figures = table.to_dataframe()
    for name in figures.columns:
        if name == "status":
            continue
        column = figures[name].to_numpy()
        empty = {"b": False, "i": 0}.get(column.dtype.kind, np.nan)
        full = np.full(total, empty, dtype=column.dtype)
        full[ran] = column
        columns[name] = full
    statuses = np.empty(total, dtype=object)
    statuses[ran] = table.statuses
    for index, problem in problems.items():
        statuses[index] = problem
    columns["status"] = statuses
    return pd.DataFrame(columns)


def sweep(
    scenario: str | Path | Mapping[str, Any],
    vary: Mapping[str, str] | Sequence[str],
    n: int | None = None,
    seed: int = 0,
    *,
    executor: Executor | None = None,
    chunk: int = CHUNK,
    summary: Summary | None = None,
    progress: Progress | None = None,
    checkpoint: str | Path | None = None,
    resume: bool = False,
) -> pd.DataFrame:
    """Run a scenario many times with some of its values varied; one row of figures per run.

    Grids combine as a product; ``n`` random draws (seeded with ``seed``) run at every grid
    point. The runs go in chunks of ``chunk`` to ``executor``; the table does not depend on
    either.

    Parameters
    ----------
    scenario : str, Path or mapping
        A scenario file, or its parsed document.
    vary : mapping of str to str, or sequence of str
        Each swept NAME (a parameter of the set such as ``supply_pressure``, or a dotted key
        such as ``load.mass``, ``control.gain``, ``initial.pressure_left``) to its SPEC:
        ``uniform(a, b)``, ``normal(mean, sd)``, ``grid(a, b, n)`` or ``values(a, b, ...)``,
        with units (``"uniform(90 psi, 110 psi)"``); ``"NAME=SPEC"`` strings do as well.
    n : int, optional
        Random draws at every grid point, >= 1: given with ``uniform()`` or ``normal()``,
        left out (None) for grids and values only.
    seed : int, optional
        Seeds the draws, >= 0 (default 0).
    executor : Executor, optional
        Where the chunks run (default: this process).
    chunk : int, optional
        Runs per chunk (default ``CHUNK``).
    summary : Summary, optional
        The figures of merit each run keeps (default :class:`~phact.engine.Summary`'s).
    progress : callable, optional
        Called with (done, total) as chunks complete.
    checkpoint : str or Path, optional
        A folder (``phact.sweeps.checkpoint``; ``phact sweep`` keeps one beside its table) that
        keeps each finished chunk's rows as the sweep goes, so that one interrupted (Ctrl-C)
        and started again with ``resume=True`` runs only the rest; the caller clears it when
        done.
    resume : bool, optional
        Take the rows ``checkpoint`` holds and run only the rest (default False).

    Returns
    -------
    pandas.DataFrame
        The swept values in SI (``supply_pressure_pa``, ``control_gain_a_per_m``), then the
        figures of merit of ``summary`` (``final_position_m``, ``peak_abs_position_m``,
        ``peak_sensor_force_n``, ``settling_time_s`` (NaN if it never settles) ...), then
        ``status``: "ok", "end stop", how the run failed, or "invalid: ..." with the
        scenario's own message for values it refuses. The same as one uninterrupted sweep's.

    Raises
    ------
    ParameterError
        Field ``vary[NAME]``, ``n`` or ``seed``, for a sweep that cannot be run.
    ScenarioError
        For a scenario that cannot be read.
    """
    whole_number("chunk", chunk, 1, "must be a whole number of runs >= 1, e.g. 4096")
    plan, builder = sweep_plan(scenario, vary, n, seed)
    values = plan.values()
    problems: dict[int, str] = {}
    packed = PackedRuns.of(_built(builder, values, problems, progress), block=chunk)

    def ran(done: int, total: int) -> None:
        if progress is not None:
            progress("run", done, total)

    base = builder.base
    summary = Summary() if summary is None else summary
    # The step is fixed here from every run (not only those still to run), so that a resumed
    # sweep runs at the step of the first attempt.
    solver = (RK4() if base.solver is None else base.solver).for_run(
        packed.smallest_step() if len(packed) else 1.0, base.duration, summary.as_recording()
    )
    done, keep = None, None
    if checkpoint is not None and len(packed):
        kept = Checkpoint(checkpoint, fingerprint(packed, solver, base.duration, summary),
                          len(packed), len(SystemKernels.summary_names))
        done, keep = kept.start(resume), kept.save
    table = summarize_batch(packed, base.duration, solver, summary, executor, chunk, ran,
                            done=done, on_chunk=keep)
    return _table(plan, values, problems, table)
