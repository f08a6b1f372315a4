"""Template of the one compiled system that runs every composition (see ``phact.system``).

Never compiled as it stands: ``phact.system`` writes this source out followed by one
dispatcher per slot and role (``load_force(kind, ...)`` switches on the load's kind code to
that load's own ``force`` kernel, reading its states and parameters into the tuples it takes),
and that module is compiled once and cached by numba. Which components a run composes, and
where their blocks start in the state and parameter arrays, is read at run time from the
*layout* block of the parameter array, right after the actuator's. Only numbers and tuples
cross into the components' kernels. These kernels allocate nothing, so they are compiled
without numba's reference counting (``_nrt=False``), which would otherwise cost atomic
operations on every array passed through the branches of the dispatchers. The placeholders
below only keep this file importable and readable.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from phact.model import actuator as model

# The layout block of the parameter array, after the actuator's own parameters.
LAYOUT_AT = model.N_PARAMETERS
LOAD_KIND = LAYOUT_AT
LOAD_AT = LAYOUT_AT + 1
LOAD_STATES_AT = LAYOUT_AT + 2
LOCKED = LAYOUT_AT + 3
CONTROLLER_KIND = LAYOUT_AT + 4
CONTROLLER_AT = LAYOUT_AT + 5
CONTROLLER_STATES_AT = LAYOUT_AT + 6
SIGNAL_KIND = LAYOUT_AT + 7
SIGNAL_AT = LAYOUT_AT + 8
N_STATES = LAYOUT_AT + 9
N_LAYOUT = 10
N_BASE_OUTPUTS = 11
N_GUARDS = 5


def _unbound(*args):
    raise RuntimeError("template kernel called without the dispatchers of the registry")


# ---- placeholders, defined by the generated module ----
load_added_mass = load_force = load_derivatives = _unbound
control_current = control_derivatives = _unbound
signal_value = signal_switch = _unbound


@njit(error_model="numpy", cache=True, inline="always")
def is_locked(p):
    """Whether the load holds the ram fixed (an immobilized ram)."""
    return p[LOCKED] != 0.0


@njit(error_model="numpy", cache=True, inline="always")
def force_from_load(t, x, v, y, p):
    """Force the load exerts on the ram besides inertia, N (none for a locked ram)."""
    if is_locked(p):
        return 0.0
    return load_force(p[LOAD_KIND], t, x, v, y, int(p[LOAD_STATES_AT]), p, int(p[LOAD_AT]))


@njit(error_model="numpy", cache=True, inline="always")
def command_at(t, p):
    """The signal's value at ``t``: the command or open-loop current."""
    return signal_value(p[SIGNAL_KIND], t, p, int(p[SIGNAL_AT]))


# Not inlined into its callers: inlining a function that takes arrays and branches makes numba
# keep reference counts on them, which would cost more than the call.
@njit(error_model="numpy", cache=True, _nrt=False)
def rhs(t, y, mode, p, dy):
    """Every state rate into ``dy`` (eqs. 3.18-3.22 with the load and controller), the
    right-hand side the integrators call; returns (current A, command, sensor force N,
    friction N)."""
    x = y[model.POSITION]
    v = y[model.VELOCITY]
    pressure_left = y[model.PRESSURE_LEFT]
    pressure_right = y[model.PRESSURE_RIGHT]
    load_kind = p[LOAD_KIND]
    load_at = int(p[LOAD_AT])
    load_states_at = int(p[LOAD_STATES_AT])
    controller_kind = p[CONTROLLER_KIND]
    controller_at = int(p[CONTROLLER_AT])
    controller_states_at = int(p[CONTROLLER_STATES_AT])
    locked = is_locked(p)
    load_push = 0.0 if locked else load_force(load_kind, t, x, v, y, load_states_at, p, load_at)
    own_force = model.actuator_side_force(p, v, pressure_left, pressure_right)
    acceleration, friction = model.ram_motion(
        p, mode, own_force + load_push, load_added_mass(load_kind, p, load_at), locked
    )
    measured_force = model.sensor_force(p, own_force, friction, acceleration)
    command = command_at(t, p)
    current = control_current(
        controller_kind, t, command, x, v, measured_force, pressure_left, pressure_right,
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
    load_derivatives(load_kind, t, x, v, y, load_states_at, p, load_at, dy)
    control_derivatives(
        controller_kind, t, command, x, v, measured_force, pressure_left, pressure_right,
        y, controller_states_at, p, controller_at, dy,
    )
    return current, command, measured_force, friction


@njit(error_model="numpy", cache=True, inline="always")
def force_at_rest(t, y, p):
    """Force on the ram at zero velocity, friction and inertia excluded, N."""
    x = y[model.POSITION]
    own = model.actuator_side_force(p, 0.0, y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    return own + force_from_load(t, x, 0.0, y, p)


@njit(error_model="numpy", cache=True, _nrt=False)
def post_step(t, y, mode, p):
    """Apply the discrete events after a (partial) step; returns the status (0 = ok)."""
    locked = is_locked(p)
    resting = mode[model.MODE_STUCK] != 0.0 or y[model.VELOCITY] * mode[model.MODE_DIRECTION] <= 0.0
    force = force_at_rest(t, y, p) if resting and not locked else 0.0
    model.update_modes(p, y, mode, force, locked)
    for j in range(int(p[N_STATES])):
        if not np.isfinite(y[j]):
            mode[model.MODE_STATUS] = model.STATUS_NOT_FINITE
    return mode[model.MODE_STATUS]


@njit(error_model="numpy", cache=True, _nrt=False)
def write_row(t, y, p, current, command, measured_force, friction, out, row):
    """Row ``row`` of ``out``: time, the states, current, command and the forces; ``current``
    ... ``friction`` are what ``rhs`` returned at (t, y)."""
    out[row, 0] = t
    for j in range(model.N_STATES):
        out[row, 1 + j] = y[j]
    out[row, 6] = current
    out[row, 7] = command
    out[row, 8] = model.piston_force(p, y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    out[row, 9] = measured_force
    out[row, 10] = friction
    for j in range(model.N_STATES, int(p[N_STATES])):
        out[row, N_BASE_OUTPUTS + j - model.N_STATES] = y[j]


@njit(error_model="numpy", cache=True, _nrt=False)
def outputs(t, y, mode, p, out, scratch):
    """One recorded row ``out`` (1-d) at (t, y), evaluating ``rhs`` into ``scratch``."""
    current, command, measured_force, friction = rhs(t, y, mode, p, scratch)
    write_row(t, y, p, current, command, measured_force, friction, out.reshape((1, -1)), 0)


@njit(error_model="numpy", cache=True, _nrt=False)
def guards(t, y, mode, p, g):
    """Continuous functions whose sign change calls for ``post_step`` (event location)."""
    g[0] = 1.0
    g[1] = 1.0
    g[2] = 1.0
    g[3] = min(y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    g[4] = signal_switch(p[SIGNAL_KIND], t, p, int(p[SIGNAL_AT]))
    if is_locked(p):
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
