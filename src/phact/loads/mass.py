"""A payload mass with viscous friction rigidly coupled to the ram (M_L, b_L of eq. 3.19)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.loads.base import Load, payload_mass
from phact.units import DAMPING, FORCE, MASS
from phact.validation import finite, non_negative

__all__ = ["PAYLOAD_KEYS", "RigidPayload", "check_payload"]

_NON_NEGATIVE = "must be a finite, non-negative number (SI)"

PAYLOAD_KEYS = (
    Key("mass", MASS, "payload mass M_L", payload=True),
    Key("damping", DAMPING, "payload viscous damping b_L", 0.0, payload=True),
    Key("external_force", FORCE, "constant external force F_ext along +x", 0.0),
)
"""The keys every payload on the ram shares: M_L and b_L (or "thesis") and F_ext."""


@njit(error_model="numpy", cache=True, inline="always")
def payload_force(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """Drag -b_L v and the push F_ext on the ram, N (eq. 3.19)."""
    _mass, damping, external_force = parameters
    return -damping * v + external_force


def check_payload(load: object, *non_negative_fields: str, finite_fields: tuple = ()) -> None:
    """Raise ParameterError naming ``load.<field>`` unless the masses, dampings and
    stiffnesses named are finite and >= 0 and the other fields finite (SI)."""
    for name in non_negative_fields:
        non_negative(f"load.{name}", getattr(load, name), _NON_NEGATIVE)
    for name in finite_fields:
        finite(f"load.{name}", getattr(load, name), "must be finite (SI)")


@dataclass(frozen=True)
class RigidPayload(Load):
    """Payload of ``mass`` kg and viscous ``damping`` N s/m, pushed by ``external_force`` N.

    The sensor between ram and payload reads F_td = M_L dv/dt + b_L v - F_ext (eq. 4.9).

    Attributes
    ----------
    mass : float
        M_L, the payload's mass, kg (default 0: the ram alone).
    damping : float
        b_L, its viscous damping, N s/m (default 0).
    external_force : float
        F_ext, a constant push on it along +x, N (default 0).
    """

    mass: float = 0.0
    damping: float = 0.0
    external_force: float = 0.0

    KIND = "mass"
    KEYS = PAYLOAD_KEYS
    PACKED = ("mass", "damping", "external_force")
    added_mass = payload_mass
    force = payload_force

    def __post_init__(self) -> None:
        check_payload(self, "mass", "damping", finite_fields=("external_force",))
