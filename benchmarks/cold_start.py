"""What a user waits for the first time: a fresh process, empty caches, Fig. 3-14 run once.

A subprocess with an empty ``PHACT_CACHE_DIR`` (phact's generated kernel modules) and an
empty ``NUMBA_CACHE_DIR`` (numba's cache of every compiled function, phact's element kernels
included, which otherwise lives beside phact's sources) imports phact, builds the Fig. 3-14
simulation, runs it once (``Simulation.run``, 2 s) and runs one batch (``run_batch`` of 10
members): the wall time split into those three parts, plus the interpreter's own start.
Then a second process with the same, now filled, caches does the same: the warm start every
later process sees. Run it alone with ``python benchmarks/cold_start.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BATCH_MEMBERS = 10
"""Members of the first batch."""


def worker() -> dict:
    """In the fresh process: time the import, the first run and the first batch, s."""
    start = time.perf_counter()
    from fig3_14 import DURATION, batch_scales, build_simulation

    import phact

    sim = build_simulation()
    members = [build_simulation(s, m) for s, m in batch_scales(BATCH_MEMBERS)]
    imported = time.perf_counter()
    sim.run(DURATION)
    first_run = time.perf_counter()
    phact.run_batch(members, DURATION, recording=phact.Recording(interval=DURATION))
    first_batch = time.perf_counter()
    return {
        "import_and_build_s": imported - start,
        "first_run_s": first_run - imported,
        "first_batch_s": first_batch - first_run,
    }


def _run_worker(env: dict) -> dict:
    start = time.perf_counter()
    completed = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--worker"],
        env=env, capture_output=True, text=True, check=False,
    )
    total = time.perf_counter() - start
    if completed.returncode != 0:
        raise RuntimeError(f"cold-start worker failed:\n{completed.stderr}")
    parts = json.loads(completed.stdout.strip().splitlines()[-1])
    parts["process_total_s"] = total
    parts["interpreter_and_exit_s"] = total - sum(
        parts[k] for k in ("import_and_build_s", "first_run_s", "first_batch_s")
    )
    return parts


def measure_cold_start() -> dict:
    """The cold process (empty caches), then a warm one (the caches it filled)."""
    with tempfile.TemporaryDirectory(prefix="phact-cold-") as folder:
        env = dict(
            os.environ,
            PHACT_CACHE_DIR=str(Path(folder) / "phact"),
            NUMBA_CACHE_DIR=str(Path(folder) / "numba"),
        )
        env.pop("NUMBA_DISABLE_JIT", None)
        cold = _run_worker(env)
        warm = _run_worker(env)
    return {"cold": cold, "warm": warm, "batch_members": BATCH_MEMBERS}


def summary(result: dict) -> str:
    """One line per process."""
    lines = []
    for name in ("cold", "warm"):
        r = result[name]
        lines.append(
            f"{name} start ({'empty' if name == 'cold' else 'filled'} caches): "
            f"{r['process_total_s']:.1f} s in all = import phact and build "
            f"{r['import_and_build_s']:.2f} s + first run {r['first_run_s']:.2f} s + first "
            f"batch ({result['batch_members']} members) {r['first_batch_s']:.2f} s + "
            f"interpreter start and exit {r['interpreter_and_exit_s']:.2f} s"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv == ["--worker"]:
        print(json.dumps(worker()))
        return 0
    print(summary(measure_cold_start()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
