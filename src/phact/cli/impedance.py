"""The ``phact`` commands of chapter 5's impedance: ``impedance-map`` and ``stiffness``.

``impedance-map`` sweeps the impedance controller (eq. 5.11) over a grid of gains and supplies
and measures each setting with a step-force test of the non-linear model
(:mod:`phact.analysis.testbench.impedance_map`); ``stiffness`` gives the open-loop air
stiffness of eqs. 5.2-5.3 (:mod:`phact.analysis.laws.air_spring`), and with ``--measure`` the
model's.
"""

from __future__ import annotations

import json
import math
from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    fmt,
    in_unit,
    interruptible,
    json_ready,
    optional_quantity,
    options_named,
    print_json,
    stderr_console,
    stdout_console,
    unit_text,
    user_errors,
)
from phact.cli.options import JsonOption, WorkLimits, cluster_option, with_option_groups
from phact.errors import ParameterError

# phact.parameters.THESIS_SET written out: importing phact.parameters for a default would cost
# every command, `phact --help` too, the parameter stack's start (pint, numba);
# tests/system/test_cli_imports.py checks that the two agree.
THESIS_SET = "thesis1983"

if TYPE_CHECKING:
    from phact.analysis.testbench.impedance_map import ImpedanceMap
    from phact.analysis.testbench.stiffness_test import StiffnessMeasurement
    from phact.parameters import ActuatorParameters

__all__ = ["impedance_map_command", "parse_list", "stiffness_command"]

DEFAULT_PAYLOAD = "10 lb"
"""Payload when the parameter set has no [payload] table (Section 5.5.2's 10 lb mass)."""

SetArgument = Annotated[
    str, typer.Argument(help="A shipped parameter set (e.g. thesis1983) or a .toml file.")
]


def parse_list(text: str, dimension: str, option: str) -> list[float]:
    """Comma-separated quantities as SI floats: "100,300,1000 lbf/ft" (the last item's unit
    serves every bare number) or "100 lbf/ft, 5 kN/m"; or an axis as ``phact sweep`` writes
    one: "loggrid(30 lbf/ft, 6000 lbf/ft, 100)", "grid(...)", "values(...)". ParameterError
    names ``option``."""
    from phact.units import parse_quantity

    if "(" in text:
        return _axis(text, dimension, option)

    items = [item.strip() for item in text.split(",")]
    if not text.strip() or any(item == "" for item in items):
        raise ParameterError(option, text, 'must be a comma-separated list such as '
                             '"100,300 lbf/ft", without empty items')
    last = items[-1]
    unit = last.split(None, 1)[1] if len(last.split(None, 1)) == 2 else ""
    values = []
    for item in items:
        bare = len(item.split(None, 1)) == 1 and unit and item[-1:].isdigit()
        values.append(parse_quantity(f"{item} {unit}" if bare else item, dimension, option))
    return values


def _axis(text: str, dimension: str, option: str) -> list[float]:
    """An axis written as a sweep's grid, loggrid or values (``phact.sweeps.spec``)."""
    from phact.sweeps.spec import parse_spec
    from phact.units import QuantityKind

    example = {"[mass]/[time]**2": '"100 lbf/ft"', "[mass]/[time]": '"5 lbf*s/ft"',
               "[current]/[force]": '"0.3 mA/lbf"', "[pressure]": '"125 psi"'}
    kind = QuantityKind(dimension, f"a value such as {example.get(dimension, '1')}")
    variation = parse_spec(text, kind, option)
    if variation.random:
        raise ParameterError(option, text, "must be an axis: loggrid(first, last, n), "
                             "grid(first, last, n) or values(a, b, ...), not a random draw")
    return [float(v) for v in variation.points()]


def _payload_mass(name: str, payload: str | None) -> float:
    from phact.parameters import load_payload
    from phact.units import parse_quantity

    if payload is not None:
        mass = parse_quantity(payload, "[mass]", "--payload")
    else:
        found = load_payload(name)
        mass = found.mass if found is not None else parse_quantity(DEFAULT_PAYLOAD, "[mass]",
                                                                    "--payload")
    if mass < 0.0:
        raise ParameterError("--payload", payload, 'must be a mass >= 0, e.g. "10 lb"')
    return mass


