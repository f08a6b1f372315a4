"""The ram clamped in place: the force-response test of Section 3.3.5.2 (Fig. 3-12)."""

from __future__ import annotations

from dataclasses import dataclass

from phact.loads.base import Load

__all__ = ["Immobilized"]


@dataclass(frozen=True)
class Immobilized(Load):
    """A fixture holding the ram at its initial position; the sensor reads the held force."""

    KIND = "immobilized"
    LOCKED = True
