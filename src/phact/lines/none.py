"""No line: the valve's load ports open straight into the chambers (the thesis's model)."""

from __future__ import annotations

from dataclasses import dataclass

from phact.lines.base import Line

__all__ = ["NoLine"]


@dataclass(frozen=True)
class NoLine(Line):
    """The valve's openings see the chambers' own pressures and feed the chambers directly:
    the thesis's actuator, whose valve sits on the cylinder."""

    KIND = "none"

    @property
    def is_thesis(self) -> bool:
        """The thesis's."""
        return True
