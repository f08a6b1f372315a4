"""Where ``phact reproduce``'s time goes: the whole command from empty caches and warm, and
each reproduction on its own.

    python benchmarks/reproduce_profile.py               # all three (several minutes)
    python benchmarks/reproduce_profile.py --entries     # only the per-reproduction profile

1. ``phact reproduce`` in a fresh process with an empty ``PHACT_CACHE_DIR`` and an empty
   ``NUMBA_CACHE_DIR`` (a new user's first report), then again with the caches it filled (a
   warm rerun): wall time of each, and whether the two ``metrics.json`` agree.
2. Each registered reproduction (``phact.reproduce.REGISTRY``) built and drawn in turn in one
   process, the kernels compiled first (excluded): wall and CPU time of each, the longest
   first. On one core, so the sum is the work that the command spreads over the cores.

The compile itself is profiled by ``compile_time.py``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COMMAND = [sys.executable, "-c", "from phact.cli import app; app()", "reproduce"]
TARGET_FIRST_S = 90.0
TARGET_WARM_S = 45.0


def whole_command() -> dict:
    """Wall time of ``phact reproduce`` from empty caches, then warm."""
    with tempfile.TemporaryDirectory(prefix="phact-reproduce-") as scratch:
        env = {**os.environ, "PHACT_CACHE_DIR": os.path.join(scratch, "phact"),
               "NUMBA_CACHE_DIR": os.path.join(scratch, "numba")}
        result = {}
        metrics = {}
        for name in ("first", "warm"):
            out = Path(scratch) / name
            start = time.perf_counter()
            done = subprocess.run([*COMMAND, "--out", str(out)], env=env,
                                  capture_output=True, text=True, check=False)
            result[f"{name}_s"] = time.perf_counter() - start
            if done.returncode != 0:
                raise SystemExit(f"phact reproduce failed:\n{done.stderr[-4000:]}")
            metrics[name] = json.loads((out / "metrics.json").read_text())
        result["metrics_equal"] = metrics["first"] == metrics["warm"]
        return result


def per_entry() -> list[dict]:
    """Wall and CPU time of each reproduction, in one process, the kernels loaded first."""
    import numba

    from phact.reproduce import REGISTRY, run_entry
    from phact.simulation import load_kernels

    load_kernels(summaries=False)
    numba.set_num_threads(1)  # as the command's workers run them
    rows = []
    with tempfile.TemporaryDirectory(prefix="phact-entries-") as out:
        for entry in REGISTRY:
            wall, cpu = time.perf_counter(), time.process_time()
            run_entry(entry, out)
            rows.append({"key": entry.key, "wall_s": time.perf_counter() - wall,
                         "cpu_s": time.process_time() - cpu, "estimated_cost_s": entry.cost})
            print(f"  {entry.key}: {rows[-1]['wall_s']:.1f} s", file=sys.stderr, flush=True)
    return sorted(rows, key=lambda row: -row["wall_s"])


def summary(whole: dict | None, entries: list[dict] | None) -> str:
    lines = []
    if whole is not None:
        lines.append(f"phact reproduce: first (empty caches) {whole['first_s']:.0f} s (target "
                     f"<= {TARGET_FIRST_S:g}), warm {whole['warm_s']:.0f} s (target <= "
                     f"{TARGET_WARM_S:g}); metrics.json equal: {whole['metrics_equal']}")
    if entries is not None:
        total = sum(row["wall_s"] for row in entries)
        lines.append(f"each reproduction on one core, {total:.0f} s in all (wall, CPU):")
        lines += [f"  {row['key']:<26}{row['wall_s']:7.1f} s {row['cpu_s']:7.1f} s"
                  for row in entries]
    return "\n".join(lines)


def main() -> int:
    from timing import load_average

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--entries", action="store_true",
                        help="only the per-reproduction profile")
    args = parser.parse_args()
    print(f"load average {load_average()}")
    whole = None if args.entries else whole_command()
    print(summary(whole, per_entry()))
    print(f"load average {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
