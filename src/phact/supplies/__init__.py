"""The air supply the servovalve draws on: an ideal source, or a regulator that droops.

Each supply is one module with a frozen dataclass that subclasses
:class:`~phact.supplies.base.Supply` and registers its ``KIND``; a parameter set chooses one in
its ``[supply]`` table (default ``ideal``: the set's supply pressure whatever the flow, as in
the thesis's model, section 3.2.1.1).
"""

from phact.supplies.base import Supply
from phact.supplies.ideal import IdealSupply
from phact.supplies.regulator import Regulator

__all__ = ["IdealSupply", "Regulator", "Supply"]
