"""The open-loop air column's inherent stiffness (Section 5.2.1) in closed form, for a set.

Sealed chambers (spool at null) make the double-acting cylinder two air springs in parallel.
Here are the thesis's laws for them evaluated for an actuator set, with the rig's defaults
(ram centred, chambers at the null pressure of 80 % of supply, isentropic n = k): the
polytropic static force (eqs. 5.1-5.2), the elastic energy it stores and how far a force
pushes the sealed ram (eq. 5.2 integrated and inverted), its linear stiffness (eq. 5.3), the
non-linear model's own static law and stiffness, and the time constant with which piston leakage
"makes the restoring force decay with time". The formulas are :mod:`phact.elements.air_spring`'s.

Sign convention. phact's +x enlarges the left chamber (eqs. 3.23-3.24), so an external force
F along +x compresses the right chamber; F is the external force that holds the ram
``displacement`` from its equilibrium, F/x > 0.

The non-linear model's chambers (eqs. 3.20-3.21) use the compliance V/(k P_av) with a fixed
mean pressure P_av, not their own pressure: its small-signal stiffness is k P_av A_p^2
(1/V_L + 1/V_R) (:func:`model_stiffness`), whatever the chambers hold.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from phact.elements.air_spring import (
    absolute_pressure,
    air_spring_stiffness,
    model_air_force,
    polytropic_energy,
    polytropic_exponent,
    polytropic_force,
    relaxation_time,
)
from phact.elements.chamber import chamber_volumes
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.model.null import null_equilibrium_pressure
from phact.parameters import ActuatorParameters
from phact.validation import positive, within

__all__ = [
    "CURVE_POINTS",
    "STROKE_FRACTION",
    "chamber_volumes_at",
    "displaced_position",
    "leakage_time_constant",
    "linear_stiffness",
    "model_static_force",
    "model_stiffness",
    "natural_stiffness",
    "passive_deflection",
    "sealed_state",
    "static_force",
    "static_force_curve",
    "stored_energy",
    "stroke_position",
]

_volumes = plain_python(chamber_volumes)  # eqs. 3.23-3.24 evaluated from Python


# ----- checks ---------------------------------------------------------------------------------


def stroke_position(actuator: ActuatorParameters, position: float, name: str = "position") -> float:
    """``position`` m as a float if it lies within the stroke, else ParameterError(``name``)."""
    return within(
        name, position, -actuator.half_stroke, actuator.half_stroke,
        f"must lie within the stroke, |x| <= {actuator.half_stroke:.6g} m (half_stroke)",
    )


def sealed_state(
    actuator: ActuatorParameters, position: float, chamber_pressure: float | None,
    exponent: float | None,
) -> tuple[float, float]:
    """(P_i, n) of the sealed chambers with the defaults: the null pressure (the valve's own
    balance, 80 % of supply for the thesis's) and n = k; the position, the pressure and the
    exponent each checked."""
    stroke_position(actuator, position)
    pressure = (
        null_equilibrium_pressure(actuator)
        if chamber_pressure is None else float(chamber_pressure)
    )
    absolute_pressure("chamber_pressure", pressure)
    n = actuator.heat_capacity_ratio if exponent is None else float(exponent)
    polytropic_exponent(n, actuator.heat_capacity_ratio)
    return pressure, n


def displaced_position(
    actuator: ActuatorParameters, position: float, displacement: np.ndarray | float
) -> np.ndarray:
    """position + ``displacement`` (m, vectorized), refused if it leaves the stroke."""
    moved = position + np.asarray(displacement, dtype=float)
    if not np.all(np.isfinite(moved)) or np.any(np.abs(moved) > actuator.half_stroke):
        raise ParameterError(
            "displacement", displacement,
            f"position + displacement must stay within the stroke, |x| <= "
            f"{actuator.half_stroke:.6g} m (half_stroke); the equilibrium is at {position:.6g} m",
        )
    return moved


# ----- the laws (eqs. 5.1-5.3) ----------------------------------------------------------------


def chamber_volumes_at(actuator: ActuatorParameters, position: float) -> tuple[float, float]:
    """(V_L, V_R) of ``actuator`` with the ram at ``position`` m, m^3 (eqs. 3.23-3.24)."""
    stroke_position(actuator, position)
    return _volumes(actuator.centre_chamber_volume, actuator.piston_area, position)


def _initial_and_displaced_volumes(
    actuator: ActuatorParameters, position: float, displacement: np.ndarray | float
) -> tuple[tuple[float, float], tuple[np.ndarray, np.ndarray]]:
    """((V_Li, V_Ri) at ``position``, (V_L, V_R) moved ``displacement`` m from it), m^3
    (eqs. 3.23-3.24): the two states a static law compares; the displacement checked first."""
    moved = displaced_position(actuator, position, displacement)
    initial = chamber_volumes_at(actuator, position)
    return initial, _volumes(actuator.centre_chamber_volume, actuator.piston_area, moved)


def static_force(
    actuator: ActuatorParameters,
    displacement: np.ndarray | float,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> np.ndarray | float:
    """External force holding the sealed ram ``displacement`` m from equilibrium, N (eq. 5.2).

    F = A_p P_i [(V_Ri/(V_Ri - A_p x))^n - (V_Li/(V_Li + A_p x))^n], the chambers taken
    polytropically (eq. 5.1) from P_i at the equilibrium ``position`` (volumes V_Li, V_Ri).
    Defaults: P_i = 80 % of supply, n = k. Vectorized over ``displacement``.
    """
    pressure, n = sealed_state(actuator, position, chamber_pressure, exponent)
    initial, volumes = _initial_and_displaced_volumes(actuator, position, displacement)
    return polytropic_force(actuator.piston_area, pressure, initial, volumes, n)


def stored_energy(
    actuator: ActuatorParameters,
    displacement: np.ndarray | float,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> np.ndarray | float:
    """Elastic energy the sealed air spring stores pushed ``displacement`` m from its
    equilibrium at ``position``, J: eq. 5.2 integrated in closed form
    (:func:`phact.elements.air_spring.polytropic_energy`); defaults as :func:`static_force`."""
    pressure, n = sealed_state(actuator, position, chamber_pressure, exponent)
    displaced_position(actuator, position, displacement)
    initial = chamber_volumes_at(actuator, position)
    return polytropic_energy(actuator.piston_area, pressure, initial, displacement, n)


def passive_deflection(
    actuator: ActuatorParameters,
    force: float,
    *,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> float:
    """How far ``force`` N along +x pushes the sealed, centred ram, m: the root of eq. 5.2,
    F(x) = ``force``, within the stroke (the half stroke where even the end stop holds less).

    Defaults as :func:`static_force`. The spring stiffens as a chamber empties (eq. 5.2
    grows without bound as V_R -> 0), so for any force a stop that leaves some volume is
    reached only if the force exceeds eq. 5.2 there."""
    positive("force", force, "must be a positive force in N")
    stop = actuator.half_stroke

    def excess(x: float) -> float:
        return float(static_force(actuator, x, chamber_pressure=chamber_pressure,
                                  exponent=exponent)) - force

    if excess(stop) <= 0.0:
        return stop
    return float(brentq(excess, 0.0, stop, xtol=1e-12 * stop, rtol=1e-12))


def linear_stiffness(
    actuator: ActuatorParameters, position: float, chamber_pressure: float, exponent: float
) -> float:
    """K = n P_i A_p^2 (1/V_Li + 1/V_Ri), N/m: eq. 5.3, the slope of eq. 5.2 at x = 0.

    (The thesis writes "F =" for this expression; it is the stiffness dF/dx.)
    """
    pressure, n = sealed_state(actuator, position, chamber_pressure, exponent)
    left, right = chamber_volumes_at(actuator, position)
    return air_spring_stiffness(n, pressure, actuator.piston_area, left, right)


def natural_stiffness(
    actuator: ActuatorParameters,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> float:
    """The open-loop actuator's air stiffness (eq. 5.3), N/m, by default as the rig stands.

    The rig stands with the ram centred, the chambers at the null pressure (80 % of supply),
    isentropic (n = k). For thesis1983: 1.4 x 14400 lbf/ft^2 x (7.5e-3 ft^2)^2 x 2/3.5e-3 ft^3
    = 648 lbf/ft.

    Parameters
    ----------
    actuator : ActuatorParameters
        The actuator, SI.
    position : float, optional
        The ram's position x, m (default 0: centred).
    chamber_pressure : float, optional
        Both chambers' pressure, Pa absolute; None (default): the null pressure.
    exponent : float, optional
        The polytropic exponent n; None (default): the gas's k (isentropic).

    Returns
    -------
    float
        The stiffness, N/m.
    """
    pressure, n = sealed_state(actuator, position, chamber_pressure, exponent)
    return linear_stiffness(actuator, position, pressure, n)


def model_stiffness(actuator: ActuatorParameters, position: float = 0.0) -> float:
    """The non-linear model's own air stiffness with the ports sealed, N/m.

    k P_av A_p^2 (1/V_L + 1/V_R): eq. 5.3 with n P_i = k P_av, since the chamber law (eqs.
    3.20-3.21) takes its compliance V/(k P_av) about the mean pressure, not the chamber's.
    Centred this is A_p^2/C_air (eq. 4.4): 518 lbf/ft for thesis1983.
    """
    return natural_stiffness(
        actuator, position=position, chamber_pressure=actuator.average_pressure,
        exponent=actuator.heat_capacity_ratio,
    )


def model_static_force(
    actuator: ActuatorParameters,
    displacement: np.ndarray | float,
    *,
    position: float = 0.0,
) -> np.ndarray | float:
    """The non-linear model's own static law, N: the force holding its sealed, leak-free ram
    ``displacement`` m from ``position`` (:func:`phact.elements.air_spring.model_air_force`)."""
    stroke_position(actuator, position)
    initial, volumes = _initial_and_displaced_volumes(actuator, position, displacement)
    return model_air_force(actuator.heat_capacity_ratio, actuator.average_pressure,
                           actuator.piston_area, initial, volumes)


# ----- leakage --------------------------------------------------------------------------------


def leakage_time_constant(
    actuator: ActuatorParameters,
    *,
    position: float = 0.0,
    chamber_pressure: float | None = None,
    exponent: float | None = None,
) -> float:
    """tau = A_p^2/(R_al K) = C_air/R_al, s: how fast piston leakage relaxes the air spring.

    With the ports sealed, eq. 4.4 reads C_air dP_pl/dt = -A_p v - R_al P_pl, with the
    series compliance of the two chambers C_air = A_p^2/K (K of eq. 5.3; centred, V*/(2 n P_i),
    Table 4-I's C_air with n P_i = k P_av). Held still (v = 0), the load pressure and so the
    restoring force decay as exp(-t/tau). Pushed by a constant force F, P_pl = -F/A_p stays
    and the ram creeps at v = R_al F/A_p^2: x(t) = (F/K)(1 + t/tau), the apparent static
    stiffness falling as K/(1 + t/tau). The air spring in series with the leakage dashpot
    A_p^2/R_al is a Maxwell element of relaxation time tau. ``math.inf`` without leakage.

    Defaults as :func:`natural_stiffness`; for the non-linear model's own chambers pass
    ``chamber_pressure = actuator.average_pressure`` and n = k.
    """
    stiffness = natural_stiffness(
        actuator, position=position, chamber_pressure=chamber_pressure, exponent=exponent
    )
    return relaxation_time(actuator.piston_area, actuator.leakage_coefficient, stiffness)


STROKE_FRACTION = 0.98
"""Share of the free travel to either end stop that the curve spans."""

CURVE_POINTS = 201
"""Displacements the curve is sampled at."""


def static_force_curve(
    actuator: ActuatorParameters, position: float, pressure: float, exponent: float,
    points: int = CURVE_POINTS,
) -> tuple[np.ndarray, np.ndarray]:
    """Displacements [m] from the equilibrium ``position`` [m] across the free stroke, and eq.
    5.2's external force [N] there, for chambers charged to ``pressure`` [Pa, absolute] and
    polytropic ``exponent`` n."""
    lower, upper = -actuator.half_stroke - position, actuator.half_stroke - position
    displacement = np.linspace(STROKE_FRACTION * lower, STROKE_FRACTION * upper, points)
    force = static_force(actuator, displacement, position=position, chamber_pressure=pressure,
                         exponent=exponent)
    return displacement, force  # type: ignore[return-value]  # an array for an array
