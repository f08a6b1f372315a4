"""A sweep's checkpoint: each finished chunk's rows on disk, so that an interrupted sweep resumes.

Beside the table a sweep writes (``sweep.csv``), a folder ``sweep.csv.resume`` holds a small
JSON header, the fingerprint of the batch (a hash of every packed run's arrays, the solver,
the duration and the summary: what decides the rows, whatever files and options produced
it), and one ``.npy`` file of summary rows per finished chunk, each written whole under a
temporary name and renamed. A sweep started again with ``resume`` reads the chunks of the same
fingerprint and runs only the rest; the rows are the same as in one uninterrupted run, since
each run's row depends on nothing but its own arrays and the batch's step. The folder goes
when the table is written.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np

from phact.errors import ParameterError
from phact.files import atomic_path, write_text_atomic
from phact.simulation import PackedRuns

__all__ = ["RESUME_SUFFIX", "Checkpoint", "checkpoint_folder", "fingerprint"]

RESUME_SUFFIX = ".resume"
"""The checkpoint folder of ``sweep.csv`` is ``sweep.csv.resume``."""

_HEADER = "sweep.json"
_FORMAT = 1


def checkpoint_folder(out: str | Path) -> Path:
    """The checkpoint folder of a sweep written to ``out``."""
    out = Path(out)
    return out.with_name(out.name + RESUME_SUFFIX)


def fingerprint(packed: PackedRuns, solver: object, duration: float, summary: object) -> str:
    """A hash of everything that decides a sweep's rows: the runs' arrays, the solver (with
    its step), the duration and what is summarized."""
    digest = hashlib.sha256()
    for array in (packed.states, packed.modes, packed.parameters, packed.default_steps):
        digest.update(repr(array.shape).encode())
        digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
    digest.update(f"{solver!r}|{float(duration)!r}|{summary!r}|{_FORMAT}".encode())
    return digest.hexdigest()


class Checkpoint:
    """The checkpoint folder ``folder`` of one sweep (the batch of fingerprint ``key``)."""

    def __init__(self, folder: str | Path, key: str, runs: int) -> None:
        self.folder = Path(folder)
        self.key = key
        self.runs = runs

    def _chunk_path(self, start: int) -> Path:
        return self.folder / f"rows-{start:012d}.npy"

    def start(self, resume: bool) -> np.ndarray | None:
        """Begin: with ``resume``, the rows already done (None if none); without, any old
        checkpoint is cleared. ParameterError("--resume") if the folder holds another sweep's
        rows."""
        if not resume:
            self.clear()
        done = self._load() if resume else None
        self.folder.mkdir(parents=True, exist_ok=True)
        header = {"format": _FORMAT, "fingerprint": self.key, "runs": self.runs}
        write_text_atomic(self.folder / _HEADER, json.dumps(header, indent=1) + "\n")
        return done

    def _load(self, check: bool = True) -> np.ndarray | None:
        header_path = self.folder / _HEADER
        if not header_path.exists():
            return None
        try:
            header = json.loads(header_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            header = {}
        mismatch = header.get("fingerprint") != self.key or header.get("format") != _FORMAT
        if check and mismatch:
            raise ParameterError(
                "--resume", str(self.folder),
                "holds the checkpoint of a different sweep (the scenario, its parameter "
                "file, --vary, -n, --seed or the step changed); run without --resume to "
                "start afresh",
            )
        parts, expected = [], 0
        for path in sorted(self.folder.glob("rows-*.npy")):
            start = int(path.stem.split("-")[1])
            if start != expected:
                break  # a gap: keep only the unbroken beginning
            try:
                rows = np.load(path, allow_pickle=False)
            except (OSError, ValueError):
                break  # unreadable: run it again
            parts.append(rows)
            expected += rows.shape[0]
        return np.concatenate(parts) if parts else None

    def save(self, start: int, rows: np.ndarray) -> None:
        """Keep the summary rows of runs ``start`` onward (one chunk), whole or not at all."""
        path = self._chunk_path(start)
        with atomic_path(path) as partial, open(partial, "wb") as stream:
            np.save(stream, np.asarray(rows, dtype=float), allow_pickle=False)

    def done_count(self) -> int:
        """Runs whose rows are kept now (the unbroken beginning of the batch), whatever its
        fingerprint."""
        rows = self._load(check=False)
        return 0 if rows is None else int(rows.shape[0])

    def clear(self) -> None:
        """Delete the checkpoint (when the table is written, or to start afresh)."""
        shutil.rmtree(self.folder, ignore_errors=True)
