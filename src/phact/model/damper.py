"""Passive hydraulic damper: orifice pressure drop proportional to |v| v (eqs. 3.25, 5.6)."""

from __future__ import annotations

from numba import njit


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
