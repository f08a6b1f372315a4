"""Chunks of a batch on a Dask cluster: a local one of N worker processes, or one running.

:func:`connect` gives a :class:`DaskExecutor` for a cluster written the way ``--cluster``
takes it: ``local:N`` starts a ``LocalCluster`` of N worker processes (one thread each) on this
machine, ``tcp://host:port`` joins a running scheduler, and a path to a ``.json`` file reads
the scheduler's address from that scheduler file (``dask scheduler --scheduler-file ...``).
Before the first chunk every worker runs the caller's ``warm`` once (load the compiled
kernels), with this process's kernel cache folder if it runs on this machine, so that the
workers load what one process compiled. Chunks are submitted a few per worker thread ahead
(memory stays bounded) and come back in order; a chunk's result does not depend on which
worker computes it. Dask (``distributed``) is the ``[dask]`` extra, imported only here and
only when a cluster is asked for.
"""

from __future__ import annotations

import os
import re
import socket
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from phact.errors import ParameterError
from phact.extras import require
from phact.kernel_cache import CACHE_ENV, cache_dir
from phact.workers import default_jobs

__all__ = [
    "AHEAD_PER_THREAD",
    "CLUSTER_FORMS",
    "ClusterAddress",
    "DaskExecutor",
    "connect",
    "parse_address",
    "prepare_worker",
    "restore_environment",
]

CLUSTER_FORMS = (
    '"local:N" (N worker processes on this machine), "tcp://host:port" (a running '
    'scheduler) or the path of a scheduler file, "scheduler.json"'
)
"""The ways to name a cluster, for messages."""

AHEAD_PER_THREAD = 2
"""Chunks in flight per worker thread: one computing, one waiting, so that no worker idles
between chunks while the memory held stays a few chunks."""

CONNECT_TIMEOUT = 30.0
"""Seconds to wait for a running scheduler to answer."""

_LOCAL = re.compile(r"^local:(\d+)$")
_HOST_PORT = re.compile(r"^[\w.\-]+:\d+$")


@dataclass(frozen=True)
class ClusterAddress:
    """A cluster as written: ``kind`` is "local" (``target`` = workers), "scheduler" (an
    address) or "file" (a scheduler file's path)."""

    kind: str
    target: Any


def parse_address(address: str) -> ClusterAddress:
    """Read a cluster as ``--cluster`` writes it (:data:`CLUSTER_FORMS`); ParameterError
    ("cluster") if it is none of them."""
    if not isinstance(address, str) or not address.strip():
        raise ParameterError("cluster", address, f"must be {CLUSTER_FORMS}")
    text = address.strip()
    if text.startswith("local"):
        found = _LOCAL.match(text)
        if found is None or int(found[1]) < 1:
            raise ParameterError(
                "cluster", address, "must be local:N with N >= 1 worker processes, e.g. local:2"
            )
        return ClusterAddress("local", int(found[1]))
    if "://" in text or _HOST_PORT.match(text):
        return ClusterAddress("scheduler", text)
    if text.endswith(".json"):
        path = Path(text).expanduser()
        if not path.is_file():
            raise ParameterError(
                "cluster", address,
                "no such scheduler file (written by `dask scheduler --scheduler-file PATH`)",
            )
        return ClusterAddress("file", path)
    raise ParameterError("cluster", address, f"must be {CLUSTER_FORMS}")


def prepare_worker(warm: Callable[[], object] | None, cache: str, host: str) -> None:
    """What each worker runs once: share the caller's kernel cache folder ``cache`` when on
    the caller's machine ``host`` (unless the worker was given one), then ``warm()``."""
    if socket.gethostname() == host and not os.environ.get(CACHE_ENV):
        os.environ[CACHE_ENV] = cache
        cache_dir.cache_clear()
    if warm is not None:
        warm()


