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

from phact import slot_table
from phact.elements.chamber import leakage_flow
from phact.elements.damper import damper_force
from phact.model import actuator as model

# The layout block of the parameter array, after the actuator's own parameters: where each
# entry sits comes from the slot table (``phact.slot_table``), which ``phact.system`` adds to
# this module's dependencies, so that a changed table compiles the system afresh.
LAYOUT_AT = model.N_PARAMETERS
N_LAYOUT = slot_table.N_LAYOUT
LOAD_KIND, LOAD_AT, LOAD_STATES_AT, LOCKED = slot_table.layout_of("load", LAYOUT_AT)
CONTROLLER_KIND, CONTROLLER_AT, CONTROLLER_STATES_AT, _ = slot_table.layout_of("control", LAYOUT_AT)
SIGNAL_KIND, SIGNAL_AT, _, _ = slot_table.layout_of("signal", LAYOUT_AT)
VALVE_KIND, VALVE_AT, VALVE_STATES_AT, _ = slot_table.layout_of("valve", LAYOUT_AT)
ORIFICE_KIND, ORIFICE_AT, _, _ = slot_table.layout_of("orifice", LAYOUT_AT)
CHAMBER_KIND, CHAMBER_AT, CHAMBER_STATES_AT, _ = slot_table.layout_of("chamber", LAYOUT_AT)
LINE_KIND, LINE_AT, LINE_STATES_AT, _ = slot_table.layout_of("line", LAYOUT_AT)
SUPPLY_KIND, SUPPLY_AT, SUPPLY_STATES_AT, _ = slot_table.layout_of("supply", LAYOUT_AT)
FRICTION_KIND, FRICTION_AT, FRICTION_STATES_AT, FRICTION_STICKS = slot_table.layout_of(
    "friction", LAYOUT_AT)
DAMPER_KIND, DAMPER_AT, DAMPER_STATES_AT, _ = slot_table.layout_of("damper", LAYOUT_AT)
N_STATES = LAYOUT_AT + slot_table.LAYOUT_FIELDS.index("n_states")
THESIS_COMPOSITION = LAYOUT_AT + slot_table.LAYOUT_FIELDS.index("thesis_composition")
"""1.0 in a run's layout: the thesis's own composition (``phact.system``)."""
N_BASE_OUTPUTS = 11
N_GUARDS = 6

# A run's summary (``phact.engine.Summary``): its figures of merit, kept instead of its
# trajectory. Units follow the names; status and steps are counts.
SUMMARY_NAMES = (
    "final_time_s",
    "final_position_m",
    "final_velocity_m_per_s",
    "final_pressure_left_pa",
    "final_pressure_right_pa",
    "final_spool_position_m",
    "final_current_a",
    "final_sensor_force_n",
    "peak_abs_position_m",
    "peak_abs_velocity_m_per_s",
    "peak_sensor_force_n",
    "min_chamber_pressure_pa",
    "max_chamber_pressure_pa",
    "peak_abs_current_a",
    "settling_time_s",
    "end_stop",
    "status",
    "steps",
)
(
    FINAL_TIME, FINAL_POSITION, FINAL_VELOCITY, FINAL_PRESSURE_LEFT, FINAL_PRESSURE_RIGHT,
    FINAL_SPOOL, FINAL_CURRENT, FINAL_SENSOR_FORCE, PEAK_POSITION, PEAK_VELOCITY,
    PEAK_SENSOR_FORCE, MIN_PRESSURE, MAX_PRESSURE, PEAK_CURRENT, SETTLING_TIME, END_STOP,
    STATUS, STEPS,
) = range(len(SUMMARY_NAMES))
N_SUMMARY = len(SUMMARY_NAMES)


def _unbound(*args):
    raise RuntimeError("template kernel called without the dispatchers of the registry")


