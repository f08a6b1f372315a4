"""Speed and accuracy of phact's compiled RK4 against SciPy and python-control (Fig. 3-14)."""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from phact.control import PositionFeedback
from phact.engine import RK4, Recording, ScipyReference
from phact.loads import RigidPayload
from phact.model import actuator as model
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    Payload,
    load_parameter_set,
    load_payload,
    reference_variables,
)
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch

DURATION = 2.0
"""Simulated time of every run, s."""
GAIN = 1.7
"""Dimensionless position gain k_x of Fig. 3-14 (eq. 3.32)."""
COMMAND_FRACTION = 0.1
"""Command step, in units of the reference position x*."""
COMMAND_START = 0.01
"""Instant of the command step, s."""
SUPPLY_SPREAD = 0.10
"""Batch: supply pressure drawn uniformly within +-10 % of nominal."""
MASS_SPREAD = 0.20
"""Batch: payload mass drawn uniformly within +-20 % of nominal."""
BATCH_SEED = 1983
BATCH_RECORD_INTERVAL = 0.01
"""Batch runs record every 10 ms."""
SAMPLE_INTERVAL = 1e-3
"""Recording interval of the LSODA and python-control runs (RK4's default: 2000 samples)."""
ADAPTIVE_RTOL = 1e-6
"""Relative tolerance of the LSODA and python-control comparisons (atol = rtol x state scale)."""
REFERENCE_RTOL = 1e-10
STEP_FACTORS = (0.5, 1.0, 2.0, 4.0, 8.0)
"""RK4 steps of the trade-off table, as multiples of the default step."""

TARGET_REAL_TIME = 500.0
TARGET_THROUGHPUT = 1000.0
TARGET_ERROR = 0.1


@dataclass(frozen=True)
class Settings:
    """Repeat counts: the full run or the ``--quick`` smoke check."""

    rk4_repeats: int
    batch_size: int
    batch_repeats: int
    serial_runs: int
    adaptive_repeats: int
    adaptive_batch_runs: int


FULL = Settings(
    rk4_repeats=30,
    batch_size=1000,
    batch_repeats=7,
    serial_runs=100,
    adaptive_repeats=5,
    adaptive_batch_runs=8,
)
QUICK = Settings(
    rk4_repeats=5,
    batch_size=100,
    batch_repeats=2,
    serial_runs=20,
    adaptive_repeats=2,
    adaptive_batch_runs=3,
)


@dataclass
class Row:
    """One line of the results table."""

    key: str
    label: str
    value: float
    unit: str
    target: str = "-"
    passed: bool | None = None
    note: str = ""


@dataclass
class Report:
    """Everything measured in one run."""

    machine: dict
    scenario: dict
    rows: list[Row] = field(default_factory=list)
    steps: list[dict] = field(default_factory=list)
    info: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def add(self, *args, **kwargs) -> Row:
        row = Row(*args, **kwargs)
        self.rows.append(row)
        return row

    def as_json(self) -> dict:
        def number(value):
            return value if isinstance(value, float | int) and math.isfinite(value) else None

        return {
            "machine": self.machine,
            "scenario": self.scenario,
            "results": [
                {
                    "key": r.key,
                    "label": r.label,
                    "value": number(r.value),
                    "unit": r.unit,
                    "target": r.target,
                    "passed": r.passed,
                    "note": r.note,
                }
                for r in self.rows
            ],
            "rk4_step_tradeoff": self.steps,
            "info": self.info,
            "notes": self.notes,
        }


# --------------------------------------------------------------------------- scenario


@lru_cache(maxsize=1)
def thesis_set() -> tuple[ActuatorParameters, Payload]:
    """The thesis parameter set and payload, read once."""
    return load_parameter_set(THESIS_SET), load_payload(THESIS_SET)


