"""The parameter sets the page may read: the named actuator sets phact ships, and uploaded files.

The page never opens a path that a user typed: it lists the shipped sets by name
(:func:`page_sets`) and reads an uploaded TOML file's bytes (:func:`read_uploaded_set`) with
phact's own loader, so an uploaded set is validated exactly as ``phact parameters FILE`` does,
under the same limits (its size, its TOML nesting, every unit checked before pint reads it),
and its errors name the field and the fix. The page parses it off the server's thread
(:func:`read_upload`), so that one upload never holds up another session.
"""

from __future__ import annotations

import asyncio
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from phact.errors import ParameterError
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    Payload,
    available_parameter_sets,
    load_parameter_set,
    load_payload,
)

__all__ = ["MAX_UPLOAD_BYTES", "PageSet", "load_page_set", "page_sets", "read_upload",
           "read_uploaded_set"]

MAX_UPLOAD_BYTES = 1_000_000
"""Largest parameter file the page accepts, bytes: a parameter set is a few kilobytes."""


@dataclass(frozen=True)
class PageSet:
    """A parameter set as the page uses it: the actuator, and the payload its scenarios carry.

    ``payload`` is the set's own ``[payload]`` table, or the thesis's 0.32 slug payload
    (Table 4-I) when the set has none (``payload_source`` says which).
    """

    label: str
    actuator: ActuatorParameters
    payload: Payload
    payload_source: str


def page_sets() -> list[str]:
    """The shipped sets the page offers: those that load as an actuator (a linear set such as
    ``thesis1983_linear`` is Table 4-I's coefficients, not an actuator, and is left out)."""
    names = []
    for name in available_parameter_sets():
        try:
            load_parameter_set(name)
        except ParameterError:
            continue
        names.append(name)
    return names


def _with_payload(label: str, actuator: ActuatorParameters, own: Payload | None) -> PageSet:
    if own is not None:
        return PageSet(label, actuator, own, f"the [payload] table of {label}")
    thesis = load_payload(THESIS_SET)
    assert thesis is not None  # the thesis's set ships its payload
    return PageSet(label, actuator, thesis,
                   f"{label} has no [payload] table: the thesis's payload (Table 4-I)")


def load_page_set(name: str) -> PageSet:
    """The shipped set ``name`` (one of :func:`page_sets`), else ParameterError naming them."""
    offered = page_sets()
    if name not in offered:
        raise ParameterError("parameter_set", name, f"must be one of {', '.join(offered)}")
    return _with_payload(name, load_parameter_set(name), load_payload(name))


def read_uploaded_set(content: bytes, filename: str) -> PageSet:
    """An uploaded parameter file (its bytes and the name the browser gave), validated by
    phact's loader; ParameterError (naming the field, the file called ``filename``) if it is
    not a loadable actuator set."""
    shown = Path(filename or "uploaded.toml").name
    if len(content) > MAX_UPLOAD_BYTES:
        raise ParameterError(
            "file", shown,
            f"is {len(content)} bytes; a parameter set is a few kilobytes (at most "
            f"{MAX_UPLOAD_BYTES}): upload the TOML file that `phact parameters --export` writes",
        )
    with tempfile.TemporaryDirectory(prefix="phact-upload-") as folder:
        # A fixed name in a private folder: the upload's own name never becomes a path.
        path = Path(folder) / "uploaded.toml"
        path.write_bytes(content)
        try:
            actuator = load_parameter_set(path)
            payload = load_payload(path)
        except ParameterError as exc:
            value = _renamed(exc.value, str(path), shown)
            raise ParameterError(exc.field, value,
                                 _renamed(exc.allowed, str(path), shown)) from None
    return _with_payload(shown, actuator, payload)


_PARSERS = ThreadPoolExecutor(max_workers=2, thread_name_prefix="phact-upload")
"""Where uploads are parsed: threads beside the server's own, which answers every session."""


async def read_upload(content: bytes, filename: str) -> PageSet:
    """:func:`read_uploaded_set` in a worker thread, awaited: the server's event loop (every
    session's sliders and plots) goes on while the file is parsed and validated."""
    loop = asyncio.get_running_loop()
    return await loop.run_in_executor(_PARSERS, read_uploaded_set, content, filename)


def _renamed(text: object, path: str, shown: str) -> object:
    """``text`` with the upload's private path replaced by the name the user knows."""
    return text.replace(path, shown) if isinstance(text, str) else text
