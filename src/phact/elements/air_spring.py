"""The sealed air spring in closed form: polytropic chambers, their stiffness, leakage relaxation.

Two sealed chambers on either side of the piston are two air springs in parallel. Their laws,
in the actuator's own numbers (SI, pressures absolute): the polytropic change of a sealed
chamber (eq. 5.1), the static force holding the ram off its equilibrium (eq. 5.2), its slope
the linear stiffness n P A_p^2 (1/V_L + 1/V_R) (eq. 5.3), the elastic energy eq. 5.2 stores
(its integral in closed form), their dimensionless forms (eqs. 5.4-5.5), the same static law
for the model's own chamber compliance V/(k P_av) (eqs. 3.20-3.21), and the time constant
with which piston leakage relaxes the spring.

Sign convention: phact's +x enlarges the left chamber (eqs. 3.23-3.24), so a force along +x
compresses the right chamber (the thesis's eq. 5.2, whose lost figure has x compress its left
chamber, is written with the chambers renamed accordingly).
"""

from __future__ import annotations

import math

import numpy as np

from phact.errors import ParameterError
from phact.validation import positive, within

__all__ = [
    "PRESSURE_ALLOWED",
    "absolute_pressure",
    "air_spring_stiffness",
    "dimensionless_linear_force",
    "dimensionless_static_force",
    "model_air_force",
    "polytropic_energy",
    "polytropic_exponent",
    "polytropic_force",
    "polytropic_pressure",
    "relaxation_time",
]

PRESSURE_ALLOWED = "must be a positive absolute pressure in Pa, e.g. 100 psia = 6.9e5"
"""What a chamber pressure of these laws may be."""


def absolute_pressure(field: str, pressure: float) -> float:
    """``pressure`` Pa as a float if it is a positive absolute pressure, else ParameterError."""
    return positive(field, pressure, PRESSURE_ALLOWED)


def polytropic_exponent(exponent: float, heat_capacity_ratio: float | None = None) -> float:
    """``exponent`` n as a float if 1 <= n (<= k, when ``heat_capacity_ratio`` k is given)."""
    upper = math.inf if heat_capacity_ratio is None else heat_capacity_ratio
    allowed = (
        "the polytropic exponent n must be >= 1 (1 isothermal, k isentropic)"
        if heat_capacity_ratio is None
        else f"the polytropic exponent n must lie between 1 (isothermal) and "
        f"k = {heat_capacity_ratio:g} (isentropic)"
    )
    return within("exponent", exponent, 1.0, upper, allowed)


def polytropic_pressure(
    initial_pressure: float, initial_volume: float, volume: np.ndarray | float, exponent: float
) -> np.ndarray | float:
    """P = P_i (V_i/V)^n, Pa: a sealed chamber taken from (P_i, V_i) to ``volume`` (eq. 5.1)."""
    absolute_pressure("initial_pressure", initial_pressure)
    polytropic_exponent(exponent)
    volumes = np.asarray(volume, dtype=float)
    if not math.isfinite(initial_volume) or initial_volume <= 0.0 or np.any(volumes <= 0.0):
        raise ParameterError("volume", volume, "chamber volumes must be positive, m^3")
    return initial_pressure * (initial_volume / volume) ** exponent


def polytropic_force(
    piston_area: float,
    initial_pressure: float,
    initial_volumes: tuple[float, float],
    volumes: tuple[np.ndarray | float, np.ndarray | float],
    exponent: float,
) -> np.ndarray | float:
    """External force holding the sealed ram where the chambers are ``volumes``, N (eq. 5.2).

    F = A_p P_i [(V_Ri/V_R)^n - (V_Li/V_L)^n]: both chambers taken polytropically (eq. 5.1)
    from P_i at the equilibrium volumes ``initial_volumes`` (V_Li, V_Ri), m^3, to ``volumes``
    (V_L, V_R); piston area A_p in m^2. Vectorized over the volumes.
    """
    left_initial, right_initial = initial_volumes
    left, right = volumes
    squeezed = polytropic_pressure(initial_pressure, right_initial, right, exponent)
    expanded = polytropic_pressure(initial_pressure, left_initial, left, exponent)
    return piston_area * (squeezed - expanded)


