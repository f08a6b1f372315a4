"""Nanoseconds per RK4 step of Fig. 3-14: the system specialized to the thesis's composition
against the one system, side by side in one process.

    python benchmarks/per_step.py              # best of 300 each, interleaved

Both systems run the same run (Fig. 3-14, k_x = 1.7, 2 s at the default step) in turn, so
both see the same machine load; each figure is the best of the repeats. Three figures each:
the whole run (``Simulation.run(2.0)``, result building included; for the one system the same
run with its kernels given explicitly), the compiled integrator alone (no Python), and one
call of the system's ``rhs`` in a compiled loop (at the state 0.3 s into the run). The two
systems' trajectories are compared bit for bit. Compilation is done first and excluded, and
the garbage collector is off while timing (as ``timeit`` does).
"""

from __future__ import annotations

import gc
import sys
import time

import numpy as np
from fig3_14 import DURATION, build_simulation
from numba import njit

from phact.engine import RK4, Recording
from phact.engine.exponential import plan_of
from phact.engine.rk4 import compile_rk4
from phact.system import compiled_system, specialized_system

REPEATS = 300
RHS_CALLS = 20_000
TARGET_NS_PER_STEP = 350.0
"""The thesis's own composition, whole run, ns per RK4 step."""


def _rhs_loop(kernels):
    rhs = kernels.rhs

    @njit
    def loop(n, y, mode, p, dy):
        total = 0.0
        for i in range(n):
            rhs(0.3 + i * 1e-9, y, mode, p, dy)
            total += dy[2]
        return total

    return loop


def measure(repeats: int = REPEATS) -> dict:
    """The per-step figures of both systems, measured in turn ``repeats`` times."""
    sim = build_simulation()
    recording = Recording()
    solver = RK4().for_run(sim.default_step(), DURATION, recording)
    n_steps, every, rows = solver.plan(DURATION, recording)
    y0, m0, p = sim.state_vector(), sim.mode_vector(), sim.parameter_vector()
    early = sim.run(0.3)
    y = y0.copy()
    for j, name in enumerate(("position", "velocity", "pressure_left", "pressure_right",
                              "spool_position")):
        y[j] = early[name][-1]
    systems = {"specialized": specialized_system(), "one system": compiled_system()}
    runs, outs, loops, modes, plans = {}, {}, {}, {}, {}
    for name, kernels in systems.items():
        integrate = compile_rk4(kernels)[0]
        outs[name] = np.full((rows, kernels.n_outputs(p)), np.nan)
        # The run's exponential-step plan, as RK4 makes it (empty for the thesis's set).
        plans[name] = plan_of(kernels.linear_part(p), solver.step)
        integrate(y0, m0, p, plans[name], 0.0, solver.step, n_steps, every, outs[name])
        runs[name] = integrate
        modes[name] = m0.copy()
        kernels.post_step(0.3, y, modes[name], p)
        loops[name] = _rhs_loop(kernels)
        loops[name](10, y.copy(), modes[name], p, np.zeros_like(y))
    identical = np.array_equal(outs["specialized"], outs["one system"], equal_nan=True)
    best = {name: {"run": np.inf, "integrator": np.inf, "rhs": np.inf} for name in systems}

    def whole_run(name: str) -> None:
        if name == "specialized":
            sim.run(DURATION)  # what a user's run takes: the specialized system
        else:  # the same steps of Simulation.run, on the one system
            raw = solver.integrate(systems[name], sim.state_vector(), sim.mode_vector(),
                                   sim.parameter_vector(), DURATION, recording)
            sim._result(raw, solver, recording)

    # As timeit does: the garbage collector off while timing, so that a collection of what
    # the rest of a long benchmark keeps alive is not charged to a run.
    gc.collect()
    gc.disable()
    try:
        _timed(repeats, systems, whole_run, runs, best, outs, loops, modes, y, y0, m0, p,
               plans, solver.step, n_steps, every)
    finally:
        gc.enable()
    return {
        "steps_per_run": n_steps,
        "repeats": repeats,
        "identical": bool(identical),
        **{
            name: {
                "run_ns_per_step": figures["run"] / n_steps * 1e9,
                "integrator_ns_per_step": figures["integrator"] / n_steps * 1e9,
                "rhs_ns": figures["rhs"] / RHS_CALLS * 1e9,
            }
            for name, figures in best.items()
        },
    }


def _timed(repeats, systems, whole_run, runs, best, outs, loops, modes, y, y0, m0, p, plans,
           step, n_steps, every) -> None:
    """The repeats, in turn, each figure's best into ``best``."""
    for _ in range(repeats):
        for name in systems:
            start = time.perf_counter()
            whole_run(name)
            best[name]["run"] = min(best[name]["run"], time.perf_counter() - start)
            start = time.perf_counter()
            runs[name](y0, m0, p, plans[name], 0.0, step, n_steps, every, outs[name])
            best[name]["integrator"] = min(best[name]["integrator"],
                                           time.perf_counter() - start)
    for _ in range(max(5, repeats // 10)):
        for name in systems:
            dy = np.zeros_like(y)
            start = time.perf_counter()
            loops[name](RHS_CALLS, y.copy(), modes[name], p, dy)
            best[name]["rhs"] = min(best[name]["rhs"], time.perf_counter() - start)


def summary(result: dict) -> str:
    """One line per system, and the ratio."""
    lines = []
    for name in ("specialized", "one system"):
        r = result[name]
        lines.append(f"{name:>12}: whole run {r['run_ns_per_step']:.0f} ns/step, integrator "
                     f"{r['integrator_ns_per_step']:.0f} ns/step, rhs {r['rhs_ns']:.1f} ns")
    s, g = result["specialized"], result["one system"]
    lines.append(f"specialized / one system: whole run "
                 f"{s['run_ns_per_step'] / g['run_ns_per_step']:.2f}, integrator "
                 f"{s['integrator_ns_per_step'] / g['integrator_ns_per_step']:.2f}; "
                 f"trajectories identical: {result['identical']} "
                 f"({result['steps_per_run']} steps per run, best of {result['repeats']})")
    return "\n".join(lines)


def main() -> int:
    from timing import load_average

    print(f"load average {load_average()}", file=sys.stderr)
    result = measure()
    print(summary(result))
    print(f"load average {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