# ---- placeholders, defined by the generated module ----
load_added_mass = load_force = load_derivatives = load_guard = _unbound
control_current = control_derivatives = control_damper_command = _unbound
damper_opening = damper_outside = damper_derivatives = _unbound
signal_value = signal_switch = _unbound
valve_openings = valve_spool_rate = valve_derivatives = orifice_volume_flow = _unbound
chamber_pressure_rates = chamber_derivatives = _unbound
line_valve_pressures = line_chamber_inflows = line_derivatives = line_lowest_pressure = _unbound
supply_pressure = supply_derivatives = _unbound
friction_force = friction_derivatives = _unbound
# The hooks' (``phact.slot_hooks``): where the slots added by the table's rows act.
with_ram_forces = ram_force_derivatives = _unbound


@njit(error_model="numpy", cache=True, inline="always")
def is_locked(p):
    """Whether the load holds the ram fixed (an immobilized ram)."""
    return p[LOCKED] != 0.0


@njit(error_model="numpy", cache=True, inline="always")
def friction_sticks(p):
    """Whether the friction law holds a ram at rest within stiction (stick/slip modes)."""
    return p[FRICTION_STICKS] != 0.0


@njit(error_model="numpy", cache=True, inline="always")
def breakaway_level(p):
    """The force that frees a held ram, N: stiction, or none for a smooth law (LuGre), whose
    ram is held only by an end stop."""
    return p[model.STICTION] if friction_sticks(p) else 0.0


@njit(error_model="numpy", cache=True, inline="always")
def friction_on_ram(v, mode, y, p):
    """The friction law's force on a ram moving at ``v`` (sliding in the mode's direction),
    N, with the set's stiction and slip levels."""
    return friction_force(
        p[FRICTION_KIND], v, mode[model.MODE_DIRECTION], p[model.STICTION], p[model.SLIP], y,
        int(p[FRICTION_STATES_AT]), p, int(p[FRICTION_AT]),
    )


@njit(error_model="numpy", cache=True, inline="always")
def force_from_load(t, x, v, y, p):
    """Force the load exerts on the ram besides inertia, N (none for a locked ram)."""
    if is_locked(p):
        return 0.0
    push = load_force(p[LOAD_KIND], t, x, v, y, int(p[LOAD_STATES_AT]), p, int(p[LOAD_AT]))
    return with_ram_forces(t, x, v, y, p, push)


@njit(error_model="numpy", cache=True, inline="always")
def supply_at_valve(y, p):
    """The pressure at the valve's supply port, Pa: the set's P_s, or what the supply's
    regulator delivers."""
    return supply_pressure(
        p[SUPPLY_KIND], p[model.SUPPLY_PRESSURE], y, int(p[SUPPLY_STATES_AT]), p,
        int(p[SUPPLY_AT]),
    )


@njit(error_model="numpy", cache=True, inline="always")
def port_pressures(y, p):
    """(P_L, P_R) the valve's load ports see, Pa: the chambers', or the near end of each line."""
    return line_valve_pressures(
        p[LINE_KIND], y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT], y,
        int(p[LINE_STATES_AT]), p, int(p[LINE_AT]),
    )


@njit(error_model="numpy", cache=True, inline="always")
def valve_inflows(y, p, supply, port_left, port_right):
    """(Q_L, Q_R, Q_s), m^3/s at rho_av: what the valve's four openings pass into each load
    port (supply in, exhaust out), each through the orifice law, from the supply port at
    ``supply`` Pa to load ports at ``port_left`` and ``port_right`` Pa; and what it draws
    from the supply."""
    valve_kind, valve_at = p[VALVE_KIND], int(p[VALVE_AT])
    supply_left, left_exhaust, supply_right, right_exhaust = valve_openings(
        valve_kind, y[model.SPOOL], p[model.PORT_WIDTH], p[model.MAX_SPOOL], y,
        int(p[VALVE_STATES_AT]), p, valve_at,
    )
    full = p[model.PORT_WIDTH] * p[model.MAX_SPOOL]
    fed_left = port_flow(supply_left, full, supply, port_left, p)
    fed_right = port_flow(supply_right, full, supply, port_right, p)
    return (
        fed_left - port_flow(left_exhaust, full, port_left, p[model.ATMOSPHERIC_PRESSURE], p),
        fed_right - port_flow(right_exhaust, full, port_right, p[model.ATMOSPHERIC_PRESSURE], p),
        fed_left + fed_right,
    )


