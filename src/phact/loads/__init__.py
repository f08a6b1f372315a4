"""The environments the ram meets at its interaction port (the force sensor).

A load is a frozen dataclass with SI values and compiled kernels, all with the same shape:

- ``locked`` (class constant): the ram is held fixed (no motion at all);
- ``N_STATES`` (class constant) states of its own, stored after the actuator's;
- ``parameters()``: the packed float array the kernels read;
- ``initial_state()``: its states at t = 0;
- ``added_mass(p, at)``: mass rigidly coupled to the ram, kg (M_L of eq. 3.19);
- ``force(t, x, v, y, offset, p, at)``: force it exerts on the ram besides inertia, N;
- ``derivatives(t, x, v, y, offset, p, at, dy)``: rates of its own states;
- optionally ``fastest_rate(moving_mass)``: its own fastest rate, 1/s, which shortens the
  default integration step (a stiff spring or contact), and ``STATE_UNITS``.

Kernels read their parameters from ``p[at:]`` and their states from ``y[offset:]`` (the
whole arrays are passed: slicing in compiled code costs a reference count per call).

New environments are new modules of this package; neither the model nor the integrator
changes.
"""

from phact.loads.free_mass import FreeMass
from phact.loads.immobilized import Immobilized
from phact.loads.mass import RigidPayload
from phact.loads.shaker import ShakenPayload
from phact.loads.tethered import TetheredPayload

Load = Immobilized | RigidPayload | TetheredPayload | FreeMass | ShakenPayload

__all__ = [
    "FreeMass",
    "Immobilized",
    "Load",
    "RigidPayload",
    "ShakenPayload",
    "TetheredPayload",
]
