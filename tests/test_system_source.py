"""The generated system calls a compiled copy of each component kernel instead of inlining it.

Inlined at numba's level, a kernel is typed and lowered again at every call site, which made
the one ``rhs`` of every registered kind take about two thirds of a first run's compilation;
the copy keeps the kernel's own options (so its arithmetic is unchanged) but neither
``inline`` nor a cache file of its own (LLVM cannot inline object code loaded from a cache).
"""

from __future__ import annotations

import re

from numba import njit

from phact import system


def test_every_kernel_of_a_fixed_size_block_is_called_as_a_copy_with_its_options() -> None:
    source, kernels = system._system_source()
    copies = re.findall(r"^(_\w+) = njit\((.*)\)\(\1\.py_func\)$", source, re.MULTILINE)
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

    decorator = system._called(kernel)
    assert decorator == "njit(error_model='numpy', fastmath=True)" or (
        decorator == "njit(fastmath=True, error_model='numpy')")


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
