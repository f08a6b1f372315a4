"""A batch's threads: as many as the free cores (never more than numba's thread count, never
fewer than one), each slice of runs computed exactly once whoever takes it."""

from __future__ import annotations

import threading

import numba
import pytest

from phact.engine import threads


@pytest.fixture
def machine(monkeypatch):
    """A machine of 4 cores whose load average and own use the test sets."""
    state = {"load": 0.0, "own": 0.0}
    monkeypatch.setattr(threads, "_cores", lambda: 4)
    monkeypatch.setattr(threads.os, "getloadavg", lambda: (state["load"], 0.0, 0.0))
    monkeypatch.setattr(threads._OWN, "cores", lambda: state["own"])
    monkeypatch.setattr(threads.numba, "get_num_threads", lambda: 4)
    return state


@pytest.mark.parametrize(
    ("load", "own", "expected"),
    [
        (0.0, 0.0, 4),   # idle: every core
        (1.0, 1.0, 4),   # the load is this process's own: still every core
        (2.0, 0.0, 2),   # two cores busy with others: the other two
        (3.6, 1.0, 1),   # 2.6 cores of others: 1.4 free, rounded
        (12.0, 1.0, 1),  # far more runnable threads than cores: one, never none
    ],
)
def test_threads_are_the_cores_others_leave_free(machine, load, own, expected) -> None:
    machine.update(load=load, own=own)
    assert threads.batch_threads() == expected


def test_never_more_threads_than_numba_allows_or_slices_of_runs(machine, monkeypatch) -> None:
    assert threads.batch_threads(runs=threads.SHARE + 1) == 2  # two slices: two threads
    monkeypatch.setattr(threads.numba, "get_num_threads", lambda: 1)  # a worker process
    assert threads.batch_threads() == 1


@pytest.mark.parametrize("count", [1, 2, 3])
def test_every_run_is_computed_once_on_any_number_of_threads(count) -> None:
    runs = 5 * threads.SHARE + 3
    seen: list[int] = []
    names: set[str] = set()
    lock = threading.Lock()

    def work(start: int, stop: int) -> None:
        with lock:
            seen.extend(range(start, stop))
            names.add(threading.current_thread().name)

    threads.over_threads(work, runs, count)
    assert sorted(seen) == list(range(runs))
    assert len(names) <= count


def test_a_failure_in_a_slice_is_raised() -> None:
    def work(start: int, stop: int) -> None:
        if start <= 2 * threads.SHARE < stop:
            raise ValueError("this slice failed")

    with pytest.raises(ValueError, match="this slice failed"):
        threads.over_threads(work, 4 * threads.SHARE, 2)


def test_the_default_is_within_the_machine() -> None:
    assert 1 <= threads.batch_threads() <= numba.get_num_threads()
