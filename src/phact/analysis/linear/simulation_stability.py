"""What the linear model predicts of a simulation's feedback loop: a warning if it is unstable.

It maps a :class:`~phact.simulation.Simulation` onto the linear model (the actuator linearized
at rest with its rigid payload, Section 4.2; the loop closed with the controller's gains,
eq. B.1) and reads the closed loop's poles; the only module of the linear analysis that knows a
simulation.
"""

from __future__ import annotations

import numpy as np

from phact.analysis.linear.impedance import critical_force_gain
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import critical_gain
from phact.control import ImpedanceController
from phact.loads import RigidPayload
from phact.model.linear import closed_loop, loop_transfer_function
from phact.parameters.linear import LinearParameters
from phact.simulation import Simulation

__all__ = ["predicted_instability"]


def _impedance_warning(
    lp: LinearParameters, controller: ImpedanceController, growth: float
) -> str:
    limit = critical_force_gain(lp, controller.stiffness, controller.damping, spool_dynamics=True)
    where = (
        f"the force gain must stay below {limit.gain:.4g} A/N" if limit.finite
        else "no force gain is stable at this stiffness and damping"
    )
    return (
        "the linear model (linearized at rest, Section 4.2) predicts this impedance loop "
        f"unstable: its fastest closed-loop pole grows at {growth:.3g} 1/s; for K_x = "
        f"{controller.stiffness:.4g} N/m and K_v = {controller.damping:.4g} N s/m {where} "
        f"(K_aK_F = {controller.force_gain:.4g} A/N given); more damping K_v raises the limit "
        "(Figs. 5-5, 6-1). The non-linear run may diverge or end in a limit cycle."
    )


def predicted_instability(simulation: Simulation) -> str | None:
    """A warning if the linear model predicts the simulation's feedback loop unstable.

    The actuator is linearized at rest (Section 4.2, chambers at 80 % of supply) with its
    rigid payload, the loop closed with the controller's gains (eq. B.1, spool dynamics
    included) and its signal path's filters and amplifier lag. Returns None for open loop, a
    locked load, an actuator with parts the linear model does not describe (a line, a
    regulator, another valve, a damper beyond the sensor or driven: it predicts nothing for
    them), a filled extension slot (a tether's force is in no linear model), a controller
    with pressure feedback, or a stable prediction. The
    simulation still runs: the thesis itself ran unstable gains (Fig. 4-8d).
    """
    gains, load = simulation.controller.loop_gains, simulation.load
    if gains is None or not isinstance(load, RigidPayload) or not simulation.actuator.thesis_parts:
        return None
    if simulation.extensions:
        return None  # the linear model would drop the extension's force on the ram unsaid
    if getattr(simulation.controller, "pressure_feedback_gain", 0.0):
        return None  # eq. B.1's loops do not hold the pressure feedback: it predicts nothing
    lp = linearize(simulation.actuator, load)
    # The signal path's filters and amplifier lag, if any, are states of the loop too.
    path = simulation.controller.linear_signal_path
    growth = float(np.max(closed_loop(lp, *gains, **path).poles().real))
    if growth <= 0.0:
        return None
    if isinstance(simulation.controller, ImpedanceController):
        return _impedance_warning(lp, simulation.controller, growth)
    limit = critical_gain(loop_transfer_function(lp, "position", 0.0, gains[1], gains[2]))
    where = (f"the critical position gain is {limit.gain:.4g} A/m" if limit.finite
             else "no position gain is stable with these velocity and force gains")
    return (
        f"the linear model (linearized at rest, Section 4.2) predicts this loop unstable: "
        f"its fastest closed-loop pole grows at {growth:.3g} 1/s; {where} against "
        f"{gains[0]:.4g} A/m given. The non-linear run may diverge or end in a limit cycle."
    )
