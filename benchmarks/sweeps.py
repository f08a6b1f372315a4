"""The sweeps of the benchmark: a 100 x 100 impedance map, and a 100,000-run summary sweep.

``impedance_map_timing`` runs the map the report's Table 5-I draws (K_x x K_aK_F, log-spaced,
no velocity feedback, the thesis's set at 125 psia with its 10 lb payload): every test a 3 s
step-force run on the batch engine, its verdict, and the fitted spring and damper.

``summary_sweep`` runs a sweep that keeps per-run figures of merit, not trajectories
(``phact.simulation.summarize_batch``), over the Fig. 3-14 batch spread, in a fresh process so
that its peak resident memory is the sweep's own; it also reports the bytes the summaries
take, which is what grows with the number of runs.

    python benchmarks/sweeps.py            # both, printed
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

MAP_POINTS = 100
"""Tests along each axis of the impedance map."""

TARGET_MAP_WALL = 60.0
"""A 100 x 100 impedance map, s."""

SWEEP_MEMBERS = 100_000
"""Runs of the summary sweep."""

TARGET_SWEEP_MEMORY = 2.0e9
"""Peak resident memory of the 100,000-run summary sweep, bytes."""

_HERE = Path(__file__).resolve().parent


def impedance_map_timing(points: int = MAP_POINTS) -> dict:
    """Wall time of a ``points`` x ``points`` impedance map (compile excluded: a 2 x 2 map
    runs first) and its verdict counts."""
    import phact
    from phact.analysis.testbench.impedance_map import impedance_map
    from phact.experiments.chapter5_map import (
        PLANE_FORCE_GAINS_MA_PER_LBF,
        PLANE_STIFFNESSES_LBF_PER_FT,
    )
    from phact.units import convert

    actuator = phact.load_parameter_set("thesis1983")
    payload = phact.load_payload("thesis1983").mass
    stiffness_ends = [convert(v, "lbf/ft", "N/m") for v in PLANE_STIFFNESSES_LBF_PER_FT]
    gain_ends = [convert(v, "mA/lbf", "A/N") for v in PLANE_FORCE_GAINS_MA_PER_LBF]

    def run(n: int):
        return impedance_map(
            actuator, stiffnesses=np.geomspace(*stiffness_ends, n), dampings=[0.0],
            force_gains=np.geomspace(*gain_ends, n),
            supply_pressures=[actuator.supply_pressure], payload_mass=payload,
        )

    run(2)
    start = time.perf_counter()
    grid = run(points)
    wall = time.perf_counter() - start
    return {
        "points": points,
        "tests": len(grid.rows),
        "wall_s": wall,
        "ms_per_test": wall / len(grid.rows) * 1e3,
        "test_duration_s": grid.duration,
        "verdicts": dict(Counter(row["verdict"] for row in grid.rows)),
    }


_SWEEP_SCRIPT = """
import json, resource, sys, time
sys.path.insert(0, {here!r})
from fig3_14 import DURATION, batch_scales, build_simulation
from phact.simulation import summarize_batch
members = {members}
start = time.perf_counter()
sims = [build_simulation(s, m) for s, m in batch_scales(members)]
built = time.perf_counter() - start
summarize_batch(sims[:4], DURATION)
start = time.perf_counter()
table = summarize_batch(sims, DURATION)
wall = time.perf_counter() - start
kept = sum(values.nbytes for values in table.columns.values()) + 8 * len(table.statuses)
print(json.dumps({{
    "members": members, "duration_s": DURATION, "build_s": built, "wall_s": wall,
    "throughput": members * DURATION / wall,
    "peak_resident_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
    "summary_bytes": kept, "figures_per_run": len(table.columns),
    "statuses": {{s: table.statuses.count(s) for s in set(table.statuses)}},
}}))
"""


def summary_sweep(members: int = SWEEP_MEMBERS) -> dict:
    """Wall time and peak resident memory of a ``members``-run summary sweep, measured in a
    fresh process (simulations built first, compile excluded)."""
    script = _SWEEP_SCRIPT.format(here=str(_HERE), members=members)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    timing = impedance_map_timing()
    print(f"impedance map {timing['points']} x {timing['points']}: {timing['wall_s']:.1f} s "
          f"({timing['ms_per_test']:.2f} ms per {timing['test_duration_s']:g} s test; target "
          f"<= {TARGET_MAP_WALL:g} s); verdicts {timing['verdicts']}")
    sweep = summary_sweep()
    print(f"summary sweep of {sweep['members']:,} runs x {sweep['duration_s']:g} s: "
          f"{sweep['wall_s']:.1f} s ({sweep['throughput']:,.0f} sim s / wall s), peak "
          f"resident {sweep['peak_resident_bytes'] / 1e9:.2f} GB (target < "
          f"{TARGET_SWEEP_MEMORY / 1e9:g} GB), summaries {sweep['summary_bytes'] / 1e6:.1f} "
          f"MB; statuses {sweep['statuses']}")


if __name__ == "__main__":
    main()
