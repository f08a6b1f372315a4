"""Files phact reads and writes: inputs read under limits, outputs checked first and written
whole or not at all.

An input (a scenario, a parameter file, a data file) is read only if it is a regular file (a
named pipe would block forever, ``/dev/zero`` never ends), no larger than its cap
(:func:`input_limit`, 10 MB for TOML, ``PHACT_MAX_INPUT``), and a TOML document only if its
arrays and tables nest no deeper than :data:`MAX_TOML_NESTING` (checked before the parser,
which recurses, sees it). An output's place is checked before any work (:func:`check_output`):
not a folder, in a folder that exists and can be written.

A file is written under a temporary name beside the target and renamed when done. An
interrupted command (Ctrl-C, a crash, a full disk) then leaves either the complete file or
none, never half of one; a reader never sees a file being written. The rename is atomic on
every file system phact supports (``os.replace`` within one folder).
"""

from __future__ import annotations

import math
import os
import re
import stat
import tomllib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from phact.errors import FileName, ParameterError

__all__ = [
    "DEFAULT_MAX_DATA",
    "DEFAULT_MAX_INPUT",
    "MAX_DATA_ENV",
    "MAX_INPUT_ENV",
    "MAX_TOML_NESTING",
    "PARTIAL",
    "atomic_path",
    "check_output",
    "check_output_folder",
    "data_limit",
    "input_limit",
    "parse_size",
    "parse_toml",
    "read_input",
    "write_text_atomic",
]

DEFAULT_MAX_INPUT = 10_000_000
"""Largest TOML input read by default, bytes (10 MB): a parameter set or a scenario is a few
kilobytes, and Python's TOML parser takes seconds per megabyte."""

MAX_INPUT_ENV = "PHACT_MAX_INPUT"
"""Environment variable raising (or lowering) :data:`DEFAULT_MAX_INPUT`: ``"50 MB"``."""

DEFAULT_MAX_DATA = 100_000_000
"""Largest CSV data file (a measured record, a frequency response) read by default, bytes
(100 MB: about 3 million rows of a few channels)."""

MAX_DATA_ENV = "PHACT_MAX_DATA"
"""Environment variable raising (or lowering) :data:`DEFAULT_MAX_DATA`."""

MAX_TOML_NESTING = 32
"""Deepest arrays and tables of a TOML document (the thesis's set nests 2 deep)."""

