"""Design aids for the hybrid actuator's components (sec. 6.2): sizing from ratings to physics."""

from __future__ import annotations

__all__: list[str] = []
