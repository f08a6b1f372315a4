"""Passive hydraulic damper: orifice pressure drop proportional to |v| v (eqs. 3.25, 5.6-5.9).

The damper is a closed oil cylinder of bore A_h whose oil is pushed through a valve orifice
C_do A_d. The incompressible orifice (Euler) equation gives the non-linear law of eq. 5.6,
F_d = c |v| v with c = rho_oil A_h^3 / (2 (C_do A_d)^2), and its tangent about a steady
velocity, b = 2 c |v_ss| (eq. 5.7). An amplitude-ratio measurement with a sinusoidal velocity
of amplitude V sees neither: it sees the first harmonic of c |v| v, the describing function
b_eq = 8 c V / (3 pi) (= 0.42 of eq. 5.7 at v_ss = V).

Two forces, opposite in sign: :func:`damper_force` is the force the damper exerts on the ram
(the model's kernel, opposing the velocity); :func:`damper_driving_force` is the force that
drives the damper rod, c |v| v along the velocity.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.validation import finite, non_negative, positive, within

__all__ = [
    "DESCRIBING_FUNCTION_FACTOR",
    "coulomb_describing_function_damping",
    "damper_driving_force",
    "damper_force",
    "damper_force_coefficient",
    "damper_opening",
    "describing_function_damping",
    "dimensionless_damper_force",
    "dimensionless_linearized_damper_force",
    "linearized_damping",
    "velocity_for_damping",
]

DESCRIBING_FUNCTION_FACTOR = 8.0 / (3.0 * math.pi)
"""b_eq / (c V): the first harmonic of c |V sin wt| V sin wt is (8 / 3 pi) c V^2 sin wt."""

_COEFFICIENT_UNIT = "N/(m/s)^2"


def damper_force_coefficient(
    hydraulic_piston_area: float,
    oil_density: float,
    discharge_coefficient: float,
    orifice_area: float,
) -> float:
    """Coefficient c of the damper force A_h P_hl = c |v| v, N/(m/s)^2 (eq. 5.6)."""
    return hydraulic_piston_area**3 * oil_density / (
        2.0 * (discharge_coefficient * orifice_area) ** 2
    )


@njit(error_model="numpy", cache=True, inline="always")
def damper_force(force_coefficient: float, velocity: float) -> float:
    """Force the damper exerts on the ram, N, opposing the velocity (A_h P_hl of eq. 3.19)."""
    return -force_coefficient * abs(velocity) * velocity


def _non_negative(field: str, value: float, unit: str) -> float:
    return non_negative(field, value, f"must be a finite number >= 0 {unit}")


def damper_opening(opening: float) -> float:
    """``opening`` a_d = A_d/A_d* as a float if it lies in (0, 1], else ParameterError."""
    return within(
        "opening", opening, 0.0, 1.0,
        "the damper opening a_d = A_d/A_d* must lie in (0, 1] (1 = valve full open); "
        "to remove the damper use damper_installed=False",
        include_low=False,
    )


def damper_driving_force(
    coefficient: float, velocity: float | np.ndarray
) -> float | np.ndarray:
    """F_d = c |v| v of eq. 5.6, N: the force that drives the damper rod at ``velocity`` m/s.

    Positive along the velocity: the damper resists with its negative, :func:`damper_force`
    (the force on the ram). ``coefficient`` is c, N/(m/s)^2.
    """
    _non_negative("coefficient", coefficient, _COEFFICIENT_UNIT)
    return -plain_python(damper_force)(coefficient, np.asarray(velocity, dtype=float))


def linearized_damping(coefficient: float, steady_velocity: float) -> float:
    """b = dF_d/dv at v_ss = 2 c |v_ss|, N s/m: eq. 5.7, rho A_h^3 |v_ss| / (C_do A_d)^2.

    The tangent of eq. 5.6 about a steady velocity ``steady_velocity`` (m/s).
    """
    _non_negative("coefficient", coefficient, _COEFFICIENT_UNIT)
    finite("steady_velocity", steady_velocity, "must be a finite velocity, m/s")
    return 2.0 * coefficient * abs(steady_velocity)


def describing_function_damping(coefficient: float, velocity_amplitude: float) -> float:
    """b_eq = 8 c V / (3 pi), N s/m: first-harmonic force over velocity for v = V sin(wt).

    What an amplitude-ratio measurement of the eq. 5.6 damper sees at velocity amplitude V
    (``velocity_amplitude``, m/s); 4/(3 pi) = 0.42 of eq. 5.7 taken at v_ss = V.
    """
    _non_negative("coefficient", coefficient, _COEFFICIENT_UNIT)
    _non_negative("velocity_amplitude", velocity_amplitude, "m/s")
    return DESCRIBING_FUNCTION_FACTOR * coefficient * velocity_amplitude


def coulomb_describing_function_damping(friction: float, velocity_amplitude: float) -> float:
    """4 F_c / (pi V), N s/m: the first-harmonic damping of a sliding friction ``friction`` N.

    A Coulomb force F_c sgn(v) against v = V sin(wt) has the first harmonic (4/pi) F_c sin(wt);
    it falls as the velocity amplitude V (m/s) grows.
    """
    _non_negative("friction", friction, "N")
    positive("velocity_amplitude", velocity_amplitude, "must be a finite velocity > 0 m/s")
    return 4.0 * friction / (math.pi * velocity_amplitude)


def dimensionless_damper_force(
    velocity_ratio: float | np.ndarray, opening: float, discharge_coefficient: float
) -> float | np.ndarray:
    """f_d = F_d / (A_h P_hl*) = |s_v| s_v / (C_do a_d)^2 (eq. 5.8), s_v = v/v*, a_d = A_d/A_d*.

    The thesis prints A_d and v_x for a_d and s_v (errata item 22).
    """
    damper_opening(opening)
    _non_negative("discharge_coefficient", discharge_coefficient, "")
    s_v = np.asarray(velocity_ratio, dtype=float)
    return np.abs(s_v) * s_v / (discharge_coefficient * opening) ** 2


def dimensionless_linearized_damper_force(
    velocity_ratio: float | np.ndarray,
    steady_velocity_ratio: float,
    opening: float,
    discharge_coefficient: float,
) -> float | np.ndarray:
    """f_d = 2 |s_v,ss| s_v / (C_do a_d)^2: eq. 5.9 as corrected (errata item 22).

    The printed 5.9 drops the steady velocity s_v,ss = v_ss/v*; dividing the dimensional
    eq. 5.7 by A_h P_hl* restores it.
    """
    damper_opening(opening)
    _non_negative("discharge_coefficient", discharge_coefficient, "")
    finite("steady_velocity_ratio", steady_velocity_ratio, "must be finite")
    s_v = np.asarray(velocity_ratio, dtype=float)
    return 2.0 * abs(steady_velocity_ratio) * s_v / (discharge_coefficient * opening) ** 2


def velocity_for_damping(coefficient: float, damping: float, seal_friction: float = 0.0) -> float:
    """Velocity amplitude V (m/s) at which the measured damping is ``damping`` N s/m.

    Solves 8 c V/(3 pi) + 4 F_c/(pi V) = b: the describing function of the orifice
    (``coefficient`` c, N/(m/s)^2) plus that of a sliding ``seal_friction`` F_c (N). With seal
    friction the damping has a least value 2 sqrt(8 c 4 F_c / (3 pi^2)) at V = sqrt(3 F_c/(2 c));
    the root above it (where the orifice dominates) is returned.
    """
    _non_negative("coefficient", coefficient, _COEFFICIENT_UNIT)
    _non_negative("seal_friction", seal_friction, "N")
    positive("damping", damping, "must be a finite damping > 0 N s/m")
    if coefficient == 0.0:
        raise ParameterError("coefficient", coefficient, "a damper with c = 0 has no damping")
    slope = DESCRIBING_FUNCTION_FACTOR * coefficient
    friction_term = 4.0 * seal_friction / math.pi
    discriminant = damping**2 - 4.0 * slope * friction_term
    if discriminant < 0.0:
        least = 2.0 * math.sqrt(slope * friction_term)
        raise ParameterError(
            "damping", damping,
            f"is below the least first-harmonic damping of this damper, {least:.4g} N s/m "
            "(orifice plus seal friction), at any velocity",
        )
    return (damping + math.sqrt(discriminant)) / (2.0 * slope)
