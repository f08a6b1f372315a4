"""What a reproduction of one thesis figure or table returns: runs, metrics, figure data, notes."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TypeVar

from phact.result import SimulationResult
from phact.units import convert


@dataclass(frozen=True)
class Metric:
    """One number compared with the thesis (``thesis`` is None where the text gives none).

    ``ours`` and ``thesis`` are in ``unit`` (SI or dimensionless); ``thesis_unit_value`` may
    carry ours in the thesis's lbf-ft-slug unit ``thesis_unit`` for the report.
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

    @property
    def relative_difference(self) -> float | None:
        """(ours - thesis) / |thesis|, or None without a thesis number."""
        if (
            self.thesis is None
            or not math.isfinite(self.thesis)
            or self.thesis == 0.0
            or not math.isfinite(self.ours)
        ):
            return None
        return (self.ours - self.thesis) / abs(self.thesis)

    def as_json(self) -> dict:
        """The metrics.json record: {name, thesis, ours, unit, source} plus extras."""
        ours = self.ours if math.isfinite(self.ours) else None
        record = {
            "name": self.name,
            "thesis": self.thesis,
            "ours": ours,
            "unit": self.unit,
            "source": self.source,
        }
        if self.relative_difference is not None:
            record["relative_difference"] = self.relative_difference
        if self.note:
            record["note"] = self.note
        return record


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
) -> Metric:
    """A metric in SI ``unit`` with ours and the thesis's value (SI) also in ``thesis_unit``."""
    return Metric(
        name, ours, unit, source, thesis=thesis, note=note, thesis_unit=thesis_unit,
        ours_in_thesis_unit=convert(ours, unit, thesis_unit) if math.isfinite(ours) else None,
        thesis_in_thesis_unit=None if thesis is None else convert(thesis, unit, thesis_unit),
    )
