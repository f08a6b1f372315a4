"""A scenario's native FMU as data: its variables, and the arrays its machine code starts from.

Everything here is read off the :class:`~phact.simulation.Simulation` that ``phact simulate``
runs for the scenario: the parameter array (``phact.system.parameter_vector``), the initial
state and modes, the RK4 step (``RK4.for_run``) and the recorded channels. The FMU's C layer
keeps these arrays and hands them to the compiled kernels; what its variables are is
expressed in them:

- an **output** is a column of the recorded row (``phact simulate``'s channels);
- an **input** is added to the parameter array at the places where the Python FMU adds it
  (``phact.fmu.cosimulation.driven``: the signal's offset, v_set, the load's force), found
  by building the array with the input at 0 and at 1 and checked to be that sum;
- a **tunable parameter** is one element of the parameter array: a field of the load, the
  controller or its signal (the payload, the gains, the set-points) that the compiled system
  reads as it is. Each is found by changing the field (``dataclasses.replace``, so the
  component checks it) and keeping it only if exactly that element changes, to exactly the
  new value, and the initial state and modes do not. Its sign is what the component accepts
  (probed with zero and a negative value), which the C layer checks when it is set;
- the **states**, their **derivatives** and the six **event indicators** (the system's guard
  functions) serve Model Exchange.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from phact.components import Component, Key
from phact.errors import ParameterError, ScenarioError
from phact.fmu.cosimulation import INPUTS, OUTPUTS, driven, input_names
from phact.model import actuator as model
from phact.scenario import Scenario
from phact.signals import Tabulated
from phact.simulation import Simulation
from phact.system import OUTPUT_NAMES, parameter_vector, state_parts
from phact.units import ureg

__all__ = ["KINDS", "NativeModel", "NativeVariable", "native_model"]

KINDS = ("time", "output", "input", "parameter", "state", "derivative", "indicator")
"""What a variable is, in the order of ``csource/phact_data.h``'s PhactKind."""

_SI = {"[mass]": "kg", "[length]": "m", "[time]": "s", "[current]": "A", "[force]": "N",
       "[pressure]": "Pa", "[temperature]": "K"}
"""The SI unit of each pint dimension a component's key is written in."""

_ACTUATOR_STATE_UNITS = ("m", "m/s", "Pa", "Pa", "m")


@dataclass(frozen=True)
class NativeVariable:
    """One variable of the native FMU: its name, what it is (:data:`KINDS`), which one of
    its kind (``index``: a column, an input, an element of the parameter array, a state, a
    guard), SI unit ('' dimensionless), description and start value."""

    name: str
    kind: str
    index: int
    unit: str
    description: str
    start: float | None = None
    sign: str = "any"
    """A tunable parameter's allowed values: "any" finite, "non_negative", "positive"."""


@dataclass(frozen=True)
class NativeModel:
    """What a native FMU carries: its variables (value reference = position) and arrays."""

    variables: tuple[NativeVariable, ...]
    parameters: np.ndarray
    """The parameter array the kernels read, SI (tunable parameters at their start)."""
    state: np.ndarray
    modes: np.ndarray
    nominals: np.ndarray
    """Each state's typical magnitude (``Simulation.state_scale``), for Model Exchange."""
    input_targets: tuple[tuple[int, ...], ...]
    """Where each input is added to the parameter array, in the order of the inputs."""
    step: float
    """The RK4 step ``phact simulate`` takes for the scenario, s."""
    plan: np.ndarray
    """The linear plan of a run at ``step`` (``phact.engine.exponential``: a line's waves
    stepped exactly), with the step appended (as ``phact_advance`` reads it: a partial step, of
    another length, is taken by RK4 in sub-steps short enough for the waves). The tunable
    parameters (payload, gains, set-points) leave it as it is."""
    stop_time: float
    output_interval: float
    """The default experiment's communication step: the scenario's record interval, s."""
    n_outputs: int
    n_guards: int

    def of_kind(self, kind: str) -> tuple[NativeVariable, ...]:
        """The variables of one kind, in value-reference order."""
        return tuple(v for v in self.variables if v.kind == kind)


