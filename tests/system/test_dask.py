"""Batches on a Dask cluster (a LocalCluster on loopback): the same numbers, bit for bit."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import socket
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from phact.engine import RK4, LocalExecutor, Recording
from phact.engine.dask_executor import connect, parse_address, prepare_worker
from phact.errors import MissingDependencyError, ParameterError
from phact.kernel_cache import CACHE_ENV, cache_dir
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import (
    InitialState,
    Simulation,
    cluster_executor,
    run_batch,
    summarize_batch,
)
from phact.sweeps import sweep

ROOT = Path(__file__).resolve().parents[2]


# ----- without a cluster --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("address", "kind", "target"),
    [("local:3", "local", 3), ("tcp://10.0.0.5:8786", "scheduler", "tcp://10.0.0.5:8786"),
     ("node7:8786", "scheduler", "node7:8786")],
)
def test_a_cluster_is_written_three_ways(address, kind, target) -> None:
    found = parse_address(address)
    assert (found.kind, found.target) == (kind, target)


def test_a_scheduler_file_is_a_path_that_exists(tmp_path) -> None:
    path = tmp_path / "scheduler.json"
    with pytest.raises(ParameterError, match="no such scheduler file"):
        parse_address(str(path))
    path.write_text("{}")
    assert parse_address(str(path)).target == path


@pytest.mark.parametrize("address", ["local:0", "local", "local:two", "", "my cluster"])
def test_a_wrong_cluster_says_how_to_write_one(address) -> None:
    with pytest.raises(ParameterError, match=r"^cluster") as caught:
        parse_address(address)
    assert "local:" in caught.value.allowed


def test_without_dask_a_cluster_names_the_extra(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MissingDependencyError, match=r'pip install "phact\[dask\]"'):
        connect("local:2")


def test_a_worker_on_this_machine_shares_its_kernel_cache(monkeypatch, tmp_path) -> None:
    warmed = []
    monkeypatch.delenv(CACHE_ENV, raising=False)
    prepare_worker(lambda: warmed.append(1), str(tmp_path), "elsewhere.example")
    assert CACHE_ENV not in os.environ and warmed == [1]
    prepare_worker(None, str(tmp_path), socket.gethostname())
    assert os.environ[CACHE_ENV] == str(tmp_path)
    cache_dir.cache_clear()  # back to this session's cache on the next call
    monkeypatch.delenv(CACHE_ENV)


# ----- on a LocalCluster ---------------------------------------------------------------------


ENVIRONMENT_BEFORE: dict[str, str] = {}


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes on loopback, their kernels loaded."""
    ENVIRONMENT_BEFORE.update(os.environ)
    with cluster_executor("local:2") as executor:
        yield executor


def _members(thesis, payload) -> list[Simulation]:
    ref = reference_variables(thesis)
    from phact.control import PositionFeedback

    base = Simulation(
        thesis, payload,
        PositionFeedback.from_dimensionless(Step(0.1 * ref.position, 0.01), 1.7, ref.position,
                                            ref.current),
        InitialState.at_null(thesis),
    )
    return [dataclasses.replace(base, actuator=thesis.with_supply_pressure(
        thesis.supply_pressure * s)) for s in np.linspace(0.7, 1.2, 9)]


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    nan = a.dtype.kind == "f"
    return a.dtype == b.dtype and np.array_equal(a, b, equal_nan=nan)


def _same_measurement(a, b) -> bool:
    return all(
        x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for x, y in zip(dataclasses.astuple(a), dataclasses.astuple(b), strict=True)
    )


@pytest.mark.slow
def test_summaries_on_the_cluster_are_the_local_ones_bit_for_bit(cluster, thesis, payload):
    members = _members(thesis, payload)
    here = summarize_batch(members, 0.5, executor=LocalExecutor(), chunk=2)
    there = summarize_batch(members, 0.5, executor=cluster, chunk=2)
    assert there.statuses == here.statuses
    for name in here.columns:
        assert _same(there[name], here[name]), name


