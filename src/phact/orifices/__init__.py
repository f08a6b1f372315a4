"""The orifice law: the flow through a metering opening for the pressures either side.

Each law is one module with a frozen dataclass that subclasses
:class:`~phact.orifices.base.OrificeLaw` and registers its ``KIND``; a parameter set chooses
one in its ``[orifice]`` table (default: the thesis's incompressible law, eq. 3.26).
"""

from phact.orifices.base import OrificeLaw
from phact.orifices.incompressible import IncompressibleOrifice
from phact.orifices.isentropic import IsentropicNozzle
from phact.orifices.iso6358 import Iso6358Orifice

__all__ = ["IncompressibleOrifice", "IsentropicNozzle", "Iso6358Orifice", "OrificeLaw"]
