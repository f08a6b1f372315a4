"""Loading actuator parameter sets (TOML data files with units and sources) into SI records."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from phact.errors import ParameterError
from phact.parameters.actuator import OVERRIDE_SOURCE, ActuatorParameters, Payload
from phact.parameters.files import (
    SET_FIELD,
    THESIS_SET,
    available_parameter_sets,
    is_parameter_file,
    read_document,
    table_entries,
)
from phact.parameters.linear import (
    LinearParameters,
    linear_cases,
    load_linear_parameters,
)
from phact.parameters.parts import PARTS, read_parts
from phact.parameters.reference import (
    DimensionlessParameters,
    ReferenceVariables,
    air_compliance,
    dimensionless_force_gain,
    dimensionless_parameters,
    dimensionless_position_gain,
    dimensionless_velocity_gain,
    reference_variables,
)
from phact.parameters.schema import (
    ACTUATOR_FIELDS,
    FIELD_BY_NAME,
    PAYLOAD_FIELD_BY_NAME,
    PAYLOAD_FIELDS,
    FieldSpec,
    check_top_keys,
    parse_field,
    unknown_field_error,
    validate_payload_values,
    validate_values,
)

__all__ = [
    "ACTUATOR_FIELDS",
    "FIELD_BY_NAME",
    "PAYLOAD_FIELDS",
    "THESIS_SET",
    "ActuatorParameters",
    "DimensionlessParameters",
    "FieldSpec",
    "LinearParameters",
    "Payload",
    "ReferenceVariables",
    "air_compliance",
    "available_parameter_sets",
    "dimensionless_force_gain",
    "dimensionless_parameters",
    "dimensionless_position_gain",
    "dimensionless_velocity_gain",
    "is_parameter_file",
    "linear_cases",
    "load_linear_parameters",
    "load_parameter_set",
    "load_payload",
    "reference_variables",
]

_TOP_LEVEL_KEYS = ("name", "description", "parameters", "payload", "calibration", *PARTS)


def _read_document(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    """Read an actuator parameter set; refuse a linear set and unknown top-level keys."""
    document, label = read_document(name_or_path, "actuator")
    if document.get("kind") == "linear":
        raise ParameterError(
            SET_FIELD, label,
            'is a linear-model parameter set (kind = "linear", Table 4-I style), not an '
            "actuator: load it with phact.parameters.load_linear_parameters or use "
            "`phact linearize`",
        )
    check_top_keys(document, _TOP_LEVEL_KEYS, label)
    return document, label


def _require(
    values: Mapping[str, object], specs: tuple[FieldSpec, ...], table: str, label: str
) -> None:
    """ParameterError for the first of ``specs`` the file ``label``'s ``[table]`` (with its
    overrides) leaves out, showing how to write it."""
    for spec in specs:
        if spec.name not in values:
            raise ParameterError(
                spec.name,
                None,
                f"is missing from [{table}] in {label}; give "
                f'{spec.name} = {{ value = "{spec.example}", source = "..." }}',
            )


def _apply_overrides(
    overrides: Mapping[str, str | float | bool] | None,
    specs: Mapping[str, FieldSpec],
    what: str,
    values: dict[str, float | bool],
    raw: dict[str, object],
    sources: dict[str, str],
) -> None:
    if overrides is None:
        return
    if not isinstance(overrides, Mapping):
        raise ParameterError("overrides", overrides, "must be a mapping of field -> value")
    for name, value in overrides.items():
        if name not in specs:
            raise unknown_field_error(name, value, specs, what)
        values[name] = parse_field(name, value, specs)
        raw[name] = value
        sources[name] = OVERRIDE_SOURCE


def _check_calibration(table: object, label: str) -> None:
    """A ``[calibration]`` table records what was identified with a set but is not part of
    the actuator (a test's drive amplitude): each entry a table of strings with a value and a
    source, and an uncertainty if known."""
    if not isinstance(table, dict):
        raise ParameterError("calibration", table, f"must be a TOML table [calibration] in "
                             f"{label}")
    for name, entry in table.items():
        if (not isinstance(entry, dict) or not {"value", "source"} <= set(entry)
                or not set(entry) <= {"value", "source", "uncertainty"}
                or not all(isinstance(v, str) for v in entry.values())):
            raise ParameterError(f"calibration.{name}", entry,
                                 'must be { value = "...", source = "...", uncertainty = '
                                 f'"..." (optional) }}, strings, in {label}')


def load_parameter_set(
    name_or_path: str | Path,
    overrides: Mapping[str, str | float | bool] | None = None,
) -> ActuatorParameters:
    """Load a parameter set into validated SI :class:`ActuatorParameters`.

    Parameters
    ----------
    name_or_path : str or Path
        The name of a shipped set (``"thesis1983"``, see :func:`available_parameter_sets`) or
        a path to a TOML file (a :class:`Path`, or a string ending in ``.toml`` or containing a
        slash).
    overrides : mapping of str to str, float or bool, optional
        Field names to values as a scenario writes them: unit strings ("110 psi"), bare
        numbers for dimensionless fields, a bool for ``damper_installed``; their source
        becomes "override".

    Returns
    -------
    ActuatorParameters
        Every field in SI (pressures absolute), with each value's source and, where the file
        gives them, its uncertainties.

    Raises
    ------
    ParameterError
        For every problem (file missing, not TOML, missing/unknown field, malformed entry, bad
        unit, impossible value), naming the field or the file.
    """
    document, label = _read_document(name_or_path)
    _check_calibration(document.get("calibration", {}), label)
    set_name = document.get("name", Path(str(name_or_path)).stem)
    if not isinstance(set_name, str) or not set_name:
        raise ParameterError("name", set_name, f"must be a non-empty string, in {label}")
    description = document.get("description", "")
    if not isinstance(description, str):
        raise ParameterError("description", description, f"must be a string, in {label}")
    if "parameters" not in document:
        raise ParameterError("parameters", None, f"the table [parameters] is missing from {label}")
    uncertainties: dict[str, float] = {}
    values, raw, sources = table_entries(
        document["parameters"], "parameters", FIELD_BY_NAME, label, uncertainties
    )
    _apply_overrides(overrides, FIELD_BY_NAME, "the parameter set", values, raw, sources)
    parts, part_sources = read_parts(document, label, uncertainties)
    for name in overrides or {}:
        uncertainties.pop(name, None)
    actuator = _build_actuator(set_name, values, raw, {**sources, **part_sources}, label, parts)
    return dataclasses.replace(actuator, uncertainties=uncertainties) if uncertainties else actuator


def _build_actuator(
    set_name: str,
    values: dict[str, float | bool],
    raw: dict[str, object],
    sources: dict[str, str],
    label: str,
    parts: Mapping[str, Any],
) -> ActuatorParameters:
    _require(values, ACTUATOR_FIELDS, "parameters", label)
    validate_values(values, raw)
    # Each value fills the field of its own name (ACTUATOR_FIELDS, checked above), which mypy
    # cannot follow through **.
    return ActuatorParameters(name=set_name, sources=sources, **values, **parts)  # type: ignore[arg-type]


def load_payload(
    name_or_path: str | Path,
    overrides: Mapping[str, str | float] | None = None,
) -> Payload | None:
    """Load the optional ``[payload]`` table (mass, damping) of a parameter set, SI.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped set's name or a TOML file's path, as for :func:`load_parameter_set`.
    overrides : mapping of str to str or float, optional
        ``mass`` / ``damping`` to unit strings ("0.32 slug").

    Returns
    -------
    Payload or None
        The payload, M_L in kg and b_L in N s/m; None when the file has no ``[payload]``
        table and no overrides are given.

    Raises
    ------
    ParameterError
        For a file that cannot be read, a missing, malformed or impossible entry.
    """
    document, label = _read_document(name_or_path)
    table = document.get("payload")
    if table is None and not overrides:
        return None
    values, raw, sources = table_entries(
        {} if table is None else table, "payload", PAYLOAD_FIELD_BY_NAME, label
    )
    _apply_overrides(overrides, PAYLOAD_FIELD_BY_NAME, "the payload", values, raw, sources)
    _require(values, PAYLOAD_FIELDS, "payload", label)
    validate_payload_values(values, raw)
    return Payload(mass=float(values["mass"]), damping=float(values["damping"]), sources=sources)