# ----- phact impedance-map -----------------------------------------------------------------------

_COLUMNS = (  # key, header, SI unit, thesis unit
    ("stiffness", "K_x", "N/m", "lbf/ft"),
    ("damping", "K_v", "N*s/m", "lbf*s/ft"),
    ("force_gain", "K_aK_F", "A/N", "mA/lbf"),
    ("supply_pressure", "P_s", "Pa", "psi"),  # absolute: psia
    ("measured_stiffness", "K static", "N/m", "lbf/ft"),
    ("dynamic_stiffness", "K fit", "N/m", "lbf/ft"),
    ("measured_damping", "B fit", "N*s/m", "lbf*s/ft"),
)
_SETTINGS = 4
"""The first four columns are the commanded settings; the verdict sits between them and the
measurements."""

_HEADER_UNITS = {"psi": "psia"}


def _map_table(grid: ImpedanceMap) -> Table:
    """One row per test in thesis units, narrow enough for an 80-column terminal (the SI
    values, the fit error and the settling time are in --out's map.csv and in --json);
    settled rows green, other stable rows dark green, unstable red."""
    from rich import box

    table = Table(title=f"Impedance map ({len(grid.rows)} tests, {grid.duration:g} s each)",
                  box=box.SIMPLE_HEAD, pad_edge=False, show_edge=False)
    for index, (_, header, _, thesis) in enumerate(_COLUMNS):
        if index == _SETTINGS:
            table.add_column("verdict", no_wrap=True)
        unit = _HEADER_UNITS.get(thesis, unit_text(thesis))
        table.add_column(f"{header}\n{unit}", justify="right", no_wrap=True)
    for row in grid.rows:
        cells = [fmt(in_unit(row[key], si, thesis)) if math.isfinite(row[key]) else "—"
                 for key, _, si, thesis in _COLUMNS]
        cells.insert(_SETTINGS, row["verdict"])
        style = "green" if row["settled"] else "dark_green" if row["stable"] else "red"
        table.add_row(*cells, style=style)
    return table


LISTED_TESTS = 100
"""A map of more tests than this prints its verdicts counted, not a row per test (the rows
are in --out's map.csv and in --json)."""


def _verdict_table(grid: ImpedanceMap) -> Table:
    """How many tests ended each way, for a map too large to list."""
    from phact.analysis.testbench.verdicts import VERDICTS

    table = Table(title=f"Impedance map ({len(grid.rows)} tests, {grid.duration:g} s each): "
                  "verdicts")
    for header in ("verdict", "tests", "share"):  # never broken; the meaning wraps
        table.add_column(header, justify="left" if header == "verdict" else "right",
                         no_wrap=True)
    table.add_column("meaning")
    counts: dict[str, int] = {}
    for row in grid.rows:
        counts[row["verdict"]] = counts.get(row["verdict"], 0) + 1
    for verdict, meaning in VERDICTS.items():
        if verdict in counts:
            share = counts[verdict] / len(grid.rows)
            table.add_row(verdict, str(counts[verdict]), f"{share:.1%}", meaning)
    return table


def _summary_lines(grid: ImpedanceMap) -> list[str]:
    lines = []
    for label, row, key, si, thesis in (
        ("stiffest settled", grid.max_stable_stiffness(), "measured_stiffness", "N/m",
         "lbf/ft"),
        ("softest settled", grid.min_stiffness(), "measured_stiffness", "N/m", "lbf/ft"),
        ("least damped (fit)", grid.min_damping(), "measured_damping", "N*s/m", "lbf*s/ft"),
    ):
        if row is None:
            lines.append(f"{label}: none")
            continue
        lines.append(
            f"{label}: {fmt(row[key])} {si} = {fmt(in_unit(row[key], si, thesis))} {thesis} "
            f"at K_x = {fmt(in_unit(row['stiffness'], 'N/m', 'lbf/ft'))} lbf/ft, K_v = "
            f"{fmt(in_unit(row['damping'], 'N*s/m', 'lbf*s/ft'))} lbf*s/ft, K_aK_F = "
            f"{fmt(in_unit(row['force_gain'], 'A/N', 'mA/lbf'))} mA/lbf, P_s = "
            f"{fmt(in_unit(row['supply_pressure'], 'Pa', 'psi'))} psia"
        )
    stable = sum(1 for r in grid.rows if r["stable"])
    settled = sum(1 for r in grid.rows if r["settled"])
    lines.append(f"{stable} of {len(grid.rows)} stable, {settled} settled within the window.")
    return lines


