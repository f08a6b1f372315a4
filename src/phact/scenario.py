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
converted to SI here. Every problem -- unknown key, wrong unit, impossible value, missing
section, wrong type, unreadable file -- raises :class:`~phact.errors.ScenarioError` whose
``field`` is the dotted scenario key (``control.current.amplitude``).
"""

from __future__ import annotations

import difflib
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from phact.control import (
    Controller,
    ImpedanceController,
    OpenLoop,
    PositionFeedback,
    PositionVelocityForceFeedback,
)
from phact.engine import RK4
from phact.errors import ParameterError, PhactError, ScenarioError
from phact.loads import FreeMass, Immobilized, Load, RigidPayload, TetheredPayload
from phact.parameters import (
    FIELD_BY_NAME,
    ActuatorParameters,
    is_parameter_file,
    load_parameter_set,
    load_payload,
    reference_variables,
)
from phact.result import SimulationResult
from phact.signals import Pulse, Signal, Sine, Step
from phact.simulation import NULL_PRESSURE_FRACTION, InitialState, Simulation
from phact.units import describe_dimension, parse_quantity

__all__ = [
    "THESIS_PAYLOAD",
    "Scenario",
    "load_scenario",
    "parse_scenario",
]

THESIS_PAYLOAD = "thesis"
"""``load.mass`` / ``load.damping`` value meaning: the parameter set's ``[payload]`` entry."""


@dataclass(frozen=True)
class Scenario:
    """A ready-to-run simulation with its duration (s) and solver, and the file it came from."""

    simulation: Simulation
    duration: float
    """Simulated time, s."""
    solver: RK4
    """Fixed-step RK4; ``step=None`` means the simulation's physics-based default step."""
    source: Path | None = None
    """The scenario file, if it was loaded from one."""

    def run(self) -> SimulationResult:
        """Simulate ``duration`` seconds with ``solver``."""
        return self.simulation.run(self.duration, self.solver)


# --- reading values ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Quantity:
    """How one kind of scenario value is written: its pint dimension and an example."""

    dimension: str
    description: str


_TIME = _Quantity("[time]", 'a time such as "0.3 s" or "20 us"')
_LENGTH = _Quantity("[length]", 'a length such as "1 in" or "25 mm"')
_VELOCITY = _Quantity("[length]/[time]", 'a velocity such as "0 in/s"')
_PRESSURE = _Quantity("[pressure]", 'an absolute pressure such as "100 psi"')
_MASS = _Quantity("[mass]", f'a mass such as "0.32 slug", or "{THESIS_PAYLOAD}"')
_DAMPING = _Quantity(
    "[mass]/[time]", f'a viscous damping such as "0 lbf*s/ft", or "{THESIS_PAYLOAD}"'
)
_FORCE = _Quantity("[force]", 'a force such as "0 lbf"')
_STIFFNESS = _Quantity("[force]/[length]", 'a stiffness such as "300 lbf/ft"')
_PLAIN_DAMPING = _Quantity("[mass]/[time]", 'a damping such as "5 lbf*s/ft"')
_PLAIN_MASS = _Quantity("[mass]", 'a mass such as "0.53 slug"')
_CURRENT = _Quantity("[current]", 'a current such as "10 mA"')
_FREQUENCY = _Quantity("1/[time]", 'a frequency such as "5 Hz"')
_ANGLE = _Quantity("", 'an angle such as "0 deg" or "1.57 rad" (a bare number is radians)')
_GAIN = _Quantity("[current]/[length]", 'a position gain such as "28 mA/ft"')
_VELOCITY_GAIN = _Quantity("[current]*[time]/[length]", 'a velocity gain such as "0.5 mA/(ft/s)"')
_FORCE_GAIN = _Quantity("[current]/[force]", 'a force gain such as "0.1 mA/lbf"')
_RATIO = _Quantity("", "a dimensionless number such as 1.3")

_MISSING: Any = object()


