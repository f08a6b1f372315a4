"""Writing a parameter set back out as a TOML data file, every value with its unit and source.

The starting point for a user's own actuator: export the thesis's set (or any set, with
overrides applied), then edit values and sources. What is written loads back to the same SI
values (to the nine significant figures written).
"""

from __future__ import annotations

import json
from pathlib import Path

from phact.parameters.actuator import ActuatorParameters, Payload
from phact.parameters.parts import PARTS, part_tables_toml
from phact.parameters.schema import ACTUATOR_FIELDS, PAYLOAD_FIELDS, FieldSpec


def _value_text(spec: FieldSpec, value: float | bool) -> str:
    if spec.dimension is None:
        return "true" if value else "false"
    number = f"{value:.9g}"
    return json.dumps(f"{number} {spec.si_unit}" if spec.si_unit else number)


def _entry(spec: FieldSpec, value: float | bool, source: str,
           uncertainty: float | None = None) -> str:
    # json.dumps writes a valid TOML basic string (quotes and backslashes escaped).
    sigma = ("" if uncertainty is None
             else f", uncertainty = {_value_text(spec, uncertainty)}")
    return (f"{spec.name} = {{ value = {_value_text(spec, value)}, source = "
            f"{json.dumps(source)}{sigma} }}")


def parameter_set_toml(
    params: ActuatorParameters, payload: Payload | None = None, description: str = ""
) -> str:
    """The TOML text of a parameter set (SI units written out), loadable by
    ``load_parameter_set``."""
    lines = [
        f"# phact parameter set {params.name!r}; values in SI (any pint unit may be used),",
        "# pressures absolute. Edit the values and say where each one comes from.",
        f"name = {json.dumps(params.name)}",
        f"description = {json.dumps(description or f'Exported from {params.name}.')}",
        "",
        "[parameters]",
    ]
    for spec in ACTUATOR_FIELDS:
        source = params.sources.get(spec.name, "unknown")
        lines.append(_entry(spec, getattr(params, spec.name), source,
                            params.uncertainties.get(spec.name)))
    lines += part_tables_toml({part: getattr(params, part) for part in PARTS}, params.sources,
                              params.uncertainties)
    if payload is not None:
        lines += ["", "[payload]"]
        for spec in PAYLOAD_FIELDS:
            source = payload.sources.get(spec.name, "unknown")
            lines.append(_entry(spec, getattr(payload, spec.name), source))
    return "\n".join(lines) + "\n"


def write_parameter_set(
    params: ActuatorParameters,
    path: str | Path,
    payload: Payload | None = None,
    description: str = "",
) -> Path:
    """Write ``params`` (and ``payload``) to ``path`` as a parameter-set TOML file."""
    path = Path(path)
    path.write_text(parameter_set_toml(params, payload, description))
    return path
