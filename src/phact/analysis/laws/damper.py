"""The passive hydraulic damper of a parameter set (Sec. 5.2.2): its coefficient, its seals.

The damper's laws in its own numbers (eqs. 5.6-5.9, the describing functions) are
:mod:`phact.elements.damper`'s; here they meet an actuator set: the coefficient c of eq. 5.6 at
any valve opening, and the friction the damper's own seals add to the ram's.
"""

from __future__ import annotations

from phact.elements.damper import damper_force_coefficient, damper_opening
from phact.parameters import ActuatorParameters

__all__ = ["damper_coefficient", "damper_seal_friction"]


def damper_coefficient(actuator: ActuatorParameters, opening: float | None = None) -> float:
    """c of eq. 5.6, F_d = c |v| v, N/(m/s)^2, for the actuator's damper at ``opening``.

    c = rho_oil A_h^3 / (2 (C_do a_d A_d*)^2). ``opening`` (a_d, in (0, 1]) defaults to the
    actuator's own; with ``opening=None`` and the damper removed, c = 0.
    """
    if opening is None:
        return actuator.damper_force_coefficient
    return damper_force_coefficient(
        actuator.hydraulic_piston_area, actuator.oil_density,
        actuator.damper_discharge_coefficient,
        damper_opening(opening) * actuator.damper_max_orifice_area,
    )


def damper_seal_friction(actuator: ActuatorParameters) -> float:
    """Sliding friction of the damper's own seals, N: slip with the damper less slip without.

    Table 3-IV gives the rig's friction with and without the damper; the difference is what
    fitting the damper added (1.89 lbf for thesis1983), and what a load cell between the
    pneumatic cylinder and the damper carries besides the orifice force. Never below zero; zero
    with the damper removed.
    """
    if not actuator.damper_installed:
        return 0.0
    return max(0.0, actuator.slip_with_damper - actuator.slip_without_damper)
