"""The rig at the model's speed: thesis1983_rig against thesis1983 per simulated second, and
how close the rig's runs stay to the tight reference (issue 22, item 2).

Three scenarios, each run on both sets in one process, alternating, best of ``--repeats``
(the old step's run apart, being thirty times longer):
Fig. 3-14's position loop at k_x = 0.4 (the step of 0.1 x* at 10 ms, the 0.32 slug payload, as
chapter 6's figures run it), the example ``examples/closed_loop_position_step.toml`` (k_x = 1.7,
2 s) with its actuator swapped for each set, and Sec. 4.4.2's soft force loop (K_x = 30 lbf/ft,
K_aK_F = 0.05 mA/lbf, below the rig's limit) backdriven by a 2 Hz push. Wall time is
``Simulation.run`` as a user calls it (its Python set-up included) divided by the simulated
time; the per-step CPU time of the compiled loop alone is printed beside it. The rig's error is
its ram's largest distance from ``ScipyReference(rtol=1e-10)``'s over the run, as a fraction
of the stroke (target: 1e-3). A row "rig, old step" runs the rig at the step the lines set
before their waves were propagated exactly (1/5 of the faster of 2 c / l and the friction's
rate at the valve's rated flow), for the speed-up. Then the corners of the lines the lead
identifies (0.3 and 3 m, 3 and 6 mm): step, how the waves are stepped, cost and error in the
force loop.

    python benchmarks/rig_lines.py            # about 2 minutes on 2 idle cores
    python benchmarks/rig_lines.py --quick    # fewer repeats, no corners
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from timing import load_average

from phact.control import ImpedanceController, PositionFeedback
from phact.elements.line import friction_rate
from phact.engine import RK4, Recording, ScipyReference
from phact.engine.exponential import plan_of
from phact.engine.rk4 import compile_rk4
from phact.kernel_cache import plain_python
from phact.lines import LumpedLine
from phact.loads import ShakenPayload
from phact.model.timescales import STEPS_PER_TIME_SCALE, fastest_rate, line_conditions
from phact.parameters import THESIS_SET, load_parameter_set, load_payload
from phact.parameters.reference import reference_variables
from phact.scenario import load_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

RIG_SET = "thesis1983_rig"
ROOT = Path(__file__).resolve().parents[1]
REFERENCE_RTOL = 1e-10
TARGET_RATIO = 2.0
TARGET_ERROR = 1e-3
CORNERS = [(length, diameter) for length in (0.3, 3.0) for diameter in (0.003, 0.006)]


def fig3_14(actuator, kx: float = 0.4) -> Simulation:
    """Fig. 3-14's position loop as chapter 6 runs it (``fig3_14_run``)."""
    ref = reference_variables(actuator)
    command = Step(amplitude=0.1 * ref.position, start=0.01)
    controller = PositionFeedback.from_dimensionless(command, kx, ref.position, ref.current)
    return Simulation(actuator, ShakenPayload(mass=load_payload(THESIS_SET).mass), controller,
                      InitialState.at_null(actuator))


def example(actuator) -> Simulation:
    """``examples/closed_loop_position_step.toml`` with ``actuator`` in its set's place."""
    simulation = load_scenario(ROOT / "examples" / "closed_loop_position_step.toml").simulation
    return Simulation(actuator, simulation.load, simulation.controller,
                      InitialState.at_null(actuator))


def force_loop(actuator, gain_ma_per_lbf: float = 0.05) -> Simulation:
    """Sec. 4.4.2's soft impedance loop below the rig's limit, pushed at 2 Hz."""
    push = ShakenPayload(mass=load_payload(THESIS_SET).mass,
                         force_amplitude=1.5 * actuator.stiction, frequency=2.0)
    rest = 0.8 * actuator.supply_pressure
    controller = ImpedanceController(Step(0.0), convert(30.0, "lbf/ft", "N/m"),
                                     convert(gain_ma_per_lbf, "mA/lbf", "A/N"))
    return Simulation(actuator, push, controller,
                      InitialState(pressure_left=rest, pressure_right=rest))


