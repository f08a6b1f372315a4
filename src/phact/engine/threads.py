"""A batch's runs over threads: as many as there are free cores, each taking the next runs
as it finishes.

The compiled batch kernels run a slice of rows each and release the GIL, so a few Python
threads run them side by side. Each thread takes the next ``SHARE`` runs whenever it is done
with its own, so a thread that the operating system holds back (another process on its core)
leaves its runs to the others instead of keeping the whole batch waiting, as a split of the
rows fixed in advance did. How many threads: the cores this process may run on
(``os.sched_getaffinity``), at most numba's thread count (``NUMBA_NUM_THREADS``,
``numba.set_num_threads``: phact's worker processes set it to 1), less the cores that other
processes keep busy: the load average, less this process's own recent use of the cores.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba

__all__ = ["SHARE", "batch_threads", "over_threads"]

SHARE = 8
"""Runs a thread takes at a time: few enough to even out threads that run at different
speeds, many enough that taking them costs nothing beside their integration (a run of the
thesis's 2 s is about half a millisecond)."""

_WINDOW = 60.0
"""The load average's time scale, s: this process's own use is measured over as long."""


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


class _OwnUse:
    """This process's recent CPU use, in cores: its CPU time over wall time since a mark
    that moves forward once it is a load average's time scale old."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._mark = (time.monotonic(), _cpu_seconds())

    def cores(self) -> float:
        with self._lock:
            wall, cpu = time.monotonic(), _cpu_seconds()
            mark_wall, mark_cpu = self._mark
            used = (cpu - mark_cpu) / (wall - mark_wall) if wall - mark_wall > 0.1 else 1.0
            if wall - mark_wall > _WINDOW:
                self._mark = (wall, cpu)
            return used


def _cpu_seconds() -> float:
    times = os.times()
    return times.user + times.system


_OWN = _OwnUse()


def batch_threads(runs: int | None = None) -> int:
    """Threads for a batch of ``runs`` runs: the free cores, at least 1, at most numba's thread
    count and at most one per ``SHARE`` runs.

    Free cores are this process's cores less the others' load: the 1-minute load average
    (``os.getloadavg``) counts every runnable thread of the machine, this one's included, so
    this process's own use of the cores over the last minute is taken off first.
    """
    cores = min(_cores(), numba.get_num_threads())
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # no load average on this system
        load = 0.0
    others = max(0.0, load - _OWN.cores())
    threads = max(1, min(cores, round(cores - others)))
    if runs is not None:
        threads = max(1, min(threads, -(-runs // SHARE)))
    return threads


def over_threads(work: Callable[[int, int], None], runs: int, threads: int | None = None) -> None:
    """``work(start, stop)`` over every slice of ``SHARE`` runs of ``range(runs)``, on
    ``threads`` threads (default :func:`batch_threads`), each taking the next slice as it
    finishes; the first exception raised by ``work`` is raised here."""
    count = batch_threads(runs) if threads is None else max(1, threads)
    if count == 1:
        work(0, runs)
        return
    lock = threading.Lock()
    taken = [0]

    def take() -> None:
        while True:
            with lock:
                start = taken[0]
                taken[0] = min(runs, start + SHARE)
            if start >= runs:
                return
            work(start, min(runs, start + SHARE))

    with ThreadPoolExecutor(count, thread_name_prefix="phact-batch") as pool:
        for future in [pool.submit(take) for _ in range(count)]:
            future.result()
