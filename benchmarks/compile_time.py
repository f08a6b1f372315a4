"""Where a first run's compilation goes: every numba compile of ``load_kernels``, timed.

    python benchmarks/compile_time.py            # in a fresh process with empty caches

A child process with an empty ``PHACT_CACHE_DIR`` and an empty ``NUMBA_CACHE_DIR`` (so that
nothing is loaded from an earlier run, as for a new user on a fresh clone) imports phact and
runs ``phact.simulation.load_kernels()``, what ``phact reproduce`` compiles before any
experiment: the one system (``rhs``, ``post_step``, ``guards`` ...) and its RK4 integrators.
numba's compile events give each function's wall and CPU time; a compile that happens inside
another's (``rhs`` inside ``steps``, which calls it) is indented under it. CPU time is the one
to compare on a loaded machine: it counts only the time the process ran.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

CHILD = r"""
import sys, time
from numba.core import event

class Timer(event.Listener):
    def __init__(self):
        self.started = []

    def on_start(self, ev):
        self.started.append((time.perf_counter(), time.process_time()))

    def on_end(self, ev):
        wall, cpu = self.started.pop()
        function = getattr((ev.data or {}).get("dispatcher"), "py_func", None)
        name = f"{getattr(function, '__module__', '')}.{getattr(function, '__qualname__', '?')}"
        if name.startswith("numba."):
            return  # numba's own overloads (np.empty, min ...): counted in their callers
        print(f"{'  ' * len(self.started)}{time.process_time() - cpu:7.2f} s cpu "
              f"{time.perf_counter() - wall:7.2f} s wall  {name}", flush=True)

event.register("numba:compile", Timer())
wall, cpu = time.perf_counter(), time.process_time()
from phact.simulation import load_kernels
print(f"import phact: {time.process_time() - cpu:.2f} s cpu", flush=True)
wall, cpu = time.perf_counter(), time.process_time()
load_kernels(summaries="--no-summaries" not in sys.argv)
print(f"load_kernels: {time.process_time() - cpu:.2f} s cpu, "
      f"{time.perf_counter() - wall:.2f} s wall", flush=True)
"""


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="phact-compile-") as scratch:
        env = {
            **os.environ,
            "PHACT_CACHE_DIR": os.path.join(scratch, "phact"),
            "NUMBA_CACHE_DIR": os.path.join(scratch, "numba"),
        }
        return subprocess.run([sys.executable, "-c", CHILD, *sys.argv[1:]], env=env).returncode


if __name__ == "__main__":
    sys.exit(main())
