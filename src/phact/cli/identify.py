"""The ``phact identify`` command: physical parameters fitted to measured records, written back.

The records are time series (their drive replayed into the non-linear model on the load the
options name) or frequency responses in the ``fit-frf`` format (the sine test simulated at
their frequencies and ``--amplitude``); the fit, its uncertainty and the file written are
:mod:`phact.analysis.identify`'s (docs/identify.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from phact.cli.common import (
    app,
    check_outputs,
    fmt,
    in_unit,
    interruptible,
    print_json,
    stderr_console,
    stdout_console,
    unit_text,
    user_errors,
    warn,
)
from phact.cli.options import JsonOption, WorkLimits, with_option_groups
from phact.errors import ParameterError

if TYPE_CHECKING:
    from phact.analysis.identify import Identification
    from phact.analysis.identify.fit import Experiment
    from phact.loads import Load
    from phact.parameters import ActuatorParameters

__all__ = ["identify_command"]

LOAD_HELP = (
    "The load the records were taken against: immobilized, payload:MASS (e.g. "
    '"payload:10 lb"), or payload:thesis (the set\'s [payload]).'
)
"""What --load takes, in messages (its --help escapes the brackets from rich's markup)."""


def _names(values: list[str] | None) -> list[str]:
    """Comma-separated and repeated option values as one list."""
    return [part.strip() for value in values or [] for part in value.split(",") if part.strip()]


def _pairs(values: list[str] | None, option: str) -> dict[str, str]:
    """NAME=VALUE pairs (comma-separated or repeated) as a dict of the texts."""
    found: dict[str, str] = {}
    for item in _names(values):
        name, sep, text = item.partition("=")
        if not sep or not name.strip() or not text.strip():
            raise ParameterError(option, item, 'must be NAME=VALUE with a unit, e.g. '
                                 f'{option} "position=0.05 mm"')
        found[name.strip()] = text.strip()
    return found


def _load(text: str, parameters: str) -> Load:
    from phact.loads import Immobilized, RigidPayload
    from phact.parameters import load_payload
    from phact.units import parse_quantity

    kind, _, value = text.partition(":")
    kind = kind.strip().lower()
    if kind == "immobilized" and not value:
        return Immobilized()
    if kind == "payload" and value.strip():
        if value.strip() == "thesis":
            payload = load_payload(parameters)
            if payload is None:
                raise ParameterError("--load", text, f"the set {parameters!r} has no "
                                     "[payload]; give its mass, payload:MASS")
            return RigidPayload(mass=payload.mass, damping=payload.damping)
        from phact.validation import relabelled

        mass = parse_quantity(value.strip(), "[mass]", "--load")
        with relabelled("--load", text):  # the option as given, not the SI value checked
            return RigidPayload(mass=mass)
    raise ParameterError("--load", text, LOAD_HELP)


def _setup(load: str | None, scenario: Path | None, parameters: str) -> tuple[Any, Load]:
    """(the RecordSetup of the time series, the load of the frequency responses)."""
    from phact.analysis.identify import RecordSetup

    if load is not None and scenario is not None:
        raise ParameterError("--load", load, "give either --load or --scenario (whose load "
                             "is used), not both")
    if scenario is not None:
        from phact.scenario import load_scenario

        simulation = load_scenario(scenario).simulation
        if simulation.extensions:
            # The fit's runs are built from the load, controller and initial state alone.
            tables = ", ".join(f"[{name}]" for name in simulation.extensions)
            raise ParameterError("--scenario", str(scenario),
                                 f"fills {tables}, an installed package's slot, which the "
                                 "identification's runs leave out; remove it from the scenario")
        setup = RecordSetup(simulation.load, simulation.controller, simulation.initial)
        return setup, simulation.load
    if load is None:
        raise ParameterError("--load", None, "say what the records were taken against: "
                             + LOAD_HELP + " Or --scenario FILE, whose load and controller "
                             "are used.")
    chosen = _load(load, parameters)
    return RecordSetup(chosen), chosen


def _experiments(
    actuator: ActuatorParameters, data: list[Path], setup: Any, load: Load,
    amplitude: str | None, channels: list[str] | None, noise: dict[str, str],
) -> list[Experiment]:
    from phact.analysis.identify import (
        frequency_experiment,
        is_frequency_response,
        read_time_series,
        time_series_experiment,
    )
    from phact.analysis.identify.records import ALIASES, MEASURED_CHANNELS, QUANTITY_DIMENSIONS
    from phact.analysis.linear.frf_data import read_frequency_response
    from phact.units import parse_quantity

    noise_si = {}
    for name, text in noise.items():
        name = ALIASES.get(name, name)
        if name not in MEASURED_CHANNELS:
            raise ParameterError("--noise", name, "is not a channel that can be fitted; "
                                 "choose from " + ", ".join(MEASURED_CHANNELS))
        noise_si[name] = parse_quantity(text, QUANTITY_DIMENSIONS[name], f"--noise {name}")
    experiments: list[Experiment] = []
    for path in data:
        if is_frequency_response(path):
            if amplitude is None:
                raise ParameterError("--amplitude", None, f"{path.name} is a frequency "
                                     "response: give the current amplitude it was measured "
                                     'at, e.g. --amplitude "2 mA"')
            current = parse_quantity(amplitude, "[current]", "--amplitude")
            experiments.append(frequency_experiment(read_frequency_response(path), actuator,
                                                    load, current))
            continue
        record = read_time_series(path)
        if record.ignored:
            warn(f"{path.name}: columns not used: {', '.join(record.ignored)}")
        experiments.append(time_series_experiment(record, actuator, setup, channels,
                                                  noise_si))
    fitted = {name for experiment in experiments for name in experiment.channels}
    for option, names in (("--channels", channels or []), ("--noise", list(noise_si))):
        for name in names:
            if ALIASES.get(name, name) not in fitted:
                raise ParameterError(option, name, "is a channel of none of the records")
    return experiments


def _parameters_table(result: Identification, units: dict[str, str]) -> Table:
    table = Table(title=f"Identified from {', '.join(result.data)}")
    for column in ("parameter", "estimate ± 1σ (SI)", "in the set's unit", "σ/value",
                   "/start"):
        table.add_column(column, justify="left" if column == "parameter" else "right")
    for p, value, sigma in zip(result.free, result.estimate, result.standard_error,
                               strict=True):
        unit = units.get(p.name)
        written = "" if unit is None else (
            f"{fmt(in_unit(value, p.si_unit, unit))} ± "
            f"{fmt(in_unit(sigma, p.si_unit, unit), 2)} {unit_text(unit)}")
        relative = sigma / abs(value) if value != 0.0 else float("nan")
        table.add_row(p.name, f"{fmt(value)} ± {fmt(sigma, 2)} {unit_text(p.si_unit)}",
                      written, f"{relative:.2%}" if relative == relative else "—",
                      f"{fmt(value / p.start, 3)}" if p.start else "—")
    return table


def _channels_table(result: Identification) -> Table:
    table = Table(title="Misfit of each channel")
    for column in ("channel", "noise left (1σ)", "rms / scale"):
        table.add_column(column, justify="left" if column == "channel" else "right")
    for channel, unit, noise, rms in zip(result.channels, result.channel_units, result.noise,
                                         result.rms, strict=True):
        table.add_row(channel, f"{fmt(noise, 3)} {unit_text(unit) if unit else 'Np'}",
                      fmt(rms, 3))
    for name, unit, value, sigma in zip(result.states, result.state_units,
                                        result.state_estimate, result.state_error, strict=True):
        if name == result.states[0]:
            table.add_section()
        table.add_row(name, f"{fmt(value)} ± {fmt(sigma, 2)} {unit_text(unit)}", "fitted")
    return table


def _document(result: Identification, units: dict[str, str], out: Path) -> dict[str, Any]:
    document = result.as_dict()
    for entry in document["parameters"]:
        unit = units.get(entry["name"])
        entry["set_unit"] = unit
        if unit is not None:
            entry["estimate_in_set_unit"] = in_unit(entry["estimate"], entry["unit"], unit)
            sigma = entry["standard_error"]
            entry["standard_error_in_set_unit"] = (
                None if sigma is None else in_unit(sigma, entry["unit"], unit))
    document["out"] = str(out)
    return document


@app.command("identify")
@with_option_groups
def identify_command(
    parameters: Annotated[str, typer.Argument(
        help="The parameter set to start from: a shipped name (thesis1983) or a .toml file.",
        show_default=False)],
    data: Annotated[list[Path], typer.Argument(
        help="Records: time-series CSVs (time_s, current_A, position_m, ... or "
        "'quantity [unit]' headers) or frequency responses (the fit-frf format).",
        show_default=False)],
    free: Annotated[list[str], typer.Option(
        "--free", help="The parameters to fit, NAME[,NAME...]: fields of the set "
        "(viscous_damping, port_width, stiction_with_damper, ...) or part keys "
        "(valve.underlap, chamber.exponent).", show_default=False)],
    out: Annotated[Path, typer.Option(
        "--out", "-o", help="The fitted parameter file to write (TOML).", show_default=False)],
    load: Annotated[str | None, typer.Option(
        "--load", help=LOAD_HELP)] = None,
    scenario: Annotated[Path | None, typer.Option(
        "--scenario", help="A scenario TOML whose load, controller and initial state the "
        "time series were taken with; the records' command column replaces its signal.")
    ] = None,
    amplitude: Annotated[str | None, typer.Option(
        "--amplitude", help='The sine current amplitude of the frequency responses, e.g. '
        '"2 mA".')] = None,
    channels: Annotated[list[str] | None, typer.Option(
        "--channels", help="The measured channels to fit, NAME[,NAME...] (default: every one "
        "a record holds).")] = None,
    noise: Annotated[list[str] | None, typer.Option(
        "--noise", help='A channel\'s noise standard deviation, CHANNEL=VALUE, e.g. '
        '"position=0.05 mm" (default: measured by the fit).')] = None,
    start: Annotated[list[str] | None, typer.Option(
        "--start", help='A starting value other than the set\'s, NAME=VALUE, e.g. '
        '"valve.underlap=0.0005 in".')] = None,
    max_evaluations: Annotated[int, typer.Option(
        "--max-evaluations", min=1, help="Misfit evaluations allowed per pass of the fit.")
    ] = 60,
    as_json: JsonOption = False,
    *,
    limits: WorkLimits,
) -> None:
    """Fit named physical parameters of the non-linear model to measured records.

    Each simulation of the fit is held to the work limits (10^8 steps per run, 1 GB of
    samples per batch); the fitted set is written whole when the fit ends, so Ctrl-C
    leaves no half file (and an earlier OUT as it was)."""
    from phact.analysis.identify import file_units, identify, write_identified_set
    from phact.analysis.identify.free import free_parameters
    from phact.parameters import FIELD_BY_NAME, load_parameter_set, load_payload

    def kept() -> str:
        earlier = " (the earlier file there is left as it was)" if out.exists() else ""
        return (f"{out} not written{earlier}: the fitted set is written only when the fit "
                "ends; nothing else is kept")

    with interruptible(kept), user_errors(), limits.applied():
        check_outputs(("--out", out))
        names = _names(free)
        actuator = load_parameter_set(parameters)
        starts: dict[str, float] = {}
        for name, text in _pairs(start, "--start").items():
            starts[name] = _start_value(actuator, name, text, FIELD_BY_NAME)
        free_parameters(actuator, names, starts)  # bad names fail before any simulation
        setup, chosen = _setup(load, scenario, parameters)
        experiments = _experiments(actuator, data, setup, chosen, amplitude,
                                   _names(channels) or None, _pairs(noise, "--noise"))
        progress = None if as_json else (
            lambda text: stderr_console().print(text, style="dim"))
        result = identify(actuator, experiments, names, starts, max_evaluations, progress)
        units = file_units(parameters, result.names)
        start_name = actuator.name
        write_identified_set(out, result, start_name, load_payload(parameters))
    for message in result.warnings:
        warn(message)
    if as_json:
        print_json(_document(result, units, out))
        return
    console = stdout_console()
    console.print(_parameters_table(result, units))
    console.print(_channels_table(result))
    console.print(f"{result.residuals} residuals, {result.evaluations} simulations, "
                  f"{result.passes} pass(es): {result.message}")
    console.print(f"Fitted set: {out} (loadable; each identified value's source gives "
                  "its uncertainty)")


def _start_value(actuator: ActuatorParameters, name: str, text: str, fields: dict) -> float:
    """A ``--start`` value in SI, in the unit of its field or part key."""
    from phact.analysis.identify import known_names
    from phact.units import parse_quantity

    if name in fields and fields[name].dimension is not None:
        return parse_quantity(text, fields[name].dimension, f"--start {name}")
    if "." in name and name in known_names(actuator):
        part, key = name.split(".", 1)
        component = getattr(actuator, part)
        spec = next(k for k in type(component).KEYS if k.name == key)
        return parse_quantity(text, spec.quantity.dimension, f"--start {name}")
    raise ParameterError("--start", name, "is not a parameter of the set; name one of the "
                         "--free parameters")
