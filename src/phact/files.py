"""Files written whole or not at all: a temporary name beside the target, renamed when done.

An interrupted command (Ctrl-C, a crash, a full disk) then leaves either the complete file or
none, never half of one; a reader never sees a file being written. The rename is atomic on
every file system phact supports (``os.replace`` within one folder).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["PARTIAL", "atomic_path", "write_text_atomic"]

PARTIAL = ".partial"
"""Suffix of a file being written (``.<name>.<pid>.partial``); one left behind is garbage."""


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path to write ``path``'s content to; renamed to ``path`` if the block ends
    normally, deleted if it raises (KeyboardInterrupt included)."""
    path = Path(path)
    partial = path.with_name(f".{path.name}.{os.getpid()}{PARTIAL}")
    try:
        yield partial
        partial.replace(path)
    finally:
        partial.unlink(missing_ok=True)


def write_text_atomic(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` whole or not at all; the path written."""
    path = Path(path)
    with atomic_path(path) as partial:
        partial.write_text(text, encoding=encoding)
    return path
