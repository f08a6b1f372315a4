"""Reading parameter TOML files: shipped sets or paths, parsed, and their value tables."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from phact.errors import ParameterError
from phact.files import parse_toml, read_input
from phact.parameters.schema import FieldSpec, parse_field, unknown_field_error
from phact.units import parse_quantity

__all__ = [
    "SET_FIELD",
    "THESIS_SET",
    "available_parameter_sets",
    "is_parameter_file",
    "read_document",
    "table_entries",
]

SET_FIELD = "parameter_set"

THESIS_SET = "thesis1983"
"""The thesis's own parameter set (Tables 3-II to 3-IV made dimensional): the default everywhere
phact needs one, and the set every reproduction runs."""
_ENTRY_KEYS = ("value", "source")


def _sets_dir() -> Any:
    """The shipped ``sets/`` folder as an importlib.resources Traversable."""
    return resources.files("phact.parameters").joinpath("sets")


def _set_kind(entry: Any) -> str:
    """"linear" for a shipped linear-model set (``kind = "linear"``), else "actuator"."""
    try:
        declared = tomllib.loads(entry.read_text(encoding="utf-8")).get("kind")
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, OSError):
        return "actuator"  # unreadable: loading it says why
    return "linear" if declared == "linear" else "actuator"


SET_KINDS = ("actuator", "linear")
"""The kinds of shipped set: actuator sets (``load_parameter_set``) and linear-model sets of
Table 4-I's kind (``load_linear_parameters``)."""


def available_parameter_sets(kind: str | None = None) -> list[str]:
    """Names of the parameter sets shipped with phact (``sets/<name>.toml``), sorted.

    Parameters
    ----------
    kind : str, optional
        "actuator" or "linear" (``SET_KINDS``): only the sets of that kind, so that an error
        lists only the sets the caller could load. None (default): every set.

    Returns
    -------
    list of str
        The sets' names, sorted.

    Raises
    ------
    ParameterError
        For a ``kind`` that is none of ``SET_KINDS``.
    """
    if kind is not None and kind not in SET_KINDS:
        raise ParameterError("kind", kind, f"must be one of {', '.join(SET_KINDS)}")
    return sorted(
        entry.name[: -len(".toml")]
        for entry in _sets_dir().iterdir()
        if entry.is_file() and entry.name.endswith(".toml")
        and (kind is None or _set_kind(entry) == kind)
    )


def is_parameter_file(name_or_path: str | Path) -> bool:
    """True if ``name_or_path`` names a file (a Path, a ``.toml`` suffix or a slash) rather
    than a parameter set shipped with phact."""
    if isinstance(name_or_path, Path):
        return True
    return name_or_path.endswith(".toml") or "/" in name_or_path or "\\" in name_or_path


def read_document(name_or_path: str | Path,
                  kind: str | None = None) -> tuple[dict[str, Any], str]:
    """Read and parse a shipped set or a TOML file; return it and a label naming the file.

    Raises ParameterError (field ``parameter_set``) for a missing or unreadable file, an
    unknown shipped name (listing the shipped sets of ``kind``, or all) or invalid TOML. What
    the document must contain is the caller's.
    """
    if not isinstance(name_or_path, str | Path):
        raise ParameterError(
            SET_FIELD, name_or_path, "must be a parameter set name or a path to a .toml file"
        )
    if is_parameter_file(name_or_path):
        path = Path(name_or_path)
        label = str(path)
        data = read_input(path, SET_FIELD, "parameter file")
    else:
        entry = _sets_dir().joinpath(f"{name_or_path}.toml")
        label = f"{name_or_path} (shipped set {name_or_path}.toml)"
        if not entry.is_file():
            shipped = ", ".join(available_parameter_sets(kind)) or "none"
            raise ParameterError(
                SET_FIELD,
                name_or_path,
                f"is neither a shipped parameter set (available: {shipped}) "
                "nor a path to a .toml file",
            )
        data = entry.read_bytes()
    return parse_toml(data, SET_FIELD, label), label


def entry_uncertainty(name: str, text: object, spec: FieldSpec, value: float, where: str) -> float:
    """The 1-sigma ``uncertainty`` of an entry in SI: a quantity of the field's own dimension
    ("0.002 ft") or a share of its value ("3 %")."""
    example = f'"{spec.example}" or "5 %"'
    if spec.dimension is None or not isinstance(text, str):
        raise ParameterError(f"{name}.uncertainty", text,
                             f"must be a string such as {example} (1 sigma), in {where}")
    share = text.strip()
    if share.endswith("%"):
        try:
            sigma = abs(value) * float(share[:-1]) / 100.0
        except ValueError:
            raise ParameterError(f"{name}.uncertainty", text,
                                 f'must be a percentage such as "5 %", in {where}') from None
    else:
        sigma = parse_quantity(text, spec.dimension, f"{name}.uncertainty")
    if not math.isfinite(sigma) or sigma < 0.0:
        raise ParameterError(f"{name}.uncertainty", text,
                             f"must be a finite, non-negative 1-sigma value, in {where}")
    return sigma


def table_entries(
    table: object, table_name: str, specs: Mapping[str, FieldSpec], label: str,
    uncertainties: dict[str, float] | None = None,
) -> tuple[dict[str, float | bool], dict[str, object], dict[str, str]]:
    """Parse ``{field = {value = ..., source = ...}}`` entries; return SI, raw and sources.

    An entry may carry ``uncertainty = "..."`` (1 sigma, as an identified value does): it is
    put in ``uncertainties`` (SI) when given, and refused otherwise."""
    where = f"[{table_name}] in {label}"
    if not isinstance(table, dict):
        raise ParameterError(table_name, table, f"must be a TOML table [{table_name}] in {label}")
    values: dict[str, float | bool] = {}
    raw: dict[str, object] = {}
    sources: dict[str, str] = {}
    for name, entry in table.items():
        if name not in specs:
            raise unknown_field_error(name, entry, specs, where)
        spec = specs[name]
        allowed = {*_ENTRY_KEYS, "uncertainty"} if uncertainties is not None else set(_ENTRY_KEYS)
        if not isinstance(entry, dict) or not set(_ENTRY_KEYS) <= set(entry) <= allowed:
            also = " (and, if known, uncertainty)" if uncertainties is not None else ""
            raise ParameterError(
                name,
                entry,
                f'must be an inline table {{ value = "{spec.example}", source = "..." }} '
                f"with the keys value and source{also}, in {where}",
            )
        source = entry["source"]
        if not isinstance(source, str) or not source.strip():
            raise ParameterError(name, source, f"source must be a non-empty string, in {where}")
        raw[name] = entry["value"]
        values[name] = parse_field(name, entry["value"], specs)
        sources[name] = source
        if uncertainties is not None and "uncertainty" in entry:
            uncertainties[name] = entry_uncertainty(name, entry["uncertainty"], spec,
                                                    float(values[name]), where)
    return values, raw, sources
