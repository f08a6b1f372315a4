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
import re
import shutil
import warnings
from pathlib import Path

import numpy as np

from phact.errors import FileName, ParameterError, PhactWarning, echoed
from phact.files import PARTIAL, atomic_path, read_input, write_text_atomic
from phact.simulation import PackedRuns

__all__ = ["RESUME_SUFFIX", "Checkpoint", "CheckpointWarning", "checkpoint_folder",
           "fingerprint"]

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


class CheckpointWarning(PhactWarning):
    """A file in a sweep's checkpoint folder is not one the sweep wrote (a stray name, a chunk
    of the wrong shape): it is skipped, and its runs are run again."""


_CHUNK = re.compile(r"^rows-(?P<start>\d{12})\.npy$")
_HEADER_BYTES = 100_000
"""Largest header read: the sweep's own is some 150 bytes."""


def _skipped(path: Path, why: str) -> None:
    warnings.warn(f"{path}: {why}; skipped, its runs are run again", CheckpointWarning,
                  stacklevel=3)


class Checkpoint:
    """The checkpoint folder ``folder`` of one sweep (the batch of fingerprint ``key``, of
    ``runs`` runs whose rows are ``width`` figures each)."""

    def __init__(self, folder: str | Path, key: str, runs: int, width: int | None = None) -> None:
        self.folder = Path(folder)
        self.key = key
        self.runs = runs
        self.width = width

    def _chunk_path(self, start: int) -> Path:
        return self.folder / f"rows-{start:012d}.npy"

    def start(self, resume: bool) -> np.ndarray | None:
        """Begin: with ``resume``, the rows already done (None if none); without, any old
        checkpoint is cleared. ParameterError("--resume") if the folder holds another sweep's
        rows, ParameterError("out") if it is not a checkpoint folder at all."""
        self.check()
        if not resume:
            self.clear()
        done = self._load() if resume else None
        self.folder.mkdir(parents=True, exist_ok=True)
        header = {"format": _FORMAT, "fingerprint": self.key, "runs": self.runs}
        write_text_atomic(self.folder / _HEADER, json.dumps(header, indent=1) + "\n")
        return done

    def check(self) -> bool:
        """Whether the folder exists; ParameterError if it is not a folder of checkpoint
        files (a file of that name, a link, a folder of the user's own): said before the
        sweep starts, since starting afresh deletes it."""
        if not self.folder.exists() and not self.folder.is_symlink():
            return False
        if self.folder.is_symlink() or not self.folder.is_dir():
            raise ParameterError("out", FileName(self.folder), "the sweep keeps its checkpoint "
                                 "under this name, which is taken by a file or a link: move "
                                 "it, or write the table elsewhere")
        foreign = sorted(entry.name for entry in self.folder.iterdir()
                         if entry.name != _HEADER and not entry.name.endswith(PARTIAL)
                         and not entry.name.startswith("rows-"))
        if foreign:
            raise ParameterError("out", FileName(self.folder), "the sweep keeps its checkpoint "
                                 f"in this folder, which holds files it did not write "
                                 f"({echoed(foreign)}): phact deletes nothing of yours; move "
                                 "them, or write the table elsewhere")
        return True

    def _header(self) -> dict:
        try:
            data = read_input(self.folder / _HEADER, "--resume", "checkpoint header",
                              limit=_HEADER_BYTES)
            header = json.loads(data.decode("utf-8"))
        except (ParameterError, ValueError):  # unreadable: as if of another sweep
            return {}
        return header if isinstance(header, dict) else {}

    def _load(self, check: bool = True) -> np.ndarray | None:
        if not self.check() or not (self.folder / _HEADER).exists():
            return None
        header = self._header()
        mismatch = header.get("fingerprint") != self.key or header.get("format") != _FORMAT
        if check and mismatch:
            raise ParameterError(
                "--resume", FileName(self.folder),
                "holds the checkpoint of a different sweep (the scenario, its parameter "
                "file, --vary, -n, --seed or the step changed); run without --resume to "
                "start afresh",
            )
        chunks = {}
        for path in sorted(self.folder.glob("rows-*")):
            named = _CHUNK.match(path.name)
            if named is None:
                _skipped(path, "not a chunk's name (rows-<12 digits>.npy)")
            else:
                chunks[int(named["start"])] = path
        parts, expected = [], 0
        while expected in chunks:
            rows = self._chunk(chunks.pop(expected), expected, check)
            if rows is None:
                break
            parts.append(rows)
            expected += rows.shape[0]
        # Past a gap or a bad chunk: kept only the unbroken beginning (the rest runs again).
        return np.concatenate(parts) if parts else None

    def _chunk(self, path: Path, start: int, check: bool) -> np.ndarray | None:
        """The rows of the chunk file ``path`` starting at run ``start``, or None (said) if
        it is not a chunk of this sweep."""
        left = self.runs - start
        if not path.is_file() or path.is_symlink():
            _skipped(path, "not a regular file")
            return None
        width = self.width if self.width is not None else 1
        if check and path.stat().st_size > 4096 + 8 * left * width:
            _skipped(path, f"larger than the {left} runs left of this sweep could make it")
            return None
        try:
            rows = np.load(path, allow_pickle=False)
        except (OSError, ValueError, EOFError) as exc:
            _skipped(path, f"unreadable ({exc})")
            return None
        shaped = rows.ndim == 2 and rows.dtype.kind == "f" and rows.shape[0] >= 1
        if check:
            shaped = shaped and rows.shape[0] <= left and (
                self.width is None or rows.shape[1] == self.width)
        if not shaped:
            _skipped(path, f"not a chunk of this sweep's rows (an array of {rows.shape} "
                     f"{rows.dtype})")
            return None
        return rows

    def save(self, start: int, rows: np.ndarray) -> None:
        """Keep the summary rows of runs ``start`` onward (one chunk), whole or not at all."""
        path = self._chunk_path(start)
        with atomic_path(path) as partial, open(partial, "wb") as stream:
            np.save(stream, np.asarray(rows, dtype=float), allow_pickle=False)

    def done_count(self) -> int:
        """Runs whose rows are kept now (the unbroken beginning of the batch), whatever its
        fingerprint."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", CheckpointWarning)  # said when it is resumed
            try:
                rows = self._load(check=False)
            except ParameterError:
                return 0
        return 0 if rows is None else int(rows.shape[0])

    def clear(self) -> None:
        """Delete the checkpoint (when the table is written, or to start afresh): only a
        folder of the sweep's own files; one that holds anything else is kept, and said."""
        try:
            ours = self.check()
        except ParameterError as exc:
            warnings.warn(f"{exc}; it is kept as it is", CheckpointWarning, stacklevel=2)
            return
        if ours:
            shutil.rmtree(self.folder, ignore_errors=True)
