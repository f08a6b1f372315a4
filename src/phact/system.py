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

import numpy as np
from numba import njit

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
    n_guards: int = N_GUARDS


@cache
def build_kernels(
    load_type: type,
    controller_type: type,
    signal_type: type,
    n_load_parameters: int,
    n_controller_parameters: int,
    n_signal_parameters: int,
) -> SystemKernels:
    """Compose (and cache) the kernels for these component types and parameter sizes."""
    locked = load_type.locked
    load_force = load_type.force
    load_mass = load_type.added_mass
    load_derivatives = load_type.derivatives
    controller_current = controller_type.current
    controller_derivatives = controller_type.derivatives
    signal_value = signal_type.value
    signal_switch = signal_type.switch

    load_at = model.N_PARAMETERS
    controller_at = load_at + n_load_parameters
    signal_at = controller_at + n_controller_parameters
    load_states_at = model.N_STATES
    controller_states_at = load_states_at + load_type.N_STATES
    n_states = controller_states_at + controller_type.N_STATES
    n_outputs = N_BASE_OUTPUTS + n_states - model.N_STATES

    @njit(error_model="numpy", cache=False, inline="always")
    def force_from_load(t, x, v, y, p):
        if locked:
            return 0.0
        return load_force(t, x, v, y, load_states_at, p, load_at)

    @njit(error_model="numpy", cache=False, inline="always")
    def evaluate(t, y, mode, p, dy):
        x = y[model.POSITION]
        v = y[model.VELOCITY]
        pressure_left = y[model.PRESSURE_LEFT]
        pressure_right = y[model.PRESSURE_RIGHT]
        own_force = model.actuator_side_force(p, v, pressure_left, pressure_right)
        acceleration, friction = model.ram_motion(
            p, mode, own_force + force_from_load(t, x, v, y, p), load_mass(p, load_at), locked
        )
        measured_force = model.sensor_force(p, own_force, friction, acceleration)
        command = signal_value(t, p, signal_at)
        current = controller_current(
            t, command, x, v, measured_force, pressure_left, pressure_right,
            y, controller_states_at, p, controller_at,
        )
        rate_left, rate_right = model.pressure_rates(
            p, x, v, pressure_left, pressure_right, y[model.SPOOL]
        )
        dy[model.POSITION] = v
        dy[model.VELOCITY] = acceleration
        dy[model.PRESSURE_LEFT] = rate_left
        dy[model.PRESSURE_RIGHT] = rate_right
        dy[model.SPOOL] = model.spool_velocity(p, y[model.SPOOL], current)
        load_derivatives(t, x, v, y, load_states_at, p, load_at, dy)
        controller_derivatives(
            t, command, x, v, measured_force, pressure_left, pressure_right,
            y, controller_states_at, p, controller_at, dy,
        )
        return current, command, measured_force, friction

    @njit(error_model="numpy", cache=False, inline="always")
    def rhs(t, y, mode, p, dy):
        evaluate(t, y, mode, p, dy)

    @njit(error_model="numpy", cache=False, inline="always")
    def force_at_rest(t, y, p):
        x = y[model.POSITION]
        own = model.actuator_side_force(p, 0.0, y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
        return own + force_from_load(t, x, 0.0, y, p)

    @njit(error_model="numpy", cache=False, inline="always")
    def post_step(t, y, mode, p):
        resting = mode[model.MODE_STUCK] != 0.0 or y[model.VELOCITY] * mode[
            model.MODE_DIRECTION
        ] <= 0.0
        force = force_at_rest(t, y, p) if resting and not locked else 0.0
        model.update_modes(p, y, mode, force, locked)
        for j in range(n_states):
            if not np.isfinite(y[j]):
                mode[model.MODE_STATUS] = model.STATUS_NOT_FINITE
        return mode[model.MODE_STATUS]

    # Called only when a sample is recorded: not inlined, to keep the integrator small.
    @njit(error_model="numpy", cache=False)
    def outputs(t, y, mode, p, out, scratch):
        current, command, measured_force, friction = evaluate(t, y, mode, p, scratch)
        out[0] = t
        for j in range(model.N_STATES):
            out[1 + j] = y[j]
        out[6] = current
        out[7] = command
        out[8] = model.piston_force(p, y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
        out[9] = measured_force
        out[10] = friction
        for j in range(model.N_STATES, n_states):
            out[N_BASE_OUTPUTS + j - model.N_STATES] = y[j]

    @njit(error_model="numpy", cache=False, inline="always")
    def guards(t, y, mode, p, g):
        """Continuous functions whose sign change calls for ``post_step`` (event location)."""
        g[0] = 1.0
        g[1] = 1.0
        g[2] = 1.0
        g[3] = min(y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
        g[4] = signal_switch(t, p, signal_at)
        if locked:
            return
        if mode[model.MODE_STUCK] != 0.0:
            force = force_at_rest(t, y, p)
            stiction = p[model.STICTION]
            if mode[model.MODE_END_STOP] <= 0.0:
                g[1] = force - stiction
            if mode[model.MODE_END_STOP] >= 0.0:
                g[2] = force + stiction
        else:
            g[0] = y[model.VELOCITY] * mode[model.MODE_DIRECTION]
            g[1] = y[model.POSITION] - p[model.HALF_STROKE]
            g[2] = y[model.POSITION] + p[model.HALF_STROKE]

    return SystemKernels(rhs, post_step, outputs, guards, n_states, n_outputs)
