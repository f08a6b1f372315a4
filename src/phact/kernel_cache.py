"""Generated kernel modules on disk, named by what they compile, so that numba caches them.

numba caches a compiled function on disk only if everything it captures is a module global
that pickles by reference, and it checks only the function's own file for staleness, not the
files of the functions it calls. So the one compiled system (``phact.system``) and its
integrators (``phact.engine.rk4``) are written out as real modules whose names carry a hash
of their own source, of the source files of every compiled function they reach (found by
walking the calls), and of numba's, numpy's and Python's versions: a changed kernel gives a new name
and is compiled afresh, while an edit to anything no kernel uses (the report, the CLI, the
analyses) changes nothing here. The first process compiles (seconds); later ones load.

The cache is shared by every process on the machine, so it must survive faults: a cache
folder that cannot be written (then a temporary one, compiled afresh), a truncated or
unreadable numba cache file (then that function is compiled again and its file rewritten),
a file numba cannot save (then the compiled code lives in memory only). Each is said once per
process, as a :class:`KernelCacheWarning`, never an error; a file of another numba or phact
version is never loaded, since both are in the module's name (and numba's own index checks
its version).

The cache trusts nothing it did not check: a generated module runs from the source phact
just generated and compared with the file (compiled in memory, never from a ``__pycache__``
file beside it, which no check covers), and numba's index and data files, which are pickles
no check can read safely, are used only from a folder no other user can write
(:func:`private_problem`): a shared or world-writable folder is refused, said once, and a
private temporary one is used instead.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import os
import stat
import sys
import tempfile
import types
import warnings
from collections.abc import Iterable
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numba
import numpy as np
from numba.core.registry import CPUDispatcher

from phact.errors import PhactWarning

__all__ = [
    "CACHE_ENV",
    "KernelCacheWarning",
    "cache_dir",
    "generate_module",
    "import_line",
    "kernel_copy",
    "kernel_files",
    "module_name",
    "on_compile",
    "plain_python",
    "private_problem",
]

CACHE_ENV = "PHACT_CACHE_DIR"
"""Environment variable naming the folder for generated kernel modules and numba's cache."""

_STAMP = 1_000_000_000
"""Modification time given to every generated file (s since the epoch). numba stamps its cache
with the source file's time and size; content named by its own hash and a fixed time make any
rewrite by a concurrent process harmless."""


class KernelCacheWarning(PhactWarning):
    """The compiled-code cache could not be used as it is; phact compiled instead."""


_TOLD: set[str] = set()


def _tell_once(kind: str, message: str) -> None:
    """Warn ``message`` the first time a fault of ``kind`` happens in this process."""
    if kind not in _TOLD:
        _TOLD.add(kind)
        warnings.warn(message, KernelCacheWarning, stacklevel=3)


def private_problem(folder: Path) -> str | None:
    """Why other users could put files in ``folder`` (it, or numba's ``__pycache__`` in it,
    belongs to another user, or its group or others may write to it), or None if only this
    user can. A symbolic link is judged by the folder it leads to."""
    for place in (folder, folder / "__pycache__"):
        try:
            info = place.stat()
        except OSError:
            continue  # not there (yet): made private below
        owner = getattr(os, "getuid", None)
        if owner is not None and info.st_uid != owner():
            return f"{place} belongs to another user (uid {info.st_uid})"
        if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            return f"other users may write to {place} (chmod go-w {place} makes it private)"
    return None


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        probe = folder / f".writable.{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return True
    except OSError:
        return False


@cache
def cache_dir() -> Path:
    """Where generated modules live: $PHACT_CACHE_DIR, else ~/.cache/phact/kernels, else a
    temporary folder (then nothing is reused across processes, but everything works)."""
    asked = Path(os.environ[CACHE_ENV]) if os.environ.get(CACHE_ENV) else None
    home = Path.home() / ".cache" / "phact" / "kernels"
    for folder in (asked, home):
        if folder is None:
            continue
        shared = private_problem(folder)
        if shared is not None:
            # numba's cache files are pickles: one planted there would run as this user.
            _tell_once("shared", f"the kernel cache folder {folder} is not private ({shared}): "
                       "compiled code there could be planted by another user, so it is not "
                       "used; compiling into a private folder (set PHACT_CACHE_DIR to a folder "
                       "only you can write)")
            continue
        if _writable(folder):
            return folder
        _tell_once("folder", f"the kernel cache folder {folder} cannot be written; "
                   "compiling into another (set PHACT_CACHE_DIR to a writable folder "
                   "to keep compiled code between runs)")
    return Path(tempfile.mkdtemp(prefix="phact-kernels-"))


_COMPILE_LISTENERS: list[Any] = []


def on_compile(listener: Any) -> None:
    """Call ``listener(function_name)`` whenever a cached kernel is not found on disk and is
    about to be compiled (the first run on a machine, or after a kernel's source changed):
    the command line says so, instead of sitting silent for the ~13 s it takes."""
    _COMPILE_LISTENERS.append(listener)


def _told_compiling(function_name: str) -> None:
    for listener in list(_COMPILE_LISTENERS):
        with contextlib.suppress(Exception):  # a message must never stop a run
            listener(function_name)


