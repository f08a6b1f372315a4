"""Speed and accuracy of phact's compiled RK4 against what a user would otherwise write.

The entry point of the core benchmark (Fig. 3-14, ``fig3_14.py``): phact's single run, batch
and step trade-off; the hand-written numpy/SciPy LSODA model (``handwritten_model.py``),
single and batch in one process and in one process per core, and python-control
(``baselines.py``); the ratios and the issue's targets; how the batch cost grows with size
and duration (``scaling.py``); and the cold compile time (``cold_start.py``). Also, each
with its target: the ns per RK4 step of the specialized system against the one system
(``per_step.py``), the batch against the single run, the commands' start (``startup.py``),
the rig set against the thesis set (``rig_speed.py``); with ``--all``, what a first run
compiles (``compile_time.py``) and ``phact reproduce`` from empty caches and warm, with each
reproduction's time (``reproduce_profile.py``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import baselines
import cold_start
import compile_time
import handwritten_model as hand
import numpy as np
import per_step
import reproduce_profile
import rig_speed
import scaling as scaling_module
import startup
import sweeps
from fig3_14 import (
    ADAPTIVE_RTOL,
    BATCH_RECORD_INTERVAL,
    BATCH_SEED,
    COMMAND_START,
    DURATION,
    MASS_SPREAD,
    REFERENCE_RTOL,
    SAMPLE_INTERVAL,
    SUPPLY_SPREAD,
    batch_scales,
    build_simulation,
    spread_subset,
)
from timing import best_of, load_average, machine_info, max_error_percent

from phact.engine import RK4, Recording, ScipyReference
from phact.engine.threads import batch_threads
from phact.parameters import THESIS_SET
from phact.simulation import run_batch

STEP_FACTORS = (0.5, 1.0, 2.0, 4.0, 8.0)
"""RK4 steps of the trade-off table, as multiples of the default step."""

TARGET_REAL_TIME = 2000.0
"""RK4 single run, simulated s per wall s."""
TARGET_THROUGHPUT = 5000.0
"""RK4 run_batch, simulated s per wall s (on this machine's 2 cores)."""
TARGET_VS_HANDWRITTEN = 10.0
"""RK4 single run over the hand-written LSODA single run."""
TARGET_BATCH_VS_HANDWRITTEN = 20.0
"""RK4 run_batch over the hand-written LSODA batch in one process."""
TARGET_VS_CONTROL = 50.0
"""RK4 single run over python-control."""
TARGET_ERROR = 0.1
"""RK4 max position error at the default step, % of the stroke."""
TARGET_BATCH_VS_SINGLE = 1.8
"""RK4 run_batch throughput over the single run's real-time factor, on 2 idle cores."""


@dataclass(frozen=True)
class Settings:
    """Repeat counts and sizes: the full run or the ``--quick`` smoke check."""

    rk4_repeats: int
    batch_size: int
    batch_repeats: int
    serial_runs: int
    control_repeats: int
    control_batch_runs: int
    handwritten_repeats: int
    scaling_sizes: tuple[int, ...]
    scaling_durations: tuple[float, ...]
    scaling_duration_batch: int
    map_points: int
    sweep_members: int
    per_step_repeats: int
    startup_repeats: int
    rig_repeats: int


FULL = Settings(
    rk4_repeats=30,
    batch_size=1000,
    batch_repeats=7,
    serial_runs=100,
    control_repeats=5,
    control_batch_runs=8,
    handwritten_repeats=20,
    scaling_sizes=scaling_module.SIZES,
    scaling_durations=scaling_module.DURATIONS,
    scaling_duration_batch=scaling_module.DURATION_BATCH,
    map_points=sweeps.MAP_POINTS,
    sweep_members=sweeps.SWEEP_MEMBERS,
    per_step_repeats=per_step.REPEATS,
    startup_repeats=startup.REPEATS,
    rig_repeats=rig_speed.REPEATS,
)
QUICK = Settings(
    rk4_repeats=5,
    batch_size=100,
    batch_repeats=2,
    serial_runs=20,
    control_repeats=2,
    control_batch_runs=3,
    handwritten_repeats=5,
    scaling_sizes=scaling_module.SIZES[:3],
    scaling_durations=scaling_module.DURATIONS[:3],
    scaling_duration_batch=100,
    map_points=20,
    sweep_members=10_000,
    per_step_repeats=50,
    startup_repeats=1,
    rig_repeats=2,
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
    scaling: dict = field(default_factory=dict)
    cold_start: dict = field(default_factory=dict)
    sweeps: dict = field(default_factory=dict)
    per_step: dict = field(default_factory=dict)
    startup: dict = field(default_factory=dict)
    rig: dict = field(default_factory=dict)
    compile: dict = field(default_factory=dict)
    reproduce: dict = field(default_factory=dict)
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
            "scaling": self.scaling,
            "cold_start": self.cold_start,
            "sweeps": self.sweeps,
            "per_step": self.per_step,
            "startup": self.startup,
            "rig": self.rig,
            "compile": self.compile,
            "reproduce": self.reproduce,
            "info": self.info,
            "notes": self.notes,
        }


def at_least(report: Report, key: str, label: str, value: float, unit: str, target: float,
             note: str) -> None:
    """A row with a ">= target" verdict."""
    report.add(key, label, value, unit, f">= {target:g}", value >= target, note)


def at_most(report: Report, key: str, label: str, value: float, unit: str, target: float,
            note: str) -> None:
    """A row with a "<= target" verdict."""
    report.add(key, label, value, unit, f"<= {target:g}", value <= target, note)


# --------------------------------------------------------------------------- the benchmark


def benchmark(settings: Settings, log: Callable[[str], None], large: bool = False,
              everything: bool = False) -> Report:
    machine = machine_info()
    cores = machine["cores"]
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
    baselines.control_response(sim, sample_times)
    control_walls, control_calls = [], 0
    for _ in range(settings.control_repeats):
        wall, response, control_calls = baselines.control_response(sim, sample_times)
        control_walls.append(wall)
    control_rtf = DURATION / min(control_walls)
    control_error = max_error_percent(response.time, response.states[0], ref_t, ref_x, stroke)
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
    serial = members[: settings.serial_runs]
    # In turn with the single runs, so that both see the same load: each batch repeat, then
    # the same members one Simulation.run at a time (the serial loop), then the nominal single
    # run a few times over. Wall and CPU time (every thread's) of each; the load takes wall
    # time from a process, hardly its CPU time.
    batch_wall = serial_wall = small_batch_wall = math.inf
    batch_cpu = serial_cpu = single_cpu = math.inf
    threads_used = []
    for _ in range(settings.batch_repeats):
        threads_used.append(batch_threads(settings.batch_size))
        wall, cpu = time.perf_counter(), time.process_time()
        results = run_batch(members, DURATION, batch_solver, recording=batch_recording)
        batch_wall = min(batch_wall, time.perf_counter() - wall)
        batch_cpu = min(batch_cpu, time.process_time() - cpu)
        wall = time.perf_counter()  # the same members as a batch, for the same-load ratio
        run_batch(serial, DURATION, batch_solver, recording=batch_recording)
        small_batch_wall = min(small_batch_wall, time.perf_counter() - wall)
        wall, cpu = time.perf_counter(), time.process_time()
        for member in serial:
            member.run(DURATION, batch_solver, batch_recording)
        serial_wall = min(serial_wall, time.perf_counter() - wall)
        serial_cpu = min(serial_cpu, time.process_time() - cpu)
        cpu = time.process_time()
        for _ in range(settings.serial_runs):
            sim.run(DURATION)
        single_cpu = min(single_cpu, (time.process_time() - cpu) / settings.serial_runs)
    batch_throughput = settings.batch_size * DURATION / batch_wall
    serial_throughput = len(serial) * DURATION / serial_wall
    info["batch_threads"] = threads_used
    info["rk4_serial_loop_throughput"] = serial_throughput
    # The batch of the serial loop's own members: the same work, so the same exposure to the
    # load (a longer run sees fewer quiet moments, and best-of favours the shorter).
    info["batch_parallel_speedup"] = len(serial) * DURATION / small_batch_wall / serial_throughput
    info["batch_cpu_per_sim_s"] = batch_cpu / (settings.batch_size * DURATION)
    info["serial_cpu_per_sim_s"] = serial_cpu / (len(serial) * DURATION)
    info["single_cpu_per_sim_s"] = single_cpu / DURATION
    # On ``cores`` idle cores the batch would run cores x (CPU per simulated second of the
    # single run / of the batch) times the single run: what the cores give when they are free.
    info["batch_vs_single_idle_estimate"] = cores * (
        info["single_cpu_per_sim_s"] / info["batch_cpu_per_sim_s"])
    info["batch_final_time_range_s"] = [
        min(float(r.time[-1]) for r in results),
        max(float(r.time[-1]) for r in results),
    ]
    batch_steps = round(DURATION / batch_step)
    info["rk4_batch_ns_per_step_per_core"] = (
        batch_wall * cores / (settings.batch_size * batch_steps) * 1e9
    )
    info["rk4_serial_ns_per_step"] = serial_wall / (len(serial) * batch_steps) * 1e9

    control_batch = []
    for supply_scale, mass_scale in spread_subset(scales, settings.control_batch_runs):
        wall, _, _ = baselines.control_response(
            build_simulation(supply_scale, mass_scale), sample_times
        )
        control_batch.append(wall)
    control_throughput = DURATION / float(np.mean(control_batch))

    log("hand-written LSODA model, single run...")
    baselines.check_same_case(hand.thesis_values(), sim)
    hand_wall, hand_run = baselines.handwritten_single(settings.handwritten_repeats)
    hand_rtf = DURATION / hand_wall
    hand_errors = hand.compare(hand_run, ref_t, ref_x, stroke)
    info["handwritten_rhs_calls_per_run"] = hand_run.rhs_calls
    info["handwritten_final_error_m"] = hand_errors["final_error_m"]
    info["handwritten_max_error_m"] = hand_errors["max_error_m"]
    odeint_wall, odeint_run = baselines.handwritten_single(
        settings.handwritten_repeats, hand.simulate_odeint
    )
    odeint_rtf = DURATION / odeint_wall
    info["handwritten_odeint_rhs_calls_per_run"] = odeint_run.rhs_calls
    info["handwritten_odeint_error_percent_stroke"] = hand.compare(
        odeint_run, ref_t, ref_x, stroke
    )["max_error_percent_stroke"]

    log(f"hand-written LSODA model, batch of {settings.batch_size}, 1 process...")
    hand_values = [hand.thesis_values(s, m) for s, m in scales]
    for member_values, member in zip(
        spread_subset(hand_values, 5), spread_subset(members, 5), strict=True
    ):
        baselines.check_same_case(member_values, member)
    hand_batch_wall, hand_positions = baselines.handwritten_batch(hand_values)
    hand_batch_throughput = settings.batch_size * DURATION / hand_batch_wall
    log(f"hand-written LSODA model, batch of {settings.batch_size}, {cores} processes...")
    pool_wall, pool_startup, pool_positions = baselines.handwritten_batch_processes(
        hand_values, cores
    )
    pool_throughput = settings.batch_size * DURATION / pool_wall
    info["handwritten_pool_startup_s"] = pool_startup
    info["handwritten_pool_same_as_one_process"] = all(
        np.array_equal(a, b) for a, b in zip(hand_positions, pool_positions, strict=True)
    )
    hand_times = np.arange(0.0, DURATION + 0.5 * BATCH_RECORD_INTERVAL, BATCH_RECORD_INTERVAL)
    info["handwritten_batch_vs_rk4_max_difference_percent_stroke"] = max(
        max_error_percent(hand_times, x, r.time, r["position"], stroke)
        for x, r in zip(hand_positions, results, strict=True)
    )

    log("ns per RK4 step, the specialized system and the one system in turn...")
    report.per_step = per_step.measure(settings.per_step_repeats)
    log("the rig set against the thesis set...")
    report.rig = rig_speed.measure(settings.rig_repeats)
    log("phact --help and phact parameters, fresh processes...")
    report.machine["load_average_before_startup"] = load_average()
    report.startup = startup.measure(settings.startup_repeats)

    log("batch scaling with size and duration...")
    sizes = settings.scaling_sizes
    if large:
        sizes = (*sizes, scaling_module.LARGE_SIZE)
    report.machine["load_average_before_scaling"] = load_average()
    report.scaling = scaling_module.run_scaling(
        sizes, settings.scaling_durations, settings.scaling_duration_batch, log
    )

    log(f"impedance map, {settings.map_points} x {settings.map_points}...")
    report.sweeps["impedance_map"] = sweeps.impedance_map_timing(settings.map_points)
    log(f"summary sweep of {settings.sweep_members:,} runs, in a fresh process...")
    report.sweeps["summary_sweep"] = sweeps.summary_sweep(settings.sweep_members)

    log("cold start: a fresh process with empty caches...")
    report.machine["load_average_before_cold_start"] = load_average()
    report.cold_start = cold_start.measure_cold_start()
    if everything:
        log("compile time from empty caches (compile_time.py), fresh processes...")
        report.machine["load_average_before_compile"] = load_average()
        report.compile = compile_time.measure()
        log("phact reproduce from empty caches and warm, then each reproduction...")
        report.machine["load_average_before_reproduce"] = load_average()
        report.reproduce = {"command": reproduce_profile.whole_command(),
                            "entries": reproduce_profile.per_entry()}

    at_least(report, "rk4_real_time_factor", "RK4 compiled, single run", rk4_rtf,
             "sim s / wall s", TARGET_REAL_TIME,
             f"best of {settings.rk4_repeats}, compile excluded")
    report.add("handwritten_real_time_factor", "hand-written LSODA, single run", hand_rtf,
               "sim s / wall s",
               note=f"best of {settings.handwritten_repeats}; numpy/SciPy, tanh friction, "
               "no events")
    report.add("handwritten_odeint_real_time_factor", "hand-written, odeint, single run",
               odeint_rtf, "sim s / wall s",
               note="same rhs and tolerances; odeint runs LSODA in Fortran (no target)")
    report.add("control_real_time_factor", "python-control, compiled rhs", control_rtf,
               "sim s / wall s", note=f"best of {settings.control_repeats}; approximate")
    at_least(report, "rk4_batch_throughput", f"RK4 run_batch, {settings.batch_size} sets",
             batch_throughput, "sim s / wall s", TARGET_THROUGHPUT,
             f"best of {settings.batch_repeats}, {cores} cores")
    report.add("handwritten_batch_throughput", "hand-written LSODA batch, 1 process",
               hand_batch_throughput, "sim s / wall s",
               note=f"MEASURED: all {settings.batch_size} members in turn, once")
    report.add("handwritten_pool_throughput",
               f"hand-written LSODA batch, {cores} processes", pool_throughput,
               "sim s / wall s",
               note=f"MEASURED: all {settings.batch_size}, Pool.map, once; pool start "
               f"{pool_startup:.1f} s excluded")
    report.add("control_batch_throughput", "python-control, batch", control_throughput,
               "sim s / wall s",
               note=f"EXTRAPOLATED ({len(control_batch)} runs, 1 process)")
    at_least(report, "ratio_single_vs_handwritten", "RK4 single / hand-written single",
             rk4_rtf / hand_rtf, "x", TARGET_VS_HANDWRITTEN, "real-time factors")
    report.add("ratio_single_vs_odeint", "RK4 single / hand-written odeint",
               rk4_rtf / odeint_rtf, "x", note="real-time factors (no target)")
    at_least(report, "ratio_batch_vs_handwritten", "RK4 batch / hand-written, 1 process",
             batch_throughput / hand_batch_throughput, "x", TARGET_BATCH_VS_HANDWRITTEN,
             "throughputs")
    report.add("ratio_batch_vs_handwritten_pool",
               f"RK4 batch / hand-written, {cores} processes",
               batch_throughput / pool_throughput, "x", note="throughputs")
    at_least(report, "ratio_single_vs_control", "RK4 single / python-control",
             rk4_rtf / control_rtf, "x", TARGET_VS_CONTROL, "real-time factors")
    at_least(report, "ratio_batch_vs_serial", "RK4 batch / its runs one by one",
             info["batch_parallel_speedup"], "x", 1.0,
             f"the same {len(serial)} runs, in turn; threads {min(threads_used)}-"
             f"{max(threads_used)} of {cores} (the free cores)")
    at_least(report, "ratio_batch_vs_single_idle", "RK4 batch / single, idle estimate",
             info["batch_vs_single_idle_estimate"], "x", TARGET_BATCH_VS_SINGLE,
             f"{cores} cores x single CPU per sim s / batch CPU per sim s")
    steps = report.per_step
    for name, label in (("specialized", "thesis composition"), ("one system", "one system")):
        figures = steps[name]
        value = figures["run_ns_per_step"]
        note = (f"integrator alone {figures['integrator_ns_per_step']:.0f}, rhs "
                f"{figures['rhs_ns']:.0f} ns")
        if name == "specialized":
            at_most(report, "rk4_ns_per_step", f"RK4 step, {label} (whole run)", value, "ns",
                    per_step.TARGET_NS_PER_STEP, note + f"; identical: {steps['identical']}")
        else:
            report.add("rk4_ns_per_step_one_system", f"RK4 step, {label} (whole run)", value,
                       "ns", note=note + "; every other composition runs here")
    for label, result in report.startup.items():
        key = "startup_" + label.split()[1].strip("-")
        at_most(report, key, label, result["best_s"], "s", startup.TARGET_S,
                f"warm, best of {len(result['walls_s'])}; imports "
                f"{', '.join(result['imported']) or 'none of the heavy ones'}")
        at_most(report, key + "_cpu", f"{label}, CPU (idle estimate)", result["best_cpu_s"],
                "s", startup.TARGET_S, "its process's user + system time")
    rig = report.rig
    at_most(report, "rig_vs_thesis", "rig / thesis set per simulated s", rig["ratio"], "x",
            rig_speed.TARGET_RATIO, f"Fig. 3-14 at k_x = {rig['gain']:g}; steps "
            + " and ".join(f"{v * 1e6:.0f}" for v in rig["default_step_s"].values()) + " us")
    at_most(report, "rig_error", "rig error against the reference",
            rig["rig_error_percent_stroke"], "% stroke", rig_speed.TARGET_ERROR,
            f"ScipyReference(rtol={rig_speed.REFERENCE_RTOL:g})")
    if report.reproduce:
        command = report.reproduce["command"]
        at_most(report, "reproduce_first", "phact reproduce, empty caches", command["first_s"],
                "s", reproduce_profile.TARGET_FIRST_S, "fresh process, whole report")
        at_most(report, "reproduce_warm", "phact reproduce, warm", command["warm_s"], "s",
                reproduce_profile.TARGET_WARM_S,
                f"metrics.json equal to the first: {command['metrics_equal']}")
    impedance = report.sweeps["impedance_map"]
    full_map = impedance["points"] == sweeps.MAP_POINTS
    report.add("impedance_map_wall", f"impedance map {impedance['points']} x "
               f"{impedance['points']}", impedance["wall_s"], "s",
               f"<= {sweeps.TARGET_MAP_WALL:g}" if full_map else "-",
               impedance["wall_s"] <= sweeps.TARGET_MAP_WALL if full_map else None,
               f"{impedance['ms_per_test']:.2f} ms per {impedance['test_duration_s']:g} s "
               "step-force test, fits included")
    sweep = report.sweeps["summary_sweep"]
    full_sweep = sweep["members"] == sweeps.SWEEP_MEMBERS
    report.add("summary_sweep_memory", f"summary sweep of {sweep['members']:,}, peak memory",
               sweep["peak_resident_bytes"] / 1e9, "GB",
               f"< {sweeps.TARGET_SWEEP_MEMORY / 1e9:g}" if full_sweep else "-",
               sweep["peak_resident_bytes"] < sweeps.TARGET_SWEEP_MEMORY if full_sweep
               else None,
               f"whole process; the summaries {sweep['summary_bytes'] / 1e6:.1f} MB "
               f"({sweep['figures_per_run']} per run); {sweep['wall_s']:.1f} s")
    report.add("summary_sweep_throughput", f"summary sweep of {sweep['members']:,}",
               sweep["throughput"], "sim s / wall s", note="summarize_batch, chunks of 4096")
    report.add("rk4_error", "RK4 error, default step", rk4_error, "% stroke",
               f"< {TARGET_ERROR:g}", rk4_error < TARGET_ERROR, "max |x - x_ref|, every step")
    report.add("handwritten_error", "hand-written LSODA error",
               hand_errors["max_error_percent_stroke"], "% stroke",
               note=f"NO STICTION: no limit cycle; final {hand_errors['final_error_m'] * 1e3:.1f}"
               " mm off")
    report.add("control_error", "python-control error", control_error, "% stroke",
               note="APPROXIMATE: no events, modes per call")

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
        "Hand-written LSODA (benchmarks/handwritten_model.py): the five state equations as one "
        "plain Python rhs(t, y) over float constants, friction F_slip tanh(v / 1 mm/s), no "
        f"events, no end stops, solve_ivp(method='LSODA', rtol={ADAPTIVE_RTOL:g}, atol = rtol "
        f"x state scale), t_eval every {SAMPLE_INTERVAL * 1e3:g} ms (single) or "
        f"{BATCH_RECORD_INTERVAL * 1e3:g} ms (batch, as phact's batch records); "
        f"{hand_run.rhs_calls} rhs calls per run. The odeint row runs the same rhs and "
        f"tolerances through scipy.integrate.odeint ({odeint_run.rhs_calls} rhs calls), which "
        "keeps LSODA's stepping in Fortran where solve_ivp takes every step through Python; "
        "the targets are against solve_ivp, as the issue states them. Neither can stick, so "
        "both miss the stiction limit cycle: their error is physics, not tolerance.",
        f"Hand-written batch: every member of phact's batch, measured, not extrapolated: in "
        f"this process, and over a spawned multiprocessing Pool of {cores} workers that have "
        f"imported and run once before the clock starts (its start-up, "
        f"{pool_startup:.1f} s, is left out). Over the batch it differs from phact's RK4 by "
        f"up to {info['handwritten_batch_vs_rk4_max_difference_percent_stroke']:.2f} % of the "
        "stroke.",
        f"python-control: nlsys whose update function calls the compiled rhs; "
        f"input_output_response with RK45, rtol {ADAPTIVE_RTOL:g}. It has NO event "
        "mechanism: each call runs post_step on a copy of the state to refresh the "
        "stick/slip modes (a stuck ram's velocity taken as zero), so the solver's trial "
        "evaluations switch modes and switching instants are not located. This is an "
        "APPROXIMATION of the hybrid system; its error is mostly stick/slip timing. Its batch "
        "throughput is EXTRAPOLATED: 2 s over the mean wall time of a few runs spread across "
        "the batch, one process.",
        f"Scaling: run_batch with Recording(interval=duration), so only 2 samples per member "
        f"are kept (t = 0 and the end); RK4 step {report.scaling['step_s'] * 1e6:.1f} us for "
        "every point (the smallest default step in the spread); members built beforehand "
        f"({report.scaling['member_build_s_per_member'] * 1e3:.2f} ms each, excluded).",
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
        f"{m['load_average_before_startup']} (before the commands), "
        f"{m['load_average_before_scaling']} (before scaling), "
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
    s = report.scaling
    grow = Table(
        title="run_batch cost against batch size and duration (2 samples kept per member)",
        box=box.ASCII2,
    )
    for name in ("members", "duration", "wall s", "sim s / wall s", "ns/member-step/core",
                 "repeats"):
        grow.add_column(name, justify="right")
    for rows in (s["by_size"], s["by_duration"]):
        for row in rows:
            grow.add_row(
                f"{row['size']:,}",
                f"{row['duration_s']:g} s",
                f"{row['wall_s']:.4f}",
                format_value(row["throughput"]),
                f"{row['ns_per_member_step_per_core']:.0f}",
                str(row["repeats"]),
            )
        if rows is s["by_size"]:
            grow.add_section()
    console.print(grow)
    console.print(
        f"Log-log slope of wall time (1.0 is linear): against batch size {s['slope_size']:.2f} "
        f"({s['slope_size_largest_two']:.2f} between the two largest), against duration "
        f"{s['slope_duration']:.2f} ({s['slope_duration_largest_two']:.2f} between the two "
        "longest).",
        soft_wrap=True,
    )
    c = report.cold_start
    console.print(
        f"Cold start, measured in a fresh process ({m['load_average_before_cold_start']} "
        f"load): {cold_start.summary(c)}",
        soft_wrap=True,
    )
    console.print(f"Per RK4 step, in turn in one process:\n{per_step.summary(report.per_step)}",
                  soft_wrap=True)
    console.print(f"Rig: {rig_speed.summary(report.rig)}", soft_wrap=True)
    console.print(f"Commands ({m['load_average_before_startup']} load): "
                  f"{startup.summary(report.startup)}", soft_wrap=True)
    if report.compile:
        console.print(
            f"Compile from empty caches ({m['load_average_before_compile']} load), CPU (wall): "
            + "; ".join(f"{name.replace('_', ' ')} {r['cpu_s']:.1f} s ({r['wall_s']:.1f} s)"
                        for name, r in report.compile.items()), soft_wrap=True)
    if report.reproduce:
        console.print(f"Reproduce ({m['load_average_before_reproduce']} load): "
                      + reproduce_profile.summary(report.reproduce["command"],
                                                  report.reproduce["entries"]), soft_wrap=True)
    i = report.info
    console.print(
        f"Batch against the single run: threads {i['batch_threads']}; CPU per simulated s "
        f"{i['single_cpu_per_sim_s'] * 1e6:.0f} us single run (mean of a loop), "
        f"{i['serial_cpu_per_sim_s'] * 1e6:.0f} us the batch's members one by one, "
        f"{i['batch_cpu_per_sim_s'] * 1e6:.0f} us the batch (every thread's).",
        soft_wrap=True,
    )
    console.print(
        f"Compile in this process (excluded above): RK4 single {i['compile_rk4_single_s']:.1f} "
        f"s, RK4 batch {i['compile_rk4_batch_s']:.1f} s, kernels for Python calls "
        f"{i['compile_kernels_for_python_calls_s']:.1f} s. RK4 {i['rk4_ns_per_step']:.0f} "
        f"ns/step ({i['rk4_steps_per_run']} steps per run). Batch step: serial loop of "
        f"Simulation.run {format_value(i['rk4_serial_loop_throughput'])} sim s / wall s "
        f"({i['rk4_serial_ns_per_step']:.0f} ns/step), run_batch "
        f"{i['batch_parallel_speedup']:.2f}x that "
        f"({i['rk4_batch_ns_per_step_per_core']:.0f} ns/step/core); reference run "
        f"{i['reference_wall_s']:.2f} s; python-control {i['control_rhs_calls_per_run']} rhs "
        f"calls per run; hand-written pool results identical to one process: "
        f"{i['handwritten_pool_same_as_one_process']}.",
        soft_wrap=True,
    )
    for note in report.notes:
        console.print(f"- {note}", soft_wrap=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="few repeats, 100-run batch")
    parser.add_argument("--large", action="store_true",
                        help=f"add a batch of {scaling_module.LARGE_SIZE:,} to the scaling table")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write the numbers as JSON")
    parser.add_argument("--all", action="store_true",
                        help="also the compile from empty caches and phact reproduce, first "
                        "and warm, with each reproduction (several minutes more)")
    parser.add_argument("--plot", type=Path, metavar="PNG",
                        help="scaling plot (default: benchmarks/scaling.png on a full run, "
                        "none with --quick)")
    args = parser.parse_args(argv)
    settings = QUICK if args.quick else FULL
    start = time.perf_counter()
    report = benchmark(
        settings, lambda message: print(message, file=sys.stderr, flush=True), args.large,
        args.all,
    )
    report.info["benchmark_wall_s"] = time.perf_counter() - start
    plot_path = args.plot if args.plot is not None or args.quick else scaling_module.PLOT_PATH
    if plot_path is not None:
        scaling_module.plot(report.scaling, plot_path)
        report.info["scaling_plot"] = str(plot_path)
    print_report(report)
    if plot_path is not None:
        print(f"Scaling plot written to {plot_path}.")
    if args.json is not None:
        args.json.write_text(json.dumps(report.as_json(), indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