def build_simulation(supply_scale: float = 1.0, mass_scale: float = 1.0) -> Simulation:
    """Fig. 3-14, k_x = 1.7, damper installed (as ``chapter3.position_closed_loop`` builds it).

    ``supply_scale`` and ``mass_scale`` scale the supply pressure (and with it the initial
    chamber pressures, 80 % of supply) and the payload mass, for the batch.
    """
    base, payload = thesis_set()
    params = base.with_overrides(
        damper_installed=True, supply_pressure=supply_scale * base.supply_pressure
    )
    ref = reference_variables(params)
    command = Step(amplitude=COMMAND_FRACTION * ref.position, start=COMMAND_START)
    controller = PositionFeedback.from_dimensionless(command, GAIN, ref.position, ref.current)
    load = RigidPayload(mass=mass_scale * payload.mass, damping=payload.damping)
    initial = InitialState.at_null(params)
    return Simulation(params, load, controller, initial)


def batch_scales(count: int) -> list[tuple[float, float]]:
    """(supply scale, payload mass scale) of each batch member, reproducible."""
    rng = np.random.default_rng(BATCH_SEED)
    supply = rng.uniform(1.0 - SUPPLY_SPREAD, 1.0 + SUPPLY_SPREAD, count)
    mass = rng.uniform(1.0 - MASS_SPREAD, 1.0 + MASS_SPREAD, count)
    return [(float(s), float(m)) for s, m in zip(supply, mass, strict=True)]


def spread_subset(scales: list, count: int) -> list:
    """``count`` members spread evenly over the batch."""
    picks = np.linspace(0, len(scales) - 1, count).round().astype(int)
    return [scales[i] for i in picks]


def lsoda_solver() -> tuple[ScipyReference, Recording]:
    """The plain-Python comparison: LSODA at ``ADAPTIVE_RTOL``, samples every 1 ms."""
    return ScipyReference(method="LSODA", rtol=ADAPTIVE_RTOL), Recording(interval=SAMPLE_INTERVAL)


# --------------------------------------------------------------------------- helpers


def best_of(function: Callable[[], object], repeats: int) -> tuple[float, object]:
    """Smallest wall time of ``repeats`` calls, and the last call's result."""
    best, result = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def max_error_percent(times, positions, ref_times, ref_positions, stroke: float) -> float:
    """max |x - x_ref| over the samples within the reference's span, % of the stroke."""
    times = np.asarray(times)
    inside = times <= ref_times[-1] + 1e-12
    x_ref = np.interp(times[inside], ref_times, ref_positions)
    return float(np.max(np.abs(np.asarray(positions)[inside] - x_ref)) / stroke * 100.0)


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def load_average() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "n/a"


def machine_info() -> dict:
    import control
    import numba
    import scipy

    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "numba_threads": numba.get_num_threads(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "control": control.__version__,
        "load_average_at_start": load_average(),
    }


# --------------------------------------------------------------------------- python-control


def control_response(sim: Simulation, sample_times: np.ndarray) -> tuple[float, object, int]:
    """Run ``sim`` with python-control's ``input_output_response``: wall s, response, calls.

    The update function calls the compiled ``rhs``. python-control has no events, so the
    stick/slip modes are refreshed by calling ``post_step`` on a copy of the state at every
    evaluation (and a stuck ram's velocity is taken as zero there): an approximation of the
    hybrid system, since the adaptive solver's trial evaluations switch the modes too.
    """
    import control

    kernels = sim.kernels
    mode = sim.mode_vector()
    p = sim.parameter_vector()
    dy = np.empty(sim.n_states)
    calls = [0]

    def update(t, x, u, params):
        calls[0] += 1
        y = np.array(x, dtype=float)
        kernels.post_step(t, y, mode, p)
        if mode[model.MODE_STUCK] != 0.0:
            y[model.VELOCITY] = 0.0
        kernels.rhs(t, y, mode, p, dy)
        return dy.copy()

    system = control.nlsys(
        update,
        None,
        inputs=0,
        outputs=sim.n_states,
        states=sim.n_states,
        name="phact_fig3_14",
    )
    x0 = sim.state_vector()
    options = {"rtol": ADAPTIVE_RTOL, "atol": ADAPTIVE_RTOL * sim.state_scale()}
    start = time.perf_counter()
    response = control.input_output_response(
        system, sample_times, 0.0, x0, solve_ivp_method="RK45", solve_ivp_kwargs=options
    )
    wall = time.perf_counter() - start
    return wall, response, calls[0]


