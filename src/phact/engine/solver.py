"""What every solver is (a value behind one small protocol), what a run records, what it returns.

A solver integrates a system given as compiled kernels (``phact.system.SystemKernels``) with
a state array, a discrete-mode array and a parameter array; it knows nothing of actuators.
``Simulation.run`` asks a solver only for the three methods of :class:`Solver`, so a new
integrator is a new module and nothing else changes. What to keep of a run, and how often,
is a separate value, :class:`Recording`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeAlias, runtime_checkable

import numpy as np

from phact.errors import ParameterError
from phact.validation import positive, whole_number

__all__ = ["DEFAULT_SAMPLES", "RawTrajectory", "Recording", "Solver", "Summary"]

Kernels: TypeAlias = Any
"""A system's compiled kernels (``phact.system.SystemKernels``, numba's functions): the engine
knows nothing of actuators, so it names the type without importing it."""

DEFAULT_SAMPLES = 2000
"""Recorded samples per run when no record interval is given."""


@dataclass(frozen=True)
class Recording:
    """What a run keeps: a sample every ``interval`` s, or about ``samples`` per run if None.

    Samples fall on whole steps of a fixed-step solver, the nearest to the interval.

    Attributes
    ----------
    interval : float or None
        The time between samples, s, > 0; None (default): ``samples`` per run.
    samples : int
        About how many samples a run keeps when ``interval`` is None, >= 2 (default
        ``DEFAULT_SAMPLES``).
    channels : tuple of str or None
        The recorded channels to keep (``time`` is always kept); None (default) keeps every
        channel.
    """

    interval: float | None = None
    samples: int = DEFAULT_SAMPLES
    channels: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.interval is not None:
            positive("record_interval", self.interval, 'must be a positive time, e.g. "0.1 ms"')
        whole_number("samples", self.samples, 2, "must be a whole number of samples >= 2")
        if self.channels is not None:
            object.__setattr__(self, "channels", tuple(self.channels))

    def spacing(self, duration: float) -> float:
        """The time between samples for a run of ``duration`` s."""
        return self.interval if self.interval is not None else duration / self.samples

    def keep(self, names: Sequence[str]) -> list[int]:
        """Indices of the recorded channels ``names`` this recording keeps."""
        if self.channels is None:
            return list(range(len(names)))
        unknown = [c for c in self.channels if c not in names]
        if unknown:
            raise ParameterError(
                "recording.channels", unknown[0], f"is not a channel; channels are {list(names)}"
            )
        return [i for i, name in enumerate(names) if name == "time" or name in self.channels]


@dataclass(frozen=True)
class Summary:
    """What a run keeps when only its figures of merit are wanted, instead of its trajectory.

    Final values, extrema and the settling time (the system says which: ``SUMMARY_NAMES`` of
    ``phact.system``), reduced inside the compiled loop, so that a sweep's memory is its number
    of runs times the number of figures. The settling time is read off ``samples`` position
    samples a run holds while it runs: the time after which the position stays within
    ``settling_band`` of its final displacement about its final value.
    """

    settling_band: float = 0.02
    samples: int = 1000

    def __post_init__(self) -> None:
        positive("settling_band", self.settling_band, "must be a fraction > 0, e.g. 0.02")
        whole_number("samples", self.samples, 2, "must be a whole number of samples >= 2")

    def as_recording(self) -> Recording:
        """The sampling of the run's position the settling time is read from."""
        return Recording(samples=self.samples)


@dataclass(frozen=True)
class RawTrajectory:
    """What an integrator returns: recorded output rows, final state and how it ended."""

    outputs: np.ndarray
    final_state: np.ndarray
    final_modes: np.ndarray
    steps_done: int
    steps_planned: int

    @property
    def failed(self) -> bool:
        """True if a post-step check stopped the run early."""
        return self.steps_done < self.steps_planned


@runtime_checkable
class Solver(Protocol):
    """An integrator of compiled systems.

    ``for_run`` returns the solver ready for one run (a fixed-step solver fills in its step
    from ``default_step``, the simulation's own, in s); ``integrate`` runs one system and
    ``integrate_batch`` many of the same kernels (state and parameter arrays stacked by row),
    keeping their trajectories; ``summarize_batch`` keeps only their summaries.
    """

    def for_run(self, default_step: float, duration: float, recording: Recording) -> Solver:
        """This solver, with whatever it needs for a run of ``duration`` s filled in."""
        ...

    def integrate(
        self, kernels: Kernels, y0: np.ndarray, mode0: np.ndarray, p: np.ndarray,
        duration: float, recording: Recording, scale: np.ndarray | None = None,
    ) -> RawTrajectory:
        """Integrate one system from ``y0`` for ``duration`` s."""
        ...

    def integrate_batch(
        self, kernels: Kernels, y0s: np.ndarray, mode0s: np.ndarray, ps: np.ndarray,
        duration: float, recording: Recording, scales: Sequence[np.ndarray | None] | None = None,
    ) -> list[RawTrajectory]:
        """Integrate every row of ``y0s``/``mode0s``/``ps`` for ``duration`` s."""
        ...

    def summarize_batch(
        self, kernels: Kernels, y0s: np.ndarray, mode0s: np.ndarray, ps: np.ndarray,
        duration: float, summary: Summary, scales: Sequence[np.ndarray | None] | None = None,
    ) -> np.ndarray:
        """Every row's summary (one row of ``kernels.n_summary`` figures each)."""
        ...


def check_duration(duration: float) -> float:
    """``duration`` if it is a positive, finite time, else ParameterError."""
    return positive("duration", duration, 'must be a positive time, e.g. "0.3 s"')
