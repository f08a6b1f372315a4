"""Determinism: one scenario gives byte-identical CSV in two processes, on 1 or 2 numba threads,
run alone or in a batch, here or on a Dask LocalCluster.

Each RK4 run is one sequential loop over its own state (a batch only hands rows to threads), so
nothing about where or beside what it runs may change a bit of it; the CSV writes every value
to 9 significant figures, and the comparisons below are of the bytes of the files themselves,
and also of the float arrays to the last bit.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

from phact.scenario import load_scenario
from phact.simulation import run_batch

ROOT = Path(__file__).resolve().parents[2]
# Stick/slip and a contact that closes and opens: the events that a thread or a batch
# neighbour could most plausibly disturb.
CASES = ("closed_loop_position_step.toml", "impedance_catch.toml")


def _short(tmp_path: Path, name: str, duration: str = "0.05 s") -> Path:
    text = (ROOT / "examples" / name).read_text()
    lines = [f'duration = "{duration}"' if line.startswith("duration =") else line
             for line in text.splitlines()]
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def _csv(result, path: Path) -> bytes:
    result.to_csv(path)
    return path.read_bytes()


@pytest.mark.parametrize("name", CASES)
def test_alone_in_a_batch_and_on_one_or_two_threads_the_csv_is_the_same(tmp_path, name) -> None:
    scenario = load_scenario(_short(tmp_path, name))
    alone = scenario.run()
    reference = _csv(alone, tmp_path / "alone.csv")
    # In a batch beside other compositions (run at this run's own step, given explicitly).
    others = [load_scenario(_short(tmp_path, other)).simulation for other in CASES]
    threads = numba.get_num_threads()
    try:
        for count in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
            numba.set_num_threads(count)
            batch = run_batch([*others, scenario.simulation, *others], scenario.duration,
                              scenario.solver.for_run(scenario.simulation.default_step(),
                                                      scenario.duration, scenario.recording),
                              recording=scenario.recording)
            mine = batch[len(others)]
            assert np.array_equal(mine.to_dataframe().to_numpy(),
                                  alone.to_dataframe().to_numpy())
            assert _csv(mine, tmp_path / f"batch{count}.csv") == reference
    finally:
        numba.set_num_threads(threads)


def test_two_processes_on_one_and_two_threads_write_the_same_bytes(tmp_path) -> None:
    path = _short(tmp_path, "impedance_catch.toml")
    here = _csv(load_scenario(path).run(), tmp_path / "here.csv")
    for threads in ("1", "2"):
        out = tmp_path / f"process{threads}.csv"
        env = {**os.environ, "NUMBA_NUM_THREADS": threads}
        done = subprocess.run(
            [sys.executable, "-c", "from phact.cli import app; app()", "simulate", str(path),
             "-o", str(out)], env=env, capture_output=True, text=True, timeout=600,
        )
        assert done.returncode == 0, done.stderr
        assert out.read_bytes() == here


@pytest.mark.slow
def test_on_a_dask_local_cluster_the_csv_is_the_same(tmp_path) -> None:
    pytest.importorskip("distributed")
    from phact.simulation import cluster_executor

    scenarios = [load_scenario(_short(tmp_path, name)) for name in CASES]
    sims = [s.simulation for s in scenarios]
    duration, recording = scenarios[0].duration, scenarios[0].recording
    local = run_batch(sims, duration, recording=recording)
    with cluster_executor("local:2") as executor:
        remote = run_batch(sims, duration, recording=recording, executor=executor, chunk=1)
    for index, (mine, theirs) in enumerate(zip(local, remote, strict=True)):
        assert _csv(mine, tmp_path / f"l{index}.csv") == _csv(theirs, tmp_path / f"r{index}.csv")
