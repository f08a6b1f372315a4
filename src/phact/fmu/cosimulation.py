"""A scenario as a co-simulation slave: parameters, inputs and outputs, stepped by phact's RK4.

This is the FMU's model without FMI (``phact.fmu.slave`` wraps it for pythonfmu): a scenario
document becomes named variables with SI units, and ``do_step`` advances the scenario's
simulation over one communication step of the importer with phact's compiled fixed-step RK4
at the step ``phact simulate`` would take (the scenario's ``step``, else the simulation's
default step shortened to divide its record interval). The RK4 steps lie on one grid from the
start time, whatever the communication step: a communication point between grid points is
reached by a partial step, and the next step goes back to the grid, so an FMU run on its own
steps exactly as ``phact simulate`` does, and a run at any communication step differs from it
only by the partial steps' local errors.

Inputs are added to what the scenario itself drives and held over each communication step
(zero-order hold, as an FMI 2.0 co-simulation importer gives them): left at their start value
of zero, the FMU follows the scenario's own signal.

- ``servo_current`` (A, open loop) or ``position_setpoint`` (m, the closed loops): added to
  the controller's signal (its ``offset``), the current of eq. 3.22 or the command x_set;
- ``velocity_setpoint`` (m/s, the impedance controller of eq. 5.11): added to its v_set;
- ``external_force`` (N, along +x): added to the load's constant force (a payload's F_ext, a
  tethered payload's push, a shaken payload's steady part). An immobilized ram's clamp or a
  free mass leaves it no place, so those FMUs have no such input.

Parameters are the actuator parameter set's fields (SI, start values the scenario's); changed
before the first step they rebuild the scenario as its ``[actuator]`` overrides would, with the
same checks.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from phact.control import Controller, ImpedanceController, OpenLoop
from phact.engine import RK4
from phact.errors import ParameterError, PhysicalRangeError, ScenarioError
from phact.loads import Load
from phact.parameters import ACTUATOR_FIELDS
from phact.scenario import Scenario, parse_scenario
from phact.signals import Signal, Tabulated
from phact.simulation import Simulation
from phact.system import OUTPUT_NAMES, parameter_vector

__all__ = ["INPUTS", "OUTPUTS", "CoSimulation", "Variable", "check_carried", "driven",
           "input_names"]

# Components the FMU can carry are phact's own: the FMU's Python imports phact, never the
# module of a kind registered by the user's own code.
_PHACT_MODULES = "phact."

OUTPUTS: tuple[tuple[str, str, str], ...] = (
    ("position", "m", "ram position x (0 = centred, + enlarges the left chamber)"),
    ("velocity", "m/s", "ram velocity v"),
    ("pressure_left", "Pa", "left chamber pressure P_L, absolute"),
    ("pressure_right", "Pa", "right chamber pressure P_R, absolute"),
    ("spool_position", "m", "servovalve spool position z"),
    ("current", "A", "servo current I reaching the valve"),
    ("piston_force", "N", "pneumatic piston force A_p (P_L - P_R)"),
    ("sensor_force", "N", "force at the load cell F_td"),
    ("friction_force", "N", "friction force on the ram"),
)
"""(name, SI unit, description) of every output: the channels of ``phact simulate``."""

INPUTS: dict[str, tuple[str, str]] = {
    "servo_current": ("A", "servo current added to the scenario's current signal"),
    "position_setpoint": ("m", "set-point x_set added to the scenario's command"),
    "velocity_setpoint": ("m/s", "velocity set-point v_set added to the scenario's"),
    "external_force": ("N", "external force along +x added to the load's own"),
}
"""(SI unit, description) of every input an FMU may have (:func:`input_names` says which)."""

_FORCE_FIELDS = ("external_force", "force_offset")
"""A load's field of a constant force along +x, in the order looked for."""


@dataclass(frozen=True)
class Variable:
    """One FMU variable: its name, causality, SI unit ('' dimensionless) and start value."""

    name: str
    causality: str
    """"parameter", "input" or "output"."""
    unit: str
    start: float | bool | None
    description: str

    @property
    def boolean(self) -> bool:
        """True for a Boolean variable (a parameter such as ``damper_installed``)."""
        return isinstance(self.start, bool)


def _carried(kind_of: str, component: object) -> None:
    module = type(component).__module__
    if not module.startswith(_PHACT_MODULES):
        kind = getattr(component, "KIND", type(component).__name__)
        raise ScenarioError(
            f"{kind_of}.kind", kind,
            f"is registered by {module!r}, not by phact: the FMU's Python imports only phact, "
            "so it cannot carry this kind; give a built-in kind (`phact kinds` lists them)",
        )


