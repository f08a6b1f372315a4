"""Where batches of runs are computed: an executor maps a function over chunks of work.

A batch of many runs is cut into chunks (thousands of runs each, enough to amortise handing
one out) and each chunk is integrated by the compiled batch kernel, in parallel over a
machine's cores. An executor says where the chunks go: :class:`LocalExecutor` computes them
here, one after the other (each already uses every core); another executor, such as a Dask
cluster's, sends them to other processes or machines. Results come back in chunk order.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any, Protocol, runtime_checkable

__all__ = ["Executor", "LocalExecutor"]


@runtime_checkable
class Executor(Protocol):
    """Maps ``function`` over ``chunks``, yielding each result in the chunks' order."""

    def map(self, function: Callable[[Any], Any], chunks: Iterable[Any]) -> Iterator[Any]:
        """``function(chunk)`` for each chunk, in order, as each is ready."""
        ...


class LocalExecutor:
    """Chunks computed in this process, one after the other."""

    def map(self, function: Callable[[Any], Any], chunks: Iterable[Any]) -> Iterator[Any]:
        """``function(chunk)`` for each chunk, lazily, in order."""
        return map(function, chunks)

    def __repr__(self) -> str:
        return "LocalExecutor()"
