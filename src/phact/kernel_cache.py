"""Generated kernel modules on disk, named by what they compile, so that numba caches them.

numba caches a compiled function on disk only if everything it captures is a module global
that pickles by reference, and it checks only the function's own file for staleness, not the
files of the functions it calls. So the one compiled system (``phact.system``) and its
integrators (``phact.engine.rk4``) are written out as real modules whose names carry a hash
of their own source, of the source files of every compiled function they reach (found by
walking the calls), and of numba's, numpy's and Python's versions: a changed kernel gives a new name
and is compiled afresh, while an edit to anything no kernel uses (the report, the CLI, the
analyses) changes nothing here. The first process compiles (seconds); later ones load.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import types
from collections.abc import Iterable
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numba
import numpy as np
from numba.core.registry import CPUDispatcher

__all__ = [
    "CACHE_ENV",
    "cache_dir",
    "generate_module",
    "import_line",
    "kernel_files",
    "plain_python",
]

CACHE_ENV = "PHACT_CACHE_DIR"
"""Environment variable naming the folder for generated kernel modules and numba's cache."""

_STAMP = 1_000_000_000
"""Modification time given to every generated file (s since the epoch). numba stamps its cache
with the source file's time and size; content named by its own hash and a fixed time make any
rewrite by a concurrent process harmless."""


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
            probe = folder / f".writable.{os.getpid()}"
            probe.write_text("")
            probe.unlink()
            return folder
        except OSError:
            continue
    return Path(tempfile.mkdtemp(prefix="phact-kernels-"))


def plain_python(kernel: Any) -> Any:
    """A compiled kernel's own Python function (numba's ``py_func``), to evaluate a closed form
    from Python without compiling it; the function itself when numba's JIT is disabled."""
    return getattr(kernel, "py_func", kernel)


def import_line(function: object, alias: str) -> str:
    """``from module import name as alias`` for a module-level (compiled) function."""
    original = getattr(function, "py_func", function)
    return f"from {original.__module__} import {original.__name__} as {alias}"


def _names(code: types.CodeType) -> set[str]:
    names = set(code.co_names)
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            names |= _names(constant)
    return names


def kernel_files(roots: Iterable[object]) -> list[Path]:
    """Source files of every compiled function reachable from ``roots``, sorted.

    From each compiled function it follows the globals its code names: other compiled
    functions, and compiled functions reached as attributes of a module it names
    (``model.piston_force``). Plain Python, numpy and the standard library are not followed.
    """
    files: set[Path] = set()
    seen: set[int] = set()
    pending = [root for root in roots if isinstance(root, CPUDispatcher)]
    while pending:
        item = pending.pop()
        if id(item) in seen:
            continue
        seen.add(id(item))
        function = item.py_func
        files.add(Path(function.__code__.co_filename).resolve())
        names = _names(function.__code__)
        for name in names:
            value = function.__globals__.get(name)
            if isinstance(value, CPUDispatcher):
                pending.append(value)
            elif isinstance(value, ModuleType):
                pending.extend(
                    attribute for attribute in (getattr(value, n, None) for n in names)
                    if isinstance(attribute, CPUDispatcher)
                )
    return sorted(files)


def _fingerprint(source: str, dependencies: Iterable[Path]) -> str:
    digest = hashlib.sha256()
    digest.update(f"{numba.__version__} {np.__version__} {sys.version}\n".encode())
    digest.update(source.encode())
    for path in sorted(set(dependencies)):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:20]


def generate_module(kind: str, source: str, dependencies: Iterable[Path]) -> ModuleType:
    """Import the generated module of ``source``, compiled code depending on the files
    ``dependencies`` (see :func:`kernel_files`); written to :func:`cache_dir` if new."""
    module_name = f"phact_kernels_{kind}_{_fingerprint(source, dependencies)}"
    if module_name in sys.modules:
        return sys.modules[module_name]
    path = cache_dir() / f"{module_name}.py"
    if not path.exists() or path.read_text() != source:
        staging = path.with_suffix(f".{os.getpid()}.tmp")
        staging.write_text(source)
        os.utime(staging, (_STAMP, _STAMP))
        staging.replace(path)  # atomic: concurrent processes never read half a file
    spec = importlib.util.spec_from_file_location(module_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    spec.loader.exec_module(module)
    return module
