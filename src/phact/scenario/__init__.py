"""Scenario files: one TOML file with units describes a whole run (actuator, load, control).

A scenario file is what a user writes to run phact without Python::

    duration = "0.3 s"
    [actuator]
    parameters = "thesis1983"
    [load]
    kind = "immobilized"
    [control]
    kind = "open_loop"
    [control.current]
    kind = "step"
    amplitude = "10 mA"
    [initial]
    pressure_left = "100 psi"
    pressure_right = "100 psi"

Every dimensional value is a string with units (parsed by pint; pressures absolute) and is
converted to SI here. The kinds of [load], [control] and its signal, and the keys each takes,
come from the component registry (``phact.components``; the list is docs/components.md), as
do those of the table of each extension slot an installed package adds (``[tether]``, see
``phact.slot_table``), which a scenario may leave out.
Every problem -- unknown key, wrong unit, impossible value, missing section, wrong type,
unreadable file -- raises :class:`~phact.errors.ScenarioError` whose ``field`` is the dotted
scenario key (``control.current.amplitude``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from phact.control import Controller
from phact.elements.orifice import null_pressure
from phact.engine import RK4, Recording
from phact.errors import ParameterError, PhactError, ScenarioError
from phact.files import parse_toml, read_input
from phact.loads import Load
from phact.loads.base import RAM_POSITION, RAM_VELOCITY
from phact.parameters import (
    FIELD_BY_NAME,
    ActuatorParameters,
    is_parameter_file,
    load_parameter_set,
)
from phact.result import SimulationResult
from phact.simulation import InitialState, Simulation
from phact.slot_table import EXTENSION_ROWS
from phact.units import LENGTH, PRESSURE, TIME, QuantityKind

from .components import THESIS_PAYLOAD, BuildContext, build_component
from .plugins import PLUGINS_KEY, load_plugins
from .values import (
    MISSING,
    check_keys,
    optional_table,
    positive_quantity,
    quantity,
    string,
    table,
    type_name,
    written,
)

__all__ = [
    "INITIAL_KEYS",
    "THESIS_PAYLOAD",
    "TOP_KEYS",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "read_scenario_document",
]


@dataclass(frozen=True)
class Scenario:
    """A ready-to-run simulation with its duration (s), solver and recording, and its file.

    Attributes
    ----------
    simulation : Simulation
        The actuator, load, controller and initial state, SI.
    duration : float
        How long it runs, s.
    solver : RK4
        The integrator (its step in s, or None for the simulation's default step).
    recording : Recording
        What the run keeps (default: :class:`~phact.engine.Recording`'s).
    source : Path or None
        The scenario file it was read from; None for a document parsed in memory.
    """

    simulation: Simulation
    duration: float
    """Simulated time, s."""
    solver: RK4
    """Fixed-step RK4; ``step=None`` means the simulation's physics-based default step."""
    recording: Recording = field(default_factory=Recording)
    """What to record, how often (``record_interval``)."""
    source: Path | None = None
    """The scenario file, if it was loaded from one."""

    def run(self) -> SimulationResult:
        """Simulate ``duration`` seconds with ``solver``, recording as ``recording`` says."""
        return self.simulation.run(self.duration, self.solver, self.recording)


TOP_KEYS = ("duration", "step", "record_interval", "actuator", "load", "control", "initial",
            PLUGINS_KEY)
"""The keys and tables at the top level of a scenario (and the extension slots' tables,
:data:`EXTENSION_ROWS`)."""
_ACTUATOR_KEYS = ("parameters", *FIELD_BY_NAME)
INITIAL_KEYS: dict[str, QuantityKind] = {
    "pressure_left": PRESSURE, "pressure_right": PRESSURE, "spool_position": LENGTH,
}
"""The keys of [initial] (the ram's position and velocity are [load]'s) and their kinds;
a chamber pressure not given is the null pressure of the supply, 0.8 P_s."""
# Simulation checks its InitialState under "initial.*"; the scenario writes the ram's
# position and velocity in [load], so those errors must name the [load] keys.
_INITIAL_FIELD_KEYS = {
    "initial.position": "load.position",
    "initial.velocity": "load.velocity",
}


def _parameter_source(text: str, base_dir: Path | None) -> str | Path:
    if not is_parameter_file(text):
        return text
    path = Path(text).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    return path


def _actuator(data: Mapping[str, Any], base_dir: Path | None) -> BuildContext:
    section = table(data, "", "actuator")
    check_keys(section, "actuator", _ACTUATOR_KEYS, " (parameters, or a parameter field)")
    name = string(
        section, "actuator", "parameters",
        'give parameters = a parameter set name such as "thesis1983" or a path to a .toml file',
    )
    source = _parameter_source(name, base_dir)
    overrides = {k: v for k, v in section.items() if k != "parameters"}
    for name_of_field, value in overrides.items():
        if isinstance(value, Mapping | list):
            raise ScenarioError(
                f"actuator.{name_of_field}", value,
                f"is {type_name(value)}; {FIELD_BY_NAME[name_of_field].allowed}",
            )
    try:
        params = load_parameter_set(source, overrides)
    except ParameterError as exc:
        if exc.field in overrides:
            raise ScenarioError(f"actuator.{exc.field}", exc.value, exc.allowed) from exc
        if exc.field in FIELD_BY_NAME:
            # A field of the set itself, rejected by a cross-field rule or a bad set file.
            raise ScenarioError(
                f"actuator.{exc.field}", exc.value,
                f"{exc.allowed} (in the parameter set {name!r})",
            ) from exc
        raise ScenarioError(
            "actuator.parameters", name, f"the parameter set cannot be loaded: {exc}"
        ) from exc
    return BuildContext(params, source)


def _load(data: Mapping[str, Any], context: BuildContext) -> tuple[Load, float, float]:
    """The load, and the ram's initial position (m) and velocity (m/s)."""
    section = table(data, "", "load")
    load = build_component("load", section, "load", context)
    assert isinstance(load, Load)
    # The ram's keys have a quantity (LENGTH, VELOCITY); Key allows None for a plain value.
    position = quantity(section, "load", RAM_POSITION.name,
                        RAM_POSITION.quantity, 0.0)  # type: ignore[arg-type]
    velocity = (
        0.0 if load.LOCKED
        else quantity(section, "load", RAM_VELOCITY.name,
                      RAM_VELOCITY.quantity, 0.0)  # type: ignore[arg-type]
    )
    return load, position, velocity


def _controller(data: Mapping[str, Any], context: BuildContext) -> Controller:
    controller = build_component("control", table(data, "", "control"), "control", context)
    assert isinstance(controller, Controller)
    return controller


def _initial(
    data: Mapping[str, Any], params: ActuatorParameters, position: float, velocity: float
) -> InitialState:
    section = optional_table(data, "", "initial") or {}
    check_keys(section, "initial", list(INITIAL_KEYS))
    null = null_pressure(params.supply_pressure)
    defaults = {"pressure_left": null, "pressure_right": null, "spool_position": 0.0}
    values = {name: quantity(section, "initial", name, kind, defaults[name])
              for name, kind in INITIAL_KEYS.items()}
    return InitialState(position=position, velocity=velocity, **values)


def _solver(data: Mapping[str, Any], duration: float) -> tuple[RK4, Recording]:
    step = None
    if "step" in data:
        step = positive_quantity(data, "", "step", TIME)
        if step > duration:
            raise ScenarioError(
                "step", data["step"],
                f"must not exceed the duration ({data['duration']!r}); a fixed RK4 step is "
                'typically some microseconds, e.g. "20 us"',
            )
    interval = (
        positive_quantity(data, "", "record_interval", TIME) if "record_interval" in data else None
    )
    return RK4(step=step), Recording(interval=interval)


def _simulation(
    data: Mapping[str, Any],
    params: ActuatorParameters,
    load: Load,
    controller: Controller,
    initial: InitialState,
    extensions: dict[str, Any],
) -> Simulation:
    try:
        return Simulation(params, load, controller, initial, extensions)
    except ParameterError as exc:
        key = _INITIAL_FIELD_KEYS.get(exc.field, exc.field)
        given = written(data, key)
        raise ScenarioError(key, exc.value if given is MISSING else given, exc.allowed) from exc


def parse_scenario(data: Mapping[str, Any], base_dir: Path | None = None) -> Scenario:
    """Build a :class:`Scenario` from a parsed scenario document (e.g. ``tomllib`` output).

    Values are converted to SI.

    Parameters
    ----------
    data : mapping of str to Any
        The document: its tables (``[actuator]``, ``[load]``, ``[control]``, ...) by name.
    base_dir : Path, optional
        The folder that relative paths (``actuator.parameters``, ``plugins``) are taken from
        (the scenario file's folder); None (default) means the working directory.

    Returns
    -------
    Scenario
        The ready-to-run scenario, ``source`` None.

    Raises
    ------
    ScenarioError
        Naming the dotted key, on any problem.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError("scenario", data, f"must be a table of keys, not {type_name(data)}")
    try:
        return _parse(data, base_dir)
    except ScenarioError:
        raise
    except ParameterError as exc:
        raise ScenarioError(exc.field, exc.value, exc.allowed) from exc
    except PhactError:
        raise
    except (TypeError, ValueError, KeyError, AttributeError) as exc:
        # The CLI promises a ScenarioError, never a traceback, for any malformed document.
        raise ScenarioError("scenario", None, f"cannot be read: {exc!r}") from exc


def _parse(data: Mapping[str, Any], base_dir: Path | None) -> Scenario:
    check_keys(data, "", (*TOP_KEYS, *(row.name for row in EXTENSION_ROWS)))
    load_plugins(data, base_dir)  # first: its kinds may fill any table below
    for section in ("actuator", "load", "control"):
        table(data, "", section)
    duration = positive_quantity(data, "", "duration", TIME)
    solver, recording = _solver(data, duration)
    context = _actuator(data, base_dir)
    load, position, velocity = _load(data, context)
    context.load = load
    controller = _controller(data, context)
    initial = _initial(data, context.actuator, position, velocity)
    # An extension slot's table is built as [load]'s is; one left out leaves the slot empty.
    extensions = {row.name: build_component(row.name, table(data, "", row.name), row.name,
                                            context)
                  for row in EXTENSION_ROWS if row.name in data}
    simulation = _simulation(data, context.actuator, load, controller, initial, extensions)
    return Scenario(simulation=simulation, duration=duration, solver=solver, recording=recording)


def read_scenario_document(path: str | Path) -> dict[str, Any]:
    """The parsed TOML document of the scenario file ``path``, unvalidated (give it to
    :func:`parse_scenario`, with the file's folder as ``base_dir``). Raises
    :class:`ScenarioError` if the file is missing, unreadable or not TOML."""
    if not isinstance(path, str | Path):
        raise ScenarioError("scenario", path, "must be a path to a .toml scenario file")
    file = Path(path).expanduser()
    data = read_input(file, "scenario", "scenario file", error=ScenarioError)
    return parse_toml(data, "scenario", str(file), error=ScenarioError)


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file into a :class:`Scenario` (SI values, ``source`` set).

    Relative paths of parameter files inside it are taken from the file's folder.

    Parameters
    ----------
    path : str or Path
        The scenario file.

    Returns
    -------
    Scenario
        The ready-to-run scenario, its ``source`` the file.

    Raises
    ------
    ScenarioError
        If the file is missing, unreadable, not TOML, or any key in it is wrong; the message
        names the dotted key and the file.
    """
    data = read_scenario_document(path)
    file = Path(path).expanduser()
    try:
        scenario = parse_scenario(data, base_dir=file.resolve().parent)
    except ScenarioError as exc:
        raise ScenarioError(exc.field, exc.value, f"{exc.allowed} (in {file})") from exc
    return Scenario(
        scenario.simulation, scenario.duration, scenario.solver, scenario.recording, source=file
    )