class DaskExecutor:
    """Maps a function over chunks on a Dask cluster's workers, results in the chunks' order.

    ``client`` is a ``distributed.Client``; what it was connected through (a LocalCluster
    started for it) is closed with it when ``owned``. Use it as a context manager, or call
    :meth:`close`.
    """

    def __init__(self, client: Any, owned: tuple[Any, ...] = ()) -> None:
        self.client = client
        self.owned = owned

    def warm(self, warm: Callable[[], object] | None) -> None:
        """Run ``warm`` once on every worker, sharing this machine's kernel cache with those
        on it (:func:`prepare_worker`). Workers that join later warm on their first chunk."""
        self.client.run(prepare_worker, warm, str(cache_dir()), socket.gethostname())

    @property
    def threads(self) -> int:
        """Worker threads of the cluster now (each computes one chunk at a time)."""
        return sum(self.client.nthreads().values())

    def map(self, function: Callable[[Any], Any], chunks: Iterable[Any]) -> Iterator[Any]:
        """``function(chunk)`` for each chunk on the workers, yielded in order; at most
        :data:`AHEAD_PER_THREAD` chunks per worker thread are in flight."""
        return self._ordered(function, iter(chunks), max(2, AHEAD_PER_THREAD * self.threads))

    def _ordered(self, function, chunks: Iterator[Any], window: int) -> Iterator[Any]:
        pending: deque = deque()
        try:
            for chunk in chunks:
                pending.append(self.client.submit(function, chunk, pure=False))
                if len(pending) >= window:
                    yield pending.popleft().result()
            while pending:
                yield pending.popleft().result()
        finally:
            if pending:
                self.client.cancel(list(pending))

    def close(self) -> None:
        """Close the client and anything started for it (a LocalCluster stops its workers)."""
        for part in (self.client, *self.owned):
            if part is not None:
                part.close()
        self.owned = ()

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"DaskExecutor({self.client.scheduler.address!r})"


_BLAS_THREADS = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")
"""What Dask would pin to one thread in its workers: left as this process has them, so that a
fit (least squares, in BLAS) on a worker gives this process's numbers to the last bit."""


def _local_cluster(distributed: Any, workers: int) -> tuple[Any, Any]:
    """A LocalCluster of ``workers`` processes, one thread each, that share this machine's
    cores among their compiled batch loops, and this process's kernel cache and BLAS
    threading. Dask sets its workers' variables in this process's environment before it
    spawns them; they are taken out again, so that processes started later do not inherit
    them."""
    import dask

    numba_threads = max(1, default_jobs() // workers)
    saved = dict(os.environ)
    unpinned = {f"distributed.nanny.pre-spawn-environ.{name}": None for name in _BLAS_THREADS}
    try:
        with dask.config.set(unpinned):
            cluster = distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True,
                dashboard_address=None,
                env={CACHE_ENV: str(cache_dir()), "NUMBA_NUM_THREADS": str(numba_threads)},
            )
    finally:
        restore_environment(saved)
    return distributed.Client(cluster), cluster


def restore_environment(saved: dict[str, str]) -> None:
    """Put this process's environment back as ``saved`` (a copy of ``os.environ``)."""
    for name in [name for name in os.environ if name not in saved]:
        del os.environ[name]
    os.environ.update(saved)


def connect(
    address: str, warm: Callable[[], object] | None = None, timeout: float = CONNECT_TIMEOUT
) -> DaskExecutor:
    """A :class:`DaskExecutor` on the cluster ``address`` (:func:`parse_address`), each of
    whose workers has run ``warm`` once. ParameterError ("cluster") if no scheduler answers
    there within ``timeout`` s or a worker fails ``warm``; MissingDependencyError if Dask is
    not installed."""
    where = parse_address(address)
    distributed = require("dask")
    if where.kind == "local":
        client, cluster = _local_cluster(distributed, where.target)
        executor = DaskExecutor(client, owned=(cluster,))
    else:
        file = {"scheduler_file": str(where.target)} if where.kind == "file" else {}
        target = where.target if where.kind == "scheduler" else None
        try:
            client = distributed.Client(target, timeout=timeout, **file)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError(
                "cluster", address, f"cannot reach the scheduler ({exc}); is it running?"
            ) from exc
        executor = DaskExecutor(client)
    try:
        executor.warm(warm)
    except Exception as exc:
        executor.close()
        raise ParameterError(
            "cluster", address,
            f"its workers could not load phact ({type(exc).__name__}: {exc}); every worker "
            'needs this environment: phact with its [dask] extra, the same versions',
        ) from exc
    except BaseException:
        executor.close()
        raise
    return executor
