"""Bounded work: runs past the step or memory limit refused before they start, whole files only,
Ctrl-C as exit 130 with what was kept, and an interrupted sweep resumed to the same table."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

import phact.reproduce
import phact.simulation
from phact.cli import app
from phact.cli.common import EXIT_INTERRUPTED
from phact.engine import RK4, Recording, ScipyReference
from phact.engine.limits import (
    DEFAULT_MAX_MEMORY,
    DEFAULT_MAX_STEPS,
    MAX_STEPS_ENV,
    current_limits,
    parse_memory,
    work_limits,
)
from phact.errors import ParameterError, WorkLimitError
from phact.files import atomic_path
from phact.scenario import load_scenario
from phact.sweeps import sweep
from phact.sweeps.checkpoint import checkpoint_folder

ROOT = Path(__file__).resolve().parents[2]
STEP = ROOT / "examples" / "closed_loop_position_step.toml"


def _scenario(tmp_path: Path, duration: str, extra: str = "") -> Path:
    path = tmp_path / "run.toml"
    text = STEP.read_text().replace('duration = "2 s"', f'duration = "{duration}"\n{extra}')
    path.write_text(text)
    return path


def test_the_defaults_are_those_of_the_issue() -> None:
    assert (DEFAULT_MAX_STEPS, DEFAULT_MAX_MEMORY) == (10**8, 10**9)
    assert parse_memory("m", "4 GB") == 4 * 10**9
    assert parse_memory("m", "512 MiB") == 512 * 2**20
    with pytest.raises(ParameterError, match="max_memory"):
        parse_memory("max_memory", "lots")


def test_a_run_of_1e9_seconds_is_refused_at_once_with_its_size(tmp_path, assert_user_error,
                                                              flat) -> None:
    path = _scenario(tmp_path, "1e9 s")
    scenario = load_scenario(path)
    step = RK4().for_run(scenario.simulation.default_step(), 1e9, Recording()).step
    start = time.perf_counter()
    result = CliRunner().invoke(app, ["simulate", str(path), "-o", str(tmp_path / "x.csv")])
    # Refused before it starts: the kernels are compiled already, so this is parsing only
    # (the run itself, 7.7e11 steps, would take weeks).
    assert time.perf_counter() - start < 30.0
    assert_user_error(result, f"{1e9 / step:.3g} steps", "--max-steps", "Shorten the duration")
    assert not (tmp_path / "x.csv").exists()


def test_the_memory_kept_is_counted_and_refused_past_the_limit(tmp_path,
                                                               assert_user_error) -> None:
    # 50 s sampled every 10 us: 5e6 + 2 rows of every channel, 8 bytes each.
    path = _scenario(tmp_path, "50 s", 'record_interval = "10 us"')
    channels = len(load_scenario(path).simulation.output_names())
    kept = (5_000_000 + 2) * channels * 8
    result = CliRunner().invoke(app, ["simulate", str(path), "--max-memory", "100 MB"])
    assert_user_error(result, f"keep {kept / 1e6:.3g} MB", "record_interval", "--max-memory")
    result = CliRunner().invoke(app, ["simulate", str(path), "--max-memory", "lots"])
    assert_user_error(result, "--max-memory", "positive size in bytes")


def test_the_step_limit_is_exact_and_raised_by_the_option(tmp_path) -> None:
    scenario = load_scenario(_scenario(tmp_path, "0.02 s"))
    solver = RK4().for_run(scenario.simulation.default_step(), 0.02, scenario.recording)
    steps = round(0.02 / solver.step)
    with work_limits(max_steps=steps - 1), pytest.raises(WorkLimitError, match="--max-steps"):
        scenario.run()
    with work_limits(max_steps=steps):
        assert scenario.run().time[-1] == pytest.approx(0.02, rel=1e-12)
    assert current_limits().max_steps == DEFAULT_MAX_STEPS  # the block's limit is gone


def test_the_environment_sets_the_limit_and_a_bad_value_is_named(monkeypatch) -> None:
    monkeypatch.setenv(MAX_STEPS_ENV, "2e9")
    assert current_limits().max_steps == 2 * 10**9
    monkeypatch.setenv(MAX_STEPS_ENV, "many")
    with pytest.raises(ParameterError, match=MAX_STEPS_ENV):
        current_limits()


def test_the_adaptive_reference_stops_at_its_evaluation_budget(tmp_path) -> None:
    scenario = load_scenario(_scenario(tmp_path, "0.5 s"))
    with work_limits(max_steps=50), pytest.raises(WorkLimitError, match="200 right-hand"):
        scenario.simulation.run(0.5, ScipyReference(), Recording(samples=10))


def test_a_batch_is_refused_by_its_total_memory(tmp_path) -> None:
    scenario = load_scenario(_scenario(tmp_path, "0.1 s"))
    sims = [scenario.simulation] * 3
    recording = Recording(samples=1000)
    width = len(scenario.simulation.output_names())
    # The default step (about 1.3 ms) is longer than the 0.1 ms asked for: every step is
    # kept, plus the first and last rows, of every channel, 8 bytes each.
    step = RK4().for_run(scenario.simulation.default_step(), 0.1, recording).step
    one = (round(0.1 / step) + 2) * width * 8
    with work_limits(max_memory=int(2.5 * one)), pytest.raises(WorkLimitError, match="3 runs"):
        phact.simulation.run_batch(sims, 0.1, recording=recording)


def test_an_atomic_write_leaves_the_old_file_or_the_whole_new_one(tmp_path) -> None:
    target = tmp_path / "table.csv"
    target.write_text("old\n")
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as partial:
        partial.write_text("half of the new")
        raise KeyboardInterrupt
    assert target.read_text() == "old\n"
    assert list(tmp_path.iterdir()) == [target]  # no partial file left
    with atomic_path(target) as partial:
        partial.write_text("new\n")
    assert target.read_text() == "new\n"
    assert list(tmp_path.iterdir()) == [target]


# ----- sweeps interrupted and resumed ---------------------------------------------------------

VARY = {"load.mass": "uniform(2 kg, 4 kg)", "supply_pressure": "grid(90 psi, 110 psi, 3)"}


def test_an_interrupted_sweep_resumes_to_the_same_table(tmp_path) -> None:
    path = _scenario(tmp_path, "0.05 s")
    whole = sweep(path, VARY, n=4, seed=5, chunk=4)  # 12 runs, 3 chunks
    folder = tmp_path / "runs.csv.resume"
    reports: list[int] = []

    def stop_after_first_chunk(stage: str, done: int, total: int) -> None:
        if stage == "run":
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(path, VARY, n=4, seed=5, chunk=4, checkpoint=folder,
              progress=stop_after_first_chunk)
    assert len(list(folder.glob("rows-*.npy"))) == 1

    def follow(stage: str, done: int, total: int) -> None:
        if stage == "run":
            reports.append(done)

    resumed = sweep(path, VARY, n=4, seed=5, chunk=4, checkpoint=folder, resume=True,
                    progress=follow)
    assert reports == [8, 12]  # only the two chunks left ran
    pd.testing.assert_frame_equal(resumed, whole, check_exact=True)


def _sweep_cli(path: Path, out: Path, *more: str):
    return CliRunner().invoke(app, ["sweep", str(path), "--vary", "load.mass=uniform(2 kg, 4 kg)",
                                    "-n", "12", "--seed", "2", "--chunk", "4", "--out", str(out),
                                    *more])


def test_phact_sweep_ctrl_c_keeps_chunks_and_resume_finishes(tmp_path, monkeypatch,
                                                            flat) -> None:
    path = _scenario(tmp_path, "0.05 s")
    fresh = tmp_path / "fresh.csv"
    assert _sweep_cli(path, fresh).exit_code == 0
    out = tmp_path / "runs.csv"
    original = phact.simulation.summarize_packed
    calls = []

    def interrupted_at_the_third_chunk(work):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return original(work)

    monkeypatch.setattr(phact.simulation, "summarize_packed", interrupted_at_the_third_chunk)
    result = _sweep_cli(path, out)
    assert result.exit_code == EXIT_INTERRUPTED, result.output
    assert "Traceback" not in result.output
    message = flat(result.stderr)
    assert "interrupted:" in message and "8 finished runs kept" in message
    assert "--resume" in message
    assert not out.exists()
    monkeypatch.setattr(phact.simulation, "summarize_packed", original)

    # Another sweep's checkpoint is not mixed in: a changed seed is refused under --resume.
    other = CliRunner().invoke(app, ["sweep", str(path), "--vary",
                                     "load.mass=uniform(2 kg, 4 kg)", "-n", "12", "--seed", "3",
                                     "--chunk", "4", "--out", str(out), "--resume"])
    assert other.exit_code == 2, other.output
    assert "Traceback" not in other.output  # said after the bar of the build that found it
    assert "error: --resume" in flat(other.stderr) and "different sweep" in flat(other.stderr)

    result = _sweep_cli(path, out, "--resume")
    assert result.exit_code == 0, result.output
    assert out.read_text() == fresh.read_text()
    assert not checkpoint_folder(out).exists()


def test_phact_reproduce_ctrl_c_says_what_it_kept(tmp_path, monkeypatch, flat) -> None:
    def interrupted(entry, out_dir):
        raise KeyboardInterrupt

    monkeypatch.setattr(phact.reproduce, "run_entry", interrupted)
    result = CliRunner().invoke(app, ["reproduce", "--only", "table3_2", "-o",
                                      str(tmp_path / "report")])
    assert result.exit_code == EXIT_INTERRUPTED, result.output
    assert "Traceback" not in result.output
    assert "whole figures kept" in flat(result.stderr)
    assert not (tmp_path / "report" / "index.html").exists()


# ----- identify, impedance-map and reproduce: Ctrl-C and the limits ---------------------------


def _record(path: Path, samples: int = 30, interval: float = 1e-3) -> Path:
    """A time series identify accepts: a sine current (excitation), a moving position."""
    rows = "".join(f"{i * interval!r},{math.sin(i / 3.0)!r},{1e-4 * i + 1e-6 * math.cos(i)!r}\n"
                   for i in range(samples))
    path.write_text("time [s],current [mA],position [m]\n" + rows)
    return path


def _identify(record: Path, out: Path, *more: str):
    return CliRunner().invoke(app, ["identify", "thesis1983", str(record), "--free",
                                    "viscous_damping", "--load", "payload:thesis", "--out",
                                    str(out), "--max-evaluations", "1", *more])


def test_phact_identify_ctrl_c_leaves_the_earlier_set_and_no_partial(tmp_path, monkeypatch,
                                                                     flat) -> None:
    import phact.analysis.identify.time_series as time_series

    record = _record(tmp_path / "run.csv")
    out = tmp_path / "fitted.toml"
    out.write_text("# the earlier fit\n")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(time_series, "run_batch", interrupted)  # Ctrl-C during the fit
    result = _identify(record, out)
    assert result.exit_code == EXIT_INTERRUPTED, result.output
    assert "Traceback" not in result.output
    message = flat(result.stderr)
    assert "interrupted:" in message and f"{out} not written" in message
    assert "left as it was" in message
    assert out.read_text() == "# the earlier fit\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fitted.toml", "run.csv"]


def test_phact_identify_ctrl_c_while_writing_leaves_no_half_set(tmp_path, monkeypatch,
                                                                flat) -> None:
    record = _record(tmp_path / "run.csv")
    out = tmp_path / "fitted.toml"
    write_text = Path.write_text

    def half_then_interrupted(self, text, *args, **kwargs):
        if self.name.endswith(".partial"):  # the fitted set's temporary file
            write_text(self, text[: len(text) // 2], *args, **kwargs)
            raise KeyboardInterrupt
        return write_text(self, text, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", half_then_interrupted)
    result = _identify(record, out)
    assert result.exit_code == EXIT_INTERRUPTED, result.output
    assert f"{out} not written" in flat(result.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]  # no file, no partial


def test_phact_identify_is_held_to_the_work_limits(tmp_path, assert_user_error) -> None:
    # 30 samples of 1 ms: a 29 ms replay of at least 29 // 1.3 ms = 22 steps at the default
    # step (about 1.3 ms, and no longer than the sample interval), so 10 steps are too few.
    record = _record(tmp_path / "run.csv")
    result = _identify(record, tmp_path / "f.toml", "--max-steps", "10")
    assert_user_error(result, "more than the limit of 10 steps", "--max-steps")
    # The first misfit keeps 29 ms / 1 ms + 2 = 31 rows of time and position, 8 bytes each.
    result = _identify(record, tmp_path / "f.toml", "--max-memory", "100 B")
    assert_user_error(result, "would keep 496 B", "(31 rows x 2 channels)",
                      "more than the limit of 100 B", "--max-memory")
    result = _identify(record, tmp_path / "f.toml", "--max-steps", "some")
    assert_user_error(result, "--max-steps", "whole number of steps")
    # A record of 30 samples a day apart would replay 29 days, 2.5e6 s: about 2e9 steps of
    # 1.3 ms, refused at the default limit of 1e8.
    result = _identify(_record(tmp_path / "slow.csv", interval=86400.0), tmp_path / "f.toml")
    assert_user_error(result, "steps", "more than the limit of 1e+08 steps")
    assert not (tmp_path / "f.toml").exists()


def _impedance_map(out: Path, *more: str):
    return CliRunner().invoke(app, ["impedance-map", "--stiffness", "1000 lbf/ft",
                                    "--force-gain", "0.1 mA/lbf", "--duration", "0.2 s",
                                    "--out", str(out), *more])


def test_phact_impedance_map_is_held_to_the_limits_and_stops_on_ctrl_c(
        tmp_path, monkeypatch, assert_user_error, flat) -> None:
    import phact.analysis.testbench.impedance_map as maps

    out = tmp_path / "map"
    # 0.2 s at the default step (about 1.3 ms) is about 150 steps: 50 are too few. The
    # refusal comes from the first chunk of tests, after the bar has started.
    result = _impedance_map(out, "--max-steps", "50")
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert "error: this run would take" in flat(result.stderr)
    assert "more than the limit of 50 steps" in flat(result.stderr)
    assert_user_error(_impedance_map(out, "--max-memory", "0 B"), "--max-memory",
                      "positive size in bytes")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(maps, "impedance_map", interrupted)
    result = _impedance_map(out)
    assert result.exit_code == EXIT_INTERRUPTED, result.output
    assert "Traceback" not in result.output
    assert "no map written" in flat(result.stderr)
    assert not (out / "map.csv").exists() and not (out / "map.json").exists()


def test_phact_reproduce_is_held_to_the_limits(tmp_path, assert_user_error) -> None:
    # Fig. 3-12's immobilized force step runs for tens of milliseconds at a step of about a
    # millisecond or less: more than 5 steps.
    result = CliRunner().invoke(app, ["reproduce", "--only", "fig3_12", "-j", "1", "-o",
                                      str(tmp_path / "report"), "--max-steps", "5"])
    assert_user_error(result, "more than the limit of 5 steps", "--max-steps")
    assert not (tmp_path / "report" / "index.html").exists()
    result = CliRunner().invoke(app, ["reproduce", "--only", "fig3_12", "-o",
                                      str(tmp_path / "report"), "--max-memory", "lots"])
    assert_user_error(result, "--max-memory")


def test_worker_processes_are_given_the_limits_in_force() -> None:
    from phact.engine.limits import limits_environment
    from phact.workers import start_workers

    with work_limits(max_steps=1234, max_memory="5 MB"):
        environment = limits_environment()
        with start_workers(1, None, environment) as pool:
            limits = pool.apply(current_limits)
    assert environment == {MAX_STEPS_ENV: "1234", "PHACT_MAX_MEMORY": "5000000"}
    assert (limits.max_steps, limits.max_memory) == (1234, 5_000_000)
    assert current_limits().max_steps == DEFAULT_MAX_STEPS  # this process's are unchanged
