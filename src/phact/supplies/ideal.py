"""The thesis's supply: an ideal pressure source at the set's supply pressure (section 3.2.1.1)."""

from __future__ import annotations

from dataclasses import dataclass

from phact.supplies.base import Supply

__all__ = ["IdealSupply"]


@dataclass(frozen=True)
class IdealSupply(Supply):
    """The valve's supply port at the set's supply pressure P_s whatever the flow it draws:
    the thesis's constant pressure (and enthalpy) source."""

    KIND = "ideal"

    @property
    def is_thesis(self) -> bool:
        """The thesis's."""
        return True
