"""Composed kernels written out as real modules, so that numba caches them across processes.

numba caches a compiled function on disk only if everything it captures is a module global
that pickles by reference; closures over other closures miss the cache every time. So each
composition (a load, a controller and a signal type, or an integrator for a system) is a
*template* module of ordinary compiled functions whose globals are placeholders, followed by
a bindings block that names this composition's components. The file's name carries a hash of
phact's own sources, numba's version and the bindings, so a changed model never reuses a
stale cache. The first run of a composition compiles (seconds); later processes load it.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from functools import cache
from pathlib import Path
from types import ModuleType

import numba

_PACKAGE_DIR = Path(__file__).resolve().parent
CACHE_ENV = "PHACT_CACHE_DIR"
"""Environment variable naming the folder for generated kernel modules and numba's cache."""


@cache
def source_fingerprint() -> str:
    """Hash of every phact source file and of numba's and Python's versions."""
    digest = hashlib.sha256()
    digest.update(f"{numba.__version__} {sys.version}".encode())
    for path in sorted(_PACKAGE_DIR.rglob("*.py")):
        digest.update(path.relative_to(_PACKAGE_DIR).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


@cache
def cache_dir() -> Path:
    """Where generated modules live: $PHACT_CACHE_DIR, else ~/.cache/phact/kernels, else a
    temporary folder (then nothing is reused across processes, but everything works)."""
    candidates = []
    if os.environ.get(CACHE_ENV):
        candidates.append(Path(os.environ[CACHE_ENV]))
    candidates.append(Path.home() / ".cache" / "phact" / "kernels")
    for folder in candidates:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            probe = folder / ".writable"
            probe.write_text("")
            return folder
        except OSError:
            continue
    return Path(tempfile.mkdtemp(prefix="phact-kernels-"))


def import_line(function: object, alias: str) -> str:
    """``from module import name as alias`` for a module-level (compiled) function."""
    original = getattr(function, "py_func", function)
    return f"from {original.__module__} import {original.__name__} as {alias}"


def generate_module(kind: str, template: ModuleType, bindings: dict[str, object]) -> ModuleType:
    """Import the generated module: ``template``'s source followed by ``bindings``.

    A binding's value is a compiled function (imported by reference), a module name given as
    ``("module", name, attribute)`` for a function of another generated module, or a Python
    literal (int, float, bool).
    """
    lines = ["", "# ---- bindings of this composition (generated) ----"]
    for name, value in bindings.items():
        if isinstance(value, tuple) and value[:1] == ("module",):
            _, module_name, attribute = value
            lines.append(f"from {module_name} import {attribute} as {name}")
        elif isinstance(value, bool | int | float):
            lines.append(f"{name} = {value!r}")
        else:
            lines.append(import_line(value, name))
    source = Path(template.__file__).read_text() + "\n".join(lines) + "\n"
    key = hashlib.sha256((source_fingerprint() + source).encode()).hexdigest()[:20]
    module_name = f"phact_kernels_{kind}_{key}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    path = cache_dir() / f"{module_name}.py"
    if not path.exists() or path.read_text() != source:
        staging = path.with_suffix(f".{os.getpid()}.tmp")
        staging.write_text(source)
        staging.replace(path)  # atomic: concurrent processes never read half a file
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    return module