def _write_outputs(grid: ImpedanceMap, out: Path) -> list[Path]:
    """map.csv (one row per test, quantity_unit SI headers) and map.json in ``out``."""
    import csv

    from phact.result import column_name

    out.mkdir(parents=True, exist_ok=True)
    from phact.files import atomic_path, write_text_atomic

    csv_path, json_path = out / "map.csv", out / "map.json"
    headers = [column_name(k, u.replace("*", "_")) if u else k for k, u in grid.COLUMNS.items()]
    # Whole files or none: an interrupted write leaves no half table.
    with atomic_path(csv_path) as partial, partial.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(headers)
        for row in grid.rows:
            writer.writerow([f"{row[k]:.9g}" if isinstance(row[k], float) else row[k]
                             for k in grid.COLUMNS])
    write_text_atomic(json_path, json.dumps(json_ready(grid.as_json()), indent=2,
                                            allow_nan=False))
    return [csv_path, json_path]


def _supplies(text: str | None, actuator: ActuatorParameters) -> list[float]:
    if text is None:
        return [actuator.supply_pressure]
    return parse_list(text, "[pressure]", "--supply")


MapCluster = cluster_option("Run the tests", more="; same numbers")


@app.command("impedance-map")
@with_option_groups
def impedance_map_command(
    parameters: SetArgument = THESIS_SET,
    stiffness: Annotated[
        str, typer.Option("--stiffness", help="Commanded stiffnesses K_x, comma-separated, "
                          'or an axis: "loggrid(30 lbf/ft, 6000 lbf/ft, 100)".')
    ] = "100,300,1000,2050 lbf/ft",
    damping: Annotated[
        str, typer.Option("--damping", help="Commanded dampings K_v, comma-separated, or "
                          "an axis (grid, loggrid, values).")
    ] = "0 lbf*s/ft",
    force_gain: Annotated[
        str, typer.Option("--force-gain", help="Force gains K_aK_F, comma-separated, or an "
                          'axis: "loggrid(0.001 mA/lbf, 3 mA/lbf, 100)".')
    ] = "0.01,0.03,0.1,0.3,1 mA/lbf",
    supply: Annotated[
        str | None, typer.Option("--supply", help='Absolute supply pressures, comma-separated '
                                 '(e.g. "125,24.7 psi") [default: the set\'s].')
    ] = None,
    payload: Annotated[
        str | None, typer.Option("--payload", help="Rigid payload mass [default: the set's "
                                 f"[payload], else {DEFAULT_PAYLOAD}].")
    ] = None,
    position: Annotated[
        str, typer.Option("--position", help="Ram position and set-point.")
    ] = "0 in",
    duration: Annotated[
        str, typer.Option("--duration", help="Length of each test.")
    ] = "3 s",
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Folder for map.csv and map.json.")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Draw the stable regions to this PNG.")
    ] = None,
    cluster: MapCluster = None,
    as_json: JsonOption = False,
    *,
    limits: WorkLimits,
) -> None:
    """Sweep the impedance controller (eq. 5.11) and measure each setting's stiffness and
    damping with a step-force test of the non-linear model (Section 5.5.1, Table 5-I).

    Each test is held to the work limits (10^8 steps; 1 GB of samples per batch), checked
    before the tests start; map.csv and map.json are written whole or not at all."""
    from phact.analysis.testbench.impedance_map import impedance_map, impedance_tests
    from phact.analysis.testbench.impedance_test import check_duration
    from phact.parameters import load_parameter_set
    from phact.simulation import cluster_executor
    from phact.units import parse_quantity

    options = {
        "stiffnesses": ("--stiffness", stiffness), "dampings": ("--damping", damping),
        "force_gains": ("--force-gain", force_gain), "supply_pressures": ("--supply", supply),
        "payload_mass": ("--payload", payload), "position": ("--position", position),
        "duration": ("--duration", duration), "cluster": ("--cluster", cluster),
    }
    nothing = "no map written (the tests run before anything is written)"
    with interruptible(lambda: nothing), user_errors(), limits.applied():
        check_outputs(("--out", out), folders=True)
        check_outputs(("--plot", plot))
        actuator = load_parameter_set(parameters)
        grids = {
            "stiffnesses": parse_list(stiffness, "[mass]/[time]**2", "--stiffness"),
            "dampings": parse_list(damping, "[mass]/[time]", "--damping"),
            "force_gains": parse_list(force_gain, "[current]/[force]", "--force-gain"),
            "supply_pressures": _supplies(supply, actuator),
        }
        mass = _payload_mass(parameters, payload)
        where = parse_quantity(position, "[length]", "--position")
        window = parse_quantity(duration, "[time]", "--duration")
        with options_named(options):  # checked before the bar starts
            impedance_tests(actuator, payload_mass=mass, positions=(where,), **grids)
            check_duration(window)
        columns = (TextColumn("impedance map"), BarColumn(), MofNCompleteColumn(),
                   TimeElapsedColumn())
        with options_named(options):
            connected = nullcontext() if cluster is None else cluster_executor(cluster)
        # The bar goes to stderr so that --json leaves stdout one JSON document.
        with connected as executor, Progress(*columns, console=stderr_console(),
                                             transient=as_json) as bar:
            task = bar.add_task("tests", total=None)

            def advance(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)

            grid = impedance_map(actuator, payload_mass=mass, position=where, duration=window,
                                 progress=advance, executor=executor, **grids)
        written = _write_outputs(grid, out) if out is not None else []
        if plot is not None:
            from phact.report.figures_map import plot_map_grid

            plot_map_grid(grid, plot, f"impedance map: {actuator.name}")
    if as_json:
        document = grid.as_json()
        document.update(parameters=actuator.name, position=where,
                        summary={"max_stable_stiffness": grid.max_stable_stiffness(),
                                 "min_stiffness": grid.min_stiffness(),
                                 "min_damping": grid.min_damping()},
                        files=[str(p) for p in written],
                        plot=None if plot is None else str(plot))
        print_json(document)
        return
    console = stdout_console()
    console.print(f"Parameter set {actuator.name}; payload {fmt(mass)} kg = "
                  f"{fmt(in_unit(mass, 'kg', 'lb'))} lb; x = {fmt(where)} m")
    if len(grid.rows) <= LISTED_TESTS:
        console.print(_map_table(grid))
    else:
        console.print(_verdict_table(grid))
        console.print(f"({len(grid.rows)} tests: every one in --out's map.csv, or --json)")
    for line in _summary_lines(grid):
        console.print(line)
    for path in written:
        console.print(f"Written: {path}")
    if plot is not None:
        console.print(f"Plot: {plot}")