def _key(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


def _where(prefix: str) -> str:
    return f"[{prefix}]" if prefix else "the top level of the scenario"


def _suggest(name: str, allowed: Sequence[str], quote: bool = False) -> str:
    guess = difflib.get_close_matches(name, list(allowed), n=1, cutoff=0.6)
    listed = ", ".join(repr(a) if quote else a for a in allowed)
    if guess:
        return f"did you mean {guess[0]!r}? (allowed: {listed})"
    return f"allowed: {listed}"


def _check_keys(
    table: Mapping[str, Any], prefix: str, allowed: Sequence[str], context: str = ""
) -> None:
    """Reject any key of ``table`` not in ``allowed``, suggesting the closest allowed key."""
    for name, value in table.items():
        if name not in allowed:
            raise ScenarioError(
                _key(prefix, str(name)),
                value,
                f"is not a key of {_where(prefix)}{context}; {_suggest(str(name), allowed)}",
            )


def _optional_table(parent: Mapping[str, Any], prefix: str, name: str) -> dict[str, Any] | None:
    """``parent[name]`` as a table, or None if absent."""
    if name not in parent:
        return None
    key = _key(prefix, name)
    value = parent[name]
    if not isinstance(value, Mapping):
        raise ScenarioError(key, value, f"must be a TOML table [{key}], not {_type_name(value)}")
    return dict(value)


def _table(parent: Mapping[str, Any], prefix: str, name: str) -> dict[str, Any]:
    """``parent[name]`` as a table; it must be there."""
    table = _optional_table(parent, prefix, name)
    if table is None:
        key = _key(prefix, name)
        raise ScenarioError(key, None, f"the table [{key}] is missing")
    return table


def _type_name(value: object) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return type(value).__name__


def _string(
    table: Mapping[str, Any], prefix: str, name: str, allowed: str, default: Any = _MISSING
) -> str:
    key = _key(prefix, name)
    if name not in table:
        if default is _MISSING:
            raise ScenarioError(key, None, f"is missing; {allowed}")
        return default
    value = table[name]
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError(
            key, value, f"must be a non-empty string, not {_type_name(value)}; {allowed}"
        )
    return value


def _kind(table: Mapping[str, Any], prefix: str, kinds: Sequence[str]) -> str:
    """The ``kind`` key of ``table``, one of ``kinds``."""
    listed = " | ".join(repr(k) for k in kinds)
    kind = _string(table, prefix, "kind", f"give kind = one of {listed}")
    if kind not in kinds:
        raise ScenarioError(
            _key(prefix, "kind"), kind, f"is not a known kind; {_suggest(kind, kinds, quote=True)}"
        )
    return kind


def _quantity(
    table: Mapping[str, Any],
    prefix: str,
    name: str,
    quantity: _Quantity,
    default: Any = _MISSING,
) -> float:
    """Parse ``table[name]`` (a unit string) into SI; ScenarioError names the dotted key."""
    key = _key(prefix, name)
    if name not in table:
        if default is _MISSING:
            raise ScenarioError(key, None, f"is missing; give {name} = {quantity.description}")
        return default
    value = table[name]
    if isinstance(value, Mapping | list):
        raise ScenarioError(key, value, f"is {_type_name(value)}; must be {quantity.description}")
    try:
        return parse_quantity(value, quantity.dimension, key)
    except ParameterError as exc:
        # units.py words uncommon dimensions ("1/[time]") generically; say what this key is.
        allowed = exc.allowed.replace(describe_dimension(quantity.dimension), quantity.description)
        raise ScenarioError(key, value, allowed) from exc


def _positive(table: Mapping[str, Any], prefix: str, name: str, quantity: _Quantity) -> float:
    value = _quantity(table, prefix, name, quantity)
    if not value > 0.0:
        raise ScenarioError(
            _key(prefix, name), table[name], f"must be positive: {quantity.description}"
        )
    return value


def _rekey(
    exc: ParameterError, key: str, given: Any = _MISSING, note: str = ""
) -> ScenarioError:
    """A deeper ParameterError re-raised under the scenario key that caused it.

    ``given`` is the value as the scenario wrote it ("-1 kg"), shown instead of the SI value.
    """
    if isinstance(exc, ScenarioError) and exc.field == key and not note:
        return exc
    value = exc.value if given is _MISSING else given
    return ScenarioError(key, value, exc.allowed + note)


def _written(data: Mapping[str, Any], key: str) -> Any:
    """The value at dotted ``key`` of the document as written, or _MISSING."""
    value: Any = data
    for name in key.split("."):
        if not isinstance(value, Mapping) or name not in value:
            return _MISSING
        value = value[name]
    return value


# --- sections ---------------------------------------------------------------------------------

_TOP_KEYS = ("duration", "step", "record_interval", "actuator", "load", "control", "initial")
_ACTUATOR_KEYS = ("parameters", *FIELD_BY_NAME)
_LOAD_KEYS = {
    "immobilized": ("kind", "position"),
    "mass": ("kind", "mass", "damping", "external_force", "position", "velocity"),
    "tethered": (
        "kind", "mass", "damping", "stiffness", "rest_position", "external_force", "position",
        "velocity",
    ),
    "free_mass": (
        "kind", "mass", "mass_position", "mass_velocity", "contact_stiffness", "contact_damping",
        "side", "position", "velocity",
    ),
}
_CONTROL_KEYS = {
    "open_loop": ("kind", "current"),
    "position": ("kind", "gain", "kx", "command"),
    "feedback": (
        "kind", "command", "position_gain", "kx", "velocity_gain", "kv", "force_gain", "kf",
    ),
    "impedance": (
        "kind", "command", "stiffness", "kx", "damping", "kv", "force_gain", "kf",
        "velocity_setpoint",
    ),
}
_SIGNAL_KEYS = {
    "step": ("kind", "amplitude", "start", "offset"),
    "pulse": ("kind", "amplitude", "start", "width", "offset"),
    "sine": ("kind", "amplitude", "frequency", "phase", "offset", "start"),
}
_INITIAL_KEYS = ("pressure_left", "pressure_right", "spool_position")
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


def _actuator(
    data: Mapping[str, Any], base_dir: Path | None
) -> tuple[ActuatorParameters, str | Path]:
    table = _table(data, "", "actuator")
    _check_keys(table, "actuator", _ACTUATOR_KEYS, " (parameters, or a parameter field)")
    name = _string(
        table, "actuator", "parameters",
        'give parameters = a parameter set name such as "thesis1983" or a path to a .toml file',
    )
    source = _parameter_source(name, base_dir)
    overrides = {k: v for k, v in table.items() if k != "parameters"}
    for field, value in overrides.items():
        if isinstance(value, Mapping | list):
            raise ScenarioError(
                f"actuator.{field}", value,
                f"is {_type_name(value)}; {FIELD_BY_NAME[field].allowed}",
            )
    try:
        params = load_parameter_set(source, overrides)
    except ParameterError as exc:
        if exc.field in overrides:
            raise _rekey(exc, f"actuator.{exc.field}") from exc
        if exc.field in FIELD_BY_NAME:
            # A field of the set itself, rejected by a cross-field rule or a bad set file.
            raise _rekey(
                exc, f"actuator.{exc.field}", note=f" (in the parameter set {name!r})"
            ) from exc
        raise ScenarioError(
            "actuator.parameters", name, f"the parameter set cannot be loaded: {exc}"
        ) from exc
    return params, source


def _payload_value(
    table: Mapping[str, Any],
    name: str,
    quantity: _Quantity,
    source: str | Path,
    default: float,
) -> float:
    if table.get(name) != THESIS_PAYLOAD:
        return _quantity(table, "load", name, quantity, default)
    try:
        payload = load_payload(source)
    except ParameterError as exc:
        raise ScenarioError(
            f"load.{name}", THESIS_PAYLOAD, f"the parameter set's [payload] is invalid: {exc}"
        ) from exc
    if payload is None:
        raise ScenarioError(
            f"load.{name}", THESIS_PAYLOAD,
            f"the parameter set {str(source)!r} has no [payload] table; "
            f"give {quantity.description}",
        )
    return float(getattr(payload, name))


def _load(
    data: Mapping[str, Any], source: str | Path
) -> tuple[Load, float, float]:
    """The load, and the ram's initial position (m) and velocity (m/s)."""
    table = _table(data, "", "load")
    kind = _kind(table, "load", tuple(_LOAD_KEYS))
    _check_keys(table, "load", _LOAD_KEYS[kind], f" with kind = {kind!r}")
    position = _quantity(table, "load", "position", _LENGTH, 0.0)
    if kind == "immobilized":
        return Immobilized(), position, 0.0
    if "mass" not in table:
        raise ScenarioError("load.mass", None, f"is missing; give mass = {_MASS.description}")
    velocity = _quantity(table, "load", "velocity", _VELOCITY, 0.0)
    try:
        load = _moving_load(kind, table, source)
    except ParameterError as exc:
        field = exc.field.removeprefix("load.")
        raise _rekey(exc, f"load.{field}", table.get(field, _MISSING)) from exc
    return load, position, velocity


def _moving_load(kind: str, table: Mapping[str, Any], source: str | Path) -> Load:
    """The load of a moving ram: a payload, a tethered payload or a free mass."""
    if kind == "free_mass":
        return FreeMass(
            mass=_quantity(table, "load", "mass", _PLAIN_MASS),
            position=_quantity(table, "load", "mass_position", _LENGTH, 0.0),
            velocity=_quantity(table, "load", "mass_velocity", _VELOCITY, 0.0),
            contact_stiffness=_quantity(table, "load", "contact_stiffness", _STIFFNESS),
            contact_damping=_quantity(table, "load", "contact_damping", _PLAIN_DAMPING, 0.0),
            side=_side(table),
        )
    mass = _payload_value(table, "mass", _MASS, source, 0.0)
    damping = _payload_value(table, "damping", _DAMPING, source, 0.0)
    force = _quantity(table, "load", "external_force", _FORCE, 0.0)
    if kind == "tethered":
        return TetheredPayload(
            mass=mass, damping=damping, external_force=force,
            stiffness=_quantity(table, "load", "stiffness", _STIFFNESS),
            rest_position=_quantity(table, "load", "rest_position", _LENGTH, 0.0),
        )
    return RigidPayload(mass=mass, damping=damping, external_force=force)


def _side(table: Mapping[str, Any]) -> int:
    side = table.get("side", 1)
    if isinstance(side, bool) or side not in (1, -1):
        raise ScenarioError(
            "load.side", side, "must be 1 (the mass on the +x side of the ram) or -1"
        )
    return int(side)


def _signal(value: Any, prefix: str, amplitude: _Quantity) -> Signal:
    """A signal from a unit string (a step at t = 0) or a table with a ``kind``."""
    if isinstance(value, str):
        try:
            return Step(amplitude=parse_quantity(value, amplitude.dimension, prefix), start=0.0)
        except ParameterError as exc:
            allowed = exc.allowed.replace(
                describe_dimension(amplitude.dimension), amplitude.description
            )
            raise ScenarioError(prefix, value, allowed) from exc
    if not isinstance(value, Mapping):
        raise ScenarioError(
            prefix, value,
            f"must be {amplitude.description} (a step at t = 0) or a table [{prefix}] "
            f"with kind = 'step' | 'pulse' | 'sine', not {_type_name(value)}",
        )
    table = dict(value)
    kind = _kind(table, prefix, tuple(_SIGNAL_KEYS))
    _check_keys(table, prefix, _SIGNAL_KEYS[kind], f" with kind = {kind!r}")
    amp = _quantity(table, prefix, "amplitude", amplitude)
    offset = _quantity(table, prefix, "offset", amplitude, 0.0)
    start = _quantity(table, prefix, "start", _TIME, 0.0)
    try:
        if kind == "step":
            return Step(amplitude=amp, start=start, offset=offset)
        if kind == "pulse":
            width = _quantity(table, prefix, "width", _TIME)
            return Pulse(amplitude=amp, start=start, width=width, offset=offset)
        frequency = _quantity(table, prefix, "frequency", _FREQUENCY)
        phase = _quantity(table, prefix, "phase", _ANGLE, 0.0)
        return Sine(amplitude=amp, frequency=frequency, phase=phase, offset=offset, start=start)
    except ScenarioError:
        raise
    except ParameterError as exc:
        raise _rekey(exc, _key(prefix, exc.field), table.get(exc.field, _MISSING)) from exc


@dataclass(frozen=True)
class _Loop:
    """One feedback loop of [control]: its gain written dimensional or dimensionless."""

    gain: str
    """Key of the dimensional gain, also the controller's field (``position_gain``)."""
    quantity: _Quantity
    dimensionless: str
    """Key of the thesis's dimensionless gain (``kx``)."""
    meaning: str
    """What the dimensionless gain is, for messages."""

    def key(self, table: Mapping[str, Any], required: bool) -> str | None:
        """The one of the two keys ``table`` gives; None for an optional loop left out."""
        one = (
            f"give {'exactly' if required else 'at most'} one of control.{self.gain} "
            f"(dimensional, e.g. {self.quantity.description.split(' such as ')[-1]}) and "
            f"control.{self.dimensionless} ({self.meaning})"
        )
        if self.gain in table and self.dimensionless in table:
            raise ScenarioError(
                f"control.{self.dimensionless}", table[self.dimensionless],
                f"is given together with control.{self.gain}; {one}",
            )
        if self.gain in table:
            return self.gain
        if self.dimensionless in table:
            return self.dimensionless
        if required:
            raise ScenarioError(f"control.{self.gain}", None, f"is missing; {one}")
        return None


_POSITION_LOOP = _Loop(
    "gain", _GAIN, "kx", "dimensionless k_x = K_a K_x x*/I*, eq. 3.32, e.g. 1.3"
)
# Eq. B.1: the position loop is required, velocity and force loops are optional (gain 0).
_FEEDBACK_LOOPS = (
    _Loop("position_gain", _GAIN, "kx", "dimensionless k_x = K_a K_x x*/I*, B.3, e.g. 1.7"),
    _Loop("velocity_gain", _VELOCITY_GAIN, "kv", "dimensionless k_v = K_a K_v v*/I*, B.3"),
    _Loop("force_gain", _FORCE_GAIN, "kf", "dimensionless k_f = K_a K_F A_p P*/I*, B.3"),
)


def _command(table: Mapping[str, Any]) -> Signal:
    """The command position x_set of a closed loop, a signal in metres."""
    if "command" not in table:
        raise ScenarioError(
            "control.command", None,
            'is missing; give command = "1 in" (a step at t = 0) or a [control.command] table '
            "with kind = 'step' | 'pulse' | 'sine'",
        )
    return _signal(table["command"], "control.command", _LENGTH)


def _position_controller(table: Mapping[str, Any], params: ActuatorParameters) -> Controller:
    key = _POSITION_LOOP.key(table, required=True)
    command = _command(table)
    try:
        if key == "gain":
            return PositionFeedback(command, _quantity(table, "control", "gain", _GAIN))
        ref = reference_variables(params)
        kx = _quantity(table, "control", "kx", _RATIO)
        return PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    except ScenarioError:
        raise
    except ParameterError as exc:
        raise _rekey(exc, f"control.{key}", table[key]) from exc


def _feedback_controller(table: Mapping[str, Any], params: ActuatorParameters) -> Controller:
    keys = {loop: loop.key(table, required=loop is _FEEDBACK_LOOPS[0]) for loop in _FEEDBACK_LOOPS}
    command = _command(table)
    dimensional = {
        loop.gain: _quantity(table, "control", key, loop.quantity)
        for loop, key in keys.items()
        if key == loop.gain
    }
    dimensionless = {
        key: _quantity(table, "control", key, _RATIO)
        for loop, key in keys.items()
        if key == loop.dimensionless
    }
    try:
        # The controller itself converts and checks both kinds of gain (its errors name
        # control.kx ... control.force_gain, the scenario's own keys). Loops written
        # dimensional replace what the conversion gave them (k_x = 1 stands in for an absent kx).
        scaled = PositionVelocityForceFeedback.from_dimensionless(
            command, **{"kx": 1.0, **dimensionless}, reference=reference_variables(params)
        )
        return replace(scaled, **dimensional)
    except ParameterError as exc:
        raise _rekey(exc, exc.field, _written({"control": table}, exc.field)) from exc


_IMPEDANCE_LOOPS = (
    _Loop("stiffness", _STIFFNESS, "kx", "dimensionless k_x = K_x/K*, B.5, e.g. 2"),
    _Loop("damping", _PLAIN_DAMPING, "kv", "dimensionless k_v = K_v/b*, B.5"),
    _Loop("force_gain", _FORCE_GAIN, "kf", "dimensionless k_f = K_a K_F A_p P*/I*, B.3"),
)


def _impedance_controller(table: Mapping[str, Any], params: ActuatorParameters) -> Controller:
    ref = reference_variables(params)
    per_unit = {"kx": ref.stiffness, "kv": ref.damping, "kf": ref.current / ref.force}
    values = {}
    for loop in _IMPEDANCE_LOOPS:  # the damping loop may be left out (K_v = 0)
        key = loop.key(table, required=loop is not _IMPEDANCE_LOOPS[1])
        if key == loop.gain:
            values[loop.gain] = _quantity(table, "control", key, loop.quantity)
        elif key is not None:
            values[loop.gain] = _quantity(table, "control", key, _RATIO) * per_unit[key]
    command = _command(table)
    try:
        return ImpedanceController(
            command, **values,
            velocity_setpoint=_quantity(table, "control", "velocity_setpoint", _VELOCITY, 0.0),
        )
    except ParameterError as exc:
        # The controller names its own field; the file may have written the dimensionless key.
        name = exc.field.removeprefix("control.")
        written = next(
            (loop.dimensionless for loop in _IMPEDANCE_LOOPS
             if loop.gain == name and loop.dimensionless in table),
            name,
        )
        raise _rekey(exc, f"control.{written}", table.get(written, _MISSING)) from exc


def _controller(data: Mapping[str, Any], params: ActuatorParameters) -> Controller:
    table = _table(data, "", "control")
    kind = _kind(table, "control", tuple(_CONTROL_KEYS))
    _check_keys(table, "control", _CONTROL_KEYS[kind], f" with kind = {kind!r}")
    if kind == "open_loop":
        if "current" not in table:
            raise ScenarioError(
                "control.current", None,
                'is missing; give current = "10 mA" (a step at t = 0) or a [control.current] '
                "table with kind = 'step' | 'pulse' | 'sine'",
            )
        return OpenLoop(_signal(table["current"], "control.current", _CURRENT))
    if kind == "position":
        return _position_controller(table, params)
    if kind == "impedance":
        return _impedance_controller(table, params)
    return _feedback_controller(table, params)


def _initial(
    data: Mapping[str, Any], params: ActuatorParameters, position: float, velocity: float
) -> InitialState:
    table = _optional_table(data, "", "initial") or {}
    _check_keys(table, "initial", _INITIAL_KEYS)
    null = NULL_PRESSURE_FRACTION * params.supply_pressure
    return InitialState(
        pressure_left=_quantity(table, "initial", "pressure_left", _PRESSURE, null),
        pressure_right=_quantity(table, "initial", "pressure_right", _PRESSURE, null),
        position=position,
        velocity=velocity,
        spool_position=_quantity(table, "initial", "spool_position", _LENGTH, 0.0),
    )


def _solver(data: Mapping[str, Any], duration: float) -> RK4:
    step = None
    if "step" in data:
        step = _positive(data, "", "step", _TIME)
        if step > duration:
            raise ScenarioError(
                "step", data["step"],
                f"must not exceed the duration ({data['duration']!r}); a fixed RK4 step is "
                'typically some microseconds, e.g. "20 us"',
            )
    record = _positive(data, "", "record_interval", _TIME) if "record_interval" in data else None
    return RK4(step=step, record_interval=record)


def _simulation(
    data: Mapping[str, Any],
    params: ActuatorParameters,
    load: Load,
    controller: Controller,
    initial: InitialState,
) -> Simulation:
    try:
        return Simulation(params, load, controller, initial)
    except ParameterError as exc:
        key = _INITIAL_FIELD_KEYS.get(exc.field, exc.field)
        raise _rekey(exc, key, _written(data, key)) from exc


# --- entry points -----------------------------------------------------------------------------


def parse_scenario(data: Mapping[str, Any], base_dir: Path | None = None) -> Scenario:
    """Build a :class:`Scenario` from a parsed scenario document (e.g. ``tomllib`` output).

    ``base_dir`` is the folder that relative parameter-file paths in ``actuator.parameters``
    are taken from (the scenario file's folder); None means the working directory. Values are
    converted to SI. Raises :class:`ScenarioError` naming the dotted key on any problem.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError("scenario", data, f"must be a table of keys, not {_type_name(data)}")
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
    _check_keys(data, "", _TOP_KEYS)
    for section in ("actuator", "load", "control"):
        _table(data, "", section)
    duration = _positive(data, "", "duration", _TIME)
    solver = _solver(data, duration)
    params, source = _actuator(data, base_dir)
    load, position, velocity = _load(data, source)
    controller = _controller(data, params)
    initial = _initial(data, params, position, velocity)
    simulation = _simulation(data, params, load, controller, initial)
    if solver.step is None:
        step = simulation.default_step()
        if step > duration:
            raise ScenarioError(
                "duration", data["duration"],
                f"is shorter than the default RK4 step ({step:.3g} s); give a longer duration "
                "or a smaller step",
            )
    return Scenario(simulation=simulation, duration=duration, solver=solver)


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file into a :class:`Scenario` (SI values, ``source`` set).

    Relative paths of parameter files inside it are taken from the file's folder. Raises
    :class:`ScenarioError` if the file is missing, unreadable, not TOML, or any key in it is
    wrong; the message names the dotted key and the file.
    """
    if not isinstance(path, str | Path):
        raise ScenarioError("scenario", path, "must be a path to a .toml scenario file")
    file = Path(path).expanduser()
    try:
        text = file.read_bytes().decode("utf-8")
    except FileNotFoundError as exc:
        raise ScenarioError("scenario", str(file), "no such scenario file") from exc
    except IsADirectoryError as exc:
        raise ScenarioError("scenario", str(file), "is a folder, not a scenario file") from exc
    except UnicodeDecodeError as exc:
        raise ScenarioError("scenario", str(file), f"is not UTF-8 text ({exc})") from exc
    except OSError as exc:
        raise ScenarioError("scenario", str(file), f"cannot be read ({exc})") from exc
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("scenario", str(file), f"is not a valid TOML file ({exc})") from exc
    try:
        scenario = parse_scenario(data, base_dir=file.resolve().parent)
    except ScenarioError as exc:
        raise ScenarioError(exc.field, exc.value, f"{exc.allowed} (in {file})") from exc
    return Scenario(scenario.simulation, scenario.duration, scenario.solver, source=file)
