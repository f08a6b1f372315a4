"""Work limits: a run's step count and the size of what it keeps, refused before it starts.

A scenario with ``duration = "1e9 s"`` would otherwise run for days and allocate an array no
machine holds. Before a run (or a batch) starts, the simulation asks its solver how many steps
it will take and how many rows it will keep (:func:`planned_work`), and :func:`check_work`
refuses it past :class:`WorkLimits` with a :class:`~phact.errors.WorkLimitError` that gives the
size and the ways out. An adaptive solver, whose step count is not known in advance, stops
itself after as many right-hand-side evaluations as RK4 makes in the step limit.

The limits are per run for steps (a batch of many short runs is fine) and per call for memory
(every run of a batch together). They come from, in order: :func:`work_limits` (a context
manager, what the ``--max-steps`` and ``--max-memory`` options set), the environment
variables ``PHACT_MAX_STEPS`` and ``PHACT_MAX_MEMORY`` (bytes, or with a unit: ``"4 GB"``),
and the defaults (10^8 steps, 1 GB). Processes started to share the work (``phact reproduce``'s
workers) are given the limits in force as those variables (:func:`limits_environment`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from phact.errors import ParameterError, WorkLimitError
from phact.files import parse_size

__all__ = [
    "DEFAULT_MAX_MEMORY",
    "DEFAULT_MAX_STEPS",
    "MAX_MEMORY_ENV",
    "MAX_STEPS_ENV",
    "WorkLimits",
    "check_memory",
    "check_work",
    "current_limits",
    "limits_environment",
    "parse_memory",
    "planned_work",
    "work_limits",
]

DEFAULT_MAX_STEPS = 100_000_000
"""Steps one run may take by default: about a minute of compiled RK4 for the plain actuator."""

DEFAULT_MAX_MEMORY = 1_000_000_000
"""Bytes of recorded samples one call may keep by default (1 GB)."""

MAX_STEPS_ENV = "PHACT_MAX_STEPS"
MAX_MEMORY_ENV = "PHACT_MAX_MEMORY"

_BYTES = 8
"""Bytes per kept value (float64)."""

def parse_memory(field: str, text: str | int | float) -> int:
    """A size in bytes from ``"4 GB"``, ``"512 MiB"``, ``"1e9"`` or a number of bytes."""
    return parse_size(field, text)


def _steps(field: str, value: object) -> int:
    allowed = "must be a whole number of steps >= 1, e.g. 1e9"
    try:
        number = float(value)  # "1e9" and 1e9 alike
    except (TypeError, ValueError):
        raise ParameterError(field, value, allowed) from None
    if isinstance(value, bool) or not math.isfinite(number) or number < 1:
        raise ParameterError(field, value, allowed)
    return int(number)


@dataclass(frozen=True)
class WorkLimits:
    """At most ``max_steps`` steps per run and ``max_memory`` bytes kept per call."""

    max_steps: int = DEFAULT_MAX_STEPS
    max_memory: int = DEFAULT_MAX_MEMORY

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_steps", _steps("max_steps", self.max_steps))
        object.__setattr__(self, "max_memory", parse_memory("max_memory", self.max_memory))


_override: list[WorkLimits] = []


def current_limits() -> WorkLimits:
    """The limits in force: the innermost :func:`work_limits`, else the environment's, else
    the defaults."""
    if _override:
        return _override[-1]
    steps = os.environ.get(MAX_STEPS_ENV)
    memory = os.environ.get(MAX_MEMORY_ENV)
    return WorkLimits(
        DEFAULT_MAX_STEPS if not steps else _steps(MAX_STEPS_ENV, steps),
        DEFAULT_MAX_MEMORY if not memory else parse_memory(MAX_MEMORY_ENV, memory),
    )


@contextmanager
def work_limits(max_steps: int | float | str | None = None,
                max_memory: int | float | str | None = None) -> Iterator[WorkLimits]:
    """Within the block, runs may take ``max_steps`` steps each and keep ``max_memory``
    bytes per call (None keeps the limit in force)."""
    outer = current_limits()
    limits = WorkLimits(
        outer.max_steps if max_steps is None else _steps("max_steps", max_steps),
        outer.max_memory if max_memory is None else parse_memory("max_memory", max_memory),
    )
    _override.append(limits)
    try:
        yield limits
    finally:
        _override.pop()


def limits_environment() -> dict[str, str]:
    """The limits in force as the environment variables that set them: what a worker process
    started from this one is given, so that it holds its runs to the same limits."""
    limits = current_limits()
    return {MAX_STEPS_ENV: str(limits.max_steps), MAX_MEMORY_ENV: str(limits.max_memory)}


def planned_work(solver: object, duration: float, spacing: float) -> tuple[int | None, int]:
    """(steps, rows kept) of one run of ``duration`` s sampled every ``spacing`` s; steps is
    None for a solver that does not know them in advance (an adaptive one)."""
    step = getattr(solver, "step", None)
    rows = math.floor(duration / spacing + 1e-9) + 2
    if step is None or not hasattr(solver, "plan"):
        return None, rows
    steps = round(duration / step)
    every = max(1, round(spacing / step))
    return steps, steps // every + 2


def _size(count: float) -> str:
    for unit, factor in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= factor:
            return f"{count / factor:.3g} {unit}"
    return f"{count:.0f} B"


def check_memory(what: str, count: float, each: float, fix: str,
                 limits: WorkLimits | None = None) -> None:
    """WorkLimitError if ``count`` items of ``each`` bytes (``what``: "this sweep's 1e+12
    runs") exceed the memory limit (default: the one in force), said before any of them is
    built, with ``fix`` (what to make smaller) and how to raise the limit."""
    limits = current_limits() if limits is None else limits
    held = float(count) * float(each)
    if held > limits.max_memory:
        raise WorkLimitError(
            f"{what} would hold {_size(held)} ({float(count):.3g} x {_size(each)}), more than "
            f"the limit of {_size(limits.max_memory)}. {fix}, or raise the limit "
            f"(--max-memory, or {MAX_MEMORY_ENV}) if you mean it."
        )


def check_work(steps: int | None, rows: int, width: int, runs: int = 1,
               step: float | None = None, limits: WorkLimits | None = None) -> None:
    """WorkLimitError if a run of ``steps`` steps (of ``step`` s) or ``runs`` runs keeping
    ``rows`` rows of ``width`` values each exceed ``limits`` (default: those in force)."""
    limits = current_limits() if limits is None else limits
    if steps is not None and steps > limits.max_steps:
        of = f" of {step:.3g} s" if step else ""
        raise WorkLimitError(
            f"this run would take {steps:.3g} steps{of}, more than the limit of "
            f"{limits.max_steps:.3g} steps per run. Shorten the duration, lengthen the step, "
            f"or raise the limit (--max-steps, or {MAX_STEPS_ENV}) if you mean it."
        )
    kept = float(rows) * width * runs * _BYTES
    if kept > limits.max_memory:
        many = f"{runs} runs x " if runs > 1 else ""
        raise WorkLimitError(
            f"this run would keep {_size(kept)} of samples ({many}{rows:.3g} rows x {width} "
            f"channels), more than the limit of {_size(limits.max_memory)}. Record less often "
            "(a longer record_interval), keep fewer channels, shorten the duration, or raise "
            f"the limit (--max-memory, or {MAX_MEMORY_ENV}) if you mean it."
        )
