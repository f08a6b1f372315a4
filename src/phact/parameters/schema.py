"""The table of actuator parameter fields: name, symbol, dimension, units, allowed range."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Literal

from phact.errors import ParameterError
from phact.units import convert, parse_quantity
from phact.validation import non_negative, positive, within

__all__ = [
    "ACTUATOR_FIELDS",
    "FIELD_BY_NAME",
    "PAYLOAD_FIELDS",
    "PAYLOAD_FIELD_BY_NAME",
    "Constraint",
    "FieldSpec",
    "check_fields",
    "check_top_keys",
    "closest_name",
    "parse_field",
    "unknown_field_error",
    "validate_payload_values",
    "validate_values",
]

Constraint = Literal["positive", "nonnegative", "fraction", "at_least_one", "bool"]
"""Per-field rule: > 0, >= 0, in (0, 1], >= 1, or a TOML boolean."""


@dataclass(frozen=True)
class FieldSpec:
    """One parameter field: how it is written, what it means and which values are allowed."""

    name: str
    symbol: str
    dimension: str | None
    """pint dimensionality string ("" dimensionless); None for a boolean field."""
    si_unit: str
    thesis_unit: str
    """Unit the thesis uses (lbf-ft-slug), for reports next to SI."""
    constraint: Constraint
    noun: str
    example: str
    description: str

    @property
    def allowed(self) -> str:
        """What is allowed, in words, e.g. ``must be a positive area, e.g. "1.1 in**2"``."""
        rule = {
            "positive": f"must be a positive {self.noun}",
            "nonnegative": f"must be a non-negative {self.noun}",
            "fraction": f"must be a {self.noun} in (0, 1]",
            "at_least_one": f"must be a {self.noun} >= 1",
            "bool": f"must be a boolean ({self.noun}), true or false",
        }[self.constraint]
        return f'{rule}, e.g. "{self.example}"' if self.constraint != "bool" else rule


def _f(
    name: str,
    symbol: str,
    dimension: str | None,
    si_unit: str,
    thesis_unit: str,
    constraint: Constraint,
    noun: str,
    example: str,
    description: str,
) -> FieldSpec:
    return FieldSpec(
        name, symbol, dimension, si_unit, thesis_unit, constraint, noun, example, description
    )


_AREA, _VOL, _LEN, _MASS = "[length]**2", "[length]**3", "[length]", "[mass]"
_PRESS, _FORCE, _DAMP = "[pressure]", "[force]", "[mass]/[time]"

#: Every field of an actuator parameter set, in dataclass order.
ACTUATOR_FIELDS: tuple[FieldSpec, ...] = (
    _f("piston_area", "A_p", _AREA, "m**2", "ft**2", "positive", "area", "1.1 in**2",
       "Pneumatic piston area [m^2]."),
    _f("centre_chamber_volume", "V*", _VOL, "m**3", "ft**3", "positive", "volume", "6.0 in**3",
       "Volume of each air chamber with the ram centred [m^3]."),
    _f("half_stroke", "x_stop", _LEN, "m", "ft", "positive", "length", "5.0 in",
       "Ram travel from centre to each end stop [m]."),
    _f("actuator_mass", "m", _MASS, "kg", "slug", "positive", "mass", "1.6 lb",
       "Lumped moving mass of the actuator [kg]."),
    _f("viscous_damping", "b", _DAMP, "N*s/m", "lbf*s/ft", "nonnegative",
       "viscous damping coefficient", "5.75 lbf*s/ft",
       "Actuator viscous friction coefficient [N s/m]."),
    _f("leakage_coefficient", "R_al", "[length]**3/([time]*[pressure])", "m**3/(s*Pa)",
       "ft**5/(lbf*s)", "nonnegative", "leakage coefficient", "1.96e-7 ft**5/(lbf*s)",
       "Linear air leakage past the piston, volume flow per pressure difference [m^3/(s Pa)]."),
    _f("supply_pressure", "P_s", _PRESS, "Pa", "lbf/ft**2", "positive", "absolute pressure",
       "125 psi", "Absolute air supply pressure, also the reference pressure P* [Pa]."),
    _f("atmospheric_pressure", "P_atm", _PRESS, "Pa", "lbf/ft**2", "positive",
       "absolute pressure", "14.7 psi", "Absolute exhaust (atmospheric) pressure [Pa]."),
    _f("supply_temperature", "T*", "[temperature]", "K", "degR", "positive",
       "absolute temperature", "520 degR", "Supply air temperature, the reference T* [K]."),
    _f("gas_constant", "R", "[length]**2/([time]**2*[temperature])", "J/(kg*K)",
       "ft*lbf/(slug*degR)", "positive", "gas constant", "1716 ft*lbf/(slug*degR)",
       "Specific gas constant of air [J/(kg K)]."),
    _f("heat_capacity_ratio", "k", "", "", "", "at_least_one", "heat capacity ratio", "1.4",
       "Ratio of specific heats of air [-]."),
    _f("average_pressure", "P_av", _PRESS, "Pa", "lbf/ft**2", "positive", "absolute pressure",
       "80 psi", "Mean chamber pressure for the air compliance V/(k P_av), eq. 3.16 [Pa]."),
    _f("average_density", "rho_av", "[mass]/[length]**3", "kg/m**3", "slug/ft**3", "positive",
       "density", "0.0163 slug/ft**3",
       "Mean air density in the orifice flow law, eq. 3.17 [kg/m^3]."),
    _f("port_width", "w", _LEN, "m", "ft", "positive", "length", "0.37 in",
       "Servovalve port width [m]."),
    _f("max_spool_position", "z_max", _LEN, "m", "ft", "positive", "length", "0.020 in",
       "Spool travel at rated current, the reference z* [m]."),
    _f("rated_current", "I*", "[current]", "A", "mA", "positive", "current", "10 mA",
       "Servovalve rated current, the reference I* [A]."),
    _f("spool_time_constant", "T", "[time]", "s", "s", "positive", "time constant", "8 ms",
       "First-order spool time constant, eq. 3.22 [s]."),
    _f("discharge_coefficient", "C_d", "", "", "", "fraction", "discharge coefficient", "0.65",
       "Servo-orifice discharge coefficient [-]."),
    _f("hydraulic_piston_area", "A_h", _AREA, "m**2", "ft**2", "positive", "area", "0.2 in**2",
       "Damper oil cylinder piston area [m^2]."),
    _f("damper_max_orifice_area", "A_d*", _AREA, "m**2", "ft**2", "positive", "area",
       "0.028 in**2", "Damper valve orifice area fully open, the reference A_d* [m^2]."),
    _f("damper_discharge_coefficient", "C_do", "", "", "", "fraction", "discharge coefficient",
       "0.16", "Damper valve discharge coefficient [-]."),
    _f("oil_density", "rho_oil", "[mass]/[length]**3", "kg/m**3", "slug/ft**3", "positive",
       "density", "1.836 slug/ft**3", "Damper oil density [kg/m^3]."),
    _f("damper_installed", "-", None, "", "", "bool", "damper installed", "true",
       "Whether the passive hydraulic damper is fitted (selects the friction pair)."),
    _f("damper_opening", "a_d", "", "", "", "fraction", "fraction of A_d*", "1.0",
       "Damper valve opening a_d = A_d / A_d* [-]."),
    _f("stiction_with_damper", "F_stat", _FORCE, "N", "lbf", "nonnegative", "force",
       "7.0 lbf", "Breakaway (static) friction force with the damper fitted [N]."),
    _f("slip_with_damper", "F_slip", _FORCE, "N", "lbf", "nonnegative", "force", "4.0 lbf",
       "Sliding (coulomb) friction force with the damper fitted [N]."),
    _f("stiction_without_damper", "F_stat", _FORCE, "N", "lbf", "nonnegative", "force",
       "5.9 lbf", "Breakaway (static) friction force without the damper [N]."),
    _f("slip_without_damper", "F_slip", _FORCE, "N", "lbf", "nonnegative", "force", "2.2 lbf",
       "Sliding (coulomb) friction force without the damper [N]."),
)

#: Field specs by name.
FIELD_BY_NAME: dict[str, FieldSpec] = {spec.name: spec for spec in ACTUATOR_FIELDS}

#: Fields of the optional ``[payload]`` table (the workpiece driven by the ram).
PAYLOAD_FIELDS: tuple[FieldSpec, ...] = (
    _f("mass", "M_L", _MASS, "kg", "slug", "nonnegative", "mass", "0.32 slug",
       "Payload (environment) mass moving with the ram [kg]."),
    _f("damping", "b_L", _DAMP, "N*s/m", "lbf*s/ft", "nonnegative", "viscous damping coefficient",
       "0 lbf*s/ft", "Payload viscous damping [N s/m]."),
)

#: Payload field specs by name.
PAYLOAD_FIELD_BY_NAME: dict[str, FieldSpec] = {spec.name: spec for spec in PAYLOAD_FIELDS}

_FRICTION_PAIRS = (
    ("stiction_with_damper", "slip_with_damper"),
    ("stiction_without_damper", "slip_without_damper"),
)


def closest_name(name: str, known: Iterable[str]) -> str | None:
    """The known name closest to ``name`` (difflib), or None if nothing is close."""
    if not isinstance(name, str):
        return None
    matches = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return matches[0] if matches else None


def unknown_field_error(
    name: str, value: object, known: Iterable[str], where: str
) -> ParameterError:
    """A ParameterError for an unknown field ``name``, suggesting the closest known name."""
    known = list(known)
    guess = closest_name(name, known)
    hint = f"did you mean {guess!r}?" if guess else "known fields: " + ", ".join(known)
    return ParameterError(name, value, f"is not a field of {where}; {hint}")


def check_top_keys(document: Mapping[str, object], known: tuple[str, ...], label: str) -> None:
    """ParameterError, with the closest known name, for the first top-level key of the file
    ``label`` that is not one of ``known``."""
    for key in document:
        if key not in known:
            raise unknown_field_error(key, document[key], known, f"the file {label}")


def parse_field(
    name: str, value: object, specs: Mapping[str, FieldSpec] = FIELD_BY_NAME
) -> float | bool:
    """Parse one field value as written by a user (unit string, number or bool) into SI.

    Raises ParameterError for an unknown field, a malformed value or a wrong unit. Range
    constraints are checked by :func:`validate_values`, not here.
    """
    if name not in specs:
        raise unknown_field_error(name, value, specs, "the parameter set")
    spec = specs[name]
    if spec.dimension is None:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.strip().lower() in ("true", "false"):
            return value.strip().lower() == "true"
        raise ParameterError(name, value, spec.allowed)
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise ParameterError(name, value, spec.allowed)
    return parse_quantity(value, spec.dimension, name)


def _shown(name: str, values: Mapping[str, object], raw: Mapping[str, object] | None) -> object:
    """The value to show in a message: as the user wrote it if known, else the SI value."""
    if raw is not None and name in raw:
        return raw[name]
    return values[name]


def _in_units(spec: FieldSpec, value_si: float) -> str:
    """``value_si`` formatted in SI and in the thesis unit, for cross-field messages."""
    text = f"{value_si:.6g} {spec.si_unit}".strip()
    if spec.thesis_unit and spec.thesis_unit != spec.si_unit:
        text += f" = {convert(value_si, spec.si_unit, spec.thesis_unit):.6g} {spec.thesis_unit}"
    return text


_RANGE_CHECKS = {
    "positive": positive,
    "nonnegative": non_negative,
    "fraction": lambda field, value, allowed: within(
        field, value, 0.0, 1.0, allowed, include_low=False
    ),
    "at_least_one": lambda field, value, allowed: within(field, value, 1.0, math.inf, allowed),
}
"""Constraint -> the phact.validation check of a number field."""


def check_fields(
    values: Mapping[str, object],
    raw: Mapping[str, object] | None,
    specs: tuple[FieldSpec, ...],
    where: str,
) -> None:
    """Check a mapping of field -> SI value against ``specs``: no unknown or missing field,
    each of its type and in its range (:data:`Constraint`). ``raw`` maps fields to the values
    as the user wrote them, shown in the messages; ``where`` names the table. Raises
    ParameterError naming the first offending field."""
    by_name = {spec.name: spec for spec in specs}
    for name in values:
        if name not in by_name:
            raise unknown_field_error(name, values[name], by_name, where)
    for spec in specs:
        if spec.name not in values:
            raise ParameterError(spec.name, None, f"is missing from {where}; {spec.allowed}")
        value = values[spec.name]
        shown = _shown(spec.name, values, raw)
        if spec.constraint == "bool":
            if not isinstance(value, bool):
                raise ParameterError(spec.name, shown, spec.allowed)
            continue
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(spec.name, shown, f"{spec.allowed} (an SI float here)")
        try:
            _RANGE_CHECKS[spec.constraint](spec.name, float(value), spec.allowed)
        except ParameterError:
            # The message shows the value as the user wrote it ("-5 psi"), not its SI float.
            raise ParameterError(spec.name, shown, spec.allowed) from None


def validate_values(
    values: Mapping[str, object], raw: Mapping[str, object] | None = None
) -> None:
    """Check a complete mapping of actuator field -> SI value (bool for damper_installed).

    ``raw`` maps fields to the values as the user wrote them ("125 psi"); messages show those.
    Checks presence, unknown names, types, per-field ranges and the cross-field rules: supply
    above atmospheric, atmospheric <= average <= supply pressure, slip <= stiction for each
    pair, and half_stroke < centre_chamber_volume / piston_area (no chamber volume reaches 0).
    Raises ParameterError naming the offending field.
    """
    check_fields(values, raw, ACTUATOR_FIELDS, "the parameter set")
    v = {name: float(x) for name, x in values.items() if not isinstance(x, bool)}

    def shown(name: str) -> object:
        return _shown(name, values, raw)

    def other(name: str) -> str:
        return f"{name} = {shown(name)!r} ({_in_units(FIELD_BY_NAME[name], v[name])})"

    if not v["supply_pressure"] > v["atmospheric_pressure"]:
        raise ParameterError(
            "supply_pressure",
            shown("supply_pressure"),
            f"must be an absolute pressure above {other('atmospheric_pressure')}",
        )
    if not v["atmospheric_pressure"] <= v["average_pressure"] <= v["supply_pressure"]:
        raise ParameterError(
            "average_pressure",
            shown("average_pressure"),
            "must be an absolute pressure between "
            f"{other('atmospheric_pressure')} and {other('supply_pressure')}",
        )
    for stiction, slip in _FRICTION_PAIRS:
        if v[slip] > v[stiction]:
            raise ParameterError(slip, shown(slip), f"must not exceed {other(stiction)}")
    max_travel = v["centre_chamber_volume"] / v["piston_area"]
    if not v["half_stroke"] < max_travel:
        raise ParameterError(
            "half_stroke",
            shown("half_stroke"),
            "must be shorter than centre_chamber_volume / piston_area = "
            f"{_in_units(FIELD_BY_NAME['half_stroke'], max_travel)}, "
            "so that no chamber volume reaches zero",
        )


def validate_payload_values(
    values: Mapping[str, object], raw: Mapping[str, object] | None = None
) -> None:
    """Check a complete payload mapping (mass, damping in SI); raise ParameterError if not."""
    check_fields(values, raw, PAYLOAD_FIELDS, "the [payload] table")
