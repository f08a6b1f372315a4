"""The scoreboard: every observation of the catalogue judged on each set from the report's metrics.

Runs no simulation: the ``data_chapter*`` reproductions and Table 5-I's map and chapter 6's
figures of merit have measured everything; each observation's verdict reads their metrics and
applies the catalogue's criterion. An observation whose numbers a partial run did not measure
is left out (``phact reproduce`` with every reproduction scores them all).
"""

from __future__ import annotations

from collections.abc import Iterable

from phact.experiments.base import Observation, Reproduction
from phact.experiments.observations.base import JUDGES, SETS, Values, prefix
from phact.experiments.observations.catalogue import catalogue

__all__ = ["SCOREBOARD", "score"]

SCOREBOARD = "scoreboard"
"""The scoreboard's reproduction key."""


def _measured_on(parameter_set: str, metrics: dict[str, float]) -> bool:
    marker = prefix(parameter_set) + "observation_data."
    return any(name.startswith(marker) for name in metrics)


def score(reproductions: Iterable[Reproduction]) -> Reproduction | None:
    """The scoreboard of ``reproductions``' metrics, or None where no set's observations were
    measured."""
    metrics = {m.name: m.ours for rep in reproductions for m in rep.metrics}
    observations = []
    for parameter_set in SETS:
        if not _measured_on(parameter_set, metrics):
            continue
        values = Values(parameter_set, metrics)
        for entry in catalogue():
            judge = JUDGES[entry.name]
            if not all(name in values for name in judge.needs):
                continue
            verdict, measured = judge.verdict(values)
            observations.append(Observation(
                entry.name, parameter_set, entry.source, entry.quote, entry.criterion,
                measured, verdict, judge.reason,
                fit_target=entry.fit_target and parameter_set == "thesis1983_rig"))
    if not observations:
        return None
    return Reproduction(
        SCOREBOARD, "The hardware's observations, scored",
        "What the thesis says its rig did, set by set",
        "Every observation the thesis makes of its hardware, with its words, the criterion "
        "written from them before any result was looked at, what phact measured and the "
        "verdict. 'fit target' marks an observation the rig set was fitted to: it shows the "
        "fit, not a prediction.", observations=observations)
