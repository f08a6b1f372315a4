"""The validated, immutable SI parameter record of one actuator (and of its payload)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from phact.chambers import ChamberLaw, MeanPressureChamber
from phact.dampers import ActuatorSideDamper, Damper
from phact.elements.chamber import chamber_volumes
from phact.elements.damper import damper_force_coefficient
from phact.errors import ParameterError
from phact.friction import CoulombFriction, Friction
from phact.kernel_cache import plain_python
from phact.lines import Line, NoLine
from phact.orifices import IncompressibleOrifice, OrificeLaw
from phact.parameters.schema import (
    ACTUATOR_FIELDS,
    FIELD_BY_NAME,
    PAYLOAD_FIELD_BY_NAME,
    PAYLOAD_FIELDS,
    unknown_field_error,
    validate_payload_values,
    validate_values,
)
from phact.supplies import IdealSupply, Supply
from phact.valves import SpoolValve, Valve

__all__ = ["ActuatorParameters", "Payload"]

OVERRIDE_SOURCE = "override"


@dataclass(frozen=True)
class ActuatorParameters:
    """Physical parameters of the hybrid actuator, all SI, pressures absolute.

    Build it with :func:`phact.parameters.load_parameter_set`; construction validates every
    field (see :mod:`phact.parameters.schema`) and raises ParameterError if one is impossible.
    """

    name: str
    """The set's name ("thesis1983")."""
    piston_area: float
    """A_p, pneumatic piston area [m^2]."""
    centre_chamber_volume: float
    """V*, each air chamber's volume with the ram centred [m^3]."""
    half_stroke: float
    """Travel from centre to each end stop [m]."""
    actuator_mass: float
    """m, lumped actuator moving mass [kg]."""
    viscous_damping: float
    """b, actuator viscous friction [N s/m]."""
    leakage_coefficient: float
    """R_al, air leakage past the piston [m^3/(s Pa)]."""
    supply_pressure: float
    """P_s = P*, absolute supply pressure [Pa]."""
    atmospheric_pressure: float
    """P_atm, absolute exhaust pressure [Pa]."""
    supply_temperature: float
    """T*, supply air temperature [K]."""
    gas_constant: float
    """R, specific gas constant of air [J/(kg K)]."""
    heat_capacity_ratio: float
    """k, ratio of specific heats [-]."""
    average_pressure: float
    """P_av, absolute mean chamber pressure of the compliance V/(k P_av) [Pa]."""
    average_density: float
    """rho_av, mean air density of the orifice law (eq. 3.17) [kg/m^3]."""
    port_width: float
    """w, servovalve port width [m]."""
    max_spool_position: float
    """z_max = z*, spool travel at rated current [m]."""
    rated_current: float
    """I*, servovalve rated current [A]."""
    spool_time_constant: float
    """T, spool time constant (eq. 3.22) [s]."""
    discharge_coefficient: float
    """C_d, servo-orifice discharge coefficient [-]."""
    hydraulic_piston_area: float
    """A_h, damper cylinder piston area [m^2]."""
    damper_max_orifice_area: float
    """A_d*, damper valve orifice area fully open [m^2]."""
    damper_discharge_coefficient: float
    """C_do, damper valve discharge coefficient [-]."""
    oil_density: float
    """rho_oil, damper oil density [kg/m^3]."""
    damper_installed: bool
    """Whether the passive hydraulic damper is fitted."""
    damper_opening: float
    """a_d = A_d / A_d*, damper valve opening in (0, 1] [-]."""
    stiction_with_damper: float
    """Breakaway friction with the damper fitted [N]."""
    slip_with_damper: float
    """Sliding friction with the damper fitted [N]."""
    stiction_without_damper: float
    """Breakaway friction without the damper [N]."""
    slip_without_damper: float
    """Sliding friction without the damper [N]."""
    valve: Valve = field(default_factory=SpoolValve)
    """The servovalve (``[valve]``; default the thesis's critically lapped spool valve)."""
    orifice: OrificeLaw = field(default_factory=IncompressibleOrifice)
    """The law of flow through its openings (``[orifice]``; default eq. 3.26)."""
    chamber: ChamberLaw = field(default_factory=MeanPressureChamber)
    """The law of the chambers' pressures (``[chamber]``; default V/(k P_av), eq. 3.20)."""
    line: Line = field(default_factory=NoLine)
    """The lines from the valve's load ports to the chambers (``[line]``; default none)."""
    supply: Supply = field(default_factory=IdealSupply)
    """The air supply at the valve's supply port (``[supply]``; default an ideal source at
    supply_pressure)."""
    friction: Friction = field(default_factory=CoulombFriction)
    """The seals' friction law (``[friction]``; default the thesis's Coulomb friction with
    stick/slip at the stiction and slip levels)."""
    damper: Damper = field(default_factory=ActuatorSideDamper)
    """Where the damper sits and how its orifice is set (``[damper]``; default the thesis's:
    the set's opening, inside the force loop). With ``damper_installed`` false it has no
    force to place (c = 0), whatever its kind."""
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)
    """Provenance of each field (its ``source`` in the set's file, or "override")."""
    uncertainties: dict[str, float] = field(default_factory=dict, compare=False, repr=False)
    """1-sigma uncertainty of the values that carry one (identified values), SI, by field."""
    """Provenance of each field (thesis table/equation/page, "assumed" or "override")."""

    def __post_init__(self) -> None:
        values = {spec.name: getattr(self, spec.name) for spec in ACTUATOR_FIELDS}
        validate_values(values)
        for spec in ACTUATOR_FIELDS:
            if spec.dimension is not None:
                object.__setattr__(self, spec.name, float(values[spec.name]))
        for name, base, package, example in (
            ("valve", Valve, "valves", "SpoolValve()"),
            ("orifice", OrificeLaw, "orifices", "IsentropicNozzle()"),
            ("chamber", ChamberLaw, "chambers", "PolytropicChamber()"),
            ("line", Line, "lines", 'LumpedLine(length=2.0, diameter=0.004)'),
            ("supply", Supply, "supplies", "Regulator(droop=3.4e4, volume=2e-5)"),
            ("friction", Friction, "friction", "StribeckFriction(stribeck_velocity=1e-3)"),
            ("damper", Damper, "dampers", "EnvironmentSideDamper()"),
        ):
            if not isinstance(getattr(self, name), base):
                raise ParameterError(name, getattr(self, name), f"must be a {name} component "
                                     f"(phact.{package}), e.g. phact.{package}.{example}")
        object.__setattr__(self, "sources", dict(self.sources))
        object.__setattr__(self, "uncertainties", dict(self.uncertainties))

    # ----- derived quantities -------------------------------------------------------------

    @property
    def spool_gain(self) -> float:
        """K_s = z_max / I*, spool position per current at steady state [m/A] (eq. 3.9)."""
        return self.max_spool_position / self.rated_current

    @property
    def damper_orifice_area(self) -> float:
        """A_d = a_d A_d*, present damper orifice area [m^2]."""
        return self.damper_opening * self.damper_max_orifice_area

    @property
    def damper_force_coefficient(self) -> float:
        """c in F_d = c |v| v: A_h^3 rho_oil / (2 (C_do A_d)^2) [N/(m/s)^2] (eq. 3.25 x A_h).

        0.0 when the damper is not installed.
        """
        if not self.damper_installed:
            return 0.0
        return damper_force_coefficient(
            self.hydraulic_piston_area, self.oil_density, self.damper_discharge_coefficient,
            self.damper_orifice_area,
        )

    @property
    def stiction(self) -> float:
        """Breakaway friction force of the present configuration (damper fitted or not) [N]."""
        return self.stiction_with_damper if self.damper_installed else self.stiction_without_damper

    @property
    def slip(self) -> float:
        """Sliding friction force of the present configuration (damper fitted or not) [N]."""
        return self.slip_with_damper if self.damper_installed else self.slip_without_damper

    @property
    def chamber_volume_at_stop(self) -> float:
        """V* - A_p half_stroke, the smaller chamber's volume at an end stop [m^3]."""
        _, smaller = plain_python(chamber_volumes)(
            self.centre_chamber_volume, self.piston_area, self.half_stroke
        )
        return smaller

    # ----- modification -------------------------------------------------------------------

    def with_overrides(self, **values: float | bool) -> ActuatorParameters:
        """A copy with the given fields replaced by SI floats (bool for damper_installed).

        The copy is re-validated (ParameterError if impossible) and the sources of the
        replaced fields read "override". Unit strings belong to ``load_parameter_set``.
        """
        for key, value in values.items():
            if key not in FIELD_BY_NAME:
                raise unknown_field_error(key, value, FIELD_BY_NAME, "ActuatorParameters")
            if isinstance(value, str):
                raise ParameterError(
                    key,
                    value,
                    "with_overrides takes SI floats; pass unit strings to "
                    "load_parameter_set(..., overrides=...)",
                )
        sources = dict(self.sources)
        sources.update(dict.fromkeys(values, OVERRIDE_SOURCE))
        uncertainties = {k: v for k, v in self.uncertainties.items() if k not in values}
        changes: dict[str, Any] = dict(values)
        return dataclasses.replace(self, sources=sources, uncertainties=uncertainties,
                                   **changes)

    def with_parts(
        self,
        valve: Valve | None = None,
        orifice: OrificeLaw | None = None,
        chamber: ChamberLaw | None = None,
        line: Line | None = None,
        supply: Supply | None = None,
        friction: Friction | None = None,
        damper: Damper | None = None,
    ) -> ActuatorParameters:
        """A copy with the given parts replaced (a valve, an orifice law, a chamber law, a
        line, a supply, a friction law, the damper's mounting and drive)."""
        changes: dict[str, object] = {name: part for name, part in
                   (("valve", valve), ("orifice", orifice), ("chamber", chamber),
                    ("line", line), ("supply", supply), ("friction", friction),
                    ("damper", damper))
                   if part is not None}
        # Each part goes to the field of its own name, which mypy cannot follow through **.
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    def with_thesis_parts(self) -> ActuatorParameters:
        """A copy with the thesis's parts in place of its own: its valve, orifice law and
        chamber law, no line, an ideal supply and Coulomb friction."""
        return dataclasses.replace(self, valve=SpoolValve(), orifice=IncompressibleOrifice(),
                                   chamber=MeanPressureChamber(), line=NoLine(),
                                   supply=IdealSupply(), friction=CoulombFriction(),
                                   damper=ActuatorSideDamper())

    @property
    def thesis_parts(self) -> bool:
        """Whether its valve, orifice law, chamber law, line and supply are all the thesis's:
        then the thesis's linear model (chapter 4) describes it."""
        return all(getattr(self, part).is_thesis
                   for part in ("valve", "orifice", "chamber", "line", "supply", "damper"))

    def with_supply_pressure(self, pressure: float) -> ActuatorParameters:
        """A copy supplied at ``pressure`` Pa (absolute), with P_av and rho_av kept at their
        fractions of the supply (Table 3-IV's p_av = P_av/P* and r_rho = rho_av/rho*)."""
        ratio = pressure / self.supply_pressure
        return self.with_overrides(
            supply_pressure=pressure,
            average_pressure=self.average_pressure * ratio,
            average_density=self.average_density * ratio,
        )

    def without_friction(self) -> ActuatorParameters:
        """A copy with every Coulomb friction level (stiction and slip, both configurations)
        at zero: the smooth, friction-free actuator."""
        return self.with_overrides(
            stiction_with_damper=0.0,
            slip_with_damper=0.0,
            stiction_without_damper=0.0,
            slip_without_damper=0.0,
        )

    def as_dict(self) -> dict[str, float | bool]:
        """Field name -> SI value (bool for damper_installed), in schema order."""
        return {spec.name: getattr(self, spec.name) for spec in ACTUATOR_FIELDS}


@dataclass(frozen=True)
class Payload:
    """The workpiece (environment) load moving with the ram: M_L and b_L of eq. 3.19, SI."""

    mass: float
    """M_L, payload mass [kg]."""
    damping: float
    """b_L, payload viscous damping [N s/m]."""
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)
    """Provenance of each field."""

    def __post_init__(self) -> None:
        values = {spec.name: getattr(self, spec.name) for spec in PAYLOAD_FIELDS}
        validate_payload_values(values)
        for spec in PAYLOAD_FIELDS:
            object.__setattr__(self, spec.name, float(values[spec.name]))
        object.__setattr__(self, "sources", dict(self.sources))

    def with_overrides(self, **values: float) -> Payload:
        """A copy with ``mass`` and/or ``damping`` replaced by SI floats, re-validated."""
        for key, value in values.items():
            if key not in PAYLOAD_FIELD_BY_NAME:
                raise unknown_field_error(key, value, PAYLOAD_FIELD_BY_NAME, "Payload")
        sources = dict(self.sources)
        sources.update(dict.fromkeys(values, OVERRIDE_SOURCE))
        changes: dict[str, Any] = dict(values)
        return dataclasses.replace(self, sources=sources, **changes)
