"""The CSV reader of the measured-data files: a header, numbered rows, cells as finite numbers.

The time-series records (:mod:`phact.analysis.identify.records`) and the frequency responses
(:mod:`phact.analysis.linear.frf_data`) are both one header row and then one row of numbers
per sample or frequency, as a spreadsheet writes them. Each reader keeps its own columns and
units; the reading of the file, the width of a row and the parsing of a cell live here, so
that both say the same about the same mistake.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from phact.errors import FileName, ParameterError
from phact.files import MAX_DATA_ENV, data_limit, read_input

__all__ = ["Row", "check_width", "finite_cell", "read_rows"]

Row = tuple[int, list[str]]
"""One row of the file: its line number (the header's being the first) and its cells."""


def read_rows(path: Path, field: str, header_example: str) -> tuple[Row, list[Row]]:
    """The header row and the data rows of the CSV at ``path``, blank rows left out.

    ``field`` names the file in an error ("time-series file"); ``header_example`` ends the
    message for an empty file ("such as time_s,current_mA"). Raises ParameterError for a
    missing file, one past the data size limit, one that is not text CSV, or an empty one.
    """
    if not path.is_file():
        raise ParameterError(field, FileName(path), "does not exist (or is not a file)")
    data = read_input(path, field, "CSV file", limit=data_limit(), variable=MAX_DATA_ENV)
    try:
        # utf-8-sig: spreadsheet programs often start a CSV with a byte-order mark.
        with io.StringIO(data.decode("utf-8-sig"), newline="") as stream:
            reader = csv.reader(stream)
            numbered = [(reader.line_num, row) for row in reader if any(c.strip() for c in row)]
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ParameterError(field, FileName(path), f"is not a text CSV file ({exc})") from exc
    if not numbered:
        raise ParameterError(field, FileName(path), f"is empty; expected a header {header_example}")
    return numbered[0], numbered[1:]


def check_width(label: str, row: Row, header: list[str]) -> None:
    """ParameterError naming row ``row`` of the file ``label`` unless it has a cell per column."""
    number, cells = row
    if len(cells) != len(header):
        raise ParameterError(f"{label} row {number}", ",".join(cells),
                             f"has {len(cells)} cells; the header has {len(header)}")


def finite_cell(cell: str, where: str, advice: str = "") -> float:
    """The number written in ``cell`` (at ``where``), or ParameterError unless it is finite.

    ``advice`` follows the message for NaN or inf (": drop or fill the missing samples").
    """
    try:
        value = float(cell)
    except ValueError as exc:
        raise ParameterError(where, cell, "must be a number") from exc
    if not math.isfinite(value):
        raise ParameterError(where, cell, f"must be a finite number (no NaN or inf){advice}")
    return value
