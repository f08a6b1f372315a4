"""What a reproduction of one thesis figure or table returns: runs, metrics, figure data, notes."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import TypeVar

from phact.errors import ParameterError
from phact.parameters import THESIS_SET
from phact.result import SimulationResult
from phact.units import convert

_DOC_LINK = re.compile(r"^docs/[\w./-]+\.md#[\w-]+$")

ORIGINS = ("input", "closed form", "simulation", "fit target", "prediction")
"""Where a metric's number comes from, for a metric with a thesis number (``Metric.origin``):

- ``input``: a parameter value echoed back (Table 3-II's P* against the set's supply);
- ``closed form``: arithmetic on the parameters (eq. 5.3's stiffness, a reference variable);
- ``simulation``: a simulated or linear-analysis number of a set no fit used it for;
- ``fit target``: a number some parameter set was fitted to (the rig set's Table 4-I G_o);
- ``prediction``: a simulated number of a set identified without it (held out of the fit).

``input`` rows are never counted as agreements: agreeing with oneself shows nothing."""

VERDICTS = ("reproduced", "partly", "not reproduced", "not attempted")
"""An observation's verdict (``Observation.verdict``), in the order the scoreboard shows them."""

_OBSERVATION_NAME = re.compile(r"^observation\.[a-z0-9_]+\.[a-z0-9_]+$")


def _relative_difference(ours: float, reference: float | None) -> float | None:
    """(ours - reference) / |reference|, or None without a finite, non-zero reference (or
    with ``ours`` not finite)."""
    if (
        reference is None
        or not math.isfinite(reference)
        or reference == 0.0
        or not math.isfinite(ours)
    ):
        return None
    return (ours - reference) / abs(reference)


@dataclass(frozen=True)
class Metric:
    """One number compared with the thesis (``thesis`` is None where the text gives none).

    ``ours``, ``thesis`` and ``expected`` are in ``unit`` (SI or dimensionless);
    ``ours_in_thesis_unit`` and ``thesis_in_thesis_unit`` may carry them in the thesis's
    lbf-ft-slug unit ``thesis_unit`` for the report.

    ``thesis`` holds only a number the thesis prints (or a statement it makes in words, a
    trend or a count, as 1 for "holds"). A number phact commands or derives to set ours
    against (a commanded K_x, a closed form of the thesis's equation evaluated for the set)
    is ``expected``, with ``expected_formula`` saying how it is had; it is compared apart and
    never counts as agreement with the thesis. ``explained_by`` ("docs/report.md#statuses")
    links the doc that shows why ours departs from the thesis, the note saying the reason.
    ``parameter_set`` is the set the number was computed with, so the report counts the
    statuses of each set apart.
    """

    name: str
    ours: float
    unit: str
    source: str
    thesis: float | None = None
    note: str = ""
    thesis_unit: str = ""
    ours_in_thesis_unit: float | None = None
    thesis_in_thesis_unit: float | None = None
    expected: float | None = None
    expected_formula: str = ""
    explained_by: str = ""
    parameter_set: str = THESIS_SET
    origin: str = ""
    """Where the number comes from (one of ``ORIGINS``); every metric with a thesis number
    has one."""

    def __post_init__(self) -> None:
        if self.origin and self.origin not in ORIGINS:
            raise ParameterError(f"{self.name}.origin", self.origin,
                                 f"must be one of {', '.join(ORIGINS)}")
        if self.expected is not None and not self.expected_formula:
            raise ParameterError(
                f"{self.name}.expected_formula", self.expected_formula,
                "a metric with an expected value must say how it is had (its formula)",
            )
        if self.explained_by and not _DOC_LINK.match(self.explained_by):
            raise ParameterError(
                f"{self.name}.explained_by", self.explained_by,
                "must link a doc of the repository and its heading, docs/<file>.md#<anchor>",
            )
        if self.explained_by and not self.note:
            raise ParameterError(
                f"{self.name}.note", self.note,
                "an explained metric must give its reason in the note",
            )
        if not self.parameter_set:
            raise ParameterError(f"{self.name}.parameter_set", self.parameter_set,
                                 "must name the parameter set the metric was computed with")

    @property
    def relative_difference(self) -> float | None:
        """(ours - thesis) / |thesis|, or None without a thesis number."""
        return _relative_difference(self.ours, self.thesis)

    @property
    def expected_difference(self) -> float | None:
        """(ours - expected) / |expected|, or None without a finite, non-zero expected value.

        Not a comparison with the thesis: ``expected`` is phact's own number.
        """
        return _relative_difference(self.ours, self.expected)

    def as_json(self) -> dict:
        """The metrics.json record: {name, thesis, ours, unit, source, parameter_set} plus
        the extras a metric has (relative difference, note, expected, explained_by)."""
        ours = self.ours if math.isfinite(self.ours) else None
        record = {
            "name": self.name,
            "thesis": self.thesis,
            "ours": ours,
            "unit": self.unit,
            "source": self.source,
            "parameter_set": self.parameter_set,
        }
        if self.relative_difference is not None:
            record["relative_difference"] = self.relative_difference
        if self.note:
            record["note"] = self.note
        if self.expected is not None:
            record["expected"] = self.expected
            record["expected_formula"] = self.expected_formula
            if self.expected_difference is not None:
                record["expected_difference"] = self.expected_difference
        if self.explained_by:
            record["explained_by"] = self.explained_by
        if self.origin:
            record["origin"] = self.origin
        return record


@dataclass(frozen=True)
class Observation:
    """One thing the thesis says its hardware did, and whether a parameter set does it too.

    ``quote`` is the thesis's words; ``criterion`` what counts as reproduced, written from
    those words before the result is looked at; ``measured`` phact's number with its unit (or
    the runs compared); ``verdict`` one of ``VERDICTS``, with ``reason`` saying why where it
    is ``not attempted`` (and, where useful, why any verdict falls as it does). ``name`` is
    ``observation.<section>.<slug>`` ("observation.3_3_5_2.null_equilibrium"); ``source`` the
    section and page ("Sec. 3.3.5.2, p. 52").
    """

    name: str
    parameter_set: str
    source: str
    quote: str
    criterion: str
    measured: str
    verdict: str
    reason: str = ""
    fit_target: bool = False
    """Whether ``parameter_set`` was fitted to it (its verdict shows the fit, not a
    prediction)."""

    def __post_init__(self) -> None:
        if not _OBSERVATION_NAME.match(self.name):
            raise ParameterError("observation.name", self.name,
                                 "must read observation.<section>.<slug>, e.g. "
                                 "observation.3_3_5_2.null_equilibrium")
        if self.verdict not in VERDICTS:
            raise ParameterError(f"{self.name}.verdict", self.verdict,
                                 f"must be one of {', '.join(VERDICTS)}")
        if self.verdict == "not attempted" and not self.reason:
            raise ParameterError(f"{self.name}.reason", self.reason,
                                 "an observation not attempted must say why")
        for field_name in ("parameter_set", "source", "quote", "criterion"):
            if not getattr(self, field_name):
                raise ParameterError(f"{self.name}.{field_name}", "",
                                     "every observation needs one")

    def as_json(self) -> dict:
        """The metrics.json record: kind "observation" and every field."""
        return {
            "name": self.name,
            "kind": "observation",
            "parameter_set": self.parameter_set,
            "source": self.source,
            "quote": self.quote,
            "criterion": self.criterion,
            "measured": self.measured,
            "verdict": self.verdict,
            "reason": self.reason,
            "fit_target": self.fit_target,
        }


@dataclass(frozen=True)
class FigureData:
    """What a figure draws besides simulation runs; each kind of figure subclasses it.

    The kinds live beside the experiments that produce them (``BodeFamily`` in
    ``chapter4_frequency``, ``RootLocus`` in ``poles`` ...), each a frozen dataclass whose
    fields say their units.
    """


Data = TypeVar("Data", bound=FigureData)


@dataclass(frozen=True)
class Reproduction:
    """One thesis figure or table reproduced: its runs, its numbers, what can be compared."""

    key: str
    title: str
    thesis_caption: str
    note: str
    runs: dict[str, SimulationResult] = field(default_factory=dict)
    metrics: list[Metric] = field(default_factory=list)
    settings: dict[str, str] = field(default_factory=dict)
    data: FigureData | None = None
    """What the figure draws besides simulation runs (frequency responses, loci, fits), or
    None where it draws runs only."""
    observations: list[Observation] = field(default_factory=list)
    """The thesis's observations of its hardware this reproduction scores (the scoreboard)."""

    def figure_data(self, kind: type[Data]) -> Data:
        """``data`` as a ``kind``; TypeError if this reproduction carries another kind or none.

        A plotter asks for the kind it draws, so a figure handed the wrong reproduction says so.
        """
        if not isinstance(self.data, kind):
            raise TypeError(
                f"reproduction {self.key} carries {type(self.data).__name__} figure data, "
                f"not {kind.__name__}"
            )
        return self.data


def thesis_metric(
    name: str,
    ours: float,
    unit: str,
    thesis_unit: str,
    source: str,
    thesis: float | None = None,
    note: str = "",
    **fields: object,
) -> Metric:
    """A metric in SI ``unit`` with ours and the thesis's value (SI) also in ``thesis_unit``.

    ``fields`` are further Metric fields (``expected``, ``expected_formula``,
    ``explained_by``, ``parameter_set``).
    """
    return Metric(
        name, ours, unit, source, thesis=thesis, note=note, thesis_unit=thesis_unit,
        ours_in_thesis_unit=convert(ours, unit, thesis_unit) if math.isfinite(ours) else None,
        thesis_in_thesis_unit=None if thesis is None else convert(thesis, unit, thesis_unit),
        **fields,  # type: ignore[arg-type]
    )