def polytropic_energy(
    piston_area: float,
    initial_pressure: float,
    initial_volumes: tuple[float, float],
    displacement: np.ndarray | float,
    exponent: float,
) -> np.ndarray | float:
    """Work done on the sealed ram pushed ``displacement`` m from equilibrium, J: eq. 5.2
    integrated from 0 to x in closed form, the elastic energy the air spring stores.

    With V_R = V_Ri - A_p x squeezed and V_L = V_Li + A_p x expanded (phact's +x), the
    integral of each chamber's A_p P dx is P_i V_i/(n - 1) [(V_i/V)^(n - 1) - 1] (the
    polytropic work of eq. 5.1; positive for the squeezed chamber, negative for the expanded
    one), so E = P_i/(n - 1) [V_Ri ((V_Ri/V_R)^(n-1) - 1) + V_Li ((V_Li/V_L)^(n-1) - 1)];
    for n = 1 (isothermal) each share is its limit P_i V_i ln(V_i/V). For small x it is
    (1/2) K x^2 with K of eq. 5.3. Vectorized over ``displacement``.
    """
    absolute_pressure("initial_pressure", initial_pressure)
    polytropic_exponent(exponent)
    left_initial, right_initial = initial_volumes
    x = np.asarray(displacement, dtype=float)
    right = right_initial - piston_area * x
    left = left_initial + piston_area * x
    if np.any(right <= 0.0) or np.any(left <= 0.0):
        raise ParameterError("displacement", displacement,
                             "empties a chamber: the volumes must stay positive")

    def share(initial: float, volume: np.ndarray) -> np.ndarray:
        if exponent == 1.0:
            return initial_pressure * initial * np.log(initial / volume)
        return initial_pressure * initial / (exponent - 1.0) * (
            (initial / volume) ** (exponent - 1.0) - 1.0)

    energy = share(right_initial, right) + share(left_initial, left)
    return float(energy) if np.ndim(energy) == 0 else energy


def air_spring_stiffness(
    exponent: float,
    pressure: float,
    piston_area: float,
    volume_left: float,
    volume_right: float,
) -> float:
    """K = n P A_p^2 (1/V_L + 1/V_R), N/m: eq. 5.3, the slope of eq. 5.2 at equilibrium.

    ``exponent`` n, chamber ``pressure`` P in Pa, ``piston_area`` A_p in m^2, chamber volumes
    in m^3. (The thesis writes "F =" for this expression; it is the stiffness dF/dx.) With
    n P = k P_av it is the model's own air stiffness, whose chambers take their compliance
    V/(k P_av) about the mean pressure (eqs. 3.20-3.21).
    """
    return exponent * pressure * piston_area**2 * (1.0 / volume_left + 1.0 / volume_right)


def _dimensionless_position(s_x: np.ndarray | float) -> np.ndarray:
    values = np.asarray(s_x, dtype=float)
    if not np.all(np.isfinite(values)) or np.any(np.abs(values) >= 1.0):
        raise ParameterError(
            "s_x", s_x, "must lie strictly between -1 and 1: s_x = x/x* = +-1 empties a chamber"
        )
    return values


def dimensionless_static_force(s_x: np.ndarray | float, exponent: float) -> np.ndarray | float:
    """f = F/(A_p P*) = (1/(1 - s_x))^n - (1/(1 + s_x))^n (eq. 5.4): eq. 5.2 with
    V_Li = V_Ri = V*, P_i = P* and s_x = x/x*, x* = V*/A_p."""
    polytropic_exponent(exponent)
    values = _dimensionless_position(s_x)
    return (1.0 / (1.0 - values)) ** exponent - (1.0 / (1.0 + values)) ** exponent


def dimensionless_linear_force(s_x: np.ndarray | float, exponent: float) -> np.ndarray | float:
    """f = 2 n s_x (eq. 5.5), the linear approximation of eq. 5.4."""
    polytropic_exponent(exponent)
    return 2.0 * exponent * _dimensionless_position(s_x)


def model_air_force(
    heat_capacity_ratio: float,
    average_pressure: float,
    piston_area: float,
    initial_volumes: tuple[float, float],
    volumes: tuple[np.ndarray | float, np.ndarray | float],
) -> np.ndarray | float:
    """The model's own static law, N: the force holding its sealed, leak-free ram where the
    chambers are ``volumes`` (V_L, V_R), m^3, from ``initial_volumes`` (V_Li, V_Ri).

    Its chambers change pressure by k P_av dV/V (eqs. 3.20-3.21), so
    F = k P_av A_p [ln(V_Ri/V_R) + ln(V_L/V_Li)]: linear stiffness k P_av A_p^2
    (1/V_Li + 1/V_Ri), eq. 5.3 with n = k and P_i = P_av, but a softer cubic term (1/3 of
    the linear one's s^2 centred, against eq. 5.4's (n + 1)(n + 2)/6).
    """
    left_initial, right_initial = initial_volumes
    left, right = volumes
    scale = heat_capacity_ratio * average_pressure * piston_area
    return scale * (np.log(right_initial / right) + np.log(left / left_initial))


def relaxation_time(piston_area: float, leakage_coefficient: float, stiffness: float) -> float:
    """tau = A_p^2/(R_al K) = C_air/R_al, s: how fast piston leakage relaxes the air spring.

    With the ports sealed, eq. 4.4 reads C_air dP_pl/dt = -A_p v - R_al P_pl, with the series
    compliance of the two chambers C_air = A_p^2/K (``stiffness`` K of eq. 5.3, N/m;
    ``leakage_coefficient`` R_al, m^3/(s Pa)). Held still, the restoring force decays as
    exp(-t/tau); the air spring in series with the leakage dashpot A_p^2/R_al is a Maxwell
    element of relaxation time tau. ``math.inf`` without leakage.
    """
    if leakage_coefficient == 0.0:
        return math.inf
    return piston_area**2 / (leakage_coefficient * stiffness)