def check_carried(scenario: Scenario) -> None:
    """ScenarioError naming the key if ``scenario`` holds a kind the FMU cannot carry: one
    that is not phact's own (the importing Python would not know it), or a signal with no
    offset for the FMU's input to be added to."""
    simulation = scenario.simulation
    _carried("load", simulation.load)
    _carried("control", simulation.controller)
    # An extension slot is an installed package's by definition (phact.slots): ignoring it
    # would give the run without it.
    for name, component in simulation.extensions.items():
        raise ScenarioError(
            name, getattr(component, "KIND", type(component).__name__),
            f"fills the slot {name!r} of {type(component).__module__!r}, not of phact: the "
            "FMU's Python imports only phact, so it cannot carry it; leave the "
            f"[{name}] table out, or leave out --python for the native FMU, which carries it",
        )
    signal = simulation.controller.signal
    _carried("control.signal", signal)
    if not (hasattr(signal, "offset") or isinstance(signal, Tabulated)):
        raise ScenarioError(
            "control.signal.kind", getattr(signal, "KIND", type(signal).__name__),
            "has no offset for the FMU's set-point input to be added to; give a step, "
            "pulse or sine",
        )


def _shifted(signal: Signal, by: float) -> Signal:
    """``signal`` plus ``by`` at every instant."""
    if by == 0.0:
        return signal
    if isinstance(signal, Tabulated):
        return replace(signal, values=np.asarray(signal.values) + by)
    return replace(signal, offset=signal.offset + by)


def _force_field(load: Load) -> str | None:
    return next((name for name in _FORCE_FIELDS if hasattr(load, name)), None)


def input_names(simulation: Simulation) -> tuple[str, ...]:
    """The inputs the FMU of ``simulation`` has: the servo current (open loop) or the
    position set-point, the velocity set-point of an impedance controller, and the external
    force where the load has a constant force to add it to."""
    names = ["servo_current" if isinstance(simulation.controller, OpenLoop)
             else "position_setpoint"]
    if isinstance(simulation.controller, ImpedanceController):
        names.append("velocity_setpoint")
    if _force_field(simulation.load) is not None:
        names.append("external_force")
    return tuple(names)


def driven(simulation: Simulation, values: Mapping[str, float]) -> tuple[Load, Controller]:
    """The load and controller of ``simulation`` with the inputs ``values`` (by name, SI)
    added to what the scenario drives: the signal's offset, v_set, the load's force."""
    controller: Controller = simulation.controller
    drive = values.get("servo_current", values.get("position_setpoint", 0.0))
    controller = replace(controller, signal=_shifted(controller.signal, drive))
    if values.get("velocity_setpoint", 0.0) != 0.0:
        controller = replace(controller, velocity_setpoint=(
            controller.velocity_setpoint + values["velocity_setpoint"]))
    load = simulation.load
    field = _force_field(load)
    if field is not None and values.get("external_force", 0.0) != 0.0:
        load = replace(load, **{field: getattr(load, field) + values["external_force"]})
    return load, controller


def _parameter_text(value: float | bool, unit: str) -> str | float | bool:
    """A parameter's SI value as a scenario's ``[actuator]`` override writes it."""
    if isinstance(value, bool) or not unit:
        return value
    return f"{value!r} {unit}"


