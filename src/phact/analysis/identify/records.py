"""A measured time series read from CSV: the columns phact knows, in SI, checked for use.

One header row, then one row per sample. Each column is a quantity and its unit, written
either as ``phact simulate`` writes them, ``quantity_unit`` (``time_s``, ``position_m``,
``velocity_m_per_s``, ``pressure_left_pa``, ``current_mA``), or with the unit in brackets,
``quantity [unit]`` (``current [mA]``, ``position [in]``). The quantities:

- ``time`` (required), strictly increasing;
- the drive: ``current`` (the servo current of an open loop) or ``command`` (the command of
  a closed loop, in its controller's unit);
- the measured channels: ``position``, ``velocity``, ``pressure_left``, ``pressure_right``,
  ``sensor_force`` (or ``force``: the load cell between ram and load), ``spool_position``.

Other columns (``piston_force``, ``friction_force``, a column of notes) are kept out and
named in :attr:`MeasuredRecord.ignored`. Every cell must be a finite number, in SI too, and
each unit within 1e-100 to 1e100 of SI (a unit such as ``m*(km/m)**400`` would overflow).
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from phact.analysis.csv_rows import cell_place, number_table, read_rows
from phact.errors import ParameterError
from phact.units import describe_dimension, unit_quantity, ureg
from phact.validation import first_not_increasing

__all__ = [
    "ALIASES",
    "DRIVES",
    "MEASURED_CHANNELS",
    "MIN_SAMPLES",
    "QUANTITY_DIMENSIONS",
    "MeasuredRecord",
    "is_frequency_response",
    "read_time_series",
]

MIN_SAMPLES = 20
"""Fewest samples a record may have: a handful of parameters and the noise of each channel
are estimated from it, and a record shorter than this cannot show a transient."""

QUANTITY_DIMENSIONS: dict[str, str | None] = {
    "time": "[time]",
    "current": "[current]",
    "command": None,
    "position": "[length]",
    "velocity": "[length]/[time]",
    "pressure_left": "[pressure]",
    "pressure_right": "[pressure]",
    "sensor_force": "[force]",
    "spool_position": "[length]",
}
"""Each quantity a record may hold and its dimension (a command's is its controller's)."""

MEASURED_CHANNELS = (
    "position", "velocity", "pressure_left", "pressure_right", "sensor_force", "spool_position",
)
"""The quantities that can be fitted: channels the simulation records."""

DRIVES = ("current", "command")
"""The quantities that can drive a simulation."""

ALIASES = {"force": "sensor_force"}
"""Other names of quantities: a load cell's ``force`` is the model's ``sensor_force``."""
_IGNORED = ("piston_force", "friction_force")
# What the message for a NaN or inf sample adds: a gap in a measured record is the usual cause.
_MISSING = ": drop or fill the missing samples"
# Names longest first, so that "pressure_left_pa" is not read as "pressure" + "left_pa".
_NAMES = sorted([*QUANTITY_DIMENSIONS, *ALIASES, *_IGNORED], key=len, reverse=True)
_BRACKETED = re.compile(r"^\s*(?P<name>[A-Za-z_ ]+?)\s*\[(?P<unit>[^\]]*)\]\s*$")
# phact's own lower-case unit suffixes (phact.result.column_name) that pint spells otherwise.
_SUFFIX_TOKENS = {"pa": "Pa", "kpa": "kPa", "mpa": "MPa", "n": "N", "a": "A", "ma": "mA"}


@dataclass(frozen=True, eq=False)
class MeasuredRecord:
    """A measured time series in SI: ``time`` (s) and each known column by its quantity.

    ``columns`` maps a quantity (``"position"``, ``"current"``...) to its SI values, except
    ``command``, which stays in the unit written (``units["command"]``) until a controller
    says what its unit must be (:meth:`command_in`). ``units`` is the unit each column was
    written in, ``label`` the file's name, ``ignored`` the columns not used.
    """

    time: np.ndarray
    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    label: str = ""
    ignored: tuple[str, ...] = ()

    @property
    def measured(self) -> tuple[str, ...]:
        """The measured channels it holds, in :data:`MEASURED_CHANNELS` order."""
        return tuple(name for name in MEASURED_CHANNELS if name in self.columns)

    @property
    def sample_interval(self) -> float:
        """The median time between samples, s."""
        return float(np.median(np.diff(self.time)))

    def command_in(self, dimension: str, si_unit: str) -> np.ndarray:
        """The ``command`` column in SI, checked to be of ``dimension`` (``si_unit`` for
        messages); ParameterError naming the column if its unit is of another kind."""
        unit = self.units.get("command", "")
        try:
            factor = unit_quantity(unit, f"{self.label} column command").to(si_unit).magnitude
        except ParameterError:
            raise
        except Exception as exc:  # pint raises several kinds for a wrong dimension
            raise ParameterError(
                f"{self.label} column command", unit,
                f"the controller's command is {describe_dimension(dimension)} ({si_unit}); "
                "write the command column in such a unit",
            ) from exc
        values = self.columns["command"] * float(factor)
        if not 1e-100 < float(factor) < 1e100 or not np.all(np.isfinite(values)):
            raise ParameterError(f"{self.label} column command", unit,
                                 f"its values in {si_unit} over- or underflow a float; write "
                                 "the command in an everyday unit")
        return values


def _unit_of_suffix(suffix: str) -> str:
    """``m_per_s`` -> ``m/s``, ``pa`` -> ``Pa``, ``mA`` -> ``mA``: a ``quantity_unit`` suffix
    as a pint unit string."""
    tokens = [_SUFFIX_TOKENS.get(token.lower(), token) for token in suffix.split("_")]
    text = ""
    for index, token in enumerate(tokens):
        if token.lower() == "per":
            text += "/"
        elif index and tokens[index - 1].lower() != "per":
            text += "*" + token
        else:
            text += token
    return text


def _parse_column(cell: str) -> tuple[str | None, str]:
    """(the quantity, the unit as written) of a header cell; (None, cell) if unknown."""
    bracketed = _BRACKETED.match(cell)
    if bracketed is not None:
        name = bracketed.group("name").strip().lower().replace(" ", "_")
        name = ALIASES.get(name, name)
        return (name if name in QUANTITY_DIMENSIONS or name in _IGNORED else None,
                bracketed.group("unit").strip())
    text = cell.strip()
    lowered = text.lower()
    for name in _NAMES:
        if lowered == name:
            return ALIASES.get(name, name), ""
        if lowered.startswith(name + "_"):
            return ALIASES.get(name, name), _unit_of_suffix(text[len(name) + 1:])
    return None, cell


def _factor(label: str, cell: str, name: str, unit: str) -> float:
    """SI per one ``unit`` of the column ``cell`` (quantity ``name``)."""
    dimension = QUANTITY_DIMENSIONS[name]
    what = describe_dimension(dimension) if dimension is not None else "a unit"
    field_name = f"{label} column {cell!r}"
    if not unit:
        raise ParameterError(field_name, cell, f"has no unit; write {name}_<unit> or "
                             f"{name} [<unit>] with {what}")
    try:
        quantity = unit_quantity(unit, field_name)
    except ParameterError:
        raise
    except Exception as exc:  # pint raises many kinds for unknown or malformed units
        raise ParameterError(field_name, unit, f"cannot read the unit {unit!r}; {name} needs "
                             f"{what}") from exc
    if dimension is None:
        return 1.0
    if quantity.dimensionality != ureg.get_dimensionality(dimension):
        raise ParameterError(field_name, unit, f"wrong unit; {name} needs {what}")
    try:
        factor = float(quantity.to_base_units().magnitude)
    except (OverflowError, ZeroDivisionError, ValueError):  # "m*(km/m)**400": 1e1200 m
        factor = math.inf
    # A factor that over- or underflows a float would turn every sample into inf or 0.
    if not 1e-100 < factor < 1e100:  # NaN too
        raise ParameterError(field_name, unit, f"is not a unit phact can scale to SI (1 "
                             f"{unit} = {factor:.3g} in SI); write {name} in an everyday "
                             f"unit, {what}")
    return factor


def _check_time(time: np.ndarray, numbers: list[int], label: str, cell: str) -> None:
    index = first_not_increasing(time)
    if index is not None:
        raise ParameterError(
            cell_place(label, numbers[index], cell), float(time[index]),
            f"time must increase strictly from row to row (the row before has "
            f"{time[index - 1]:.9g} s): sort the file or drop the repeated samples",
        )


def read_time_series(path: str | Path) -> MeasuredRecord:
    """Read a measured time series (format in the module docstring) into SI.

    Rows are numbered as lines of the file, the header being row 1.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Returns
    -------
    MeasuredRecord
        The time [s] and each known column in SI (``command`` in the unit written), the
        unit each was written in, the file's name and the columns not used.

    Raises
    ------
    ParameterError
        Naming the file, column or row, for a missing or non-text file, no time column, a
        column without a unit or with one that does not parse or is of the wrong kind, a
        repeated column, fewer than :data:`MIN_SAMPLES` rows, a cell that is not a finite
        number, or a time that does not increase.
    """
    path = Path(path)
    label = path.name
    (_, header), rows = read_rows(path, "time-series file",
                                  "such as time_s,current_mA,position_m")
    names: dict[str, int] = {}
    units: dict[str, str] = {}
    factors: dict[str, float] = {}
    ignored: list[str] = []
    for index, cell in enumerate(header):
        name, unit = _parse_column(cell)
        if name is None or name in _IGNORED:
            ignored.append(cell)
            continue
        if name in names:
            raise ParameterError(f"{label} column {cell!r}", cell,
                                 f"a second {name} column; keep one")
        factors[name] = _factor(label, cell, name, unit)
        names[name], units[name] = index, unit
    if "time" not in names:
        raise ParameterError(
            f"{label} columns", ",".join(header),
            "no time column: the first row must name the columns with units, such as "
            "time_s,current_mA,position_m or time [s],current [mA],position [m]",
        )
    if len(rows) < MIN_SAMPLES:
        raise ParameterError(
            "time-series file", str(path),
            f"has {len(rows)} samples; need at least {MIN_SAMPLES} to identify from",
        )
    table = number_table(rows, header, label, list(names.values()), _MISSING,
                         [factors[name] for name in names])
    columns = {name: table[:, j].copy() for j, name in enumerate(names)}
    time = columns.pop("time")
    _check_time(time, [number for number, _ in rows], label, header[names["time"]])
    return MeasuredRecord(time, columns, units, label, tuple(ignored))


def is_frequency_response(path: str | Path) -> bool:
    """Whether the CSV at ``path`` is a frequency response (its header has a ``frequency``
    column, the ``fit-frf`` format) rather than a time series. False for a file that cannot
    be read (a named pipe, a folder): reading it as a time series then says why."""
    if not Path(path).is_file():  # never opened: a named pipe would wait for a writer
        return False
    try:
        with Path(path).open(newline="", encoding="utf-8-sig") as stream:
            for row in csv.reader(stream):
                if any(cell.strip() for cell in row):
                    return any(cell.strip().lower().startswith("frequency") for cell in row)
    except (OSError, UnicodeDecodeError, csv.Error):
        return False
    return False
