"""Template of a composed system's compiled kernels (see ``phact.system``).

Never compiled as it stands: ``phact.kernel_cache.generate_module`` writes this source out
followed by the bindings of one composition (which load, controller and signal kernels, and
where their blocks start in the state and parameter arrays), and that module is compiled and
cached by numba. The placeholders below only keep this file importable and readable.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from phact.model import actuator as model


def _unbound(*args):
    raise RuntimeError("template kernel called without the bindings of a composition")


# ---- placeholders, rebound by the generated module ----
LOCKED = False
LOAD_AT = model.N_PARAMETERS
CONTROLLER_AT = LOAD_AT
SIGNAL_AT = LOAD_AT
LOAD_STATES_AT = model.N_STATES
CONTROLLER_STATES_AT = LOAD_STATES_AT
N_STATES = model.N_STATES
N_BASE_OUTPUTS = 11
load_force = load_mass = load_derivatives = _unbound
controller_current = controller_derivatives = _unbound
signal_value = signal_switch = _unbound


@njit(error_model="numpy", cache=True, inline="always")
def force_from_load(t, x, v, y, p):
    """Force the load exerts on the ram besides inertia, N (none for a locked ram)."""
    if LOCKED:
        return 0.0
    return load_force(t, x, v, y, LOAD_STATES_AT, p, LOAD_AT)


@njit(error_model="numpy", cache=True, inline="always")
def evaluate(t, y, mode, p, dy):
    """Every state rate into ``dy`` (eqs. 3.18-3.22 with the load and controller);
    returns (current A, command, sensor force N, friction N)."""
    x = y[model.POSITION]
    v = y[model.VELOCITY]
    pressure_left = y[model.PRESSURE_LEFT]
    pressure_right = y[model.PRESSURE_RIGHT]
    own_force = model.actuator_side_force(p, v, pressure_left, pressure_right)
    acceleration, friction = model.ram_motion(
        p, mode, own_force + force_from_load(t, x, v, y, p), load_mass(p, LOAD_AT), LOCKED
    )
    measured_force = model.sensor_force(p, own_force, friction, acceleration)
    command = signal_value(t, p, SIGNAL_AT)
    current = controller_current(
        t,
        command,
        x,
        v,
        measured_force,
        pressure_left,
        pressure_right,
        y,
        CONTROLLER_STATES_AT,
        p,
        CONTROLLER_AT,
    )
    rate_left, rate_right = model.pressure_rates(
        p, x, v, pressure_left, pressure_right, y[model.SPOOL]
    )
    dy[model.POSITION] = v
    dy[model.VELOCITY] = acceleration
    dy[model.PRESSURE_LEFT] = rate_left
    dy[model.PRESSURE_RIGHT] = rate_right
    dy[model.SPOOL] = model.spool_velocity(p, y[model.SPOOL], current)
    load_derivatives(t, x, v, y, LOAD_STATES_AT, p, LOAD_AT, dy)
    controller_derivatives(
        t,
        command,
        x,
        v,
        measured_force,
        pressure_left,
        pressure_right,
        y,
        CONTROLLER_STATES_AT,
        p,
        CONTROLLER_AT,
        dy,
    )
    return current, command, measured_force, friction


@njit(error_model="numpy", cache=True, inline="always")
def rhs(t, y, mode, p, dy):
    """State rates into ``dy``: the right-hand side the integrators call."""
    evaluate(t, y, mode, p, dy)


@njit(error_model="numpy", cache=True, inline="always")
def force_at_rest(t, y, p):
    """Force on the ram at zero velocity, friction and inertia excluded, N."""
    x = y[model.POSITION]
    own = model.actuator_side_force(p, 0.0, y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    return own + force_from_load(t, x, 0.0, y, p)


@njit(error_model="numpy", cache=True, inline="always")
def post_step(t, y, mode, p):
    """Apply the discrete events after a (partial) step; returns the status (0 = ok)."""
    resting = mode[model.MODE_STUCK] != 0.0 or y[model.VELOCITY] * mode[model.MODE_DIRECTION] <= 0.0
    force = force_at_rest(t, y, p) if resting and not LOCKED else 0.0
    model.update_modes(p, y, mode, force, LOCKED)
    for j in range(N_STATES):
        if not np.isfinite(y[j]):
            mode[model.MODE_STATUS] = model.STATUS_NOT_FINITE
    return mode[model.MODE_STATUS]


# Called only when a sample is recorded: not inlined, to keep the integrator small.
@njit(error_model="numpy", cache=True)
def outputs(t, y, mode, p, out, scratch):
    """One recorded row: time, the states, current, command and the forces."""
    current, command, measured_force, friction = evaluate(t, y, mode, p, scratch)
    out[0] = t
    for j in range(model.N_STATES):
        out[1 + j] = y[j]
    out[6] = current
    out[7] = command
    out[8] = model.piston_force(p, y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    out[9] = measured_force
    out[10] = friction
    for j in range(model.N_STATES, N_STATES):
        out[N_BASE_OUTPUTS + j - model.N_STATES] = y[j]


@njit(error_model="numpy", cache=True, inline="always")
def guards(t, y, mode, p, g):
    """Continuous functions whose sign change calls for ``post_step`` (event location)."""
    g[0] = 1.0
    g[1] = 1.0
    g[2] = 1.0
    g[3] = min(y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    g[4] = signal_switch(t, p, SIGNAL_AT)
    if LOCKED:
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
