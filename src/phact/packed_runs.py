"""Many runs as the compiled batch kernels read them: packed rows, chunks, and what a worker runs.

A batch (``phact.simulation.run_batch``, ``summarize_batch``) goes to its executor in chunks:
each chunk the initial states, modes and parameters of its runs as rows of arrays (SI),
zero-padded to one width (each row's layout says what is used), with the registry it was packed
under; a worker runs a chunk by :func:`integrate_packed` or :func:`summarize_packed`, which
import only the compiled system. Packing needs of a simulation only its vectors, so a sweep
may hold its runs packed (:class:`PackedRuns`) and drop the simulations.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from phact.components import check_registry, registry_signature
from phact.engine import RawTrajectory, Recording, Solver, Summary
from phact.model import actuator as model
from phact.system import SystemKernels, system_for

if TYPE_CHECKING:
    from phact.simulation import Simulation

__all__ = [
    "CHUNK",
    "LazilyPacked",
    "PackedRuns",
    "integrate_packed",
    "member_rows",
    "summarize_packed",
    "summary_chunks",
    "trajectory_chunks",
]

CHUNK = 4096
"""Runs per chunk of a batch: enough to amortise handing a chunk out, few enough that a chunk's
arrays stay small (a summary batch holds one settling trace per run of the chunk)."""


def _stacked(rows: Sequence[np.ndarray]) -> np.ndarray:
    """Rows of different lengths as one array, zero-padded (the layout says what is used)."""
    width = max(row.size for row in rows)
    stacked = np.zeros((len(rows), width))
    for index, row in enumerate(rows):
        stacked[index, : row.size] = row
    return stacked


@dataclass(frozen=True)
class PackedRuns:
    """Many runs as the compiled batch kernels read them: a row of initial states, modes and
    parameters (SI) each, zero-padded to one width, and each run's default step (s).

    What a batch needs of its simulations, without them: 100,000 runs take some tens of MB.
    """

    states: np.ndarray
    modes: np.ndarray
    parameters: np.ndarray
    default_steps: np.ndarray

    @classmethod
    def of(cls, simulations: Iterable[Simulation], block: int = CHUNK) -> PackedRuns:
        """Pack ``simulations`` (any iterable, consumed once, ``block`` at a time)."""
        blocks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        steps: list[float] = []
        members: list[Simulation] = []
        for sim in simulations:
            members.append(sim)
            steps.append(sim.default_step())
            if len(members) == block:
                blocks.append(member_rows(members))
                members = []
        if members:
            blocks.append(member_rows(members))
        if not blocks:
            return cls(np.zeros((0, 0)), np.zeros((0, model.N_MODES)), np.zeros((0, 0)),
                       np.zeros(0))
        states, modes, parameters = zip(*blocks, strict=True)
        return cls(_padded(states), np.concatenate(modes), _padded(parameters), np.array(steps))

    def __len__(self) -> int:
        return self.states.shape[0]

    @staticmethod
    def summarized_bytes(simulation: Simulation) -> int:
        """Bytes each run like ``simulation`` holds in a summarized batch (a sweep) until its
        table is made: its packed row twice (the blocks, then joined), its figures four times
        (the chunk's rows, the table, its frame, a column being filled) and its status; what
        a sweep is sized by before it builds anything (about 1.5 kB, docs/scale.md)."""
        packed = (simulation.state_vector().size + simulation.mode_vector().size
                  + simulation.parameter_vector().size + 1)
        return 8 * (2 * packed + 4 * len(SystemKernels.summary_names)) + 64

    def rows(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(states, modes, parameters) of runs ``start`` to ``stop``."""
        return self.states[start:stop], self.modes[start:stop], self.parameters[start:stop]

    def smallest_step(self) -> float:
        """The smallest default step of the runs, s: the batch's step unless one is given."""
        return float(np.min(self.default_steps))


def member_rows(members: Sequence[Simulation]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(states, modes, parameters) of ``members``, one row each."""
    return (
        _stacked([s.state_vector() for s in members]),
        np.stack([s.mode_vector() for s in members]),
        _stacked([s.parameter_vector() for s in members]),
    )


def _padded(blocks: Sequence[np.ndarray]) -> np.ndarray:
    """Blocks of rows stacked, each zero-padded to the widest."""
    width = max(block.shape[1] for block in blocks)
    return np.concatenate([np.pad(block, ((0, 0), (0, width - block.shape[1])))
                           for block in blocks])


class LazilyPacked:
    """Simulations packed a chunk at a time, as the batch asks for them (bounded memory)."""

    def __init__(self, simulations: Sequence[Simulation]) -> None:
        self.simulations = simulations

    def __len__(self) -> int:
        return len(self.simulations)

    def rows(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return member_rows(self.simulations[start:stop])

    def smallest_step(self) -> float:
        return min(sim.default_step() for sim in self.simulations)


def integrate_packed(work: tuple) -> list[RawTrajectory]:
    """One chunk of a batch of trajectories, from its packed arrays: ``(y0s, mode0s, ps,
    scales, duration, solver, recording, registry)``; what an executor's workers run (the
    registry it was packed under must be theirs)."""
    y0s, mode0s, ps, scales, duration, solver, recording, registry = work
    check_registry(registry)
    return solver.integrate_batch(
        system_for(ps), y0s, mode0s, ps, duration, recording, scales=scales
    )


def trajectory_chunks(
    simulations: Sequence[Simulation], size: int, duration: float, solver: Solver,
    recording: Recording,
) -> Iterator[tuple]:
    for start in range(0, len(simulations), size):
        members = simulations[start:start + size]
        scales = [s.state_scale() for s in members]
        yield (*member_rows(members), scales, duration, solver, recording, registry_signature())


def summarize_packed(work: tuple) -> np.ndarray:
    """One chunk of a summary batch, from its packed arrays: ``(y0s, mode0s, ps, duration,
    solver, summary, registry)``; what an executor's workers run (it imports only what it
    needs; the registry it was packed under must be theirs)."""
    y0s, mode0s, ps, duration, solver, summary, registry = work
    check_registry(registry)
    return solver.summarize_batch(system_for(ps), y0s, mode0s, ps, duration, summary)


def summary_chunks(runs: PackedRuns | LazilyPacked, size: int, duration: float, solver: Solver,
                    summary: Summary, first: int = 0) -> Iterator[tuple]:
    for start in range(first, len(runs), size):
        yield (*runs.rows(start, start + size), duration, solver, summary,
               registry_signature())