@pytest.mark.slow
def test_trajectories_on_the_cluster_are_the_local_ones_bit_for_bit(cluster, thesis, payload):
    members = _members(thesis, payload)[:5]
    recording = Recording(interval=1e-3)
    here = run_batch(members, 0.3, RK4(), recording=recording)
    there = run_batch(members, 0.3, RK4(), recording=recording, executor=cluster, chunk=2)
    for mine, theirs in zip(here, there, strict=True):
        assert mine.channels.keys() == theirs.channels.keys()
        for name in mine.channels:
            assert _same(theirs[name], mine[name]), name


@pytest.mark.slow
def test_a_sweep_on_the_cluster_is_the_local_one_bit_for_bit(cluster) -> None:
    document = tomllib.loads((ROOT / "examples" / "closed_loop_position_step.toml").read_text())
    document["duration"] = "0.3 s"
    vary = {"supply_pressure": "uniform(90 psi, 110 psi)", "load.mass": "normal(3 kg, 2 kg)",
            "control.kx": "values(1.2, 1.7)"}
    here = sweep(document, vary, n=25, seed=11, chunk=8)
    there = sweep(document, vary, n=25, seed=11, chunk=8, executor=cluster)
    assert (here["status"] != "ok").any()  # invalid masses too
    pd.testing.assert_frame_equal(there, here, check_exact=True)
    for name in here.columns:
        if here[name].dtype != object:
            assert _same(there[name].to_numpy(), here[name].to_numpy()), name


@pytest.mark.slow
def test_impedance_tests_on_the_cluster_measure_the_same(cluster, thesis) -> None:
    from phact.analysis.testbench.impedance_map import impedance_tests
    from phact.analysis.testbench.impedance_test import measure_impedances
    from phact.units import convert

    tests = impedance_tests(
        thesis, stiffnesses=[convert(k, "lbf/ft", "N/m") for k in (300.0, 1000.0)],
        dampings=[0.0], force_gains=[convert(g, "mA/lbf", "A/N") for g in (0.1, 1.0)],
        supply_pressures=[thesis.supply_pressure], payload_mass=4.67, positions=(0.0,),
    )
    here = measure_impedances(tests, duration=1.0)
    there = measure_impedances(tests, duration=1.0, executor=cluster)
    assert len(there) == len(here) == 4
    assert all(_same_measurement(a, b) for a, b in zip(there, here, strict=True))


@pytest.mark.slow
def test_a_running_scheduler_is_joined_by_address_or_file(cluster, tmp_path) -> None:
    address = cluster.client.scheduler.address
    with connect(address) as joined:
        assert joined.threads == 2
        assert list(joined.map(abs, [-1, -2, 3])) == [1, 2, 3]
    path = tmp_path / "scheduler.json"
    path.write_text(json.dumps({"address": address}))  # as `dask scheduler` writes it
    with connect(str(path)) as joined:
        assert joined.threads == 2


@pytest.mark.slow
def test_workers_that_cannot_load_phact_are_a_clear_error(cluster) -> None:
    with pytest.raises(ParameterError, match="its workers could not load phact"):
        connect(cluster.client.scheduler.address, warm=lambda: 1 / 0)


@pytest.mark.slow
def test_no_scheduler_there_is_a_clear_error() -> None:
    with pytest.raises(ParameterError, match="cannot reach the scheduler"):
        connect("tcp://127.0.0.1:1", timeout=1.0)


@pytest.mark.slow
def test_the_workers_share_this_processes_kernel_cache(cluster) -> None:
    found = cluster.client.run(lambda: str(__import__("phact.kernel_cache").kernel_cache
                                           .cache_dir()))
    assert set(found.values()) == {str(cache_dir())}


@pytest.mark.slow
def test_a_local_cluster_leaves_this_processes_environment_as_it_was(cluster) -> None:
    """Dask writes its workers' variables (one BLAS thread, a hash seed) into the environment
    of the process that starts them: processes started afterwards (``phact reproduce``'s
    workers) would fit in one BLAS thread, to other last bits than this process."""
    ours = "PYTEST_CURRENT_TEST"  # pytest's own, changed by every test
    assert {k: v for k, v in os.environ.items() if k != ours} == {
        k: v for k, v in ENVIRONMENT_BEFORE.items() if k != ours
    }
    names = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
    found = cluster.client.run(lambda: [os.environ.get(name) for name in names])
    assert all(values == [os.environ.get(name) for name in names] for values in found.values())
