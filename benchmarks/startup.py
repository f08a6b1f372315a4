"""How long the commands that print at once take to answer: ``phact --help`` and
``phact parameters NAME``, warm.

    python benchmarks/startup.py               # best of 3 each, after one untimed call

Each command runs in a fresh process (``phact.cli:app``, what the ``phact`` script runs),
with the kernel cache as it is: warm, as a user sees every call after the first. Reported: the
best wall time of the repeats, the best CPU time (the process's own: what the wall time
comes to on an idle machine, the disk's reads aside), and which of the heavy libraries (numba,
SciPy, pandas, matplotlib, Dask, python-control, pint, the compiled system) the process
imported: they are what costs a command its start.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time

COMMANDS = {
    "phact --help": ["--help"],
    "phact parameters thesis1983": ["parameters", "thesis1983"],
}
REPEATS = 3
TARGET_S = 1.5
"""Each command, warm, s."""
HEAVY = ("numba", "scipy", "pandas", "matplotlib", "dask", "phact.system", "control", "pint")

_RUN = (
    "import sys, json, atexit\n"
    "def _report():\n"
    f"    heavy = {HEAVY!r}\n"
    "    print(json.dumps(sorted(h for h in heavy if h in sys.modules)), file=sys.stderr)\n"
    "atexit.register(_report)\n"
    "sys.argv = ['phact', *sys.argv[1:]]\n"
    "from phact.cli import app\n"
    "app()\n"
)


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _once(arguments: list[str]) -> tuple[float, float, list[str]]:
    start, cpu = time.perf_counter(), _children_cpu()
    done = subprocess.run([sys.executable, "-c", _RUN, *arguments], capture_output=True,
                          text=True, check=False)
    wall, cpu = time.perf_counter() - start, _children_cpu() - cpu
    if done.returncode != 0:
        raise SystemExit(f"phact {' '.join(arguments)} failed:\n{done.stderr}")
    return wall, cpu, json.loads(done.stderr.strip().splitlines()[-1])


def measure(repeats: int = REPEATS) -> dict:
    """Best wall and CPU time of each command (its process's user and system time, which on
    a busy machine is close to what the wall time would be on an idle one), and what it
    imported."""
    results = {}
    for label, arguments in COMMANDS.items():
        _once(arguments)  # warm the disk cache and the kernel cache
        walls, cpus, imported = [], [], []
        for _ in range(repeats):
            wall, cpu, imported = _once(arguments)
            walls.append(wall)
            cpus.append(cpu)
        results[label] = {"best_s": min(walls), "walls_s": walls, "best_cpu_s": min(cpus),
                          "imported": imported}
    return results


def summary(result: dict) -> str:
    return "; ".join(
        f"{label} {r['best_s']:.2f} s, CPU {r['best_cpu_s']:.2f} s (imports "
        f"{', '.join(r['imported']) or 'none of them'})"
        for label, r in result.items()
    )


def main() -> int:
    from timing import load_average

    print(f"load average {load_average()}")
    print(summary(measure()))
    print(f"load average {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
