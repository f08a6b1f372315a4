"""The actuator's ram equations (eqs. 3.18-3.19, 3.25) and discrete modes, in SI.

State: ram position x, ram velocity v, chamber pressures P_L and P_R (absolute), spool
position z. The ram interacts with its environment (a load) through the force sensor; the
load supplies the force it exerts and any mass rigidly coupled to the ram (eq. 3.19's M_L).
The pressures' and the spool's rates are the actuator's parts' (its valve, orifice law and
chamber law: ``phact.valves``, ``phact.orifices``, ``phact.chambers``), wired by
``phact.system``. The parameter set is packed into a flat float array for compiled code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from phact.elements.damper import damper_force
from phact.elements.friction import (
    breakaway_direction,
    has_come_to_rest,
    held_friction,
)
from phact.parameters import ActuatorParameters

STATE_NAMES = ("position", "velocity", "pressure_left", "pressure_right", "spool_position")
POSITION, VELOCITY, PRESSURE_LEFT, PRESSURE_RIGHT, SPOOL = range(5)
N_STATES = 5

# Discrete modes held between integration steps.
MODE_STUCK, MODE_DIRECTION, MODE_END_STOP, MODE_STATUS = range(4)
N_MODES = 4
STATUS_OK = 0.0
STATUS_PRESSURE_LEFT = 1.0
STATUS_PRESSURE_RIGHT = 2.0
STATUS_NOT_FINITE = 3.0
STATUS_LINE_PRESSURE = 4.0

(
    PISTON_AREA,
    CENTRE_VOLUME,
    HALF_STROKE,
    MASS,
    VISCOUS_DAMPING,
    LEAKAGE,
    SUPPLY_PRESSURE,
    ATMOSPHERIC_PRESSURE,
    HEAT_CAPACITY_RATIO,
    AVERAGE_PRESSURE,
    AVERAGE_DENSITY,
    PORT_WIDTH,
    MAX_SPOOL,
    SPOOL_GAIN,
    SPOOL_TIME_CONSTANT,
    DISCHARGE_COEFFICIENT,
    DAMPER_COEFFICIENT,
    STICTION,
    SLIP,
    SUPPLY_TEMPERATURE,
    GAS_CONSTANT,
    DAMPER_OPENING,
) = range(22)
N_PARAMETERS = 22


def pack_actuator(params: ActuatorParameters) -> np.ndarray:
    """The actuator parameters as the flat SI array the compiled model reads."""
    packed = np.empty(N_PARAMETERS)
    packed[PISTON_AREA] = params.piston_area
    packed[CENTRE_VOLUME] = params.centre_chamber_volume
    packed[HALF_STROKE] = params.half_stroke
    packed[MASS] = params.actuator_mass
    packed[VISCOUS_DAMPING] = params.viscous_damping
    packed[LEAKAGE] = params.leakage_coefficient
    packed[SUPPLY_PRESSURE] = params.supply_pressure
    packed[ATMOSPHERIC_PRESSURE] = params.atmospheric_pressure
    packed[HEAT_CAPACITY_RATIO] = params.heat_capacity_ratio
    packed[AVERAGE_PRESSURE] = params.average_pressure
    packed[AVERAGE_DENSITY] = params.average_density
    packed[PORT_WIDTH] = params.port_width
    packed[MAX_SPOOL] = params.max_spool_position
    packed[SPOOL_GAIN] = params.spool_gain
    packed[SPOOL_TIME_CONSTANT] = params.spool_time_constant
    packed[DISCHARGE_COEFFICIENT] = params.discharge_coefficient
    packed[DAMPER_COEFFICIENT] = params.damper_force_coefficient
    packed[STICTION] = params.stiction
    packed[SLIP] = params.slip
    packed[SUPPLY_TEMPERATURE] = params.supply_temperature
    packed[GAS_CONSTANT] = params.gas_constant
    packed[DAMPER_OPENING] = params.damper_opening
    return packed


@njit(error_model="numpy", cache=True, inline="always")
def piston_force(pa: np.ndarray, pressure_left: float, pressure_right: float) -> float:
    """Pneumatic force on the piston A_p (P_L - P_R), N."""
    return pa[PISTON_AREA] * (pressure_left - pressure_right)


@njit(error_model="numpy", cache=True, inline="always")
def ram_own_force(pa: np.ndarray, velocity: float, pressure_left: float,
                  pressure_right: float, damper: float) -> float:
    """Forces on the ram from the actuator itself but friction, N: piston, viscous and
    ``damper`` (the damper's force when it is on the ram's side of the sensor, else 0)."""
    return piston_force(pa, pressure_left, pressure_right) - pa[VISCOUS_DAMPING] * velocity + damper


@njit(error_model="numpy", cache=True, inline="always")
def damper_coefficient_at(pa: np.ndarray, opening: float) -> float:
    """c of eq. 5.6 at the opening a_d, N/(m/s)^2: the set's c (at its a_set) times
    (a_set / a_d)^2, since c goes as 1/(C_do a_d A_d*)^2 (exactly the set's at a_set)."""
    if opening == pa[DAMPER_OPENING]:
        return pa[DAMPER_COEFFICIENT]
    ratio = pa[DAMPER_OPENING] / opening
    return pa[DAMPER_COEFFICIENT] * ratio * ratio


@njit(error_model="numpy", cache=True, inline="always")
def actuator_side_force(
    pa: np.ndarray, velocity: float, pressure_left: float, pressure_right: float
) -> float:
    """Forces on the ram from the actuator itself but friction, N: piston, viscous, damper."""
    return (
        piston_force(pa, pressure_left, pressure_right)
        - pa[VISCOUS_DAMPING] * velocity
        + damper_force(pa[DAMPER_COEFFICIENT], velocity)
    )


@njit(error_model="numpy", cache=True, inline="always")
def ram_motion(
    pa: np.ndarray,
    mode: np.ndarray,
    applied_force: float,
    added_mass: float,
    locked: bool,
    friction: float,
) -> tuple[float, float]:
    """Ram acceleration (m/s^2) and friction force (N) given every other force on it (3.19).

    ``applied_force`` is everything on the moving mass but friction and inertia: actuator side
    plus the load's force; ``friction`` is the friction law's force on the ram unless it is
    held (``phact.friction``: the slip level against the sliding direction, for the thesis's).
    A locked (immobilized) ram and a stuck one do not accelerate.
    """
    if locked:
        return 0.0, held_friction(applied_force, pa[STICTION])
    if mode[MODE_STUCK] != 0.0:
        return 0.0, -applied_force
    return (applied_force + friction) / (pa[MASS] + added_mass), friction


@njit(error_model="numpy", cache=True, inline="always")
def sensor_force(
    pa: np.ndarray, actuator_force: float, friction: float, acceleration: float
) -> float:
    """Force the ram passes through the sensor to its environment, N (eq. 4.8 with friction)."""
    return actuator_force + friction - pa[MASS] * acceleration


@njit(error_model="numpy", cache=True, inline="always")
def initial_modes(velocity: float, mode: np.ndarray, sticks: bool = True) -> None:
    """Set the discrete modes for a ram starting with ``velocity``: at rest means stuck, for
    a friction law that ``sticks`` (a smooth one, LuGre, never holds the ram by a mode)."""
    mode[MODE_STUCK] = 1.0 if velocity == 0.0 and sticks else 0.0
    mode[MODE_DIRECTION] = 1.0 if velocity >= 0.0 else -1.0
    mode[MODE_END_STOP] = 0.0
    mode[MODE_STATUS] = STATUS_OK


@njit(error_model="numpy", cache=True, inline="always")
def update_modes(
    pa: np.ndarray, y: np.ndarray, mode: np.ndarray, force_at_rest: float, locked: bool,
    sticks: bool = True,
) -> None:
    """Apply the discrete events after an integration step, in place.

    Stick/slip (3.3.3), end stops at +-half_stroke (a chamber volume never reaches zero; the
    impact is inelastic), the spool's travel limit, and the physical range of the pressures.
    ``force_at_rest`` is the force on the ram, friction and inertia excluded, at zero velocity.
    A friction law that does not ``stick`` (LuGre) has no stick/slip: the sliding direction
    follows the velocity, and a ram at an end stop leaves it under any force away from it.
    """
    if not sticks:
        _smooth_modes(pa, y, mode, force_at_rest, locked)
        _range_status(y, mode)
        return
    limit = pa[MAX_SPOOL]
    if y[SPOOL] > limit:
        y[SPOOL] = limit
    elif y[SPOOL] < -limit:
        y[SPOOL] = -limit
    if not locked:
        if mode[MODE_STUCK] != 0.0:
            direction = breakaway_direction(force_at_rest, pa[STICTION], mode[MODE_END_STOP])
            if direction != 0.0:
                mode[MODE_STUCK] = 0.0
                mode[MODE_DIRECTION] = direction
                mode[MODE_END_STOP] = 0.0
        else:
            if has_come_to_rest(y[VELOCITY], mode[MODE_DIRECTION]):
                y[VELOCITY] = 0.0
                direction = breakaway_direction(force_at_rest, pa[STICTION], 0.0)
                if direction == 0.0:
                    mode[MODE_STUCK] = 1.0
                else:
                    mode[MODE_DIRECTION] = direction
            _end_stop(pa, y, mode)
    _range_status(y, mode)


@njit(error_model="numpy", cache=True, inline="always")
def _smooth_modes(
    pa: np.ndarray, y: np.ndarray, mode: np.ndarray, force_at_rest: float, locked: bool
) -> None:
    """The spool's limit and the end stops for a friction law without stick/slip."""
    limit = pa[MAX_SPOOL]
    y[SPOOL] = min(max(y[SPOOL], -limit), limit)
    if locked:
        return
    if mode[MODE_STUCK] != 0.0:
        # Only an end stop holds the ram: it leaves under a force away from the stop.
        direction = breakaway_direction(force_at_rest, 0.0, mode[MODE_END_STOP])
        if direction != 0.0:
            mode[MODE_STUCK] = 0.0
            mode[MODE_DIRECTION] = direction
            mode[MODE_END_STOP] = 0.0
        return
    if y[VELOCITY] != 0.0:
        mode[MODE_DIRECTION] = 1.0 if y[VELOCITY] > 0.0 else -1.0
    _end_stop(pa, y, mode)


@njit(error_model="numpy", cache=True, inline="always")
def _end_stop(pa: np.ndarray, y: np.ndarray, mode: np.ndarray) -> None:
    """A ram moving in ``mode``'s direction at or past +-half_stroke stops there: the impact
    is inelastic (velocity zero, held stuck against the stop it hit), so a chamber volume
    never reaches zero."""
    stop = pa[HALF_STROKE]
    if y[POSITION] * mode[MODE_DIRECTION] >= stop:
        y[POSITION] = stop * mode[MODE_DIRECTION]
        y[VELOCITY] = 0.0
        mode[MODE_STUCK] = 1.0
        mode[MODE_END_STOP] = mode[MODE_DIRECTION]


@njit(error_model="numpy", cache=True, inline="always")
def _range_status(y: np.ndarray, mode: np.ndarray) -> None:
    """The physical range of the pressures, into the status mode."""
    if not (math.isfinite(y[PRESSURE_LEFT]) and math.isfinite(y[PRESSURE_RIGHT])):
        mode[MODE_STATUS] = STATUS_NOT_FINITE
    elif y[PRESSURE_LEFT] <= 0.0:
        mode[MODE_STATUS] = STATUS_PRESSURE_LEFT
    elif y[PRESSURE_RIGHT] <= 0.0:
        mode[MODE_STATUS] = STATUS_PRESSURE_RIGHT
