"""Input signals (servo current or command position) as small compiled functions of time.

Each is one module with a frozen dataclass that subclasses :class:`~phact.signals.base.Signal`
and registers its ``KIND`` (see :mod:`phact.components`).
"""

from phact.signals.base import Signal
from phact.signals.pulse import Pulse
from phact.signals.sine import Sine
from phact.signals.step import Step
from phact.signals.tabulated import Tabulated

__all__ = ["Pulse", "Signal", "Sine", "Step", "Tabulated"]
