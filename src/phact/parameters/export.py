"""Writing a parameter set back out as a TOML data file, every value with its unit and source.

The starting point for a user's own actuator: export the thesis's set (or any set, with
overrides applied), then edit values and sources. What is written loads back to the same SI
values (to the nine significant figures written). The document is built with tomlkit, which
writes TOML's strings, inline tables and comments correctly whatever a source says (quotes,
backslashes, newlines).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import tomlkit

from phact.files import write_text_atomic
from phact.parameters.actuator import ActuatorParameters, Payload
from phact.parameters.parts import PARTS, part_tables
from phact.parameters.schema import ACTUATOR_FIELDS, PAYLOAD_FIELDS, FieldSpec

__all__ = ["parameter_set_toml", "write_parameter_set"]


def _value(spec: FieldSpec, value: float | bool) -> bool | str:
    if spec.dimension is None:
        return bool(value)
    number = f"{value:.9g}"
    return f"{number} {spec.si_unit}" if spec.si_unit else number


def _entry(spec: FieldSpec, value: float | bool, source: str,
           uncertainty: float | None = None) -> Any:
    entry = tomlkit.inline_table()
    entry.update({"value": _value(spec, value), "source": source})
    if uncertainty is not None:
        entry["uncertainty"] = _value(spec, uncertainty)
    return entry


def _inline(table: dict[str, Any]) -> Any:
    written = tomlkit.table()
    for key, value in table.items():
        if isinstance(value, dict):
            entry = tomlkit.inline_table()
            entry.update(value)
            written[key] = entry
        else:
            written[key] = value
    return written


def parameter_set_toml(
    params: ActuatorParameters, payload: Payload | None = None, description: str = "",
    name: str | None = None,
) -> str:
    """The TOML text of a parameter set (SI units written out), loadable by
    ``load_parameter_set``; its ``name`` is ``name`` (default: the set's own)."""
    name = params.name if name is None else name
    document = tomlkit.document()
    document.add(tomlkit.comment(f"phact parameter set {name!r}; values in SI (any pint "
                                 "unit may be used),"))
    document.add(tomlkit.comment("pressures absolute. Edit the values and say where each "
                                 "one comes from."))
    document["name"] = name
    document["description"] = description or f"Exported from {params.name}."
    values = tomlkit.table()
    for spec in ACTUATOR_FIELDS:
        values[spec.name] = _entry(spec, getattr(params, spec.name),
                                   params.sources.get(spec.name, "unknown"),
                                   params.uncertainties.get(spec.name))
    document["parameters"] = values
    parts = part_tables({part: getattr(params, part) for part in PARTS}, params.sources,
                        params.uncertainties)
    for part, table in parts.items():
        document[part] = _inline(table)
    if payload is not None:
        carried = tomlkit.table()
        for spec in PAYLOAD_FIELDS:
            carried[spec.name] = _entry(spec, getattr(payload, spec.name),
                                        payload.sources.get(spec.name, "unknown"))
        document["payload"] = carried
    return tomlkit.dumps(document)


def write_parameter_set(
    params: ActuatorParameters,
    path: str | Path,
    payload: Payload | None = None,
    description: str = "",
) -> Path:
    """Write ``params`` (and ``payload``) to ``path`` as a parameter-set TOML file, named
    after the file (``my_actuator.toml`` holds ``name = "my_actuator"``), whole or not at
    all."""
    path = Path(path)
    description = description or f"Exported from {params.name}."
    return write_text_atomic(path, parameter_set_toml(params, payload, description,
                                                      name=path.stem))
