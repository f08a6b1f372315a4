"""The pneumatic lines between the servovalve's load ports and the chambers.

Each line is one module with a frozen dataclass that subclasses
:class:`~phact.lines.base.Line` and registers its ``KIND``; a parameter set chooses one in its
``[line]`` table (default ``none``: the valve's ports open straight into the chambers, as in
the thesis).
"""

from phact.lines.base import Line
from phact.lines.lumped import LumpedLine
from phact.lines.none import NoLine

__all__ = ["Line", "LumpedLine", "NoLine"]
