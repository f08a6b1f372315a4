"""Worker processes for phact's long jobs, sharing this process's compiled-code cache.

They are spawned (a fresh interpreter each, safe beside threads and numba), ignore Ctrl-C
(the parent stops them), run their batches on one numba thread (the processes themselves fill
the cores), take the environment variables the parent hands them (its work limits), and may
import the module their work needs as they start, so that importing it overlaps with the
parent's own start-up.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Mapping
from importlib import import_module
from multiprocessing.pool import Pool

import numba

from phact.kernel_cache import CACHE_ENV, cache_dir

__all__ = ["default_jobs", "start_workers"]


def default_jobs() -> int:
    """Processes a long job uses by default: one per core this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _start(cache: str, preload: str | None, environment: dict[str, str]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.update(environment)
    os.environ[CACHE_ENV] = cache
    cache_dir.cache_clear()
    numba.set_num_threads(1)
    if preload is not None:
        import_module(preload)


def start_workers(count: int, preload: str | None = None,
                  environment: Mapping[str, str] | None = None) -> Pool:
    """A pool of ``count`` spawned workers; each sets the variables of ``environment`` (the
    work limits, ``phact.engine.limits.limits_environment``) and imports the module named
    ``preload`` as it starts. Use it as a context manager: leaving it (Ctrl-C included) stops
    them at once."""
    context = multiprocessing.get_context("spawn")
    return context.Pool(count, _start, (str(cache_dir()), preload, dict(environment or {})))
