"""Controllers: the law that sets the servo current from the command and the measurements.

A controller is a frozen dataclass with SI values, a ``signal`` (its command or input, see
``phact.signals``) and compiled kernels of one shape:

- ``N_STATES`` (class constant): states of its own (filters, observers), after the load's;
- ``parameters()``: the packed float array the kernels read;
- ``initial_state()``: its states at t = 0;
- ``current(t, command, x, v, sensor_force, p_left, p_right, y, offset, p, at) -> I`` (A);
- ``derivatives(t, command, x, v, sensor_force, p_left, p_right, y, offset, p, at, dy)``,

reading parameters from ``p[at:]`` and states from ``y[offset:]``.

The measurements offered are those of the thesis's rig plus the two chamber pressures that
chapter 6 recommends adding. New controllers are new modules; the integrator never changes.
"""

from phact.control.feedback import PositionVelocityForceFeedback
from phact.control.impedance import ImpedanceController
from phact.control.open_loop import OpenLoop
from phact.control.position import PositionFeedback

Controller = OpenLoop | PositionFeedback | PositionVelocityForceFeedback | ImpedanceController

__all__ = [
    "Controller",
    "ImpedanceController",
    "OpenLoop",
    "PositionFeedback",
    "PositionVelocityForceFeedback",
]
