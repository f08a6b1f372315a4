"""Reading parameter TOML files: shipped sets or paths, parsed, and their value tables."""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from phact.errors import ParameterError
from phact.parameters.schema import FieldSpec, parse_field, unknown_field_error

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


def available_parameter_sets() -> list[str]:
    """Names of the parameter sets shipped with phact (``sets/<name>.toml``), sorted."""
    return sorted(
        entry.name[: -len(".toml")]
        for entry in _sets_dir().iterdir()
        if entry.is_file() and entry.name.endswith(".toml")
    )


def is_parameter_file(name_or_path: str | Path) -> bool:
    """True if ``name_or_path`` names a file (a Path, a ``.toml`` suffix or a slash) rather
    than a parameter set shipped with phact."""
    if isinstance(name_or_path, Path):
        return True
    return name_or_path.endswith(".toml") or "/" in name_or_path or "\\" in name_or_path


def read_document(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    """Read and parse a shipped set or a TOML file; return it and a label naming the file.

    Raises ParameterError (field ``parameter_set``) for a missing or unreadable file, an
    unknown shipped name or invalid TOML. What the document must contain is the caller's.
    """
    if not isinstance(name_or_path, str | Path):
        raise ParameterError(
            SET_FIELD, name_or_path, "must be a parameter set name or a path to a .toml file"
        )
    if is_parameter_file(name_or_path):
        path = Path(name_or_path)
        label = str(path)
        try:
            data = path.read_bytes()
        except FileNotFoundError as exc:
            raise ParameterError(SET_FIELD, label, "no such parameter file") from exc
        except OSError as exc:
            raise ParameterError(SET_FIELD, label, f"cannot be read ({exc})") from exc
    else:
        entry = _sets_dir().joinpath(f"{name_or_path}.toml")
        label = f"{name_or_path} (shipped set {name_or_path}.toml)"
        if not entry.is_file():
            shipped = ", ".join(available_parameter_sets()) or "none"
            raise ParameterError(
                SET_FIELD,
                name_or_path,
                f"is neither a shipped parameter set (available: {shipped}) "
                "nor a path to a .toml file",
            )
        data = entry.read_bytes()
    try:
        document = tomllib.loads(data.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(SET_FIELD, label, f"is not a valid TOML file ({exc})") from exc
    return document, label


def table_entries(
    table: object, table_name: str, specs: Mapping[str, FieldSpec], label: str
) -> tuple[dict[str, float | bool], dict[str, object], dict[str, str]]:
    """Parse ``{field = {value = ..., source = ...}}`` entries; return SI, raw and sources."""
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
        if not isinstance(entry, dict) or set(entry) != set(_ENTRY_KEYS):
            raise ParameterError(
                name,
                entry,
                f'must be an inline table {{ value = "{spec.example}", source = "..." }} '
                f"with exactly the keys value and source, in {where}",
            )
        source = entry["source"]
        if not isinstance(source, str) or not source.strip():
            raise ParameterError(name, source, f"source must be a non-empty string, in {where}")
        raw[name] = entry["value"]
        values[name] = parse_field(name, entry["value"], specs)
        sources[name] = source
    return values, raw, sources
