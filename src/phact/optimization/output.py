"""What an optimization hands back: a loadable parameter set or scenario naming the optimization.

From a parameter set, the optimized set is written as every set is
(:func:`phact.parameters.export.parameter_set_toml`), named after the file, each optimized
value's source saying which tool, which day, from what and to what end (``optimized by phact
optimize (2025-01-31) from thesis1983: natural_stiffness_centred = 7297 N/m``); the impedance
law's gains, which a set does not hold, go in its description. From a scenario, the scenario
is written again with the optimized values in its ``[actuator]``, ``[load]`` and
``[control]`` tables and a comment at its head naming the optimization; a parameter file it
names by a relative path is named relative to the new file's folder.
"""

from __future__ import annotations

import dataclasses
import datetime
import json
import os
from pathlib import Path
from typing import Any

from phact.errors import ParameterError
from phact.files import write_text_atomic
from phact.parameters.export import parameter_set_toml
from phact.parameters.files import is_parameter_file

from .design import CONTROL_GAINS
from .run import Optimization

__all__ = ["optimized_toml", "source_note", "write_optimized"]


def source_note(found: Optimization, today: datetime.date | None = None) -> str:
    """``optimized by phact optimize (DATE) from SOURCE: FIGURE = VALUE UNIT, ...``."""
    today = today or datetime.date.today()
    reached = ", ".join(f"{name} = {value:.6g} {_unit_of(found, name)}".rstrip()
                        if value is not None else f"{name}: none"
                        for name, value in found.figures.items())
    return (f"optimized by phact optimize ({today.isoformat()}) from {found.source.text}: "
            f"{reached}")


def _unit_of(found: Optimization, figure: str) -> str:
    return found.as_json()["figure_units"].get(figure, "")


def _set_toml(found: Optimization, name: str, note: str) -> str:
    design = found.design
    sources = dict(design.actuator.sources)
    for value_name in found.values:
        bare = value_name.removeprefix("actuator.")
        if value_name in CONTROL_GAINS or value_name.startswith("payload."):
            continue
        sources[bare] = note
        if bare == "supply_pressure":  # moved with the supply (with_supply_pressure)
            for kept in ("average_pressure", "average_density"):
                sources[kept] = f"{note} (kept at its share of supply)"
    actuator = dataclasses.replace(design.actuator, name=name, sources=sources)
    payload = design.payload
    if payload is not None:
        payload_sources = dict(payload.sources)
        payload_sources.update({n.split(".", 1)[1]: note for n in found.values
                                if n.startswith("payload.")})
        payload = dataclasses.replace(payload, sources=payload_sources)
    gains = [f"{n} = {v:.9g} {r.unit}" for r in found.problem.ranges
             for n, v in found.values.items() if n == r.name and n in CONTROL_GAINS]
    description = (f"{found.source.text}, {note}"
                   + (f"; at the impedance law's {', '.join(gains)}" if gains else "")
                   + f"; freed: {', '.join(r.text for r in found.problem.ranges)}.")
    return parameter_set_toml(actuator, payload, description)


def _toml_value(value: Any) -> str:
    # json.dumps writes a valid TOML basic string (quotes and backslashes escaped).
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + " }"
    raise ParameterError("scenario", value, "holds a value the writer cannot write")


def _scenario_toml(found: Optimization, destination: Path, note: str) -> str:
    document = json.loads(json.dumps(found.source.document))  # a deep copy of plain data
    for r in found.problem.ranges:
        value = found.values[r.name]
        written = f"{value!r} {r.unit}".strip()
        if r.name in CONTROL_GAINS:
            document.setdefault("control", {})[CONTROL_GAINS[r.name][0]] = written
        elif r.name == "payload.mass":
            document.setdefault("load", {})["mass"] = written
        elif r.name == "payload.damping":
            document.setdefault("load", {})["damping"] = written
        else:
            document.setdefault("actuator", {})[r.name.removeprefix("actuator.")] = written
    parameters = document.get("actuator", {}).get("parameters")
    if isinstance(parameters, str) and is_parameter_file(parameters) and not Path(
            parameters).expanduser().is_absolute() and found.source.path is not None:
        original = (found.source.path.parent / parameters).resolve()
        document["actuator"]["parameters"] = os.path.relpath(
            original, destination.resolve().parent).replace(os.sep, "/")
    lines = [f"# {note}", f"# freed: {', '.join(r.text for r in found.problem.ranges)}", ""]
    lines += [f"{k} = {_toml_value(v)}" for k, v in document.items() if not isinstance(v, dict)]
    for table, entries in document.items():
        if isinstance(entries, dict):
            lines += ["", f"[{table}]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in entries.items()]
    return "\n".join(lines) + "\n"


def optimized_toml(found: Optimization, destination: str | Path,
                   today: datetime.date | None = None) -> str:
    """The TOML text of the optimized set (named after ``destination``'s file) or scenario."""
    destination = Path(destination)
    note = source_note(found, today)
    if found.source.kind == "scenario":
        return _scenario_toml(found, destination, note)
    return _set_toml(found, destination.stem, note)


def write_optimized(found: Optimization, destination: str | Path) -> Path:
    """Write :func:`optimized_toml` to ``destination``, whole or not at all.

    Parameters
    ----------
    found : Optimization
        What :func:`optimize` found.
    destination : str or Path
        A ``.toml`` file; the optimized set is named after it.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    ParameterError
        For a destination that is no ``.toml`` file.
    """
    destination = Path(destination)
    if destination.suffix != ".toml":
        raise ParameterError("--out", str(destination), "must be a .toml file, e.g. "
                             "--out optimized.toml")
    return write_text_atomic(destination, optimized_toml(found, destination))
