"""The generated system calls a compiled copy of each component kernel instead of inlining it.

Inlined at numba's level, a kernel is typed and lowered again at every call site, which made
the one ``rhs`` of every registered kind take about two thirds of a first run's compilation;
the copy keeps the kernel's own options (so its arithmetic is unchanged) but not ``inline``,
and is cached apart (``kernel_cache.kernel_copy``: numba keeps a cached function's bitcode,
which LLVM inlines) under a fingerprint of the files it reaches, so that a system compiled
anew for a new kind loads the kernels that did not change.
"""

from __future__ import annotations

import re

import pytest
from numba import njit

from phact import system


def test_every_kernel_of_a_fixed_size_block_is_called_as_a_copy_with_its_options() -> None:
    source, kernels = system._system_source()
    copies = re.findall(r"^(_\w+) = kernel_copy\(\1(.*)\)$", source, re.MULTILINE)
    aliases = re.findall(r"^from \S+ import \w+ as (_\w+)$", source, re.MULTILINE)
    # Kernels that take the arrays themselves (a line's, a tabulated signal's) are called with
    # ``p, at`` and no tuple: those keep numba's inlining, every other is a copy.
    array_taking = set(re.findall(r"\b(_[a-z]+_\w+_\d+)\([^()]*\bp, at(?:, dy)?\)", source))
    assert array_taking  # the lumped line's four kernels and the tabulated signal's two
    assert sorted(name for name, _ in copies) == sorted(set(aliases) - array_taking)
    assert len(kernels) == len(aliases)
    for _, options in copies:
        assert "inline" not in options and "cache" not in options
        assert "error_model='numpy'" in options  # the kernels' own option, kept


def test_the_copy_keeps_options_such_as_fastmath() -> None:
    @njit(fastmath=True, error_model="numpy", inline="always")
    def kernel(x):
        return x + 1.0

    line = system._called(kernel, "_k")
    assert line in ("_k = kernel_copy(_k, error_model='numpy', fastmath=True)",
                    "_k = kernel_copy(_k, fastmath=True, error_model='numpy')")


def test_a_copy_is_cached_apart_under_a_fingerprint_of_what_it_reaches(tmp_path, monkeypatch):
    """numba checks only a function's own file: the copy's cache is stamped with every file
    it reaches, so an edit to a callee in another file compiles the copy again."""
    import importlib.util
    import sys

    from phact import kernel_cache

    (tmp_path / "callee_module.py").write_text(
        "from numba import njit\n@njit\ndef callee(x):\n    return 2.0 * x\n")
    (tmp_path / "kernel_module.py").write_text(
        "from numba import njit\nfrom callee_module import callee\n"
        "@njit(error_model='numpy')\ndef kernel(x):\n    return callee(x) + 1.0\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    # The edit below keeps the callee's size within the same second: a bytecode file written
    # by the first import would be taken for the edited source, so none is written.
    monkeypatch.setattr(sys, "dont_write_bytecode", True)
    monkeypatch.setattr(kernel_cache, "cache_dir", lambda: tmp_path / "cache")

    def copy_of_kernel():
        for name in ("callee_module", "kernel_module"):
            sys.modules.pop(name, None)
        spec = importlib.util.find_spec("kernel_module")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return kernel_cache.kernel_copy(module.kernel, error_model="numpy")

    first = copy_of_kernel()
    assert first(1.0) == 3.0
    assert first._cache._cache_path == str(tmp_path / "cache" / "copies")
    stamp = first._cache._cache_file._source_stamp
    assert copy_of_kernel()._cache._cache_file._source_stamp == stamp  # nothing changed
    (tmp_path / "callee_module.py").write_text(
        "from numba import njit\n@njit\ndef callee(x):\n    return 3.0 * x\n")
    edited = copy_of_kernel()
    assert edited._cache._cache_file._source_stamp != stamp
    assert edited(1.0) == 4.0  # compiled again, not the stale copy loaded


@pytest.mark.slow
def test_the_generated_system_is_the_same_in_every_process() -> None:
    """The compiled system is cached by a fingerprint of its source: a source that depended
    on string hashing (set order, different in every process) would compile afresh in each.
    Two slots once shared an order and swapped places between processes."""
    import hashlib
    import os
    import subprocess
    import sys

    code = ("import hashlib; from phact import system; "
            "print(hashlib.sha256(system._system_source()[0].encode()).hexdigest())")
    digests = {
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                       env={**os.environ, "PYTHONHASHSEED": seed}).stdout.strip()
        for seed in ("1", "2", "3", "4")
    }
    here = hashlib.sha256(system._system_source()[0].encode()).hexdigest()
    assert digests == {here}


def test_every_slot_has_its_own_place_in_the_system() -> None:
    from phact.components import slots

    orders = [slot.order for slot in slots()]
    assert len(orders) == len(set(orders)), orders
