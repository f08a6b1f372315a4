"""The thesis's friction: Coulomb, with separate stiction and slip levels (section 3.3.3)."""

from __future__ import annotations

from dataclasses import dataclass

from phact.friction.base import Friction

__all__ = ["CoulombFriction"]


@dataclass(frozen=True)
class CoulombFriction(Friction):
    """A ram at rest stays stuck while the force on it is within the set's stiction; once
    broken away it slides against the constant slip level until its velocity returns to zero
    (F_coul of eq. 3.19)."""

    KIND = "coulomb"

    @property
    def is_thesis(self) -> bool:
        """The thesis's."""
        return True
