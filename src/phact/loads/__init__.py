"""The environments the ram meets at its interaction port (the force sensor).

Each is one module with a frozen dataclass that subclasses :class:`~phact.loads.base.Load`
and registers its ``KIND`` (see :mod:`phact.components`). New environments are new modules;
neither the model nor the integrator changes.
"""

from phact.loads.base import Load
from phact.loads.free_mass import FreeMass
from phact.loads.immobilized import Immobilized
from phact.loads.mass import RigidPayload
from phact.loads.shaker import ShakenPayload
from phact.loads.tethered import TetheredPayload

__all__ = [
    "FreeMass",
    "Immobilized",
    "Load",
    "RigidPayload",
    "ShakenPayload",
    "TetheredPayload",
]
