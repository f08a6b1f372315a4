"""phact: model, simulate and design the impedance control of pneumatic/hydraulic actuators.

``import phact`` gives the names a user needs (``__all__``, documented in docs/api.md): the
parameter sets, the components (loads, controllers, signals), ``Simulation`` and its solvers,
scenario files and sweeps of them, the linear analysis, the virtual tests of the non-linear
model, identification of its parameters from measured records, an actuator's datasheet and
designs optimized to a specification of its figures, and ``reproduce``. Each is
loaded the first time it is used, so ``import phact`` itself is quick; every other module of
the package is phact's own and may change between versions.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_PUBLIC = {
    # parameter sets (data)
    "phact.parameters": (
        "THESIS_SET", "ActuatorParameters", "LinearParameters", "Payload",
        "available_parameter_sets", "dimensionless_parameters", "load_linear_parameters",
        "load_parameter_set", "load_payload", "reference_variables",
    ),
    "phact.units": ("convert",),
    # components
    "phact.loads": (
        "FreeMass", "Immobilized", "Load", "RigidPayload", "ShakenPayload", "TetheredPayload",
    ),
    "phact.control": (
        "Controller", "ImpedanceController", "OpenLoop", "PositionFeedback",
        "PositionVelocityForceFeedback",
    ),
    "phact.signals": ("Pulse", "Signal", "Sine", "Step", "Tabulated"),
    "phact.system": ("kinds",),
    # simulating
    "phact.simulation": ("InitialState", "Simulation", "cluster_executor", "run_batch"),
    "phact.result": ("SimulationResult",),
    "phact.engine": ("RK4", "Recording", "ScipyReference", "Solver"),
    "phact.scenario": ("Scenario", "load_scenario", "parse_scenario"),
    "phact.sweeps": ("sweep",),
    # the linear model and its analysis (chapter 4, Section 5.4)
    "phact.model.linear": ("closed_loop", "loop_transfer_function", "open_loop"),
    "phact.analysis.linear.linearize": ("OperatingPoint", "linearize"),
    "phact.analysis.linear.stability": ("critical_gain",),
    "phact.analysis.linear.impedance": (
        "critical_force_gain", "impedance_closed_loop", "port_static_stiffness",
    ),
    "phact.analysis.linear.passivity": ("actuator_port", "continuous_margin", "z_width"),
    "phact.analysis.linear.frf_data": ("read_frequency_response",),
    "phact.analysis.linear.frf_fit": ("fit_velocity_response",),
    # the non-linear model on a virtual test bench (chapter 5)
    "phact.analysis.laws.air_spring": ("natural_stiffness",),
    "phact.analysis.testbench.frequency_test": ("simulate_frequency_response",),
    "phact.analysis.testbench.stiffness_test": ("measure_stiffness",),
    "phact.analysis.testbench.damping_test": ("measure_damping",),
    "phact.analysis.testbench.impedance_test": ("measure_impedance",),
    "phact.analysis.testbench.impedance_map": ("impedance_map",),
    # identification: parameters fitted to measured records
    "phact.analysis.identify": (
        "Identification", "RecordSetup", "frequency_experiment", "identify",
        "read_time_series", "time_series_experiment", "write_identified_set",
    ),
    # an actuator's datasheet, and designs optimized to a specification of its figures
    "phact.analysis.datasheet": ("Datasheet", "datasheet"),
    "phact.optimization": ("Optimization", "optimize", "write_optimized"),
    "phact.report.pareto": ("write_pareto",),
    # the thesis reproduced
    "phact.reproduce": ("reproduce",),
    # errors
    "phact.errors": ("ParameterError", "PhactError", "PhysicalRangeError", "ScenarioError"),
}
_HOME = {name: module for module, names in _PUBLIC.items() for name in names}

__all__ = [
    "RK4",
    "THESIS_SET",
    "ActuatorParameters",
    "Controller",
    "Datasheet",
    "FreeMass",
    "Identification",
    "Immobilized",
    "ImpedanceController",
    "InitialState",
    "LinearParameters",
    "Load",
    "OpenLoop",
    "OperatingPoint",
    "Optimization",
    "ParameterError",
    "Payload",
    "PhactError",
    "PhysicalRangeError",
    "PositionFeedback",
    "PositionVelocityForceFeedback",
    "Pulse",
    "RecordSetup",
    "Recording",
    "RigidPayload",
    "Scenario",
    "ScenarioError",
    "ScipyReference",
    "ShakenPayload",
    "Signal",
    "Simulation",
    "SimulationResult",
    "Sine",
    "Solver",
    "Step",
    "Tabulated",
    "TetheredPayload",
    "actuator_port",
    "available_parameter_sets",
    "closed_loop",
    "cluster_executor",
    "continuous_margin",
    "convert",
    "critical_force_gain",
    "critical_gain",
    "datasheet",
    "dimensionless_parameters",
    "fit_velocity_response",
    "frequency_experiment",
    "identify",
    "impedance_closed_loop",
    "impedance_map",
    "kinds",
    "linearize",
    "load_linear_parameters",
    "load_parameter_set",
    "load_payload",
    "load_scenario",
    "loop_transfer_function",
    "measure_damping",
    "measure_impedance",
    "measure_stiffness",
    "natural_stiffness",
    "open_loop",
    "optimize",
    "parse_scenario",
    "port_static_stiffness",
    "read_frequency_response",
    "read_time_series",
    "reference_variables",
    "reproduce",
    "run_batch",
    "simulate_frequency_response",
    "sweep",
    "time_series_experiment",
    "write_identified_set",
    "write_optimized",
    "write_pareto",
    "z_width",
]
"""Every public name; each is loaded from its module (``_PUBLIC``) on first use."""


def __getattr__(name: str) -> Any:
    if name not in _HOME:
        raise AttributeError(f"module 'phact' has no attribute {name!r}")
    value = getattr(import_module(_HOME[name]), name)
    globals()[name] = value  # the next lookup does not come here
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


if TYPE_CHECKING:  # for type checkers and editors; at run time the names load on first use
    from phact.analysis.identify import (
        Identification,
        RecordSetup,
        frequency_experiment,
        identify,
        read_time_series,
        time_series_experiment,
        write_identified_set,
    )
    from phact.analysis.laws.air_spring import natural_stiffness
    from phact.analysis.linear.frf_data import read_frequency_response
    from phact.analysis.linear.frf_fit import fit_velocity_response
    from phact.analysis.linear.impedance import (
        critical_force_gain,
        impedance_closed_loop,
        port_static_stiffness,
    )
    from phact.analysis.linear.linearize import OperatingPoint, linearize
    from phact.analysis.linear.passivity import actuator_port, continuous_margin, z_width
    from phact.analysis.linear.stability import critical_gain
    from phact.analysis.testbench.damping_test import measure_damping
    from phact.analysis.testbench.frequency_test import simulate_frequency_response
    from phact.analysis.testbench.impedance_map import impedance_map
    from phact.analysis.testbench.impedance_test import measure_impedance
    from phact.analysis.testbench.stiffness_test import measure_stiffness
    from phact.control import (
        Controller,
        ImpedanceController,
        OpenLoop,
        PositionFeedback,
        PositionVelocityForceFeedback,
    )
    from phact.engine import RK4, Recording, ScipyReference, Solver
    from phact.errors import ParameterError, PhactError, PhysicalRangeError, ScenarioError
    from phact.loads import (
        FreeMass,
        Immobilized,
        Load,
        RigidPayload,
        ShakenPayload,
        TetheredPayload,
    )
    from phact.model.linear import closed_loop, loop_transfer_function, open_loop
    from phact.parameters import (
        THESIS_SET,
        ActuatorParameters,
        LinearParameters,
        Payload,
        available_parameter_sets,
        dimensionless_parameters,
        load_linear_parameters,
        load_parameter_set,
        load_payload,
        reference_variables,
    )
    from phact.reproduce import reproduce
    from phact.result import SimulationResult
    from phact.scenario import Scenario, load_scenario, parse_scenario
    from phact.signals import Pulse, Signal, Sine, Step, Tabulated
    from phact.simulation import InitialState, Simulation, cluster_executor, run_batch
    from phact.sweeps import sweep
    from phact.system import kinds
    from phact.units import convert