# ----- phact stiffness ---------------------------------------------------------------------------


def _measured(found: StiffnessMeasurement) -> dict[str, Any]:
    return {"stiffness": found.stiffness, "expected": found.expected,
            "force_amplitude": found.force_amplitude,
            "displacement_amplitude": found.displacement_amplitude,
            "stuck_fraction": found.stuck_fraction, "end_stop": found.end_stop,
            "frequency": found.test.frequency}


@app.command("stiffness")
def stiffness_command(
    parameters: SetArgument = THESIS_SET,
    position: Annotated[
        str, typer.Option("--position", help="Equilibrium ram position.")
    ] = "0 in",
    pressure: Annotated[
        str | None, typer.Option("--pressure", help="Initial chamber pressure P_i, absolute "
                                 "[default: 80 % of supply].")
    ] = None,
    exponent: Annotated[
        float | None, typer.Option("--exponent", help="Polytropic exponent n, 1 (isothermal) "
                                   "to k (isentropic) [default: k].")
    ] = None,
    measure: Annotated[
        bool, typer.Option("--measure", help="Also measure the non-linear model's air "
                           "stiffness with an oscillating force (Section 5.2.1).")
    ] = False,
    force: Annotated[
        str | None, typer.Option("--force", help="Force amplitude of --measure [default: "
                                 "5 x stiction or 5 % of the clearance's spring force].")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Draw eq. 5.2's force against displacement "
                                  "and eq. 5.3's line to this PNG.")
    ] = None,
    as_json: JsonOption = False,
) -> None:
    """The open-loop air cylinder's natural stiffness n P_i A_p^2 (1/V_L + 1/V_R) (eq. 5.3)."""
    from phact.analysis.laws.air_spring import model_stiffness, natural_stiffness
    from phact.analysis.testbench.stiffness_test import measure_stiffness, sliding_force_amplitude
    from phact.elements.orifice import null_pressure
    from phact.parameters import load_parameter_set
    from phact.units import parse_quantity

    with user_errors():
        check_outputs(("--plot", plot))
        actuator = load_parameter_set(parameters)
        where = parse_quantity(position, "[length]", "--position")
        charged = (null_pressure(actuator.supply_pressure) if pressure is None
                   else parse_quantity(pressure, "[pressure]", "--pressure"))
        n = actuator.heat_capacity_ratio if exponent is None else exponent
        with options_named({"position": "--position", "chamber_pressure": "--pressure",
                            "exponent": "--exponent"}):
            stiffness = natural_stiffness(actuator, position=where, chamber_pressure=charged,
                                          exponent=n)
        model = model_stiffness(actuator, position=where)
        amplitude = optional_quantity(force, "[force]", "--force")
        measured = None
        if measure:
            if amplitude is None:
                amplitude = sliding_force_amplitude(actuator, where, charged)
            with options_named({"force_amplitude": ("--force", force)}):
                measured = _measured(measure_stiffness(actuator, position=where,
                                                       chamber_pressure=charged,
                                                       force_amplitude=amplitude))
        if plot is not None:
            from phact.report.stiffness_curve import plot_stiffness_curve

            plot_stiffness_curve(plot, actuator, where, charged, n, stiffness)
    document = {
        "parameters": actuator.name, "position": where, "chamber_pressure": charged,
        "exponent": n, "stiffness": stiffness,
        "stiffness_lbf_per_ft": in_unit(stiffness, "N/m", "lbf/ft"),
        "model_stiffness": model, "model_stiffness_lbf_per_ft": in_unit(model, "N/m", "lbf/ft"),
        "measured": measured, "plot": None if plot is None else str(plot),
    }
    if as_json:
        print_json(document)
        return
    _print_stiffness(actuator, document)


