"""The seals' friction on the ram: Coulomb (the thesis's), Stribeck, or LuGre.

Each law is one module with a frozen dataclass that subclasses
:class:`~phact.friction.base.Friction` and registers its ``KIND``; a parameter set chooses one
in its ``[friction]`` table (default ``coulomb``: stiction and slip with the stick/slip
switch, section 3.3.3). Their levels are the set's stiction and slip fields.
"""

from phact.friction.base import Friction
from phact.friction.coulomb import CoulombFriction
from phact.friction.lugre import LuGreFriction
from phact.friction.stribeck import StribeckFriction

__all__ = ["CoulombFriction", "Friction", "LuGreFriction", "StribeckFriction"]