SCENARIOS = {"Fig. 3-14, k_x = 0.4": (fig3_14, 1.0),
             "closed_loop_position_step.toml": (example, 2.0),
             "force loop, 0.05 mA/lbf": (force_loop, 1.0)}


def old_step(simulation: Simulation) -> float:
    """The step the line set before (1/5 of the faster of its ladder's 2 c / l and its
    friction's slope at atmospheric density and the valve's rated flow, whatever the speed)."""
    actuator, line = simulation.actuator, simulation.actuator.line
    gas_constant, temperature, lowest, largest = line_conditions(actuator)
    wave = 2.0 * line.sound_speed(gas_constant, temperature) / line.segment_length
    density = lowest / (gas_constant * temperature)
    friction = 1.75 * plain_python(friction_rate)(largest, density, line.diameter,
                                                  line.viscosity)
    rate = max(fastest_rate(actuator, simulation.moving_mass()), wave, friction)
    return min(simulation.default_step(), 1.0 / (STEPS_PER_TIME_SCALE * rate))


def _fitted(step: float, duration: float) -> float:
    """``step`` shortened to divide the default recording's interval, as ``RK4.for_run``."""
    span = duration / 2000
    return span / math.ceil(span / step - 1e-9)


def wall_per_second(runs: dict[str, tuple], repeats: int) -> dict[str, float]:
    """Best wall time of each ``(simulation, duration, solver)``, s per simulated s, the
    runs alternating so that the machine's load falls on all of them alike."""
    best = dict.fromkeys(runs, math.inf)
    for simulation, duration, solver in runs.values():
        simulation.run(duration, solver)  # compile / warm
    for _ in range(repeats):
        for name, (simulation, duration, solver) in runs.items():
            start = time.perf_counter()
            simulation.run(duration, solver)
            best[name] = min(best[name], (time.perf_counter() - start) / duration)
    return best


def step_cost(simulation: Simulation, duration: float, repeats: int) -> float:
    """CPU time of the compiled loop alone, ns per step, at the default step."""
    kernels = simulation.kernels
    integrate, _, _ = compile_rk4(kernels)
    solver = RK4().for_run(simulation.default_step(), duration, Recording())
    p = simulation.parameter_vector()
    steps, every, rows = solver.plan(duration, Recording())
    arguments = (simulation.state_vector(), simulation.mode_vector(), p,
                 plan_of(kernels.linear_part(p), solver.step), 0.0, solver.step, steps, every,
                 np.full((rows, kernels.n_outputs(p)), np.nan))
    integrate(*arguments)
    best = math.inf
    for _ in range(repeats):
        start = time.process_time()
        integrate(*arguments)
        best = min(best, time.process_time() - start)
    return best / steps * 1e9


def position_error(simulation: Simulation, duration: float, solver=None) -> float:
    """Largest |x - x_ref| over the run, fraction of the stroke 2 x half_stroke."""
    recording = Recording(interval=1e-3)
    run = simulation.run(duration, solver, recording)
    reference = simulation.run(duration, ScipyReference(rtol=REFERENCE_RTOL), recording)
    error = np.max(np.abs(np.asarray(run["position"]) - np.asarray(reference["position"])))
    return float(error / (2.0 * simulation.actuator.half_stroke))


