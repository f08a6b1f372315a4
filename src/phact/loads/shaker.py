"""A payload on the ram pushed by a sinusoidal force: the shaker of the air-stiffness test (5.2.1).

The thesis estimated the open-loop air column's stiffness "by comparing the amplitudes of an
oscillating disturbance force and the resulting displacement" (Section 5.2.1); this load is
that disturbance: a mass rigidly on the ram, viscous drag, and F_offset + F_amp sin(2 pi f t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.components import Key
from phact.errors import ParameterError
from phact.loads.base import Load, payload_mass
from phact.loads.mass import check_payload
from phact.units import DAMPING, FORCE, FREQUENCY, MASS, TIME
from phact.validation import positive

__all__ = ["ShakenPayload"]


@njit(error_model="numpy", cache=True, inline="always")
def shaken_force(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """Drag and the sinusoidal disturbance on the ram (removed from ``force_duration`` on), N."""
    _mass, damping, force_offset, force_amplitude, frequency, force_duration = parameters
    if t >= force_duration:
        return -damping * v
    return -damping * v + force_offset + force_amplitude * math.sin(2.0 * math.pi * frequency * t)


@njit(error_model="numpy", cache=True, inline="always")
def shaken_guard(t: float, x: float, v: float, states: tuple, parameters: tuple) -> float:
    """Time left of the disturbance, s: its sign changes where the push is removed."""
    return parameters[5] - t if parameters[5] < math.inf else 1.0


@dataclass(frozen=True)
class ShakenPayload(Load):
    """Payload of ``mass`` kg and viscous ``damping`` N s/m on the ram, pushed along +x by
    ``force_offset + force_amplitude sin(2 pi frequency t)`` N (``frequency`` in Hz).

    The force starts at t = 0 at its offset (the sine is zero there), so a run has no jump to
    locate. With ``force_amplitude = 0`` it is a constant push, the creep test of a sealed
    cylinder. The sensor reads F_td = M_L dv/dt + b_L v - F(t), as for a RigidPayload.

    Attributes
    ----------
    mass : float
        M_L, the payload's mass, kg (default 0).
    damping : float
        b_L, its viscous damping, N s/m (default 0).
    force_offset : float
        The steady part of the disturbance force, along +x, N (default 0).
    force_amplitude : float
        The amplitude of its sinusoidal part, N (default 0).
    frequency : float
        The frequency of its sinusoidal part, Hz (default 1).
    force_duration : float
        How long the disturbance acts from t = 0, s (a push, then let go); inf (default):
        throughout.
    """

    mass: float = 0.0
    damping: float = 0.0
    force_offset: float = 0.0
    force_amplitude: float = 0.0
    frequency: float = 1.0
    force_duration: float = math.inf

    KIND = "shaken"
    KEYS = (
        Key("mass", MASS, "payload mass M_L", 0.0, payload=True),
        Key("damping", DAMPING, "payload viscous damping b_L", 0.0, payload=True),
        Key("force_offset", FORCE, "steady part of the disturbance force, along +x", 0.0),
        Key("force_amplitude", FORCE, "amplitude of its sinusoidal part", 0.0),
        Key("frequency", FREQUENCY, "frequency of its sinusoidal part", 1.0),
        Key("force_duration", TIME, "how long the disturbance acts from t = 0 (a push, then "
            "let go); inf: throughout", math.inf),
    )
    PACKED = ("mass", "damping", "force_offset", "force_amplitude", "frequency",
              "force_duration")
    added_mass = payload_mass
    force = shaken_force
    guard = shaken_guard

    def __post_init__(self) -> None:
        check_payload(self, "mass", "damping", finite_fields=("force_offset", "force_amplitude"))
        positive("load.frequency", self.frequency, "must be a finite frequency > 0 Hz")
        if not float(self.force_duration) > 0.0:  # NaN fails too; inf never stops
            raise ParameterError("load.force_duration", self.force_duration,
                                 'must be a time > 0 (e.g. "0.2 s"), or inf for a disturbance '
                                 "that never stops")

    def applied_force(self, time: np.ndarray) -> np.ndarray:
        """The disturbance force F(t) at ``time`` (s), N, without the payload's drag."""
        t = np.asarray(time, dtype=float)
        force = self.force_offset + self.force_amplitude * np.sin(2.0 * np.pi * self.frequency * t)
        return np.where(t < self.force_duration, force, 0.0)
