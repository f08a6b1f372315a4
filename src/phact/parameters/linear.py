"""The coefficients of the linear model (eqs. 4.3-4.5, Table 4-I): record, schema and loading."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from phact.errors import ParameterError
from phact.parameters.files import read_document, table_entries
from phact.parameters.schema import (
    Constraint,
    FieldSpec,
    check_fields,
    check_top_keys,
    unknown_field_error,
)

__all__ = [
    "CASE_FIELDS",
    "COMMON_LINEAR_FIELDS",
    "LINEAR_FIELDS",
    "LINEAR_KIND",
    "LinearParameters",
    "linear_cases",
    "load_linear_parameters",
]

LINEAR_KIND = "linear"
"""The ``kind`` a parameter file declares when it holds linear-model coefficients."""

_DAMP = "[mass]/[time]"
_COMPLIANCE = "[length]**4*[time]**2/[mass]"  # m^5/N
_FLOW_GAIN = "[length]**5/([time]*[current])"  # m^5/(s A)
_LEAKAGE = "[length]**4*[time]/[mass]"  # m^5/(N s)


def _spec(name: str, symbol: str, dimension: str | None, si: str, thesis: str,
          constraint: Constraint, noun: str, example: str, description: str) -> FieldSpec:
    return FieldSpec(name, symbol, dimension, si, thesis, constraint, noun, example, description)


#: Fields shared by every case of a linear set ([parameters] table).
COMMON_LINEAR_FIELDS: tuple[FieldSpec, ...] = (
    _spec("piston_area", "A_p", "[length]**2", "m**2", "ft**2", "positive", "area",
          "7.5e-3 ft**2", "Pneumatic piston area [m^2]."),
    _spec("actuator_mass", "m", "[mass]", "kg", "slug", "positive", "mass", "0.050 slug",
          "Actuator moving mass, on the actuator side of the force sensor [kg]."),
    _spec("payload_mass", "M_L", "[mass]", "kg", "slug", "nonnegative", "mass", "0.32 slug",
          "Payload (workpiece) mass, on the environment side of the force sensor [kg]."),
    _spec("payload_damping", "b_L", _DAMP, "N*s/m", "lbf*s/ft", "nonnegative",
          "viscous damping coefficient", "0 lbf*s/ft", "Payload viscous damping [N s/m]."),
    _spec("air_compliance", "C_air", _COMPLIANCE, "m**5/N", "ft**5/lbf", "positive",
          "compliance", "1.1e-7 ft**5/lbf",
          "Mean air compliance of the load pressure, V*/(2 k P_av), eq. 4.4 [m^5/N]."),
    _spec("spool_time_constant", "T", "[time]", "s", "s", "positive", "time constant",
          "8 ms", "Servovalve spool time constant, eq. 4.5 [s]."),
    _spec("spool_gain", "K_s", "[length]/[current]", "m/A", "ft/mA", "positive",
          "spool gain", "1.7e-4 ft/mA", "Steady spool position per current, eq. 4.5 [m/A]."),
)

#: Fields of one damping case ([cases.<name>] table), Table 4-I.
CASE_FIELDS: tuple[FieldSpec, ...] = (
    _spec("flow_gain", "G_o", _FLOW_GAIN, "m**5/(s*A)", "ft**5/(s*mA)", "positive",
          "flow gain", "6.6e-5 ft**5/(s*mA)",
          "G_o = C_z K_s A_p: load flow per current times piston area [m^5/(s A)]."),
    _spec("damping", "B_o", _DAMP, "N*s/m", "lbf*s/ft", "nonnegative",
          "viscous damping coefficient", "7.0 lbf*s/ft",
          "B_o = b + b_h + b_L, all the viscous damping on the moving mass [N s/m]."),
    _spec("leakage", "C_1", _LEAKAGE, "m**5/(N*s)", "ft**5/(lbf*s)", "nonnegative",
          "leakage coefficient", "0 ft**5/(lbf*s)",
          "C_1 = C_P/2 + R_al: load flow lost per load pressure [m^5/(N s)]."),
)

LINEAR_FIELDS: tuple[FieldSpec, ...] = COMMON_LINEAR_FIELDS + CASE_FIELDS
_COMMON_BY_NAME = {spec.name: spec for spec in COMMON_LINEAR_FIELDS}
_CASE_BY_NAME = {spec.name: spec for spec in CASE_FIELDS}


@dataclass(frozen=True)
class LinearParameters:
    """Coefficients of the thesis's linear model, eqs. 4.3-4.5, all SI.

    (m + M_L) dv/dt = A_p P_pl - B_o v + F_ext;  C_air dP_pl/dt = C_z z - A_p v - C_1 P_pl;
    T dz/dt = -z + K_s I, with G_o = C_z K_s A_p. ``operating_point`` says where the
    coefficients come from (a table, or the state a non-linear model was linearized at).
    """

    name: str
    """Its name: a linear set's ``name:case``, or ``"<actuator> linearized"``."""
    piston_area: float
    """A_p [m^2]."""
    actuator_mass: float
    """m, moving mass on the actuator side of the force sensor [kg]."""
    payload_mass: float
    """M_L, payload mass on the environment side of the sensor [kg]."""
    payload_damping: float
    """b_L [N s/m]."""
    air_compliance: float
    """C_air = V*/(2 k P_av) [m^5/N] (eq. 4.4)."""
    spool_time_constant: float
    """T [s] (eq. 4.5)."""
    spool_gain: float
    """K_s [m/A] (eq. 4.5)."""
    flow_gain: float
    """G_o = C_z K_s A_p [m^5/(s A)]."""
    damping: float
    """B_o = b + b_h + b_L [N s/m]."""
    leakage: float
    """C_1 = C_P/2 + R_al [m^5/(N s)]."""
    operating_point: str = ""
    """Where the coefficients come from, in words."""
    sources: dict[str, str] = field(default_factory=dict, compare=False, repr=False)
    """Provenance of each field."""

    def __post_init__(self) -> None:
        values = {spec.name: getattr(self, spec.name) for spec in LINEAR_FIELDS}
        check_fields(values, None, LINEAR_FIELDS, f"the linear parameters {self.name!r}")
        for spec in LINEAR_FIELDS:
            object.__setattr__(self, spec.name, float(values[spec.name]))
        if self.damping < self.payload_damping:
            raise ParameterError(
                "damping", self.damping,
                f"B_o = b + b_h + b_L must be at least the payload damping b_L = "
                f"{self.payload_damping:.6g} N s/m",
            )
        object.__setattr__(self, "sources", dict(self.sources))

    @property
    def total_mass(self) -> float:
        """M_T = m + M_L [kg]."""
        return self.actuator_mass + self.payload_mass

    @property
    def actuator_damping(self) -> float:
        """b + b_h = B_o - b_L, the damping on the actuator side of the sensor [N s/m]."""
        return self.damping - self.payload_damping

    @property
    def flow_coefficient(self) -> float:
        """C_z = G_o/(K_s A_p), load flow per spool position [m^2/s]."""
        return self.flow_gain / (self.spool_gain * self.piston_area)

    @property
    def air_stiffness(self) -> float:
        """A_p^2/C_air, the stiffness of the sealed air column [N/m] (eq. 5.3)."""
        return self.piston_area**2 / self.air_compliance

    def with_overrides(self, **values: float) -> LinearParameters:
        """A copy with fields replaced by SI floats, re-validated; their source "override"."""
        for key, value in values.items():
            if key not in _COMMON_BY_NAME and key not in _CASE_BY_NAME:
                raise unknown_field_error(
                    key, value, [s.name for s in LINEAR_FIELDS], "LinearParameters"
                )
        sources = dict(self.sources)
        sources.update(dict.fromkeys(values, "override"))
        changes: dict[str, Any] = dict(values)
        return dataclasses.replace(self, sources=sources, **changes)

    def as_dict(self) -> dict[str, float]:
        """Field name -> SI value."""
        return {spec.name: getattr(self, spec.name) for spec in LINEAR_FIELDS}


