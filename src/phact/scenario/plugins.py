"""A scenario's ``plugins``: the modules and files of components it runs, imported first.

``plugins = ["mypackage.loads", "components/push.py"]`` at the top of a scenario file names
Python code its author chose to run: each entry a module on the Python path or a ``.py`` file
(relative to the scenario file's folder), imported before any table is read so that its kinds
are known to ``[load]``, ``[control]``, the signals and the parameter set's parts
(``phact.plugins``). Nothing else in a scenario is ever run as code.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from phact.errors import PluginError, ScenarioError
from phact.plugins import load_plugin

from .values import type_name

__all__ = ["PLUGINS_KEY", "load_plugins"]

PLUGINS_KEY = "plugins"
"""The top-level key listing a scenario's plugins."""

_FORM = ('a list of module names and paths of .py files, e.g. plugins = ["mypackage.loads", '
         '"components/push.py"] (paths relative to the scenario file)')


def load_plugins(data: Mapping[str, Any], base_dir: Path | None) -> None:
    """Import every plugin ``data`` names under ``plugins`` (none if the key is absent);
    ScenarioError at ``plugins`` for a value that is not a list of strings, a path that does
    not exist or is a folder, or a plugin that fails to import."""
    if PLUGINS_KEY not in data:
        return
    entries = data[PLUGINS_KEY]
    if not isinstance(entries, list):
        raise ScenarioError(PLUGINS_KEY, entries, f"is {type_name(entries)}; give {_FORM}")
    for entry in entries:  # every entry's form first: nothing is imported from a bad list
        if not isinstance(entry, str):
            raise ScenarioError(PLUGINS_KEY, entries,
                                f"holds {type_name(entry)}, {entry!r}; give {_FORM}")
    for entry in entries:
        try:
            load_plugin(entry, base_dir, PLUGINS_KEY)
        except PluginError as exc:
            raise ScenarioError(exc.field, exc.value, exc.allowed) from exc
