"""Damper valve selection (sec. 6.2.3.2, Fig. 6-3): a valve's rated flow gives its damping.

Servovalve makers rate a valve by the oil flow Q_rated it passes at a rated pressure drop
(1000 psi, usually in gpm). The orifice (Euler) equation Q = C sqrt(dP) (eq. 6.1) turns that
rating into the flow coefficient C = Q_rated / sqrt(dP_rated), which is C_do A_d sqrt(2/rho)
for an orifice; eq. 5.7 in terms of C is the linearized damping b_h = 2 A_h^3 v_ss / C^2
(eq. 6.2). So b_h = 2 A_h^3 v_ss dP_rated / Q_rated^2: cubic in the bore, linear in the
velocity and in the rated pressure drop, and inverse-square in the rated flow.

The printed eq. 6.3 reads b_h = 5.8e10 x 2 A_h^3 v_ss / Q_rated: the flow is not squared and,
with the explicit 2, the constant is twice 1/(5.9e-6)^2 = 2.9e10 (errata item 24). Everything
here is SI; ``parse_rated_flow`` reads "10 gpm" or "38 L/min" at the edges.
"""

from __future__ import annotations

import math
import re

import numpy as np

from phact.errors import ParameterError
from phact.parameters import ActuatorParameters
from phact.units import convert, parse_quantity
from phact.validation import finite_values, positive_values

__all__ = [
    "RATED_PRESSURE_DROP",
    "actuator_flow_coefficient",
    "bore_scaling",
    "flow_coefficient",
    "linearized_damping",
    "orifice_flow_coefficient",
    "parse_rated_flow",
    "pressure_drop_scaling",
    "rated_flow",
    "rated_flow_for_damping",
    "selection_chart",
    "thesis_flow_coefficient_factor",
    "thesis_selection_constant",
    "valve_damping",
    "velocity_scaling",
]

RATED_PRESSURE_DROP = convert(1000.0, "psi", "Pa")
"""The pressure drop servovalves are rated at, 1000 psi in Pa (sec. 6.2.3.2)."""

_FLOW_DIMENSION = "[length]**3/[time]"


def _positive(name: str, values: float | np.ndarray, unit: str) -> np.ndarray:
    return positive_values(name, values, f"must be a finite value > 0 {unit}")


def _finite(name: str, values: float | np.ndarray, unit: str) -> np.ndarray:
    return finite_values(name, values, f"must be finite, {unit}")


def _scalar_or_array(values: np.ndarray) -> float | np.ndarray:
    return float(values) if values.ndim == 0 else values


def parse_rated_flow(text: str | float) -> float:
    """A rated flow as SI m^3/s from "10 gpm", "37.9 L/min", "6.3e-4 m**3/s" (a float is SI).

    "gpm" is the US gallon per minute of the valve makers' catalogues.
    """
    if isinstance(text, int | float) and not isinstance(text, bool):
        return float(_positive("rated_flow", text, "m^3/s"))
    if not isinstance(text, str):
        raise ParameterError("rated_flow", text, 'must be a flow such as "10 gpm" or "38 L/min"')
    spelled = re.sub(r"\bgpm\b", "gallon/minute", text, flags=re.IGNORECASE)
    value = parse_quantity(spelled, _FLOW_DIMENSION, "rated_flow")
    return float(_positive("rated_flow", value, "m^3/s"))


def flow_coefficient(
    rated_flow: float | np.ndarray, rated_pressure_drop: float = RATED_PRESSURE_DROP
) -> float | np.ndarray:
    """C = Q_rated / sqrt(dP_rated), m^3/(s Pa^0.5): eq. 6.1 solved for the coefficient.

    ``rated_flow`` m^3/s (one or an array) passed at ``rated_pressure_drop`` Pa.
    """
    flow = _positive("rated_flow", rated_flow, "m^3/s")
    drop = float(_positive("rated_pressure_drop", rated_pressure_drop, "Pa"))
    return _scalar_or_array(flow / math.sqrt(drop))


def orifice_flow_coefficient(
    discharge_coefficient: float, orifice_area: float, oil_density: float
) -> float:
    """C = C_do A_d sqrt(2 / rho_oil), m^3/(s Pa^0.5), of an orifice (eq. 6.1)."""
    c_do = float(_positive("discharge_coefficient", discharge_coefficient, ""))
    area = float(_positive("orifice_area", orifice_area, "m^2"))
    density = float(_positive("oil_density", oil_density, "kg/m^3"))
    return c_do * area * math.sqrt(2.0 / density)


def actuator_flow_coefficient(actuator: ActuatorParameters, opening: float = 1.0) -> float:
    """C of an actuator's damper valve at ``opening`` a_d (default full open), m^3/(s Pa^0.5)."""
    if (isinstance(opening, bool) or not isinstance(opening, int | float | np.floating)
            or not math.isfinite(opening) or not 0.0 < opening <= 1.0):
        raise ParameterError("opening", opening,
                             "the damper opening a_d = A_d/A_d* must lie in (0, 1]")
    return orifice_flow_coefficient(actuator.damper_discharge_coefficient,
                                    opening * actuator.damper_max_orifice_area,
                                    actuator.oil_density)


def rated_flow(
    coefficient: float | np.ndarray, rated_pressure_drop: float = RATED_PRESSURE_DROP
) -> float | np.ndarray:
    """Q_rated = C sqrt(dP_rated), m^3/s: the flow a valve of coefficient C is rated at (6.1)."""
    c = _positive("coefficient", coefficient, "m^3/(s Pa^0.5)")
    drop = float(_positive("rated_pressure_drop", rated_pressure_drop, "Pa"))
    return _scalar_or_array(c * math.sqrt(drop))


