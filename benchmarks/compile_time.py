"""Where a first run's compilation goes: every numba compile of ``load_kernels``, timed.

    python benchmarks/compile_time.py            # in a fresh process with empty caches
    python benchmarks/compile_time.py --no-summaries --no-specialized   # as phact reproduce
    python benchmarks/compile_time.py --fig3-14  # what a new user's first run of Fig. 3-14 compiles

A child process with an empty ``PHACT_CACHE_DIR`` and an empty ``NUMBA_CACHE_DIR`` (so that
nothing is loaded from an earlier run, as for a new user on a fresh clone) imports phact and
runs ``phact.simulation.load_kernels()``, what ``phact reproduce`` compiles before any
experiment: the one system (``rhs``, ``post_step``, ``guards`` ...) and its RK4 integrators,
and the system specialized to the thesis's composition and its integrators (``--no-specialized``
leaves it out); ``--fig3-14`` instead compiles what one run of Fig. 3-14 does (the specialized
system alone).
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
if "--fig3-14" in sys.argv:
    sys.path.insert(0, "benchmarks")
    from fig3_14 import build_simulation
    build_simulation().run(0.01)
    what = "Fig. 3-14's first run"
else:
    load_kernels(summaries="--no-summaries" not in sys.argv,
                 specialized="--no-specialized" not in sys.argv)
    what = "load_kernels"
print(f"{what}: {time.process_time() - cpu:.2f} s cpu, "
      f"{time.perf_counter() - wall:.2f} s wall", flush=True)
"""


def _child(arguments: list[str], capture: bool) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="phact-compile-") as scratch:
        env = {
            **os.environ,
            "PHACT_CACHE_DIR": os.path.join(scratch, "phact"),
            "NUMBA_CACHE_DIR": os.path.join(scratch, "numba"),
        }
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        return subprocess.run([sys.executable, "-c", CHILD, *arguments], env=env, cwd=root,
                              capture_output=capture, text=True, check=False)


CASES = {
    "fig3_14_first_run": ["--fig3-14"],
    "reproduce_one_system": ["--no-summaries", "--no-specialized"],
    "both_systems": ["--no-summaries"],
}
"""What the benchmark compiles, each from empty caches: a new user's first run of Fig. 3-14
(the specialized system alone), what ``phact reproduce`` compiles before its first experiment
(the one system: its reproductions run unspecialized), and both systems (``load_kernels``
without summaries, what a Dask worker warms up with)."""


def measure() -> dict:
    """CPU and wall seconds of each of :data:`CASES`, in fresh processes."""
    result = {}
    for name, arguments in CASES.items():
        done = _child(arguments, capture=True)
        if done.returncode != 0:
            raise SystemExit(f"compile_time {' '.join(arguments)} failed:\n{done.stderr}")
        last = done.stdout.strip().splitlines()[-1]  # "<what>: X s cpu, Y s wall"
        cpu, wall = (float(part.split()[0]) for part in last.split(": ", 1)[1].split(", "))
        result[name] = {"cpu_s": cpu, "wall_s": wall}
    return result


def main() -> int:
    return _child(sys.argv[1:], capture=False).returncode


if __name__ == "__main__":
    sys.exit(main())