def _unit_row(table: Table, label: str, value: float, si: str, thesis: str,
              thesis_shown: str | None = None) -> None:
    """A row of ``value`` in ``si`` units and again in ``thesis`` units (shown as
    ``thesis_shown``, as psia for psi)."""
    table.add_row(label, f"{fmt(value)} {si}",
                  f"{fmt(in_unit(value, si, thesis))} {thesis_shown or thesis}")


def _print_stiffness(actuator: ActuatorParameters, doc: dict[str, Any]) -> None:
    table = Table(title=f"Natural air stiffness of {actuator.name} (eq. 5.3)")
    for column in ("", "SI", "thesis units"):
        table.add_column(column, justify="right")
    _unit_row(table, "position x", doc["position"], "m", "in")
    _unit_row(table, "chamber pressure P_i", doc["chamber_pressure"], "Pa", "psi", "psia")
    table.add_row("exponent n", fmt(doc["exponent"]), "")
    _unit_row(table, "stiffness n P_i A_p² (1/V_L + 1/V_R)", doc["stiffness"], "N/m", "lbf/ft")
    _unit_row(table, "the model's own, k P_av A_p² (1/V_L + 1/V_R)", doc["model_stiffness"],
              "N/m", "lbf/ft")
    measured = doc["measured"]
    if measured is not None:
        table.add_section()
        _unit_row(table, f"measured at {fmt(measured['frequency'])} Hz (Re F/X + M ω²)",
                  measured["stiffness"], "N/m", "lbf/ft")
        _unit_row(table, "linear model's prediction", measured["expected"], "N/m", "lbf/ft")
        _unit_row(table, "force amplitude", measured["force_amplitude"], "N", "lbf")
        table.add_row("share of the window stuck", fmt(measured["stuck_fraction"], 2), "")
    console = stdout_console()
    console.print(table)
    if doc["plot"] is not None:
        console.print(f"Plot: {doc['plot']}")
