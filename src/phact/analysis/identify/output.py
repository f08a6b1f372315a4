"""What an identification hands back: a loadable parameter file, and the units its user wrote.

The fitted set is written as every parameter set is (:mod:`phact.parameters.export`): each
value with its unit and source, the identified ones' sources saying which data, which tool,
which day and how uncertain (``identified from run.csv (phact identify, 2025-01-31): +-
0.12 N*s/m (1 sigma)``). Its ``[payload]`` is the starting set's, so that scenarios asking
for ``"thesis"`` still find it. The units a set's own file wrote each value in are read back
for the table, beside SI.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from phact.files import write_text_atomic
from phact.parameters import Payload
from phact.parameters.export import parameter_set_toml
from phact.parameters.files import read_document
from phact.units import check_unit_text, ureg

from .fit import Identification

__all__ = ["file_units", "identified_set_toml", "write_identified_set"]


def _unit_written(value: object) -> str | None:
    """The unit of a value as a set's file writes it (``"5.753 lbf*s/ft"`` -> ``lbf*s/ft``);
    None for a bare number or a value pint reads otherwise alone (an offset temperature)."""
    if not isinstance(value, str) or check_unit_text(value) is not None:
        return None
    try:
        quantity: Any = ureg.Quantity(value)
        if quantity.dimensionless:
            return None
        unit = f"{quantity.units:~C}"
        ureg.Quantity(1.0, unit).to_base_units()  # the short form must read back
    except Exception:  # pint raises many kinds; the table then shows SI only
        return None
    return unit


def file_units(name_or_path: str | Path, names: tuple[str, ...]) -> dict[str, str]:
    """NAME -> the unit the set's file writes it in (``lbf*s/ft``), for those it gives with
    a unit; the others (dimensionless, or a part the file leaves to its default) are left
    out. The file has loaded already, so it is read without checks."""
    document, _ = read_document(name_or_path)
    found: dict[str, str] = {}
    for name in names:
        table_name, key = name.split(".", 1) if "." in name else ("parameters", name)
        entry = document.get(table_name, {}).get(key) if isinstance(
            document.get(table_name), dict) else None
        if isinstance(entry, dict):
            unit = _unit_written(entry.get("value"))
            if unit is not None:
                found[name] = unit
    return found


def identified_set_toml(result: Identification, start_name: str,
                        payload: Payload | None = None) -> str:
    """The TOML text of the fitted set (loadable by ``load_parameter_set``), named
    ``<start_name>_identified`` so that it does not pass for the set it started from."""
    fitted = dataclasses.replace(result.actuator, name=f"{start_name}_identified")
    description = (f"{start_name} with {', '.join(result.names)} identified by phact "
                   f"identify from {', '.join(result.data)}; each source gives its "
                   "uncertainty.")
    return parameter_set_toml(fitted, payload, description)


def write_identified_set(path: str | Path, result: Identification, start_name: str,
                         payload: Payload | None = None) -> Path:
    """Write the fitted set to ``path`` (TOML), whole or not at all.

    An interrupted write leaves no half file. The set is named ``<start_name>_identified``
    (loadable by ``load_parameter_set``), so that it does not pass for the set it started from.

    Parameters
    ----------
    path : str or Path
        The file to write.
    result : Identification
        The fit, from :func:`identify`.
    start_name : str
        The name of the set it started from.
    payload : Payload, optional
        A ``[payload]`` table to write with it.

    Returns
    -------
    Path
        The path written.
    """
    return write_text_atomic(path, identified_set_toml(result, start_name, payload))

