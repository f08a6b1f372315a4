"""A sweep's table written to CSV or Parquet, and read back; its outcome in a few numbers.

CSV keeps every float to the last bit (shortest repr) and writes a figure that does not
exist (a settling time of a run that never settles) as an empty field; Parquet (the
``[parquet]`` extra, pyarrow) keeps the column types and writes it as a null. Both read back
to the same table.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from phact.errors import ParameterError
from phact.extras import require
from phact.files import atomic_path, check_output

__all__ = [
    "COMPLETED",
    "FORMATS",
    "INVALID",
    "KEY_FIGURES",
    "FigureRange",
    "check_destination",
    "figure_ranges",
    "read_table",
    "status_counts",
    "status_group",
    "write_table",
]

FORMATS = (".csv", ".parquet")
"""The file types a sweep's table is written to, by suffix."""

KEY_FIGURES = ("final_position_m", "peak_abs_position_m", "peak_sensor_force_n",
               "settling_time_s")
"""The figures of merit a sweep's summary shows."""

COMPLETED = ("ok", "end stop")
"""Statuses of runs that ran their whole duration (their figures are the summary's)."""


def _format(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ParameterError(
            "out", str(path), "must be a file ending in .csv or .parquet, e.g. sweep.csv"
        )
    return suffix


def check_destination(path: str | Path) -> Path:
    """``path`` if a table can be written there (a .csv, or a .parquet with pyarrow
    installed): checked before a long sweep rather than after it."""
    path = Path(path)
    if _format(path) == ".parquet":
        require("parquet")
    return check_output(path, "out")


def write_table(frame: pd.DataFrame, path: str | Path) -> Path:
    """Write ``frame`` to ``path``, CSV or Parquet by its suffix, whole or not at all (under
    a temporary name, then renamed); the path written."""
    path = Path(path)
    kind = _format(path)
    if kind == ".parquet":
        require("parquet")
    with atomic_path(path) as partial:
        if kind == ".parquet":
            frame.to_parquet(partial, index=False, engine="pyarrow")
        else:
            frame.to_csv(partial, index=False)
    return path


def read_table(path: str | Path) -> pd.DataFrame:
    """Read a table :func:`write_table` wrote (status as text, end_stop as booleans)."""
    path = Path(path)
    if _format(path) == ".parquet":
        require("parquet")
        return pd.read_parquet(path, engine="pyarrow")
    return pd.read_csv(path, keep_default_na=False, na_values=[""],
                       dtype={"status": str, "end_stop": bool})


INVALID = "invalid: "
"""How the status of a run the scenario refuses begins (then the scenario's message)."""


def status_group(status: str) -> str:
    """A status without the value that made a run invalid: "invalid: load.mass"."""
    if status.startswith(INVALID):
        return INVALID + status[len(INVALID):].split(" = ")[0]
    return status


def status_counts(frame: pd.DataFrame) -> dict[str, int]:
    """How many runs ended each way (invalid runs by the key that made them so), the most
    frequent first."""
    counts = frame["status"].map(status_group).value_counts(sort=True)
    return {str(status): int(count) for status, count in counts.items()}


@dataclass(frozen=True)
class FigureRange:
    """One figure of merit over the completed runs: how many have it, and its min, median
    and max (NaN where no run has it)."""

    name: str
    count: int
    minimum: float
    median: float
    maximum: float


def figure_ranges(frame: pd.DataFrame, names: tuple[str, ...] = KEY_FIGURES) -> list[FigureRange]:
    """Each figure ``names`` over the runs whose status is in :data:`COMPLETED`."""
    done = frame[frame["status"].isin(COMPLETED)]
    ranges = []
    for name in names:
        values = done[name].to_numpy(dtype=float)
        values = values[np.isfinite(values)]
        if values.size:
            ranges.append(FigureRange(name, int(values.size), float(values.min()),
                                      float(np.median(values)), float(values.max())))
        else:
            ranges.append(FigureRange(name, 0, np.nan, np.nan, np.nan))
    return ranges
