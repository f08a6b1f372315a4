"""How an observation is measured and judged: data metrics per set, and a verdict from them.

Each ``data_chapter*`` module holds, side by side, the reproductions that measure what the
observations need (metrics named ``observation_data.<section>.<slug>.<quantity>``, with the
set's prefix: ``rig.`` for ``thesis1983_rig``, none for ``thesis1983``) and, for each
observation, a verdict: a function of those numbers (and of other reproductions' metrics, such
as Table 5-I's map) that applies the catalogue's criterion. The scoreboard
(:mod:`phact.experiments.observations.scoreboard`) runs every verdict once all reproductions are
done, so that a verdict never runs a simulation of its own.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from phact.experiments.base import Metric
from phact.parameters import THESIS_SET

__all__ = [
    "JUDGES",
    "RIG",
    "SETS",
    "Judge",
    "Values",
    "data_metric",
    "data_name",
    "data_names",
    "judges",
    "prefix",
]

RIG = "thesis1983_rig"
SETS = (THESIS_SET, RIG)
"""The parameter sets every observation is scored on."""

PREFIX = {THESIS_SET: "", RIG: "rig."}


def prefix(parameter_set: str) -> str:
    """The metric-name prefix of ``parameter_set``'s reproductions ("rig." for the rig)."""
    return PREFIX[parameter_set]


def data_name(slug: str, quantity: str) -> str:
    """``observation_data.<slug>.<quantity>``: a number an observation's verdict reads."""
    return f"observation_data.{slug}.{quantity}"


def data_names(slug: str, *quantities: str) -> tuple[str, ...]:
    """The :func:`data_name` of each of ``quantities`` of ``slug``: what a verdict needs."""
    return tuple(data_name(slug, quantity) for quantity in quantities)


def data_metric(parameter_set: str, slug: str, quantity: str, value: float, unit: str,
                note: str, source: str = "") -> Metric:
    """One measured number for an observation, named for its set."""
    return Metric(prefix(parameter_set) + data_name(slug, quantity), float(value), unit,
                  source or f"observation {slug}", note=note, parameter_set=parameter_set)


class Values:
    """One set's metrics by name without the set's prefix: ``values["impedance.x"]`` reads
    ``rig.impedance.x`` for the rig; ``values.data(slug, quantity)`` an observation's own."""

    def __init__(self, parameter_set: str, metrics: Mapping[str, float]) -> None:
        self.parameter_set = parameter_set
        self._prefix = prefix(parameter_set)
        self._metrics = metrics

    def __getitem__(self, name: str) -> float:
        return self._metrics[self._prefix + name]

    def __contains__(self, name: str) -> bool:
        return self._prefix + name in self._metrics

    def data(self, slug: str, quantity: str) -> float:
        """An observation's own measured number."""
        return self[data_name(slug, quantity)]


@dataclass(frozen=True)
class Judge:
    """The verdict of one observation: ``needs`` are the metric names (without the set's
    prefix) it reads, ``verdict`` gives (verdict, what was measured) from them."""

    name: str
    needs: tuple[str, ...]
    verdict: Callable[[Values], tuple[str, str]]
    reason: str = ""
    """Why it is not attempted (for an observation that measures nothing)."""


JUDGES: dict[str, Judge] = {}


def judges(name: str, needs: tuple[str, ...] = (), reason: str = ""
           ) -> Callable[[Callable[[Values], tuple[str, str]]], Callable]:
    """Register the decorated function as observation ``name``'s verdict."""

    def register(function: Callable[[Values], tuple[str, str]]) -> Callable:
        if name in JUDGES:
            raise ValueError(f"observation {name} is judged twice")
        JUDGES[name] = Judge(name, needs, function, reason)
        return function

    return register


def grade(reproduced: bool, partly: bool) -> str:
    """The verdict of a criterion's two tiers."""
    if reproduced:
        return "reproduced"
    return "partly" if partly else "not reproduced"


def within(value: float, low: float, high: float) -> bool:
    """low <= value <= high, False for NaN."""
    return math.isfinite(value) and low <= value <= high


def fmt(value: float, unit: str = "", digits: int = 3) -> str:
    """A number to ``digits`` figures with its unit ("inf", "none" for NaN)."""
    if math.isnan(value):
        return "none"
    text = "inf" if math.isinf(value) else f"{value:.{digits}g}"
    return f"{text} {unit}".strip()


def rising(values: list[float]) -> bool:
    """Whether each value is above the one before."""
    return all(b > a for a, b in itertools.pairwise(values))


def falling(values: list[float]) -> bool:
    """Whether each value is below the one before."""
    return all(b < a for a, b in itertools.pairwise(values))