# --------------------------------------------------------------------------- plain-Python worker


def lsoda_worker(spec: dict) -> dict:
    """In a NUMBA_DISABLE_JIT=1 process: LSODA on plain-Python kernels, nominal and batch."""
    import numba

    sim = build_simulation()
    kernels = sim.kernels
    plain = not hasattr(kernels.rhs, "py_func")
    solver, recording = lsoda_solver()
    best, result = best_of(lambda: sim.run(DURATION, solver, recording), spec["repeats"])
    batch_walls = []
    for supply_scale, mass_scale in spec["scales"]:
        member = build_simulation(supply_scale, mass_scale)
        wall, _ = best_of(lambda m=member: m.run(DURATION, solver, recording), 1)
        batch_walls.append(wall)
    return {
        "jit_disabled": bool(numba.config.DISABLE_JIT),
        "kernels_plain_python": plain,
        "rhs_type": type(kernels.rhs).__name__,
        "best_wall": best,
        "time": result.time.tolist(),
        "position": result["position"].tolist(),
        "batch_walls": batch_walls,
    }


def run_lsoda_worker(settings: Settings, scales: list) -> dict:
    spec = {
        "repeats": settings.adaptive_repeats,
        "scales": spread_subset(scales, settings.adaptive_batch_runs),
    }
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    completed = subprocess.run(
        [sys.executable, str(Path(__file__).resolve()), "--lsoda-worker", json.dumps(spec)],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    if completed.returncode != 0:
        raise RuntimeError(f"plain-Python LSODA worker failed:\n{completed.stderr}")
    return json.loads(completed.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- the benchmark


def benchmark(settings: Settings, log: Callable[[str], None]) -> Report:
    machine = machine_info()
    sim = build_simulation()
    dt = sim.default_step()
    stroke = 2.0 * sim.actuator.half_stroke
    report = Report(
        machine,
        {
            "name": "Fig. 3-14 closed-loop position step, k_x = 1.7, damper installed",
            "parameter_set": THESIS_SET,
            "payload_mass_kg": sim.load.mass,
            "command_m": sim.controller.signal.amplitude,
            "command_start_s": COMMAND_START,
            "duration_s": DURATION,
            "default_step_s": dt,
            "stroke_m": stroke,
            "quick": settings is QUICK,
        },
    )
    info = report.info

    log("compiling the RK4 engine (single run)...")
    start = time.perf_counter()
    sim.run(DURATION)
    info["compile_rk4_single_s"] = time.perf_counter() - start

    log("tight-tolerance reference (SciPy LSODA, rtol 1e-10, compiled kernels)...")
    start = time.perf_counter()
    sim.run(0.01, ScipyReference(rtol=1e-6))
    info["compile_kernels_for_python_calls_s"] = time.perf_counter() - start
    fine = sim.run(DURATION, ScipyReference(rtol=REFERENCE_RTOL), Recording(interval=dt / 2))
    coarse_wall, _ = best_of(
        lambda: sim.run(
            DURATION, ScipyReference(rtol=REFERENCE_RTOL), Recording(interval=SAMPLE_INTERVAL)
        ),
        1,
    )
    check = sim.run(DURATION, ScipyReference("DOP853", 1e-12), Recording(interval=dt / 2))
    ref_t, ref_x = fine.time, fine["position"]
    info["reference_wall_s"] = coarse_wall
    info["reference_dop853_1e-12_difference_percent_stroke"] = max_error_percent(
        check.time, check["position"], ref_t, ref_x, stroke
    )

    log("RK4 single run...")
    rk4_wall, _ = best_of(lambda: sim.run(DURATION), settings.rk4_repeats)
    rk4_rtf = DURATION / rk4_wall
    info["rk4_steps_per_run"] = round(DURATION / dt)
    info["rk4_ns_per_step"] = rk4_wall / round(DURATION / dt) * 1e9

    log("RK4 step trade-off...")
    rk4_error = math.nan
    for factor in STEP_FACTORS:
        step = factor * dt
        trace = sim.run(DURATION, RK4(step=step), Recording(interval=step))
        error = max_error_percent(trace.time, trace["position"], ref_t, ref_x, stroke)
        wall, _ = best_of(lambda s=step: sim.run(DURATION, RK4(step=s)), settings.rk4_repeats)
        if factor == 1.0:
            rk4_error = error
        report.steps.append(
            {
                "factor": factor,
                "step_s": step,
                "real_time_factor": DURATION / wall,
                "error_percent_stroke": error,
                "passed": error < TARGET_ERROR,
            }
        )

    log("python-control input_output_response...")
    sample_times = np.arange(0.0, DURATION + 0.5 * SAMPLE_INTERVAL, SAMPLE_INTERVAL)
    control_response(sim, sample_times)
    control_walls, control_calls = [], 0
    for _ in range(settings.adaptive_repeats):
        wall, response, control_calls = control_response(sim, sample_times)
        control_walls.append(wall)
    control_rtf = DURATION / min(control_walls)
    control_error = max_error_percent(
        response.time, response.states[model.POSITION], ref_t, ref_x, stroke
    )
    info["control_rhs_calls_per_run"] = control_calls

    log(f"batch of {settings.batch_size} parameter sets...")
    scales = batch_scales(settings.batch_size)
    start = time.perf_counter()
    members = [build_simulation(s, m) for s, m in scales]
    info["batch_setup_s"] = time.perf_counter() - start
    batch_step = min(m.default_step() for m in members)
    info["batch_step_s"] = batch_step
    info["batch_default_steps_s"] = [
        min(m.default_step() for m in members),
        max(m.default_step() for m in members),
    ]
    batch_solver = RK4(step=batch_step)
    batch_recording = Recording(interval=BATCH_RECORD_INTERVAL)
    start = time.perf_counter()
    run_batch(members[:2], DURATION, batch_solver, recording=batch_recording)
    info["compile_rk4_batch_s"] = time.perf_counter() - start
    batch_wall, results = best_of(
        lambda: run_batch(members, DURATION, batch_solver, recording=batch_recording),
        settings.batch_repeats,
    )
    batch_throughput = settings.batch_size * DURATION / batch_wall
    info["batch_final_time_range_s"] = [
        min(float(r.time[-1]) for r in results),
        max(float(r.time[-1]) for r in results),
    ]
    serial = members[: settings.serial_runs]

    def serial_loop():
        for member in serial:
            member.run(DURATION, batch_solver, batch_recording)

    serial_wall, _ = best_of(serial_loop, 3)
    serial_throughput = len(serial) * DURATION / serial_wall
    info["rk4_serial_loop_throughput"] = serial_throughput
    info["batch_parallel_speedup"] = batch_throughput / serial_throughput
    batch_steps = round(DURATION / batch_step)
    info["rk4_batch_ns_per_step_per_core"] = (
        batch_wall * (os.cpu_count() or 1) / (settings.batch_size * batch_steps) * 1e9
    )
    info["rk4_serial_ns_per_step"] = serial_wall / (len(serial) * batch_steps) * 1e9

    control_batch = []
    for supply_scale, mass_scale in spread_subset(scales, settings.adaptive_batch_runs):
        wall, _, _ = control_response(build_simulation(supply_scale, mass_scale), sample_times)
        control_batch.append(wall)
    control_throughput = DURATION / float(np.mean(control_batch))

    log("plain-Python LSODA (subprocess, NUMBA_DISABLE_JIT=1)...")
    worker = run_lsoda_worker(settings, scales)
    if not (worker["jit_disabled"] and worker["kernels_plain_python"]):
        report.notes.append("WARNING: the LSODA worker's kernels were not plain Python.")
    lsoda_rtf = DURATION / worker["best_wall"]
    lsoda_error = max_error_percent(worker["time"], worker["position"], ref_t, ref_x, stroke)
    lsoda_throughput = DURATION / float(np.mean(worker["batch_walls"]))
    info["lsoda_worker_rhs_type"] = worker["rhs_type"]

    report.add(
        "rk4_real_time_factor",
        "RK4 compiled, single run",
        rk4_rtf,
        "sim s / wall s",
        f">= {TARGET_REAL_TIME:g}",
        rk4_rtf >= TARGET_REAL_TIME,
        f"best of {settings.rk4_repeats}, compile excluded",
    )
    report.add(
        "lsoda_real_time_factor",
        "LSODA, plain-Python rhs",
        lsoda_rtf,
        "sim s / wall s",
        note=f"RK4 is {rk4_rtf / lsoda_rtf:.0f}x faster",
    )
    report.add(
        "control_real_time_factor",
        "python-control, compiled rhs",
        control_rtf,
        "sim s / wall s",
        note=f"RK4 is {rk4_rtf / control_rtf:.0f}x faster; approximate",
    )
    report.add(
        "rk4_batch_throughput",
        f"RK4 run_batch, {settings.batch_size} sets",
        batch_throughput,
        "sim s / wall s",
        f">= {TARGET_THROUGHPUT:g}",
        batch_throughput >= TARGET_THROUGHPUT,
        f"best of {settings.batch_repeats}, {os.cpu_count()} cores",
    )
    report.add(
        "lsoda_batch_throughput",
        "LSODA, plain-Python rhs, batch",
        lsoda_throughput,
        "sim s / wall s",
        note=f"EXTRAPOLATED ({len(worker['batch_walls'])} runs, 1 process); "
        f"RK4 batch {batch_throughput / lsoda_throughput:.0f}x faster",
    )
    report.add(
        "control_batch_throughput",
        "python-control, batch",
        control_throughput,
        "sim s / wall s",
        note=f"EXTRAPOLATED ({len(control_batch)} runs, 1 process); "
        f"RK4 batch {batch_throughput / control_throughput:.0f}x faster",
    )
    report.add(
        "rk4_error",
        "RK4 error, default step",
        rk4_error,
        "% stroke",
        f"< {TARGET_ERROR:g}",
        rk4_error < TARGET_ERROR,
        "max |x - x_ref|, every step",
    )
    report.add(
        "lsoda_error",
        "LSODA plain-Python error",
        lsoda_error,
        "% stroke",
        note=f"rtol {ADAPTIVE_RTOL:g}, events located",
    )
    report.add(
        "control_error",
        "python-control error",
        control_error,
        "% stroke",
        note="APPROXIMATE: no events, modes per call",
    )

    report.notes += [
        f"Scenario: {report.scenario['name']}, {DURATION:g} s simulated, thesis payload "
        f"{sim.load.mass:.3g} kg, command {sim.controller.signal.amplitude * 1e3:.2f} mm at "
        f"t = {COMMAND_START:g} s. Default RK4 step {dt * 1e6:.1f} us.",
        f"Reference: ScipyReference(LSODA, rtol={REFERENCE_RTOL:g}) on the compiled kernels, "
        f"with stick/slip events located; against DOP853 at rtol 1e-12 it differs by "
        f"{info['reference_dop853_1e-12_difference_percent_stroke']:.1e} % of the stroke.",
        f"Batch: supply pressure +-{SUPPLY_SPREAD:.0%} and payload mass +-{MASS_SPREAD:.0%} "
        f"(uniform, seed {BATCH_SEED}), record every {BATCH_RECORD_INTERVAL * 1e3:g} ms, step "
        f"= the smallest member default step ({batch_step * 1e6:.1f} us) so that every member "
        f"runs at or below its own default step.",
        f"LSODA: solve_ivp(method='LSODA', rtol={ADAPTIVE_RTOL:g}, atol=rtol x state scale) "
        "through ScipyReference in a subprocess with NUMBA_DISABLE_JIT=1, so every phact "
        f"kernel is plain Python (rhs is a {worker['rhs_type']}); stick/slip by events.",
        f"python-control: nlsys whose update function calls the compiled rhs; "
        f"input_output_response with RK45, rtol {ADAPTIVE_RTOL:g}. It has NO event "
        "mechanism: each call runs post_step on a copy of the state to refresh the "
        "stick/slip modes (a stuck ram's velocity taken as zero), so the solver's trial "
        "evaluations switch modes and switching instants are not located. This is an "
        "APPROXIMATION of the hybrid system; its error is mostly stick/slip timing.",
        "Batch throughputs of LSODA and python-control are EXTRAPOLATED: simulated seconds "
        "over the mean wall time of a few runs spread across the batch, one process (two "
        "processes on two cores would at best double them).",
    ]
    machine["load_average_at_end"] = load_average()
    return report


# --------------------------------------------------------------------------- output


def format_value(value: float) -> str:
    if not math.isfinite(value):
        return "n/a"
    if value >= 100:
        return f"{value:,.0f}"
    if value >= 1:
        return f"{value:.1f}"
    return f"{value:.2g}" if value >= 1e-3 else f"{value:.1e}"


def verdict(passed: bool | None) -> str:
    return "-" if passed is None else ("PASS" if passed else "FAIL")


def print_report(report: Report) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    console = Console(width=132)
    m = report.machine
    console.print(
        f"Machine: {m['cpu']}, {m['cores']} cores ({m['numba_threads']} numba threads); "
        f"Python {m['python']}, numpy {m['numpy']}, scipy {m['scipy']}, numba {m['numba']}, "
        f"control {m['control']}; load average {m['load_average_at_start']} (start), "
        f"{m['load_average_at_end']} (end)",
        soft_wrap=True,
    )
    table = Table(title="phact core benchmark", box=box.ASCII2)
    for name in ("quantity", "value", "unit", "target", "result", "note"):
        table.add_column(name, justify="right" if name == "value" else "left")
    for row in report.rows:
        table.add_row(
            row.label,
            format_value(row.value),
            row.unit,
            row.target,
            verdict(row.passed),
            row.note,
        )
    console.print(table)
    steps = Table(title="RK4 step trade-off (error vs the reference)", box=box.ASCII2)
    for name in ("step", "x default", "real-time factor", "error, % stroke", "< 0.1 %"):
        steps.add_column(name, justify="right")
    for entry in report.steps:
        steps.add_row(
            f"{entry['step_s'] * 1e6:.1f} us",
            f"{entry['factor']:g}",
            format_value(entry["real_time_factor"]),
            format_value(entry["error_percent_stroke"]),
            verdict(entry["passed"]),
        )
    console.print(steps)
    i = report.info
    console.print(
        f"Compile (excluded above): RK4 single {i['compile_rk4_single_s']:.1f} s, RK4 batch "
        f"{i['compile_rk4_batch_s']:.1f} s, kernels for Python calls "
        f"{i['compile_kernels_for_python_calls_s']:.1f} s. RK4 {i['rk4_ns_per_step']:.0f} "
        f"ns/step ({i['rk4_steps_per_run']} steps per run). Batch step: serial loop of "
        f"Simulation.run {format_value(i['rk4_serial_loop_throughput'])} sim s / wall s "
        f"({i['rk4_serial_ns_per_step']:.0f} ns/step), run_batch "
        f"{i['batch_parallel_speedup']:.2f}x that "
        f"({i['rk4_batch_ns_per_step_per_core']:.0f} ns/step/core); reference run "
        f"{i['reference_wall_s']:.2f} s; "
        f"python-control {i['control_rhs_calls_per_run']} rhs calls per run.",
        soft_wrap=True,
    )
    for note in report.notes:
        console.print(f"- {note}", soft_wrap=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="few repeats, 100-run batch")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write the numbers as JSON")
    parser.add_argument("--lsoda-worker", metavar="SPEC", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.lsoda_worker is not None:
        print(json.dumps(lsoda_worker(json.loads(args.lsoda_worker))))
        return 0
    settings = QUICK if args.quick else FULL
    start = time.perf_counter()
    report = benchmark(settings, lambda message: print(message, file=sys.stderr, flush=True))
    report.info["benchmark_wall_s"] = time.perf_counter() - start
    print_report(report)
    if args.json is not None:
        args.json.write_text(json.dumps(report.as_json(), indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