def _unit_of(key: Key | None, signal_unit: str) -> str:
    """The SI unit a key's value is held in ('' dimensionless)."""
    if key is None or key.quantity is None:
        return ""
    dimension = key.quantity.dimension
    if not dimension:
        return signal_unit if key.quantity.description.startswith("a value in the unit") else ""
    unit = dimension
    for name, symbol in _SI.items():
        unit = unit.replace(name, symbol)
    return unit


def _per_second(unit: str) -> str:
    """The unit of a rate of a quantity in ``unit``: ``m/s`` -> ``m/s**2``."""
    return format(ureg.Unit(f"({unit})/s" if unit else "1/s"), "~C")


def _keys_by_field(component: Component) -> dict[str, Key]:
    return {key.target: key for key in component.scenario_keys()}


def _rebuilt(simulation: Simulation, where: str, component: Component) -> Simulation:
    """``simulation`` with the component at ``where`` ("load", "control",
    "control.signal") replaced."""
    if where == "load":
        return replace(simulation, load=component)
    if where == "control":
        return replace(simulation, controller=component)
    return replace(simulation, controller=replace(simulation.controller, signal=component))


def _arrays(simulation: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (parameter_vector(simulation.actuator, simulation.load, simulation.controller,
                             simulation.extensions),
            simulation.state_vector(), simulation.mode_vector())


def _accepts(simulation: Simulation, where: str, component: Component, name: str,
             value: float) -> Simulation | None:
    """The simulation with ``name`` of ``component`` set to ``value``, or None if the
    component (or the simulation) refuses it."""
    try:
        return _rebuilt(simulation, where, replace(component, **{name: value}))
    except (ParameterError, ValueError, TypeError):
        return None


def _element_of(simulation: Simulation, where: str, component: Component,
                name: str) -> int | None:
    """The one element of the parameter array that is the field ``name`` of ``component``,
    or None if the compiled system reads it otherwise (or it changes the initial state)."""
    value = float(getattr(component, name))
    trial = value * 1.25 if value != 0.0 else 1.0
    changed = _accepts(simulation, where, component, name, trial)
    if changed is None:
        return None
    before, after = _arrays(simulation), _arrays(changed)
    if before[0].shape != after[0].shape:
        return None
    moved = np.flatnonzero(before[0] != after[0])
    if (moved.size != 1 or after[0][moved[0]] != trial or before[0][moved[0]] != value
            or not np.array_equal(before[1], after[1]) or not np.array_equal(before[2], after[2])):
        return None
    return int(moved[0])


def _sign(simulation: Simulation, where: str, component: Component, name: str) -> str:
    magnitude = abs(float(getattr(component, name))) or 1.0
    if _accepts(simulation, where, component, name, -magnitude) is not None:
        return "any"
    if _accepts(simulation, where, component, name, 0.0) is not None:
        return "non_negative"
    return "positive"


def _signal_key(simulation: Simulation) -> Key | None:
    return next((key for key in simulation.controller.scenario_keys() if key.signal), None)


def _tunables(simulation: Simulation) -> list[NativeVariable]:
    """The fields of the load, the controller and its signal that are one element of the
    parameter array each (the payload, the gains, the set-points), as tunable parameters."""
    signal_key = _signal_key(simulation)
    signal_unit = _unit_of(signal_key, "")
    signal_name = signal_key.name if signal_key is not None else "signal"
    parts: list[tuple[str, str, Component]] = [
        ("load", "load", simulation.load),
        ("control", "control", simulation.controller),
        ("control.signal", f"control.{signal_name}", simulation.controller.signal),
    ]
    found: list[NativeVariable] = []
    for where, prefix, component in parts:
        if isinstance(component, Tabulated):
            continue  # a table of values, not a field of one number
        keys = _keys_by_field(component)
        numbers = {f.name for f in fields(component)
                   if isinstance(getattr(component, f.name), int | float)
                   and not isinstance(getattr(component, f.name), bool)}
        for name in dict.fromkeys(component.PACKED):
            if name not in numbers or not math.isfinite(float(getattr(component, name))):
                continue
            key = keys.get(name)
            if key is None or key.quantity is None or key.signal or key.numbers:
                continue
            element = _element_of(simulation, where, component, name)
            if element is None:
                continue
            found.append(NativeVariable(
                f"{prefix}.{name}", "parameter", element, _unit_of(key, signal_unit),
                key.doc, float(getattr(component, name)),
                _sign(simulation, where, component, name),
            ))
    return found


def _input_targets(simulation: Simulation, name: str) -> tuple[int, ...]:
    """The elements of the parameter array an input is added to (checked to be a sum)."""
    base = parameter_vector(simulation.actuator, *driven(simulation, {}), simulation.extensions)
    pushed = parameter_vector(simulation.actuator, *driven(simulation, {name: 1.0}),
                              simulation.extensions)
    if base.shape != pushed.shape:
        raise ScenarioError(name, None, "changes the composition: the FMU cannot carry it")
    moved = np.flatnonzero(base != pushed)
    difference = pushed[moved] - base[moved]
    if moved.size == 0 or not np.allclose(difference, 1.0, rtol=0.0,
                                          atol=1e-12 * max(1.0, float(np.max(np.abs(base))))):
        raise ScenarioError(
            "control.signal.kind", name,
            "has no offset for the FMU's input to be added to; give a step, pulse, sine or "
            "table",
        )
    return tuple(int(i) for i in moved)


def _states(simulation: Simulation) -> list[tuple[str, str]]:
    names = list(model.STATE_NAMES)
    units = list(_ACTUATOR_STATE_UNITS)
    for part in state_parts(simulation.actuator, simulation.load, simulation.controller,
                            simulation.extensions):
        names += part.STATE_NAMES
        units += [u if u not in ("1", None) else "" for u in
                  (part.STATE_UNITS or ("",) * part.N_STATES)]
    seen: dict[str, int] = {}
    unique = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        unique.append(name if seen[name] == 1 else f"{name}_{seen[name]}")
    return list(zip(unique, units, strict=True))


def native_model(scenario: Scenario) -> NativeModel:
    """The native FMU's variables and arrays for ``scenario`` (a loaded scenario file)."""
    simulation = scenario.simulation
    solver = scenario.solver.for_run(simulation.default_step(), scenario.duration,
                                     scenario.recording)
    record_every = max(1, round(scenario.recording.spacing(scenario.duration) / solver.step))
    parameters, state, modes = _arrays(simulation)
    kernels = simulation.kernels
    n_outputs = kernels.n_outputs(parameters)
    variables = [NativeVariable("time", "time", 0, "s", "simulation time")]
    variables += [NativeVariable(name, "output", OUTPUT_NAMES.index(name), unit, text)
                  for name, unit, text in OUTPUTS]
    names = input_names(simulation)
    variables += [NativeVariable(name, "input", i, INPUTS[name][0], INPUTS[name][1], 0.0)
                  for i, name in enumerate(names)]
    variables += _tunables(simulation)
    states = _states(simulation)
    variables += [NativeVariable(f"state.{name}", "state", i, unit,
                                 f"continuous state {name} (Model Exchange)", float(state[i]))
                  for i, (name, unit) in enumerate(states)]
    variables += [NativeVariable(f"der(state.{name})", "derivative", i, _per_second(unit),
                                 f"rate of {name}")
                  for i, (name, unit) in enumerate(states)]
    variables += [NativeVariable(f"event_indicator[{i}]", "indicator", i, "",
                                 "guard function of the stick/slip, end-stop, pressure, "
                                 "signal-jump and load events")
                  for i in range(kernels.n_guards)]
    return NativeModel(
        variables=tuple(variables),
        parameters=parameters, state=state, modes=modes,
        nominals=simulation.state_scale(),
        input_targets=tuple(_input_targets(simulation, name) for name in names),
        step=float(solver.step),
        plan=np.append(solver._plan(kernels, parameters, solver.step), solver.step),
        stop_time=float(scenario.duration),
        output_interval=float(record_every * solver.step),
        n_outputs=n_outputs, n_guards=kernels.n_guards,
    )