def linearized_damping(
    hydraulic_piston_area: float,
    steady_velocity: float | np.ndarray,
    coefficient: float | np.ndarray,
) -> float | np.ndarray:
    """b_h = 2 A_h^3 |v_ss| / C^2, N s/m (eq. 6.2): eq. 5.7 in terms of the flow coefficient.

    ``hydraulic_piston_area`` A_h m^2, ``steady_velocity`` v_ss m/s, ``coefficient`` C in
    m^3/(s Pa^0.5); velocity and coefficient broadcast against each other.
    """
    area = float(_positive("hydraulic_piston_area", hydraulic_piston_area, "m^2"))
    velocity = _finite("steady_velocity", steady_velocity, "m/s")
    c = _positive("coefficient", coefficient, "m^3/(s Pa^0.5)")
    return _scalar_or_array(2.0 * area**3 * np.abs(velocity) / c**2)


def valve_damping(
    rated_flow: float | np.ndarray,
    hydraulic_piston_area: float,
    steady_velocity: float | np.ndarray,
    rated_pressure_drop: float = RATED_PRESSURE_DROP,
) -> float | np.ndarray:
    """b_h of a valve rated ``rated_flow`` m^3/s at ``rated_pressure_drop`` Pa, N s/m.

    Eq. 6.2 with C from eq. 6.1: 2 A_h^3 |v_ss| dP_rated / Q_rated^2 (the corrected eq. 6.3).
    """
    return linearized_damping(hydraulic_piston_area, steady_velocity,
                              flow_coefficient(rated_flow, rated_pressure_drop))


def selection_chart(
    rated_flows: np.ndarray,
    steady_velocities: np.ndarray,
    hydraulic_piston_area: float,
    rated_pressure_drop: float = RATED_PRESSURE_DROP,
) -> np.ndarray:
    """Fig. 6-3: b_h (N s/m), one row per steady velocity (m/s), one column per rated flow.

    ``rated_flows`` m^3/s at ``rated_pressure_drop`` Pa; ``hydraulic_piston_area`` A_h m^2.
    """
    flows = np.atleast_1d(_positive("rated_flows", rated_flows, "m^3/s"))
    velocities = np.atleast_1d(_positive("steady_velocities", steady_velocities, "m/s"))
    return np.asarray(valve_damping(flows[np.newaxis, :], hydraulic_piston_area,
                                    velocities[:, np.newaxis], rated_pressure_drop))


def rated_flow_for_damping(
    damping: float,
    hydraulic_piston_area: float,
    steady_velocity: float,
    rated_pressure_drop: float = RATED_PRESSURE_DROP,
) -> float:
    """The rated flow (m^3/s at ``rated_pressure_drop`` Pa) whose valve gives ``damping`` N s/m.

    Eq. 6.2/6.1 inverted: Q_rated = sqrt(2 A_h^3 v_ss dP_rated / b_h).
    """
    b = float(_positive("damping", damping, "N s/m"))
    area = float(_positive("hydraulic_piston_area", hydraulic_piston_area, "m^2"))
    velocity = float(_positive("steady_velocity", steady_velocity, "m/s"))
    drop = float(_positive("rated_pressure_drop", rated_pressure_drop, "Pa"))
    return math.sqrt(2.0 * area**3 * velocity * drop / b)


def bore_scaling(new_area: float, old_area: float) -> float:
    """Factor on a chart's b_h for another oil cylinder bore: (A_h,new / A_h,old)^3."""
    new = float(_positive("new_area", new_area, "m^2"))
    old = float(_positive("old_area", old_area, "m^2"))
    return (new / old) ** 3


def velocity_scaling(new_velocity: float, old_velocity: float) -> float:
    """Factor on a chart's b_h for another steady velocity: v_ss,new / v_ss,old."""
    new = float(_positive("new_velocity", new_velocity, "m/s"))
    old = float(_positive("old_velocity", old_velocity, "m/s"))
    return new / old


def pressure_drop_scaling(new_drop: float, old_drop: float = RATED_PRESSURE_DROP) -> float:
    """Factor on a chart's b_h for flows rated at another drop: dP_new / dP_old.

    Reading the chart (drawn for ``old_drop``) at a valve's flow number rated at ``new_drop``:
    at a fixed Q_rated, C^2 = Q_rated^2 / dP goes as 1/dP, so b_h = 2 A_h^3 v_ss / C^2 goes as
    dP. This is the text's rule, and it follows from eqs. 6.1-6.2.
    """
    new = float(_positive("new_drop", new_drop, "Pa"))
    old = float(_positive("old_drop", old_drop, "Pa"))
    return new / old


def thesis_flow_coefficient_factor() -> float:
    """C per gpm rated at 1000 psi in ft^4/(lbf^0.5 s): the thesis's 5.9e-6 (sec. 6.2.3.2).

    1 gpm = 2.228e-3 ft^3/s over sqrt(1000 psi = 144 000 lbf/ft^2), computed with pint.
    """
    per_gpm = convert(1.0, "gallon/minute", "ft**3/s")
    return per_gpm / math.sqrt(convert(RATED_PRESSURE_DROP, "Pa", "lbf/ft**2"))


def thesis_selection_constant() -> float:
    """The constant of the corrected eq. 6.3, 1/(C per gpm)^2 = 2.9e10 (errata item 24).

    b_h [lbf s/ft] = 2.9e10 x 2 A_h^3 [ft^6] v_ss [ft/s] / Q_rated^2 [gpm^2 at 1000 psi].
    """
    return 1.0 / thesis_flow_coefficient_factor() ** 2
