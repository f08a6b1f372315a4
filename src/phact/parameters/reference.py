"""Reference variables (Table 3-II) and dimensionless groups (Tables 3-III/3-IV), computed."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from phact.errors import ParameterError
from phact.parameters.actuator import ActuatorParameters
from phact.units import convert
from phact.validation import non_negative

__all__ = [
    "DimensionlessParameters",
    "ReferenceVariables",
    "Row",
    "air_compliance",
    "dimensionless_force_gain",
    "dimensionless_parameters",
    "dimensionless_position_gain",
    "dimensionless_velocity_gain",
    "reference_variables",
]

Row = tuple[str, str, float, str, float, str]
"""(name, symbol, SI value, SI unit, value in thesis units, thesis unit), for reports."""

# name -> (symbol, SI unit, thesis unit)
_REFERENCE_UNITS: dict[str, tuple[str, str, str]] = {
    "pressure": ("P*", "Pa", "lbf/ft**2"),
    "temperature": ("T*", "K", "degR"),
    "density": ("rho*", "kg/m**3", "slug/ft**3"),
    "volume": ("V*", "m**3", "ft**3"),
    "spool_position": ("z*", "m", "ft"),
    "position": ("x*", "m", "ft"),
    "velocity": ("v*", "m/s", "ft/s"),
    "current": ("I*", "A", "mA"),
    "damper_orifice_area": ("A_d*", "m**2", "ft**2"),
    "hydraulic_load_pressure": ("P_hl*", "Pa", "lbf/ft**2"),
    "stiffness": ("K*", "N/m", "lbf/ft"),
    "damping": ("b*", "N*s/m", "lbf*s/ft"),
    "natural_frequency": ("omega_n*", "rad/s", "rad/s"),
    "damping_ratio": ("zeta*", "", ""),
    "force": ("F*", "N", "lbf"),
    "time": ("1/omega_n*", "s", "s"),
}


@dataclass(frozen=True)
class ReferenceVariables:
    """The reference variables of Table 3-II, SI, computed from an ActuatorParameters."""

    pressure: float
    """P* = P_s [Pa]."""
    temperature: float
    """T* [K]."""
    density: float
    """rho* = P* / (R T*) [kg/m^3]."""
    volume: float
    """V* [m^3]."""
    spool_position: float
    """z* = z_max [m]."""
    position: float
    """x* = V* / A_p [m]."""
    velocity: float
    """v* = (w z* / A_p) sqrt(2 R T*) [m/s]."""
    current: float
    """I* [A]."""
    damper_orifice_area: float
    """A_d* [m^2]."""
    hydraulic_load_pressure: float
    """P_hl* = (A_h v* / A_d*)^2 rho_oil / 2 [Pa]."""
    stiffness: float
    """K* = A_p^2 P* / V* [N/m]."""
    damping: float
    """b* = A_p P* / v* [N s/m] (Table 3-II prints A_p P*/V*, a misprint)."""
    natural_frequency: float
    """omega_n* = sqrt(K* / m) [rad/s]."""
    damping_ratio: float
    """zeta* = b* / (2 sqrt(K* m)) [-]."""
    force: float
    """F* = A_p P* [N]."""
    time: float
    """1 / omega_n* [s]; dimensionless time tau = omega_n* t."""

    def as_rows(self) -> list[Row]:
        """One row per variable: (name, symbol, SI value, SI unit, thesis value, thesis unit)."""
        rows: list[Row] = []
        for f in fields(self):
            symbol, si_unit, thesis_unit = _REFERENCE_UNITS[f.name]
            value = getattr(self, f.name)
            rows.append(
                (f.name, symbol, value, si_unit, convert(value, si_unit, thesis_unit), thesis_unit)
            )
        return rows


def reference_variables(p: ActuatorParameters) -> ReferenceVariables:
    """Compute the reference variables of Table 3-II from ``p`` (never typed in).

    Parameters
    ----------
    p : ActuatorParameters
        The actuator, SI.

    Returns
    -------
    ReferenceVariables
        All SI: P* = P_s [Pa], T* = T_s [K], rho* [kg/m^3], V* = V_0 [m^3], z* = z_max [m],
        x* = V_0/A_p [m], v* = w z_max sqrt(2 R T_s)/A_p [m/s], I* = rated current [A], the
        damper's a* [m^2] and P_hl* [Pa], K* = A_p^2 P*/V_0 [N/m], b* = A_p P*/v* [N s/m],
        omega* = sqrt(K*/m) [rad/s], zeta* = b*/(2 sqrt(K* m)), F* = A_p P* [N] and
        t* = 1/omega* [s].
    """
    pressure = p.supply_pressure
    velocity = (
        p.port_width
        * p.max_spool_position
        / p.piston_area
        * math.sqrt(2.0 * p.gas_constant * p.supply_temperature)
    )
    stiffness = p.piston_area**2 * pressure / p.centre_chamber_volume
    damping = p.piston_area * pressure / velocity
    omega = math.sqrt(stiffness / p.actuator_mass)
    return ReferenceVariables(
        pressure=pressure,
        temperature=p.supply_temperature,
        density=pressure / (p.gas_constant * p.supply_temperature),
        volume=p.centre_chamber_volume,
        spool_position=p.max_spool_position,
        position=p.centre_chamber_volume / p.piston_area,
        velocity=velocity,
        current=p.rated_current,
        damper_orifice_area=p.damper_max_orifice_area,
        hydraulic_load_pressure=(
            (p.hydraulic_piston_area * velocity / p.damper_max_orifice_area) ** 2
            * p.oil_density
            / 2.0
        ),
        stiffness=stiffness,
        damping=damping,
        natural_frequency=omega,
        damping_ratio=damping / (2.0 * math.sqrt(stiffness * p.actuator_mass)),
        force=p.piston_area * pressure,
        time=1.0 / omega,
    )


_DIMENSIONLESS_SYMBOLS: dict[str, str] = {
    "delta_b": "delta_b",
    "delta_h": "delta_h",
    "l_a": "l_a",
    "r_m": "r_m",
    "r_b": "r_b",
    "r_rho": "r_rho",
    "p_av": "p_av",
    "k": "k",
    "t_omega": "T omega_n*",
    "c_d": "C_d",
    "c_do": "C_do",
    "p_atm": "p_atm",
    "a_d": "a_d",
    "f_stat_with_damper": "f_stat (damper)",
    "f_slip_with_damper": "f_slip (damper)",
    "f_stat_without_damper": "f_stat (no damper)",
    "f_slip_without_damper": "f_slip (no damper)",
}


@dataclass(frozen=True)
class DimensionlessParameters:
    """The dimensionless groups of Tables 3-III/3-IV (all [-])."""

    delta_b: float
    """b / b*."""
    delta_h: float
    """(A_h / A_p) P_hl* / P*."""
    l_a: float
    """R_al b* / A_p^2."""
    r_m: float
    """(m + M_L) / m."""
    r_b: float
    """(b + b_L) / b (1 when both are 0)."""
    r_rho: float
    """rho_av / rho*."""
    p_av: float
    """P_av / P*."""
    k: float
    """Ratio of specific heats."""
    t_omega: float
    """T omega_n*, spool time constant in dimensionless time."""
    c_d: float
    """Servo-orifice discharge coefficient."""
    c_do: float
    """Damper valve discharge coefficient."""
    p_atm: float
    """P_atm / P*."""
    a_d: float
    """Damper opening A_d / A_d*."""
    f_stat_with_damper: float
    """Stiction / (A_p P*), damper fitted."""
    f_slip_with_damper: float
    """Slip friction / (A_p P*), damper fitted."""
    f_stat_without_damper: float
    """Stiction / (A_p P*), no damper."""
    f_slip_without_damper: float
    """Slip friction / (A_p P*), no damper."""
    damper_installed: bool
    """Which friction pair f_stat / f_slip return."""

    @property
    def f_stat(self) -> float:
        """Dimensionless stiction of the present configuration."""
        return self.f_stat_with_damper if self.damper_installed else self.f_stat_without_damper

    @property
    def f_slip(self) -> float:
        """Dimensionless slip friction of the present configuration."""
        return self.f_slip_with_damper if self.damper_installed else self.f_slip_without_damper

    def as_rows(self) -> list[Row]:
        """One row per group: (name, symbol, value, "", value, "") (no units)."""
        return [
            (name, symbol, getattr(self, name), "", getattr(self, name), "")
            for name, symbol in _DIMENSIONLESS_SYMBOLS.items()
        ]


def dimensionless_parameters(
    p: ActuatorParameters, payload_mass: float = 0.0, payload_damping: float = 0.0
) -> DimensionlessParameters:
    """Compute the dimensionless groups of Table 3-III/3-IV from ``p`` and the payload.

    Parameters
    ----------
    p : ActuatorParameters
        The actuator, SI.
    payload_mass : float, optional
        M_L, kg, >= 0 (default 0).
    payload_damping : float, optional
        b_L, N s/m, >= 0 (default 0).

    Returns
    -------
    DimensionlessParameters
        The groups of Tables 3-III and 3-IV (r_m, r_b and the rest), dimensionless.

    Raises
    ------
    ParameterError
        If r_b = (b + b_L)/b is undefined (b = 0 < b_L) or the payload is negative.
    """
    for name, value in (("payload_mass", payload_mass), ("payload_damping", payload_damping)):
        non_negative(name, value, "must be a finite SI value >= 0")
    ref = reference_variables(p)
    b = p.viscous_damping
    if b == 0.0:
        if payload_damping > 0.0:
            raise ParameterError(
                "payload_damping",
                payload_damping,
                "r_b = (b + b_L)/b is undefined with viscous_damping = 0; "
                "give viscous_damping > 0 or payload damping 0",
            )
        r_b = 1.0
    else:
        r_b = (b + payload_damping) / b
    force = ref.force
    return DimensionlessParameters(
        delta_b=b / ref.damping,
        delta_h=(p.hydraulic_piston_area / p.piston_area)
        * ref.hydraulic_load_pressure
        / ref.pressure,
        l_a=p.leakage_coefficient * ref.damping / p.piston_area**2,
        r_m=(p.actuator_mass + payload_mass) / p.actuator_mass,
        r_b=r_b,
        r_rho=p.average_density / ref.density,
        p_av=p.average_pressure / ref.pressure,
        k=p.heat_capacity_ratio,
        t_omega=p.spool_time_constant * ref.natural_frequency,
        c_d=p.discharge_coefficient,
        c_do=p.damper_discharge_coefficient,
        p_atm=p.atmospheric_pressure / ref.pressure,
        a_d=p.damper_opening,
        f_stat_with_damper=p.stiction_with_damper / force,
        f_slip_with_damper=p.slip_with_damper / force,
        f_stat_without_damper=p.stiction_without_damper / force,
        f_slip_without_damper=p.slip_without_damper / force,
        damper_installed=p.damper_installed,
    )


def air_compliance(p: ActuatorParameters) -> float:
    """C_air = V* / (2 k P_av), the linear model's mean air compliance [m^3/Pa] (eq. 4.4)."""
    return p.centre_chamber_volume / (2.0 * p.heat_capacity_ratio * p.average_pressure)


def dimensionless_position_gain(p: ActuatorParameters, ka_kx: float) -> float:
    """k_x = K_a K_x x* / I* (eq. 3.32, B.3) for a position gain ``ka_kx`` [A/m]."""
    return ka_kx * reference_variables(p).position / p.rated_current


def dimensionless_velocity_gain(p: ActuatorParameters, ka_kv: float) -> float:
    """k_v = K_a K_v v* / I* (B.3) for a velocity gain ``ka_kv`` [A/(m/s)]."""
    return ka_kv * reference_variables(p).velocity / p.rated_current


def dimensionless_force_gain(p: ActuatorParameters, ka_kf: float) -> float:
    """k_f = K_a K_F A_p P* / I* (B.3) for a force gain ``ka_kf`` [A/N]."""
    return ka_kf * p.piston_area * p.supply_pressure / p.rated_current
