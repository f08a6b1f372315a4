"""Plugins: components written outside phact, loaded from a module, a file or a package.

A plugin is Python code its user chose to run, named in one of three ways:

- a module on the Python path, ``"mypackage.loads"`` (a scenario's ``plugins`` list, or
  ``phact kinds --plugin``);
- a ``.py`` file, ``"components/push.py"`` (relative to the scenario file that names it);
- an installed distribution's entry point in the group ``phact.components`` (its
  ``pyproject.toml``: ``[project.entry-points."phact.components"] push = "mypackage.loads"``),
  loaded by every process the first time the component registry is consulted.

Importing it registers the components it defines (``phact.components`` checks each one's
declarations as it registers). This module imports them, remembers where each came from (so
that ``phact kinds`` can say so) and turns every failure into a
:class:`~phact.errors.PluginError` naming the plugin, the file and line, never a traceback.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import re
import sys
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import entry_points
from pathlib import Path
from types import ModuleType

from phact.errors import PhactError, PluginError

__all__ = [
    "ENTRY_POINT_GROUP",
    "current_origin",
    "is_plugin_file",
    "load_installed",
    "load_plugin",
]

ENTRY_POINT_GROUP = "phact.components"
"""The entry-point group an installed distribution lists its component modules under."""

_MODULE_NAME = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")
_LOADING: list[str] = []
_FILES: dict[Path, ModuleType] = {}
_INSTALLED: list[bool] = [False]


def current_origin() -> str | None:
    """Where the component being registered comes from, while a plugin is being imported
    (``"file /path/push.py"``, ``"module mypackage.loads"``, ``"entry point ..."``)."""
    return _LOADING[-1] if _LOADING else None


@contextmanager
def _loading(origin: str) -> Iterator[None]:
    _LOADING.append(origin)
    try:
        yield
    finally:
        _LOADING.pop()


def is_plugin_file(text: str) -> bool:
    """Whether a plugin entry names a file (a path, ``.py``) rather than a module."""
    return text.endswith(".py") or "/" in text or "\\" in text


def load_plugin(text: str, base_dir: Path | None = None, field: str = "plugins") -> ModuleType:
    """Import the plugin ``text`` (a module name or a path to a ``.py`` file, relative to
    ``base_dir``) once per process, registering its components; PluginError at ``field``
    if it does not exist, is a folder, or fails to import."""
    if not isinstance(text, str) or not text.strip():
        raise PluginError(
            field, text, 'must be a module name ("mypackage.loads") or a path to a .py file '
            '("components/push.py", relative to the scenario file)',
        )
    if is_plugin_file(text):
        return _load_file(text, base_dir, field)
    return _load_module(text, field)


def _load_file(text: str, base_dir: Path | None, field: str) -> ModuleType:
    path = Path(text).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    path = path.resolve()
    relative = "" if Path(text).expanduser().is_absolute() else (
        " (a relative path is taken from the scenario file's folder)" if base_dir is not None
        else " (a relative path is taken from the working directory)")
    if path.is_dir():
        raise PluginError(field, text, f"is a folder ({path}), not a .py file: name the file "
                          "of the components, or the package as a module on the Python path")
    if not path.exists():
        raise PluginError(field, text, f"no such file: {path}{relative}")
    if path.suffix != ".py":
        raise PluginError(field, text, f"{path} is not a Python file ending in .py")
    if path in _FILES:
        return _FILES[path]
    try:
        content = path.read_bytes()
    except OSError as exc:
        raise PluginError(field, text, f"{path} cannot be read ({exc.strerror or exc})") from exc
    # A module name of its own per content, so that two plugins called push.py do not
    # collide, while the same file gives the same name wherever it lies: the compiled system
    # imports the kernels by that name, and is cached under a hash of its source.
    digest = hashlib.sha256(content).hexdigest()[:12]
    name = f"phact_plugin_{re.sub(r'[^0-9A-Za-z_]', '_', path.stem)}_{digest}"
    if name in sys.modules:  # the same file, copied elsewhere: loaded already
        _FILES[path] = sys.modules[name]
        return _FILES[path]
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise PluginError(field, text, f"{path} cannot be imported as a Python module")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        with _loading(f"file {path}"):
            spec.loader.exec_module(module)
    except BaseException as exc:
        del sys.modules[name]
        if not isinstance(exc, Exception):
            raise  # Ctrl-C, SystemExit: not the plugin's error to report
        raise PluginError(field, text, _failure(exc, path)) from exc
    _FILES[path] = module
    return module


def _load_module(text: str, field: str) -> ModuleType:
    if not _MODULE_NAME.match(text):
        raise PluginError(field, text, 'is neither a module name ("mypackage.loads") nor a '
                          'path to a .py file ("components/push.py")')
    try:
        with _loading(f"module {text}"):
            return importlib.import_module(text)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (text == exc.name or text.startswith(f"{exc.name}.")):
            raise PluginError(
                field, text, f"no module {exc.name!r} on the Python path: install its package, "
                "add its folder to PYTHONPATH, or give the path of its .py file",
            ) from exc
        raise PluginError(field, text, _failure(exc, None)) from exc
    except Exception as exc:
        raise PluginError(field, text, _failure(exc, None)) from exc


def _failure(exc: Exception, path: Path | None) -> str:
    """What went wrong importing a plugin, and where (its file and line)."""
    if isinstance(exc, PhactError):  # a component refused as it registered: its own message
        return f"refused: {exc}"
    where = ""
    if isinstance(exc, SyntaxError) and exc.lineno is not None:
        where = f" at line {exc.lineno} of {exc.filename}"
    else:
        machinery = (str(Path(importlib.__file__).parent), "<frozen")
        frames = [f for f in traceback.extract_tb(exc.__traceback__)
                  if not f.filename.startswith(machinery) and f.filename != __file__]
        ours = [f for f in frames if path is None or Path(f.filename).resolve() == path]
        if ours or frames:
            frame = (ours or frames)[-1]
            where = f" at line {frame.lineno} of {frame.filename}"
    return f"fails to import: {type(exc).__name__}: {exc}{where}"


def load_installed() -> None:
    """Import every installed distribution's ``phact.components`` entry point, once per
    process (the first call; later ones return at once); PluginError naming the entry point
    and its distribution if one fails."""
    if _INSTALLED[0]:
        return
    _INSTALLED[0] = True
    for point in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda p: p.name):
        dist = point.dist
        label = f"{dist.name} {dist.version}" if dist is not None else "an unknown distribution"
        try:
            with _loading(f"entry point {point.name!r} of {label}"):
                point.load()
        except Exception as exc:
            raise PluginError(
                f"entry point {point.name!r} ({ENTRY_POINT_GROUP})", point.value,
                f"of the installed distribution {label} {_failure(exc, None)}; fix or "
                "uninstall that distribution",
            ) from exc