def waves_by(simulation: Simulation, step: float) -> str:
    """How a run at ``step`` steps the line's waves: exactly, by RK4, or there is no line."""
    part = simulation.kernels.linear_part(simulation.parameter_vector())
    if part is None:
        return "no line"
    return "exponential" if plan_of(part, step)[0] else "RK4"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="5 repeats, no corners")
    parser.add_argument("--repeats", type=int, default=21, help="timing repeats (default 21)")
    parser.add_argument("--json", type=Path, help="also write every number to this file")
    options = parser.parse_args(argv)
    repeats = 5 if options.quick else options.repeats
    thesis, rig = load_parameter_set(THESIS_SET), load_parameter_set(RIG_SET)
    print(f"load average at start: {load_average()}")
    results: dict[str, dict] = {}
    print(f"\n{'scenario':32s} {'set':22s} {'step ms':>8s} {'waves':>11s} {'ms/sim-s':>9s} "
          f"{'ns/step':>8s} {'ratio':>6s} {'error/stroke':>12s}")
    for title, (build, duration) in SCENARIOS.items():
        model, on_rig = build(thesis), build(rig)
        before = RK4(step=_fitted(old_step(on_rig), duration), exponential=False)
        walls = wall_per_second({"thesis1983": (model, duration, None),
                                 RIG_SET: (on_rig, duration, None)}, repeats)
        # Apart: a run thirty times longer between the two would disturb their timings.
        walls.update(wall_per_second({"rig, old step": (on_rig, duration, before)},
                                     max(1, repeats // 3)))
        rows = {"thesis1983": (model, None), RIG_SET: (on_rig, None),
                "rig, old step": (on_rig, before)}
        results[title] = {}
        for name, (simulation, solver) in rows.items():
            step = solver.step if solver else simulation.default_step()
            error = position_error(simulation, duration, solver) if name != "rig, old step" \
                else math.nan
            row = {"step_s": step, "waves": waves_by(simulation, step) if solver is None
                   else "RK4", "wall_s_per_simulated_s": walls[name],
                   "ratio_to_thesis": walls[name] / walls["thesis1983"],
                   "error_of_stroke": error,
                   "ns_per_step": step_cost(simulation, duration, repeats)
                   if solver is None else math.nan}
            results[title][name] = row
            print(f"{title:32s} {name:22s} {step * 1e3:8.3f} {row['waves']:>11s} "
                  f"{walls[name] * 1e3:9.3f} {row['ns_per_step']:8.0f} "
                  f"{row['ratio_to_thesis']:6.2f} {error:12.2e}")
    worst = max(r[RIG_SET]["ratio_to_thesis"] for r in results.values())
    error = max(r[RIG_SET]["error_of_stroke"] for r in results.values())
    print(f"\nrig / thesis wall time per simulated second, worst scenario: {worst:.2f} "
          f"(target {TARGET_RATIO:g}: {'met' if worst <= TARGET_RATIO else 'NOT met'}); "
          f"rig's error {error:.2e} of the stroke (target {TARGET_ERROR:g}: "
          f"{'met' if error <= TARGET_ERROR else 'NOT met'})")
    if not options.quick:
        print(f"\ncorners of the line (2 segments), force loop, 1 s\n{'length':>7s} "
              f"{'bore':>5s} {'step ms':>8s} {'waves':>11s} {'ms/sim-s':>9s} {'ratio':>6s} "
              f"{'error/stroke':>12s}")
        model = force_loop(thesis)
        results["corners"] = {}
        for length, diameter in CORNERS:
            actuator = rig.with_parts(line=LumpedLine(length=length, diameter=diameter,
                                                      segments=2))
            simulation = force_loop(actuator)
            walls = wall_per_second({"thesis": (model, 1.0, None),
                                     "corner": (simulation, 1.0, None)}, repeats)
            step = simulation.default_step()
            row = {"step_s": step, "waves": waves_by(simulation, step),
                   "wall_s_per_simulated_s": walls["corner"],
                   "ratio_to_thesis": walls["corner"] / walls["thesis"],
                   "error_of_stroke": position_error(simulation, 1.0)}
            results["corners"][f"{length} m, {diameter * 1e3:g} mm"] = row
            print(f"{length:6.1f}m {diameter * 1e3:4.0f}mm {step * 1e3:8.3f} "
                  f"{row['waves']:>11s} {walls['corner'] * 1e3:9.3f} "
                  f"{row['ratio_to_thesis']:6.2f} {row['error_of_stroke']:12.2e}")
    print(f"\nload average at end: {load_average()}")
    if options.json:
        options.json.write_text(json.dumps(results, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
