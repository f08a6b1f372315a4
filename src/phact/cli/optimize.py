"""The ``phact optimize`` command: the design that meets a datasheet specification.

The search, its figures and what it writes are :mod:`phact.optimization`'s
(docs/optimize.md); the Pareto front's plot is :mod:`phact.report.pareto`'s.
"""

from __future__ import annotations

import time
from contextlib import nullcontext
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    fmt,
    interruptible,
    print_json,
    stderr_console,
    stdout_console,
    unit_text,
    user_errors,
)
from phact.cli.options import JsonOption, WorkLimits, cluster_option, with_option_groups

__all__ = ["optimize_command"]

FREE_HELP = ('A NAME to vary and its range, NAME=LOW..HIGH with units, e.g. '
             '"supply_pressure=50 psi..150 psi"; NAME a parameter field, a part key '
             '(valve.underlap), payload.mass, or a gain: control.force_gain, '
             'control.stiffness, control.damping. Repeat for more.')


def _values_table(found) -> Table:
    table = Table(title=f"phact optimize {found.source.text}", caption=found.message)
    table.add_column("freed", overflow="fold", max_width=34)
    table.add_column("value (SI)", no_wrap=True, justify="right")
    table.add_column("range", overflow="fold", max_width=26)
    for r in found.problem.ranges:
        table.add_row(r.name, f"{fmt(found.values[r.name], 7)} {unit_text(r.unit)}",
                      r.text.partition("=")[2])
    return table


def _figures_table(found) -> Table:
    document = found.as_json()
    units = document["figure_units"]
    table = Table(title="figures reached" + ("" if found.feasible else
                                             " (no design keeps every bound)"))
    table.add_column("figure", overflow="fold", max_width=34)
    table.add_column("reached (SI)", no_wrap=True, justify="right")
    table.add_column("asked", overflow="fold", max_width=26)
    asked = {g.figure: (f"= {fmt(g.value, 6)} {unit_text(g.unit)}" if g.kind == "target"
                        else g.kind) for g in found.problem.goals}
    for bound, kept in zip(found.problem.bounds, document["constraints"], strict=True):
        text = f"{'<=' if bound.upper else '>='} {fmt(bound.value, 6)} {unit_text(bound.unit)}"
        asked[bound.figure] = (asked.get(bound.figure, "") + " " + text
                               + ("" if kept["kept"] else " (broken)")).strip()
    for name, value in found.figures.items():
        table.add_row(name, "none" if value is None else
                      f"{fmt(value, 7)} {unit_text(units.get(name, ''))}", asked.get(name, ""))
    return table


OptimizeCluster = cluster_option("Read the batches")


@app.command("optimize")
@with_option_groups
def optimize_command(
    source: Annotated[str, typer.Argument(help="A parameter set (thesis1983, or a .toml "
                                          "file) or a scenario .toml file.")],
    free: Annotated[list[str], typer.Option("--free", help=FREE_HELP)],
    target: Annotated[list[str] | None, typer.Option(
        "--target", help='A figure to reach, FIGURE=VALUE with its unit, e.g. '
        '"natural_stiffness_centred=500 lbf/ft". Repeat for more.')] = None,
    minimize: Annotated[list[str] | None, typer.Option(
        "--minimize", help="A figure to make least (with --maximize or a second --minimize: "
        "a Pareto front).")] = None,
    maximize: Annotated[list[str] | None, typer.Option(
        "--maximize", help="A figure to make greatest.")] = None,
    constraint: Annotated[list[str] | None, typer.Option(
        "--constraint", help='A bound to keep, "FIGURE<=VALUE" or "FIGURE>=VALUE" with its '
        'unit, e.g. "air_consumption_at_rest<=1 g/s". Repeat for more.')] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the differential evolution.")] = 0,
    population: Annotated[int, typer.Option(
        "--population", help="Designs per freed NAME in each generation.")] = 10,
    generations: Annotated[int, typer.Option(
        "--generations", help="Generations of the evolution at most.")] = 30,
    cluster: OptimizeCluster = None,
    out: Annotated[Path | None, typer.Option(
        "--out", help="Write the optimized set (or scenario, from a scenario) to this .toml "
        "file, its sources naming the optimization.")] = None,
    plot: Annotated[Path, typer.Option(
        "--plot", help="Where a Pareto front's plot is written (.png), with two figures.")
    ] = Path("pareto.png"),
    as_json: JsonOption = False,
    *,
    limits: WorkLimits,
) -> None:
    """Find the parameters, parts or gains that meet a specification of datasheet figures:
    seeded differential evolution, then a local polish (SciPy); two figures give a Pareto
    front and its plot."""
    from phact.optimization import optimize, write_optimized

    start = time.perf_counter()
    with interruptible(lambda: "nothing written"), user_errors(), \
            limits.applied():
        if out is not None and out.suffix != ".toml":
            from phact.errors import ParameterError

            raise ParameterError("--out", str(out), "must be a .toml file, e.g. "
                                 "--out optimized.toml")
        check_outputs(("--out", out))  # before the search, not after it
        if len(minimize or ()) + len(maximize or ()) == 2:  # a Pareto front: its plot too
            check_outputs(("--plot", plot))
        connected = nullcontext()
        if cluster is not None:
            from phact.simulation import cluster_executor

            connected = cluster_executor(cluster)
        with connected as executor:
            found = optimize(source, free, target=target or (), minimize=minimize or (),
                             maximize=maximize or (), constraint=constraint or (), seed=seed,
                             population=population, generations=generations,
                             executor=executor)
        written = None if out is None else write_optimized(found, out)
        drawn = None
        if found.front is not None:
            from phact.report.pareto import write_pareto

            drawn = write_pareto(found, plot)
    elapsed = time.perf_counter() - start
    if as_json:
        document = found.as_json()
        document.update({"out": None if written is None else str(written),
                         "plot": None if drawn is None else str(drawn),
                         "seconds": round(elapsed, 3)})
        print_json(document)
        return
    console = stdout_console()
    console.print(_values_table(found))
    console.print(_figures_table(found))
    where = f" on {cluster}" if cluster else ""
    console.print(f"{found.evaluations} designs read in {elapsed:.1f} s{where}, seed {seed}.")
    for label, path in (("Written", written), ("Pareto front", drawn)):
        if path is not None:
            stderr_console().print(f"{label}: {path}")