@njit(error_model="numpy", cache=True, inline="always")
def port_flow(area, full_area, upstream, downstream, p):
    """One opening's flow from ``upstream`` to ``downstream`` by the orifice law, m^3/s at
    rho_av (an opening that is shut passes nothing)."""
    if area == 0.0:
        return 0.0
    return orifice_volume_flow(
        p[ORIFICE_KIND], area, full_area, upstream, downstream,
        p[model.DISCHARGE_COEFFICIENT], p[model.AVERAGE_DENSITY], p[model.SUPPLY_TEMPERATURE],
        p[model.GAS_CONSTANT], p[model.HEAT_CAPACITY_RATIO], p, int(p[ORIFICE_AT]),
    )


@njit(error_model="numpy", cache=True, inline="always")
def damper_forces(y, p, v):
    """(on the ram's side of the sensor, beyond it), N: the damper's force of eq. 5.6 at its
    present opening, on the side its part puts it (the other 0)."""
    kind, at = p[DAMPER_KIND], int(p[DAMPER_AT])
    opening = damper_opening(kind, p[model.DAMPER_OPENING], y, int(p[DAMPER_STATES_AT]), p, at)
    force = damper_force(model.damper_coefficient_at(p, opening), v)
    if damper_outside(kind, p, at) != 0.0:
        return 0.0, force
    return force, 0.0


@njit(error_model="numpy", cache=True, inline="always")
def command_at(t, p):
    """The signal's value at ``t``: the command or open-loop current."""
    return signal_value(p[SIGNAL_KIND], t, p, int(p[SIGNAL_AT]))