class CoSimulation:
    """One scenario as a co-simulation slave: set parameters and inputs, ``do_step``, read
    outputs (SI). ``document`` is the scenario's parsed TOML, ``base_dir`` the folder its
    relative parameter file is taken from."""

    def __init__(self, document: Mapping[str, Any], base_dir: Path | None = None) -> None:
        self._document = dict(document)
        self._base_dir = base_dir
        self.scenario = parse_scenario(self._document, base_dir)
        check_carried(self.scenario)
        self.variables = self._variables()
        self._values: dict[str, float | bool] = {
            v.name: v.start for v in self.variables if v.start is not None
        }
        self._outputs = dict.fromkeys((name for name, _, _ in OUTPUTS), 0.0)
        self._started = False

    # ----- the interface -----------------------------------------------------------------

    @property
    def inputs(self) -> tuple[str, ...]:
        """The input names this scenario's FMU has."""
        return input_names(self.scenario.simulation)

    def _variables(self) -> tuple[Variable, ...]:
        actuator = self.scenario.simulation.actuator
        parameters = tuple(
            Variable(f"actuator.{spec.name}", "parameter", spec.si_unit,
                     bool(getattr(actuator, spec.name)) if spec.constraint == "bool"
                     else float(getattr(actuator, spec.name)), spec.description)
            for spec in ACTUATOR_FIELDS
        )
        inputs = tuple(Variable(name, "input", INPUTS[name][0], 0.0, INPUTS[name][1])
                       for name in self.inputs)
        outputs = tuple(Variable(name, "output", unit, None, text)
                        for name, unit, text in OUTPUTS)
        return parameters + inputs + outputs

    def get(self, name: str) -> float | bool:
        """The value of a variable (SI): an output as of the last communication point."""
        if name in self._outputs:
            return self._outputs[name]
        return self._values[name]

    def set(self, name: str, value: float | bool) -> None:
        """Set a parameter (before the first step) or an input (held until the next step)."""
        if name not in self._values:
            raise ParameterError(name, value, "is not a parameter or an input of this FMU")
        if name.startswith("actuator.") and self._started:
            raise ParameterError(name, value, "is a fixed parameter: set it before the run")
        if not isinstance(value, bool) and not math.isfinite(float(value)):
            raise ParameterError(name, value, "must be a finite number (SI units)")
        self._values[name] = value

    # ----- the run -----------------------------------------------------------------------

    def start(self, time: float = 0.0) -> None:
        """Rebuild the scenario with the parameters set, and take the state at ``time`` s."""
        changed = {
            v.name.removeprefix("actuator."): _parameter_text(self._values[v.name], v.unit)
            for v in self.variables
            if v.causality == "parameter" and self._values[v.name] != v.start
        }
        if changed:
            document = {**self._document,
                        "actuator": {**self._document["actuator"], **changed}}
            self.scenario = parse_scenario(document, self._base_dir)
        scenario = self.scenario
        simulation = scenario.simulation
        self.solver = scenario.solver.for_run(
            simulation.default_step(), scenario.duration, scenario.recording
        )
        self.step_size: float = self.solver.step
        self._kernels = simulation.kernels
        self._state = simulation.state_vector()
        self._modes = simulation.mode_vector()
        self._start_time = float(time)
        self.time = float(time)
        self._applied: tuple[float, ...] | None = None
        self._parameters = self._parameter_vector()
        self._started = True
        self._advance(self.time, 0, self.step_size)

    def _parameter_vector(self) -> np.ndarray:
        """The parameter array with the inputs added (rebuilt only when they change)."""
        applied = tuple(float(self._values[name]) for name in self.inputs)
        if applied == self._applied:
            return self._parameters
        simulation = self.scenario.simulation
        load, controller = driven(simulation, dict(zip(self.inputs, applied, strict=True)))
        self._applied = applied
        self._parameters = parameter_vector(simulation.actuator, load, controller)
        return self._parameters

    def do_step(self, current_time: float, step_size: float) -> None:
        """Advance from ``current_time`` by ``step_size`` s (any positive length) with the
        inputs as set; PhysicalRangeError if the run leaves its physical range."""
        if not self._started:
            self.start(current_time)
        if not step_size > 0.0:
            raise ParameterError("step_size", step_size, "must be a positive time, s")
        h = self.step_size
        tiny = 1e-9 * h
        if abs(current_time - self.time) > tiny:
            raise ParameterError(
                "current_time", current_time,
                f"must be where the last step ended, t = {self.time:.9g} s: the FMU cannot "
                "go back or skip ahead (it cannot get and set its state)",
            )
        self._parameters = self._parameter_vector()
        target = self.time + step_size
        while target - self.time > tiny:
            steps_done = (self.time - self._start_time) / h
            grid = round(steps_done)
            if abs(steps_done - grid) * h <= tiny:
                # On the grid: whole steps to the last grid point before the target, then
                # (if the target is between grid points) a partial step to it.
                whole = math.floor((target - self._start_time) / h + 1e-9) - grid
                if whole >= 1:
                    self._advance(self._start_time + grid * h, whole, h)
                    self.time = self._start_time + (grid + whole) * h
                else:
                    self._advance(self.time, 1, target - self.time)
                    self.time = target
            else:
                # Off the grid (after a partial step): back onto it, or to the target first.
                following = self._start_time + math.ceil(steps_done) * h
                end = following if following <= target + tiny else target
                self._advance(self.time, 1, end - self.time)
                self.time = end

    def _advance(self, time: float, steps: int, step: float) -> None:
        raw = RK4(step=self.step_size).resume(
            self._kernels, self._state, self._modes, self._parameters, time, steps, step
        )
        row = raw.outputs[-1]
        if raw.failed:
            raise PhysicalRangeError(
                f"the run left its physical range at t = {row[0]:.6g} s (a chamber or a "
                "line emptied below vacuum, or a state became NaN): check the inputs and the "
                "parameters, or give the scenario a smaller step"
            )
        self._state, self._modes = raw.final_state, raw.final_modes
        for name in self._outputs:
            self._outputs[name] = float(row[OUTPUT_NAMES.index(name)])

    def outputs(self) -> dict[str, float]:
        """Every output (SI) as of the last communication point."""
        return dict(self._outputs)