# ----- loading ----------------------------------------------------------------------------------

_TOP_KEYS = ("name", "description", "kind", "parameters", "cases")


def _read(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    document, label = read_document(name_or_path, "linear")
    if document.get("kind") != LINEAR_KIND:
        raise ParameterError(
            "kind", document.get("kind"),
            f'{label} is not a linear parameter set: it must declare kind = "{LINEAR_KIND}" '
            "(an actuator parameter set is linearized with phact.analysis.linear.linearize "
            "instead)",
        )
    check_top_keys(document, _TOP_KEYS, label)
    return document, label


def linear_cases(name_or_path: str | Path = "thesis1983_linear") -> list[str]:
    """The case names ([cases.<name>] tables) of a linear parameter set, in file order."""
    document, label = _read(name_or_path)
    cases = document.get("cases")
    if not isinstance(cases, dict) or not cases:
        raise ParameterError("cases", cases, f"{label} must have at least one [cases.<name>]")
    return list(cases)


def load_linear_parameters(
    name_or_path: str | Path = "thesis1983_linear", case: str | None = None
) -> LinearParameters:
    """Load one case of a linear parameter set (default: Table 4-I, ``thesis1983_linear``).

    The file declares ``kind = "linear"``, holds the shared coefficients in ``[parameters]``
    and one ``[cases.<name>]`` table per damping case (flow_gain, damping, leakage); each
    value is ``{ value = "<number> <unit>", source = "..." }``.

    Parameters
    ----------
    name_or_path : str or Path, optional
        A shipped linear set's name or a TOML file's path (default ``"thesis1983_linear"``).
    case : str, optional
        The case to load; None (default): the file's first.

    Returns
    -------
    LinearParameters
        The coefficients of eqs. 4.3-4.5 of that case, SI, with their sources.

    Raises
    ------
    ParameterError
        For every problem, naming the field or the case.
    """
    document, label = _read(name_or_path)
    cases = linear_cases(name_or_path)
    chosen = cases[0] if case is None else case
    if chosen not in cases:
        raise ParameterError("case", case, f"is not a case of {label}; cases: {', '.join(cases)}")
    common, _, sources = table_entries(document.get("parameters"), "parameters",
                                       _COMMON_BY_NAME, label)
    own, _, own_sources = table_entries(document["cases"][chosen], f"cases.{chosen}",
                                        _CASE_BY_NAME, label)
    values = common | own
    sources |= own_sources
    for spec in LINEAR_FIELDS:
        if spec.name not in values:
            where = "[parameters]" if spec.name in _COMMON_BY_NAME else f"[cases.{chosen}]"
            raise ParameterError(
                spec.name, None,
                f'is missing from {where} in {label}; give {spec.name} = '
                f'{{ value = "{spec.example}", source = "..." }}',
            )
    name = document.get("name", Path(str(name_or_path)).stem)
    return LinearParameters(
        name=f"{name}:{chosen}", operating_point=f"{label}, case {chosen}",
        sources=sources, **values,
    )
