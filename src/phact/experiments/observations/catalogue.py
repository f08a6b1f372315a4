"""The catalogue of the thesis's observations of its hardware: quotes and criteria, as data.

``catalogue.toml`` beside this module holds each observation's name, section, the thesis's
words and the criterion that counts as reproduced, written before any result was looked at.
The measurements and verdicts (the ``data_chapter*`` modules) implement those criteria; a test
checks that every catalogue entry has exactly one verdict and every verdict an entry.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import cache
from importlib.resources import files

__all__ = ["Entry", "catalogue", "entry"]


@dataclass(frozen=True)
class Entry:
    """One observation of the hardware: ``name`` (observation.<section>.<slug>), ``source``
    (section and page), ``quote`` (the thesis's words), ``criterion`` (what counts as
    reproduced and partly), and whether the rig set was fitted to it (``fit_target``)."""

    name: str
    source: str
    quote: str
    criterion: str
    fit_target: bool = False

    @property
    def slug(self) -> str:
        """The name without its ``observation.`` prefix: <section>.<slug>."""
        return self.name.split(".", 1)[1]


@cache
def catalogue() -> tuple[Entry, ...]:
    """Every observation, in the catalogue's order (the thesis's)."""
    text = files("phact.experiments.observations").joinpath("catalogue.toml").read_text()
    return tuple(Entry(**row) for row in tomllib.loads(text)["observation"])


def entry(name: str) -> Entry:
    """The catalogue's entry called ``name``; KeyError naming it if there is none."""
    for found in catalogue():
        if found.name == name:
            return found
    raise KeyError(f"no observation {name!r} in the catalogue")