_SIZE_UNITS = {"": 1, "b": 1, "kb": 10**3, "mb": 10**6, "gb": 10**9, "tb": 10**12,
               "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}
_SIZE = re.compile(r"^\s*(?P<number>[0-9.eE+]+)\s*(?P<unit>[a-zA-Z]*)\s*$")


def parse_size(field: str, text: str | int | float) -> int:
    """A size in bytes from ``"4 GB"``, ``"512 MiB"``, ``"1e9"`` or a number of bytes;
    ParameterError naming ``field`` otherwise."""
    allowed = 'must be a positive size in bytes, or with a unit: "4 GB", "512 MiB"'
    if isinstance(text, bool):
        raise ParameterError(field, text, allowed)
    if isinstance(text, int | float):
        number, unit = float(text), ""
    else:
        match = _SIZE.match(str(text))
        if match is None or match["unit"].lower() not in _SIZE_UNITS:
            raise ParameterError(field, text, allowed)
        try:
            number = float(match["number"])
        except ValueError:
            raise ParameterError(field, text, allowed) from None
        unit = match["unit"].lower()
    size = number * _SIZE_UNITS[unit]
    if not math.isfinite(size) or size < 1:
        raise ParameterError(field, text, allowed)
    return int(size)


def input_limit() -> int:
    """The largest TOML input read, bytes: ``PHACT_MAX_INPUT`` if set, else 10 MB."""
    asked = os.environ.get(MAX_INPUT_ENV)
    return DEFAULT_MAX_INPUT if not asked else parse_size(MAX_INPUT_ENV, asked)


def data_limit() -> int:
    """The largest CSV data file read, bytes: ``PHACT_MAX_DATA`` if set, else 100 MB."""
    asked = os.environ.get(MAX_DATA_ENV)
    return DEFAULT_MAX_DATA if not asked else parse_size(MAX_DATA_ENV, asked)


def _size_text(count: float) -> str:
    for unit, factor in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= factor:
            return f"{count / factor:.3g} {unit}"
    return f"{count:.0f} bytes"


_NOT_REGULAR = ((stat.S_ISDIR, "is a folder"), (stat.S_ISFIFO, "is a named pipe"),
                (stat.S_ISCHR, "is a device"), (stat.S_ISBLK, "is a device"),
                (stat.S_ISSOCK, "is a socket"))


def read_input(path: str | Path, field: str, kind: str = "file", *, limit: int | None = None,
               error: type[ParameterError] = ParameterError,
               variable: str = MAX_INPUT_ENV) -> bytes:
    """The bytes of the input file ``path`` (a ``kind``: "scenario file", "parameter file"),
    read only if it is a regular file of at most ``limit`` bytes (default
    :func:`input_limit`; the message says ``variable`` raises it). ``error(field, path,
    why)`` otherwise: no such file, a folder, a named pipe, a device or a socket (named as
    such, never waited on), too large (with the limit and how to raise it), unreadable."""
    limit = input_limit() if limit is None else limit
    shown = FileName(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        # Non-blocking: opening a named pipe with no writer returns at once (fstat names it).
        descriptor = os.open(path, flags)
    except FileNotFoundError:
        raise error(field, shown, f"no such {kind}") from None
    except IsADirectoryError:
        raise error(field, shown, f"is a folder, not a {kind}") from None
    except OSError as exc:
        raise error(field, shown, f"cannot be read ({exc.strerror or exc})") from None
    except ValueError:  # a NUL character, which no file name holds
        raise error(field, shown, f"is not a file name (it holds a NUL character): give the "
                    f"{kind}'s path") from None
    try:
        info = os.fstat(descriptor)
        for test, what in _NOT_REGULAR:
            if test(info.st_mode):
                raise error(field, shown, f"{what}, not a {kind}: phact reads regular files only")
        too_large = (f"more than the limit of {_size_text(limit)} for a {kind}; raise it with "
                     f"{variable} (e.g. {variable}=\"{_size_text(10 * limit)}\") if you mean it")
        if info.st_size > limit:
            raise error(field, shown, f"is {_size_text(info.st_size)}, {too_large}")
        with os.fdopen(descriptor, "rb", closefd=False) as stream:
            data = stream.read(limit + 1)
    except OSError as exc:
        raise error(field, shown, f"cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(descriptor)
    if len(data) > limit:  # it grew since fstat
        raise error(field, shown, f"is larger than {_size_text(limit)}, {too_large}")
    return data


# A TOML string, comment, bracket, dot or separator, longest first at each place: strings and
# comments are skipped whole (their brackets and dots are text), the rest counted.
_TOML_TOKEN = re.compile(
    r'"{3}(?:\\[\s\S]|[^\\])*?"{3,5}|\'{3}[\s\S]*?\'{3,5}|"(?:\\.|[^"\\\n])*"|\'[^\'\n]*\''
    r"|#[^\n]*|[\[\]{}.=,\n]"
)


def _too_deep(text: str) -> bool:
    """Whether the arrays, inline tables or dotted keys (``a.b.c = 1``) of a TOML text nest
    deeper than :data:`MAX_TOML_NESTING`, read without the parser (and stopped there): the
    parser recurses into brackets, and takes quadratic time over a long dotted key."""
    if text.count("[") + text.count("{") + text.count(".") <= MAX_TOML_NESTING:
        return False
    depth = dots = 0
    for token in _TOML_TOKEN.finditer(text):
        mark = token.group()
        if mark == ".":
            dots += 1
            if dots > MAX_TOML_NESTING:
                return True
            continue
        if len(mark) == 1:
            dots = 0  # a key's dots end at "=", a separator, a line's end or a bracket
        if mark in ("[", "{"):
            depth += 1
            if depth > MAX_TOML_NESTING:
                return True
        elif mark in ("]", "}"):
            depth = max(depth - 1, 0)
    return False


def _document_depth(document: dict[str, Any]) -> int:
    """How deep a parsed document's tables and arrays nest (dotted keys nest too), without
    recursing."""
    deepest = 0
    pending: list[tuple[object, int]] = [(document, 0)]
    while pending:
        item, depth = pending.pop()
        deepest = max(deepest, depth)
        if depth > MAX_TOML_NESTING:
            break
        children = item.values() if isinstance(item, dict) else item
        pending.extend((child, depth + 1) for child in children
                       if isinstance(child, dict | list))
    return deepest


def parse_toml(data: bytes, field: str, label: str,
               error: type[ParameterError] = ParameterError) -> dict[str, Any]:
    """The TOML document ``data`` (UTF-8) of the file called ``label``; ``error(field, label,
    why)`` if it is not UTF-8 or TOML, or nests deeper than :data:`MAX_TOML_NESTING` (said
    before the parser, which recurses, is given it)."""
    label = FileName(label)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(field, label, f"is not a valid TOML file: not UTF-8 text ({exc})") from None
    deep = f"its arrays, tables or dotted keys nest deeper than {MAX_TOML_NESTING}"
    if _too_deep(text):
        raise error(field, label, f"is not a TOML file phact reads: {deep}")
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(field, label, f"is not a valid TOML file ({exc})") from None
    except ValueError as exc:  # an integer of more than 4300 digits, which Python refuses
        raise error(field, label, f"is not a TOML file phact reads ({exc})") from None
    except RecursionError:  # not reached after the check above; never a traceback
        raise error(field, label, f"is not a TOML file phact reads: {deep}") from None
    if _document_depth(document) > MAX_TOML_NESTING:
        raise error(field, label, f"is not a TOML file phact reads: {deep} (dotted keys)")
    return document


def _unwritable(folder: Path, name: str) -> str | None:
    """Why a file called ``name`` cannot be made in ``folder`` (tried: made and removed)."""
    probe = folder / f".{name}.{os.getpid()}{PARTIAL}"
    try:
        with open(probe, "xb"):
            pass
    except OSError as exc:
        return f"cannot be written there ({exc.strerror or exc})"
    finally:
        probe.unlink(missing_ok=True)
    return None


def check_output(path: str | Path, field: str, suffixes: tuple[str, ...] = ()) -> Path:
    """``path`` if a file can be written there, checked before any work: ParameterError
    naming ``field`` and the path for a folder, a missing folder, something not a regular
    file (a device), a place that cannot be written (tried: a file is made there and
    removed), or a suffix not among ``suffixes``."""
    path = Path(path).expanduser()
    shown = FileName(path)
    if "\0" in str(path):
        raise ParameterError(field, shown, "is not a file name (it holds a NUL character)")
    if suffixes and path.suffix.lower() not in suffixes:
        endings = " or ".join(f'"{suffix}"' for suffix in suffixes)
        raise ParameterError(field, shown, f"must be a file name ending in {endings}")
    if path.is_dir():
        raise ParameterError(field, shown, "is a folder; give a file name")
    if not path.parent.is_dir():
        raise ParameterError(field, shown, f"the folder {str(path.parent)!r} does not exist: "
                             "create it, or give a path in a folder that does")
    if path.exists() and not path.is_file():
        raise ParameterError(field, shown, "is not a regular file (a device, a pipe): give a "
                             "file name")
    why = _unwritable(path.parent, path.name)
    if why is not None:
        raise ParameterError(field, shown, why)
    return path


def check_output_folder(path: str | Path, field: str) -> Path:
    """``path`` if files can be written into it as a folder (one that exists, or one that can
    be made in an existing folder), checked before any work and without making it:
    ParameterError naming ``field`` for a file, a missing parent, a place that cannot be
    written."""
    path = Path(path).expanduser()
    shown = FileName(path)
    if "\0" in str(path):
        raise ParameterError(field, shown, "is not a folder's name (it holds a NUL character)")
    if path.exists() and not path.is_dir():
        raise ParameterError(field, shown, "is a file, not a folder: give a folder's path")
    folder = next((above for above in (path, *path.parents) if above.exists()), Path("."))
    if not folder.is_dir():
        raise ParameterError(field, shown, f"{str(folder)!r} is a file, not a folder: give a "
                             "folder's path")
    why = _unwritable(folder, "phact")
    if why is not None:
        raise ParameterError(field, shown, why)
    return path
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
