"""Speed of this checkout against an earlier revision of phact, measured side by side in one run.

    python benchmarks/compare_revisions.py 12a522a          # against that commit
    python benchmarks/compare_revisions.py 12a522a --rounds 5

The earlier revision is checked out into a temporary git worktree; the same measurement (the
Fig. 3-14 closed loop of ``bench_core.py``: a single 2 s run, best of 100; the system's ``rhs``
alone in a compiled loop, at the state 0.3 s into that run; and a batch of 200 runs with the
supply and payload spread) runs in a fresh process of each revision in turn, ``--rounds``
times, alternating, so that both see the same machine load. Compilation is excluded (each
process compiles, or loads its cache, before timing). Reported: the best of each, the ratio
new/old, the ns per RK4 step of the whole single run, and the largest difference between
their final positions (the same model should give the same trajectory). Needs git and the
project's environment (numba, numpy ...).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Runs inside each revision's process; written against both the old API (RK4 had a
# record_interval) and the new one (a Recording value).
MEASURE = r"""
import json, time
import numpy as np
from phact.control import PositionFeedback
from phact.loads import RigidPayload
from phact.parameters import load_parameter_set, load_payload, reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.engine import RK4
try:
    from phact.engine import Recording
except ImportError:
    Recording = None

params, payload = load_parameter_set("thesis1983"), load_payload("thesis1983")
ref = reference_variables(params)
rng = np.random.default_rng(1983)

def build(supply=1.0, mass=1.0):
    actuator = params.with_supply_pressure(params.supply_pressure * supply)
    load = RigidPayload(mass=payload.mass * mass, damping=payload.damping)
    control = PositionFeedback.from_dimensionless(
        Step(0.1 * ref.position, start=0.01), 1.7, ref.position, ref.current)
    return Simulation(actuator, load, control, InitialState.at_null(actuator))

def batch(sims, duration):
    if Recording is None:
        return run_batch(sims, duration, RK4(record_interval=0.01))
    return run_batch(sims, duration, recording=Recording(interval=0.01))

sim = build()
sim.run(0.01)
members = [build(*s) for s in rng.uniform([0.9, 0.8], [1.1, 1.2], size=(200, 2))]
batch(members[:2], 0.01)
# Best of many: on a loaded machine a 0.5 ms run often goes through uninterrupted.
single = min(
    (lambda t: (sim.run(2.0), time.perf_counter() - t)[1])(time.perf_counter())
    for _ in range(100)
)
# The right-hand side alone, in a compiled loop, at the state and modes 0.3 s into the run.
from numba import njit
kernels = sim.kernels
rhs_kernel = kernels.rhs
y = np.ascontiguousarray(sim.state_vector(), dtype=float)
mode = np.ascontiguousarray(sim.mode_vector(), dtype=float)
p = np.ascontiguousarray(sim.parameter_vector(), dtype=float)
early = sim.run(0.3)
for j, name in enumerate(("position", "velocity", "pressure_left", "pressure_right",
                          "spool_position")):
    y[j] = early[name][-1]
kernels.post_step(0.3, y, mode, p)
dy = np.zeros_like(y)

@njit
def rhs_loop(n, y, mode, p, dy):
    total = 0.0
    for i in range(n):
        rhs_kernel(0.3 + i * 1e-9, y, mode, p, dy)
        total += dy[2]
    return total

rhs_loop(10, y, mode, p, dy)
rhs_best = min(
    (lambda t: (rhs_loop(20000, y, mode, p, dy), time.perf_counter() - t)[1])(
        time.perf_counter())
    for _ in range(100)
) / 20000
start = time.perf_counter()
results = batch(members, 2.0)
batch_wall = time.perf_counter() - start
print(json.dumps({
    "single_real_time_factor": 2.0 / single,
    "rhs_ns": rhs_best * 1e9,
    "batch_throughput": 200 * 2.0 / batch_wall,
    "final_positions": [float(r["position"][-1]) for r in results[:20]],
    "single_final_position": float(sim.run(2.0)["position"][-1]),
    "steps": round(2.0 / sim.default_step()),
}))
"""


def _measure(source: Path, cache: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(source), "PHACT_CACHE_DIR": str(cache)}
    done = subprocess.run(
        [sys.executable, "-c", MEASURE], env=env, capture_output=True, text=True, check=False
    )
    if done.returncode != 0:
        raise SystemExit(f"measurement failed in {source}:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier git revision to compare against")
    parser.add_argument("--rounds", type=int, default=3, help="alternating measurements each")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="phact-compare-") as scratch:
        old_tree = Path(scratch) / "old"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(old_tree),
             args.revision], check=True,
        )
        try:
            revisions = {"old": old_tree / "src", "new": ROOT / "src"}
            best: dict[str, dict] = {}
            for round_number in range(args.rounds):
                for name, source in revisions.items():
                    print(f"round {round_number + 1}: {name}", file=sys.stderr, flush=True)
                    found = _measure(source, Path(scratch) / f"cache-{name}")
                    kept = best.setdefault(name, found)
                    for key in ("single_real_time_factor", "batch_throughput"):
                        kept[key] = max(kept[key], found[key])
                    kept["rhs_ns"] = min(kept["rhs_ns"], found["rhs_ns"])
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old_tree)],
                check=False,
            )
    old, new = best["old"], best["new"]
    drift = max(
        abs(a - b) for a, b in zip(old["final_positions"], new["final_positions"], strict=True)
    )
    print(f"{'quantity':<40}{'old':>12}{'new':>12}{'new/old':>10}")
    for key, label in (("single_real_time_factor", "single run, sim s per wall s"),
                       ("batch_throughput", "batch of 200, sim s per wall s")):
        print(f"{label:<40}{old[key]:>12,.0f}{new[key]:>12,.0f}{new[key] / old[key]:>10.2f}")
    print(f"{'one rhs call, ns (compiled loop)':<40}{old['rhs_ns']:>12.1f}{new['rhs_ns']:>12.1f}"
          f"{new['rhs_ns'] / old['rhs_ns']:>10.2f}")
    step_old, step_new = (2.0 / r["single_real_time_factor"] / r["steps"] * 1e9 for r in (old, new))
    print(f"{'RK4 step, ns (whole single run)':<40}{step_old:>12.0f}{step_new:>12.0f}"
          f"{step_new / step_old:>10.2f}")
    print(f"largest difference of final positions: {drift:.3g} m "
          f"(single run: {abs(old['single_final_position'] - new['single_final_position']):.3g} m)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
