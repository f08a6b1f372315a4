"""The sealed actuator's dynamic stiffness F/X on the linear model: the stiffness test's prediction.

With the spool at null the linear model (eqs. 4.3-4.5) is the air spring A_p^2/C_air in series
with the leakage dashpot A_p^2/C_1, in parallel with the viscous damping, carrying the moving
mass: what the non-linear model's stiffness test
(:mod:`phact.analysis.testbench.stiffness_test`) should measure.
"""

from __future__ import annotations

import math

from phact.analysis.laws.air_spring import stroke_position
from phact.analysis.linear.linearize import OperatingPoint, linearize
from phact.model.linear import open_loop
from phact.parameters import ActuatorParameters, Payload
from phact.validation import positive

__all__ = ["linear_dynamic_stiffness"]


def linear_dynamic_stiffness(
    actuator: ActuatorParameters,
    frequency: float,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    payload_mass: float = 0.0,
    payload_damping: float = 0.0,
) -> complex:
    """F/X at ``frequency`` Hz of the linear model (eqs. 4.3-4.5) with the spool at null, N/m.

    The actuator is linearized (``phact.analysis.linear.linearize``) at rest at ``position`` with
    both chambers at ``chamber_pressure`` (default 80 % of supply), carrying the payload; its
    compliance is the set's V/(k P_av). Re(F/X) + M_T omega^2 = K (omega tau)^2/(1 +
    (omega tau)^2): the air spring less what the leakage relaxes in a period; the viscous
    damping is all in Im(F/X). The damper, linearized at rest, adds nothing.
    """
    positive("frequency", frequency, "must be a finite frequency > 0 Hz")
    stroke_position(actuator, position)
    point = OperatingPoint.at_rest(actuator, chamber_pressure, position=position)
    plant = open_loop(
        linearize(actuator, Payload(mass=payload_mass, damping=payload_damping), point),
        spool_dynamics=True, with_position=True,
    )
    response = plant(2j * math.pi * frequency)
    compliance = response[plant.output_index["position"], plant.input_index["external_force"]]
    return complex(1.0 / compliance)