# Not inlined into its callers: inlining a function that takes arrays and branches makes numba
# keep reference counts on them, which would cost more than the call.
@njit(error_model="numpy", cache=True, _nrt=False)
def rhs(t, y, mode, p, dy):
    """Every state rate into ``dy`` (eqs. 3.18-3.22 with the load and controller, the lines
    and the supply), the right-hand side the integrators call; returns (current A, command,
    sensor force N, friction N)."""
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
    # The hooked slots' forces on the ram join the load's push (phact.slot_hooks).
    load_push = 0.0 if locked else with_ram_forces(
        t, x, v, y, p, load_force(load_kind, t, x, v, y, load_states_at, p, load_at))
    # The damper's force is on the ram's side of the sensor (the rig) or beyond it (5.5.1).
    inside, beyond = damper_forces(y, p, v)
    own_force = model.ram_own_force(p, v, pressure_left, pressure_right, inside)
    acceleration, friction = model.ram_motion(
        p, mode, own_force + beyond + load_push, load_added_mass(load_kind, p, load_at), locked,
        friction_on_ram(v, mode, y, p),
    )
    measured_force = model.sensor_force(p, own_force, friction, acceleration)
    command = command_at(t, p)
    current = control_current(
        controller_kind, t, command, x, v, measured_force, pressure_left, pressure_right,
        y, controller_states_at, p, controller_at,
    )
    supply = supply_at_valve(y, p)
    port_left, port_right = port_pressures(y, p)
    valve_left, valve_right, supply_flow = valve_inflows(y, p, supply, port_left, port_right)
    line_kind, line_at, line_states_at = p[LINE_KIND], int(p[LINE_AT]), int(p[LINE_STATES_AT])
    density = p[model.AVERAGE_DENSITY]
    inflow_left, inflow_right = line_chamber_inflows(
        line_kind, valve_left, valve_right, density, y, line_states_at, p, line_at
    )
    leak = leakage_flow(p[model.LEAKAGE], pressure_left, pressure_right)
    chamber_kind, chamber_at = p[CHAMBER_KIND], int(p[CHAMBER_AT])
    chamber_states_at = int(p[CHAMBER_STATES_AT])
    rate_left, rate_right = chamber_pressure_rates(
        chamber_kind, x, v, pressure_left, pressure_right, inflow_left, inflow_right, leak,
        p[model.PISTON_AREA], p[model.CENTRE_VOLUME], p[model.HEAT_CAPACITY_RATIO],
        p[model.AVERAGE_PRESSURE], p[model.AVERAGE_DENSITY], p[model.GAS_CONSTANT],
        p[model.SUPPLY_TEMPERATURE], y, chamber_states_at, p, chamber_at,
    )
    dy[model.POSITION] = v
    dy[model.VELOCITY] = acceleration
    dy[model.PRESSURE_LEFT] = rate_left
    dy[model.PRESSURE_RIGHT] = rate_right
    valve_kind, valve_at = p[VALVE_KIND], int(p[VALVE_AT])
    valve_states_at = int(p[VALVE_STATES_AT])
    z = y[model.SPOOL]
    dy[model.SPOOL] = valve_spool_rate(
        valve_kind, t, z, current, p[model.SPOOL_GAIN], p[model.SPOOL_TIME_CONSTANT],
        p[model.MAX_SPOOL], supply, port_left, port_right, y, valve_states_at, p, valve_at,
    )
    valve_derivatives(
        valve_kind, t, z, current, p[model.SPOOL_GAIN], p[model.SPOOL_TIME_CONSTANT],
        p[model.MAX_SPOOL], supply, port_left, port_right, y, valve_states_at, p, valve_at, dy,
    )
    chamber_derivatives(
        chamber_kind, x, v, pressure_left, pressure_right, inflow_left, inflow_right, leak,
        p[model.PISTON_AREA], p[model.CENTRE_VOLUME], p[model.HEAT_CAPACITY_RATIO],
        p[model.AVERAGE_PRESSURE], p[model.AVERAGE_DENSITY], p[model.GAS_CONSTANT],
        p[model.SUPPLY_TEMPERATURE], y, chamber_states_at, p, chamber_at, dy,
    )
    line_derivatives(
        line_kind, valve_left, valve_right, pressure_left, pressure_right, density,
        p[model.GAS_CONSTANT], p[model.SUPPLY_TEMPERATURE], y, line_states_at, p, line_at, dy,
    )
    supply_derivatives(
        p[SUPPLY_KIND], p[model.SUPPLY_PRESSURE], supply_flow, p[model.ATMOSPHERIC_PRESSURE],
        p[model.DISCHARGE_COEFFICIENT], p[model.PORT_WIDTH] * p[model.MAX_SPOOL], density,
        p[model.HEAT_CAPACITY_RATIO], p[model.GAS_CONSTANT], p[model.SUPPLY_TEMPERATURE], y,
        int(p[SUPPLY_STATES_AT]), p, int(p[SUPPLY_AT]), dy,
    )
    load_derivatives(load_kind, t, x, v, y, load_states_at, p, load_at, dy)
    ram_force_derivatives(t, x, v, y, p, dy)
    control_derivatives(
        controller_kind, t, command, x, v, measured_force, pressure_left, pressure_right,
        y, controller_states_at, p, controller_at, dy,
    )
    friction_derivatives(
        p[FRICTION_KIND], v, p[model.STICTION], p[model.SLIP], y, int(p[FRICTION_STATES_AT]),
        p, int(p[FRICTION_AT]), dy,
    )
    damper_derivatives(
        p[DAMPER_KIND],
        control_damper_command(
            controller_kind, t, command, x, v, measured_force, pressure_left, pressure_right,
            y, controller_states_at, p, controller_at,
        ),
        p[model.DAMPER_OPENING], y, int(p[DAMPER_STATES_AT]), p, int(p[DAMPER_AT]), dy,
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
    model.update_modes(p, y, mode, force, locked, friction_sticks(p))
    lowest = line_lowest_pressure(p[LINE_KIND], y, int(p[LINE_STATES_AT]), p, int(p[LINE_AT]))
    if lowest <= 0.0 and mode[model.MODE_STATUS] == model.STATUS_OK:
        mode[model.MODE_STATUS] = model.STATUS_LINE_PRESSURE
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
def track(y, mode, current, measured_force, summary, first):
    """Fold one step's state and forces into a run's extrema (``first``: start them), and
    note whether the ram rests against an end stop (``end_stop`` 1.0 once it has)."""
    against = 1.0 if mode[model.MODE_END_STOP] != 0.0 else 0.0
    position = abs(y[model.POSITION])
    velocity = abs(y[model.VELOCITY])
    force = abs(measured_force)
    low = min(y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    high = max(y[model.PRESSURE_LEFT], y[model.PRESSURE_RIGHT])
    drive = abs(current)
    if first:
        summary[PEAK_POSITION] = position
        summary[PEAK_VELOCITY] = velocity
        summary[PEAK_SENSOR_FORCE] = force
        summary[MIN_PRESSURE] = low
        summary[MAX_PRESSURE] = high
        summary[PEAK_CURRENT] = drive
        summary[END_STOP] = against
        return
    summary[PEAK_POSITION] = max(summary[PEAK_POSITION], position)
    summary[PEAK_VELOCITY] = max(summary[PEAK_VELOCITY], velocity)
    summary[PEAK_SENSOR_FORCE] = max(summary[PEAK_SENSOR_FORCE], force)
    summary[MIN_PRESSURE] = min(summary[MIN_PRESSURE], low)
    summary[MAX_PRESSURE] = max(summary[MAX_PRESSURE], high)
    summary[PEAK_CURRENT] = max(summary[PEAK_CURRENT], drive)
    summary[END_STOP] = max(summary[END_STOP], against)


@njit(error_model="numpy", cache=True, _nrt=False)
def trace(y):
    """What a run keeps of each sample for its settling time: the ram position, m."""
    return y[model.POSITION]


@njit(error_model="numpy", cache=True, _nrt=False)
def close_summary(t, y, current, measured_force, summary, samples, rows, interval, band, status,
                  done):
    """The final values, and the settling time: from the last sample outside ``band`` times
    the final displacement |x_f - x_0| about x_f (``samples[:rows]``, ``interval`` s apart;
    NaN if that is in the last tenth of the run, where settling cannot be told apart from
    not settling)."""
    summary[FINAL_TIME] = t
    summary[FINAL_POSITION] = y[model.POSITION]
    summary[FINAL_VELOCITY] = y[model.VELOCITY]
    summary[FINAL_PRESSURE_LEFT] = y[model.PRESSURE_LEFT]
    summary[FINAL_PRESSURE_RIGHT] = y[model.PRESSURE_RIGHT]
    summary[FINAL_SPOOL] = y[model.SPOOL]
    summary[FINAL_CURRENT] = current
    summary[FINAL_SENSOR_FORCE] = measured_force
    summary[STATUS] = status
    summary[STEPS] = done
    final = y[model.POSITION]
    width = band * abs(final - samples[0])
    last_outside = -1
    for row in range(rows):
        if abs(samples[row] - final) > width:
            last_outside = row
    settled = 0.0 if last_outside < 0 else (last_outside + 1) * interval
    summary[SETTLING_TIME] = settled if settled <= 0.9 * t else np.nan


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
    g[5] = 1.0
    if is_locked(p):
        return
    if mode[model.MODE_STUCK] != 0.0:
        force = force_at_rest(t, y, p)
        stiction = breakaway_level(p)
        if mode[model.MODE_END_STOP] <= 0.0:
            g[1] = force - stiction
        if mode[model.MODE_END_STOP] >= 0.0:
            g[2] = force + stiction
    else:
        # A smooth law (LuGre) has no event at zero velocity: its force is continuous there.
        g[0] = y[model.VELOCITY] * mode[model.MODE_DIRECTION] if friction_sticks(p) else 1.0
        g[1] = y[model.POSITION] - p[model.HALF_STROKE]
        g[2] = y[model.POSITION] + p[model.HALF_STROKE]
    g[5] = load_guard(
        p[LOAD_KIND], t, y[model.POSITION], y[model.VELOCITY], y, int(p[LOAD_STATES_AT]), p,
        int(p[LOAD_AT]),
    )
