"""The rig set's cost against the thesis set's, per simulated second, and its accuracy.

    python benchmarks/rig_speed.py             # best of 5 each, in turn

Fig. 3-14's closed loop at k_x = 0.4 for 1 s (the thesis payload, the damper installed, a
step of 0.1 x*), once on each parameter set (``thesis1983``, ``thesis1983_rig``: the rig's
lines, supply and signal path), each at its own default RK4 step. Reported: the wall time per
simulated second of each (the best of the repeats, taken in turn so that both see the same
load), their ratio, each one's step, and the rig run's largest position error against the
tight SciPy reference (``ScipyReference(rtol=1e-9)``, events located) as % of the stroke.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from phact.control import PositionFeedback
from phact.engine import Recording, ScipyReference
from phact.loads import RigidPayload
from phact.parameters import load_parameter_set, load_payload, reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation

SETS = ("thesis1983", "thesis1983_rig")
GAIN = 0.4
DURATION = 1.0
REPEATS = 5
REFERENCE_RTOL = 1e-9
TARGET_RATIO = 2.0
"""The rig set's wall time per simulated second over the thesis set's, at most."""
TARGET_ERROR = 0.1
"""The rig run's position error against the tight reference, % of the stroke, at most."""


def build(name: str) -> Simulation:
    """Fig. 3-14's loop at k_x = 0.4 on parameter set ``name``."""
    params = load_parameter_set(name).with_overrides(damper_installed=True)
    payload = load_payload(name)
    ref = reference_variables(params)
    controller = PositionFeedback.from_dimensionless(
        Step(0.1 * ref.position, start=0.01), GAIN, ref.position, ref.current
    )
    load = RigidPayload(mass=payload.mass, damping=payload.damping)
    return Simulation(params, load, controller, InitialState.at_null(params))


def measure(repeats: int = REPEATS) -> dict:
    sims = {name: build(name) for name in SETS}
    for sim in sims.values():
        sim.run(DURATION)  # compile (or load) first
    best = dict.fromkeys(SETS, np.inf)
    for _ in range(repeats):
        for name, sim in sims.items():
            start = time.perf_counter()
            sim.run(DURATION)
            best[name] = min(best[name], time.perf_counter() - start)
    rig = sims[SETS[1]]
    step = rig.default_step()
    run = rig.run(DURATION, recording=Recording(interval=step))
    reference = rig.run(DURATION, ScipyReference(rtol=REFERENCE_RTOL),
                        Recording(interval=step / 2))
    x_ref = np.interp(run.time, reference.time, reference["position"])
    stroke = 2.0 * rig.actuator.half_stroke
    error = float(np.max(np.abs(run["position"] - x_ref)) / stroke * 100.0)
    return {
        "duration_s": DURATION,
        "gain": GAIN,
        "wall_per_simulated_s": {name: best[name] / DURATION for name in SETS},
        "default_step_s": {name: sims[name].default_step() for name in SETS},
        "ratio": best[SETS[1]] / best[SETS[0]],
        "rig_error_percent_stroke": error,
    }


def summary(result: dict) -> str:
    wall, step = result["wall_per_simulated_s"], result["default_step_s"]
    return (f"Fig. 3-14 at k_x = {result['gain']:g}, {result['duration_s']:g} s: "
            + ", ".join(f"{name} {wall[name] * 1e3:.2f} ms per simulated s (step "
                        f"{step[name] * 1e6:.1f} us)" for name in SETS)
            + f"; rig / thesis {result['ratio']:.1f}x (target <= {TARGET_RATIO:g}); rig error "
            f"{result['rig_error_percent_stroke']:.2g} % of the stroke against the tight "
            f"reference (target <= {TARGET_ERROR:g})")


def main() -> int:
    from timing import load_average

    print(f"load average {load_average()}")
    print(summary(measure()))
    print(f"load average {load_average()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
