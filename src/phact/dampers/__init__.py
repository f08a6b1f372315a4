"""The hydraulic damper's mounting and drive: where it sits and how its orifice is set.

Each is one module with a frozen dataclass that subclasses :class:`~phact.dampers.base.Damper`
and registers its ``KIND``; a parameter set chooses one in its ``[damper]`` table (default
``actuator_side``: the thesis's rig, the set's fixed opening a_d, the damper between the ram and
the force sensor, Section 2.3). The damper's law itself (eq. 5.6) is the set's
(``phact.elements.damper``); these parts say only where its force goes and what its opening is.
"""

from phact.dampers.base import Damper
from phact.dampers.passive import ActuatorSideDamper, EnvironmentSideDamper
from phact.dampers.semi_active import SemiActiveDamper

__all__ = ["ActuatorSideDamper", "Damper", "EnvironmentSideDamper", "SemiActiveDamper"]
