"""The chamber law: how each air chamber's pressure answers its inflow and its change of volume.

Each law is one module with a frozen dataclass that subclasses
:class:`~phact.chambers.base.ChamberLaw` and registers its ``KIND``; a parameter set chooses
one in its ``[chamber]`` table (default: the thesis's compliance V/(k P_av), eq. 3.16).
"""

from phact.chambers.base import ChamberLaw
from phact.chambers.heat_transfer import HeatTransferChamber
from phact.chambers.mean_pressure import MeanPressureChamber
from phact.chambers.polytropic import PolytropicChamber

__all__ = ["ChamberLaw", "HeatTransferChamber", "MeanPressureChamber", "PolytropicChamber"]
