"""What a sweep costs here and on Dask workers: the numbers of docs/scale.md.

    python benchmarks/dask_throughput.py                 # all three parts below
    python benchmarks/dask_throughput.py monte-carlo     # or: workers, chunks

- ``monte-carlo``: the 100,000-run Monte Carlo of docs/scale.md from Python (Fig. 3-14's
  closed loop, 3 values varied, 2 s each): building, total, peak resident memory.
- ``workers``: 8192 runs of it in this process and on LocalClusters of 1, 2 and 4 workers,
  best of 3 rounds alternating the configurations; each cluster's results are compared with
  this process's, bit for bit.
- ``chunks``: 4096 runs of 0.05 s in 1, 16 and 256 chunks, here and on 1 and 2 workers: the
  cost of a chunk.

Needs the ``[dask]`` extra. A 2-core machine shared with other jobs gives noisy rounds; the
load average is printed.
"""

from __future__ import annotations

import os
import resource
import sys
import time
from pathlib import Path

import phact
from phact.simulation import cluster_executor, load_kernels

SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "closed_loop_position_step.toml"
VARY = {
    "supply_pressure": "uniform(90 psi, 110 psi)",
    "load.mass": "uniform(0.25 slug, 0.4 slug)",
    "control.kx": "normal(1.7, 0.1)",
}
CONFIGURATIONS = ("here", "local:1", "local:2", "local:4")


def _sweep(n: int, executor=None, chunk: int = 4096, document=None):
    start = time.perf_counter()
    frame = phact.sweep(document or SCENARIO, VARY, n=n, seed=1, executor=executor,
                        chunk=chunk)
    return frame, time.perf_counter() - start


def monte_carlo(n: int = 100_000) -> None:
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    marks: dict[str, float] = {}
    start = time.perf_counter()

    def progress(stage: str, done: int, total: int) -> None:
        marks[stage] = time.perf_counter() - start

    frame = phact.sweep(SCENARIO, VARY, n=n, seed=1, progress=progress)
    total = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"monte carlo, {n:,} runs: building {marks.get('build', float('nan')):.1f} s, total "
          f"{total:.1f} s ({n / total:,.0f} runs/s, {2.0 * n / total:,.0f} simulated s per wall "
          f"s), {frame['steps'][0]} steps a run; peak resident {peak:.0f} MB, of which "
          f"{base:.0f} MB before the sweep; the table "
          f"{frame.memory_usage(deep=True).sum() / 1e6:.0f} MB", flush=True)


def workers(n: int = 8192, rounds: int = 3) -> None:
    best: dict[str, float] = {}
    starts: dict[str, list[float]] = {}
    reference = None
    for _ in range(rounds):
        for configuration in CONFIGURATIONS:
            if configuration == "here":
                frame, wall = _sweep(n, chunk=1024)
            else:
                begin = time.perf_counter()
                with cluster_executor(configuration) as executor:
                    starts.setdefault(configuration, []).append(time.perf_counter() - begin)
                    frame, wall = _sweep(n, executor, chunk=1024)
            if reference is None:
                reference = frame
            elif not frame.equals(reference):
                raise SystemExit(f"{configuration}: results differ from this process's")
            best[configuration] = min(best.get(configuration, float("inf")), wall)
    for configuration in CONFIGURATIONS:
        started = starts.get(configuration)
        cluster = (f", cluster start {min(started):.1f}-{max(started):.1f} s" if started
                   else "")
        print(f"workers, {configuration:8s}: {n / best[configuration]:,.0f} runs/s, "
              f"{2.0 * n / best[configuration]:,.0f} simulated s per wall s{cluster} "
              "(identical results)", flush=True)


def chunks(n: int = 4096, repeats: int = 4) -> None:
    import tomllib

    document = {**tomllib.loads(SCENARIO.read_text()), "duration": "0.05 s"}
    for configuration in ("here", "local:1", "local:2"):
        executor = None if configuration == "here" else cluster_executor(configuration)
        try:
            walls = {}
            for size in (n, n // 16, n // 256):
                walls[size] = min(_sweep(n, executor, size, document)[1]
                                  for _ in range(repeats))
            per_chunk = (walls[n // 256] - walls[n]) / (256 - 1)
            print(f"chunks, {configuration:8s}: 1 x {n}: {walls[n]:.2f} s, 16 x {n // 16}: "
                  f"{walls[n // 16]:.2f} s, 256 x {n // 256}: {walls[n // 256]:.2f} s; "
                  f"{per_chunk * 1e3:.1f} ms per chunk", flush=True)
        finally:
            if executor is not None:
                executor.close()


def main(parts: list[str]) -> None:
    print(f"load average {os.getloadavg()}", flush=True)
    load_kernels()
    wanted = parts or ["monte-carlo", "workers", "chunks"]
    for part in wanted:
        {"monte-carlo": monte_carlo, "workers": workers, "chunks": chunks}[part]()
    print(f"load average {os.getloadavg()}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
