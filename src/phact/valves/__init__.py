"""The servovalve: which ports its spool opens, and how the spool follows the current.

Each valve is one module with a frozen dataclass that subclasses
:class:`~phact.valves.base.Valve` and registers its ``KIND`` (see :mod:`phact.components`);
a parameter set chooses one in its ``[valve]`` table (default: the thesis's spool valve).
"""

from phact.valves.base import Valve
from phact.valves.pressure_control import PressureControlValve
from phact.valves.spool import SecondOrderSpoolValve, SpoolValve
from phact.valves.two_stage import TwoStageSecondOrderValve, TwoStageValve

__all__ = ["PressureControlValve", "SecondOrderSpoolValve", "SpoolValve",
           "TwoStageSecondOrderValve", "TwoStageValve", "Valve"]
