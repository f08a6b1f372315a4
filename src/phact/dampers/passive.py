"""The passive damper at its fixed opening, on either side of the force sensor (5.5.1, 6.2.3.1).

``actuator_side`` is the thesis's rig: the damper rod on the ram, inside the force loop, so the
force sensor reads the damper's force with the piston's and the impedance controller's force
loop works against it (Section 6.2.3.1: "located on the actuator side of the force transducer,
however, the hydraulic damper actually degrades performance when force feedback is used").
``environment_side`` is the thesis's recommendation (Section 6.4.1, item 5): the damper acts on
the port beyond the sensor, so its damping adds to whatever the force loop renders.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from phact.dampers.base import Damper

__all__ = ["ActuatorSideDamper", "EnvironmentSideDamper"]


@njit(error_model="numpy", cache=True, inline="always")
def beyond_sensor(parameters):
    """1.0: the damper's force acts on the environment side of the force sensor."""
    return 1.0


@dataclass(frozen=True)
class ActuatorSideDamper(Damper):
    """The thesis's damper: the set's opening, between the ram and the force sensor."""

    KIND = "actuator_side"

    @property
    def is_thesis(self) -> bool:
        """The thesis's rig."""
        return True


@dataclass(frozen=True)
class EnvironmentSideDamper(Damper):
    """The set's damper at its opening, on the environment side of the force sensor: the
    sensor reads the force into the damper and the load, not the damper's own."""

    KIND = "environment_side"
    outside = beyond_sensor

    @property
    def outside_force_loop(self) -> bool:
        """Always: the sensor does not read the damper's force."""
        return True
