"""A payload on the ram pushed by a sinusoidal force: the shaker of the air-stiffness test (5.2.1).

The thesis estimated the open-loop air column's stiffness "by comparing the amplitudes of an
oscillating disturbance force and the resulting displacement" (Section 5.2.1); this load is
that disturbance: a mass rigidly on the ram, viscous drag, and F_offset + F_amp sin(2 pi f t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from phact.errors import ParameterError
from phact.loads.immobilized import _no_states
from phact.loads.mass import _payload_mass, check_load_values


@njit(error_model="numpy", cache=True, inline="always")
def _shaken_force(
    t: float, x: float, v: float, y: np.ndarray, offset: int, p: np.ndarray, at: int
) -> float:
    # [mass, damping, force_offset, force_amplitude, frequency]
    return -p[at + 1] * v + p[at + 2] + p[at + 3] * math.sin(2.0 * math.pi * p[at + 4] * t)


@dataclass(frozen=True)
class ShakenPayload:
    """Payload of ``mass`` kg and viscous ``damping`` N s/m on the ram, pushed along +x by
    ``force_offset + force_amplitude sin(2 pi frequency t)`` N (``frequency`` in Hz).

    The force starts at t = 0 at its offset (the sine is zero there), so a run has no jump to
    locate. With ``force_amplitude = 0`` it is a constant push, the creep test of a sealed
    cylinder. The sensor reads F_td = M_L dv/dt + b_L v - F(t), as for a RigidPayload.
    """

    mass: float = 0.0
    damping: float = 0.0
    force_offset: float = 0.0
    force_amplitude: float = 0.0
    frequency: float = 1.0

    locked: ClassVar[bool] = False
    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    added_mass: ClassVar = _payload_mass
    force: ClassVar = _shaken_force
    derivatives: ClassVar = _no_states

    def __post_init__(self) -> None:
        check_load_values(self, ("mass", "damping"), ("force_offset", "force_amplitude"))
        if not math.isfinite(self.frequency) or self.frequency <= 0.0:
            raise ParameterError(
                "load.frequency", self.frequency, "must be a finite frequency > 0 Hz"
            )

    def applied_force(self, time: np.ndarray) -> np.ndarray:
        """The disturbance force F(t) at ``time`` (s), N, without the payload's drag."""
        t = np.asarray(time, dtype=float)
        return self.force_offset + self.force_amplitude * np.sin(2.0 * np.pi * self.frequency * t)

    def parameters(self) -> np.ndarray:
        """Packed [mass, damping, force_offset, force_amplitude, frequency] for the kernels."""
        return np.array(
            [self.mass, self.damping, self.force_offset, self.force_amplitude, self.frequency]
        )

    def initial_state(self) -> np.ndarray:
        """No states of its own: it moves with the ram."""
        return np.zeros(0)