def _guard_numba_cache() -> None:
    """Make numba's disk cache fail soft: a file it cannot read is compiled again (and then
    rewritten), a file it cannot write leaves the code compiled in memory. numba raises on a
    truncated file (UnpicklingError, EOFError) and on a folder made read-only after its
    check; neither must stop a run."""
    from numba.core.caching import Cache

    if getattr(Cache, "_phact_guarded", False):
        return
    load, save = Cache._load_overload, Cache._save_overload

    def name(cache_of) -> str:
        function = getattr(cache_of, "_py_func", None)
        return getattr(function, "__qualname__", "a compiled function")

    def load_or_recompile(self, sig, target_context):
        try:
            loaded = load(self, sig, target_context)
        except Exception as exc:  # any unreadable file: compiling is always correct
            _tell_once("load", f"a compiled-code cache file of {name(self)} "
                       f"could not be read ({type(exc).__name__}: {exc}); compiling it again "
                       "(and rewriting the file)")
            loaded = None
        if loaded is None:  # numba compiles it next
            _told_compiling(name(self))
        return loaded

    def save_or_keep_in_memory(self, sig, data):
        try:
            try:
                save(self, sig, data)
            except Exception:
                # numba reads the index before it adds to it: a truncated index is dropped
                # (it only lists what the data files hold) and the save tried once more.
                index = getattr(getattr(self, "_cache_file", None), "_index_path", None)
                if index is None:
                    raise
                Path(index).unlink(missing_ok=True)
                save(self, sig, data)
        except Exception as exc:  # the code is compiled already; only reuse is lost
            _tell_once("save", f"compiled code of {name(self)} could not be "
                       f"cached on disk ({type(exc).__name__}: {exc}); it is kept in memory "
                       "for this process")

    Cache._load_overload = load_or_recompile
    Cache._save_overload = save_or_keep_in_memory
    Cache._phact_guarded = True


_guard_numba_cache()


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


def module_name(kind: str, source: str, dependencies: Iterable[Path]) -> str:
    """The name :func:`generate_module` gives the module of ``source`` (nothing written)."""
    return f"phact_kernels_{kind}_{_fingerprint(source, dependencies)}"


def generate_module(kind: str, source: str, dependencies: Iterable[Path]) -> ModuleType:
    """Import the generated module of ``source``, compiled code depending on the files
    ``dependencies`` (see :func:`kernel_files`); written to :func:`cache_dir` if new."""
    name = module_name(kind, source, dependencies)
    if name in sys.modules:
        return sys.modules[name]
    try:
        path = _written(cache_dir() / f"{name}.py", source)
    except OSError as exc:  # the folder became unwritable or unreadable since cache_dir()
        _tell_once("module", f"the generated kernel module {name} could not be "
                   f"written to {cache_dir()} ({exc}); compiling in a temporary folder")
        path = _written(Path(tempfile.mkdtemp(prefix="phact-kernels-")) / f"{name}.py", source)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    # What runs is the source checked above, compiled here: never a __pycache__ file beside
    # it (the file's fixed time would let a planted one pass Python's own staleness check).
    exec(compile(source, str(path), "exec", dont_inherit=True), module.__dict__)
    return module


_COPIES: dict[Any, tuple[str, str]] = {}
"""Each kernel copy's Python function: (its cache file's disambiguator, its fingerprint)."""


def kernel_copy(kernel: Any, **options: Any) -> Any:
    """A copy of the compiled ``kernel`` compiled with ``options`` (its own, less inlining),
    for a generated module to call, cached on disk apart from its callers.

    A generated module (the one system) calls each component's kernel as a function of its
    own, which LLVM inlines into the caller (numba caches a function's bitcode beside its
    object code for that). Cached apart, the kernels of an unchanged component are loaded,
    not compiled again, when the system is compiled anew because a kind was added or changed:
    a plugin's first run compiles its own kernels and the system's dispatchers, not every
    component's. numba checks only a function's own file for staleness, so the copy is
    cached in :func:`cache_dir` under a fingerprint of every file it reaches
    (:func:`kernel_files`) and of the versions, as the generated modules are.
    """
    function = getattr(kernel, "py_func", kernel)
    where = f"{function.__module__}.{function.__qualname__} {sorted(options.items())!r}"
    _COPIES[function] = (
        hashlib.sha256(f"{where} {function.__code__.co_filename}".encode()).hexdigest()[:12],
        _fingerprint(where, kernel_files([kernel])),
    )
    return numba.njit(cache=True, **options)(function)


def _copy_locator() -> type:
    """numba's cache locator for the kernel copies (:func:`kernel_copy`), first in its list:
    other functions go on to numba's own locators."""
    from numba.core import caching

    class KernelCopyLocator(caching._CacheLocator):
        def __init__(self, py_func: Any) -> None:
            self._disambiguator, self._stamp = _COPIES[py_func]

        def get_cache_path(self) -> str:
            return str(cache_dir() / "copies")

        def get_source_stamp(self) -> str:
            return self._stamp

        def get_disambiguator(self) -> str:
            return self._disambiguator

        @classmethod
        def from_function(cls, py_func: Any, py_file: str) -> Any:
            return cls(py_func) if py_func in _COPIES else None

    return KernelCopyLocator


def _locate_copies() -> None:
    from numba.core import caching

    implementation = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    if not any(c.__name__ == "KernelCopyLocator" for c in implementation._locator_classes):
        implementation._locator_classes.insert(0, _copy_locator())


_locate_copies()


def _written(path: Path, source: str) -> Path:
    """``path`` holding exactly ``source`` (a truncated or stale file is rewritten)."""
    try:
        current = path.read_text() if path.exists() else None
    except (OSError, UnicodeDecodeError):
        current = None
    if current != source:
        staging = path.with_suffix(f".{os.getpid()}.tmp")
        staging.write_text(source)
        os.utime(staging, (_STAMP, _STAMP))
        staging.replace(path)  # atomic: concurrent processes never read half a file
    return path
