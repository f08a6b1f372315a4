"""Composition of actuator, load, controller and input signal into one set of compiled kernels.

This is where the thesis's block diagram is wired: the load and the ram's own forces give
the ram's motion and the sensor force; the signal gives the command; the controller turns
command and measurements into servo current; the model gives every state's rate. The
integrators (``phact.engine``) only ever see the kernels built here.

State array: [x, v, P_L, P_R, z | load states | controller states].
Parameter array: [actuator | load | controller | signal]; the actuator block starts at 0,
so the model reads it with its own indices, and each component gets its block's offset.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

from phact import system_kernels
from phact.kernel_cache import generate_module
from phact.model import actuator as model

OUTPUT_NAMES = (
    "time",
    "position",
    "velocity",
    "pressure_left",
    "pressure_right",
    "spool_position",
    "current",
    "command",
    "piston_force",
    "sensor_force",
    "friction_force",
)
OUTPUT_UNITS = ("s", "m", "m/s", "Pa", "Pa", "m", "A", None, "N", "N", "N")
N_BASE_OUTPUTS = len(OUTPUT_NAMES)
N_GUARDS = 5


@dataclass(frozen=True)
class SystemKernels:
    """Compiled kernels of one composition, and the sizes the engine needs."""

    rhs: object
    post_step: object
    outputs: object
    guards: object
    n_states: int
    n_outputs: int
    module_name: str = ""
    n_guards: int = N_GUARDS


@cache
def build_kernels(
    load_type: type,
    controller_type: type,
    signal_type: type,
    n_load_parameters: int,
    n_controller_parameters: int,
) -> SystemKernels:
    """Compose (and cache) the kernels for these component types and parameter sizes."""
    load_at = model.N_PARAMETERS
    controller_at = load_at + n_load_parameters
    load_states_at = model.N_STATES
    controller_states_at = load_states_at + load_type.N_STATES
    n_states = controller_states_at + controller_type.N_STATES
    module = generate_module(
        "system",
        system_kernels,
        {
            "LOCKED": bool(load_type.locked),
            "LOAD_AT": load_at,
            "CONTROLLER_AT": controller_at,
            "SIGNAL_AT": controller_at + n_controller_parameters,
            "LOAD_STATES_AT": load_states_at,
            "CONTROLLER_STATES_AT": controller_states_at,
            "N_STATES": n_states,
            "N_BASE_OUTPUTS": N_BASE_OUTPUTS,
            "load_force": load_type.force,
            "load_mass": load_type.added_mass,
            "load_derivatives": load_type.derivatives,
            "controller_current": controller_type.current,
            "controller_derivatives": controller_type.derivatives,
            "signal_value": signal_type.value,
            "signal_switch": signal_type.switch,
        },
    )
    return SystemKernels(
        module.rhs,
        module.post_step,
        module.outputs,
        module.guards,
        n_states,
        N_BASE_OUTPUTS + n_states - model.N_STATES,
        module_name=module.__name__,
    )
