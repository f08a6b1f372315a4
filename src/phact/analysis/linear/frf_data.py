"""A velocity-per-current frequency response (measured or simulated) and its CSV file.

The CSV format is shared by every phact module that reads or writes frequency responses: one
header row whose column names carry their units in square brackets, then one row per frequency.
Accepted columns are ``frequency [<frequency unit>]`` plus either ``magnitude [<unit>]`` and
``phase [deg|rad]``, or ``real [<unit>]`` and ``imag [<unit>]``, where ``<unit>`` is a velocity
per current (``m/s/A``, ``ft/s/mA``, ...). A magnitude may also be given in ``dB`` (re
1 (m/s)/A) or ``dB re <unit>``. Written files always use :data:`CSV_HEADER`.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pint

from phact.analysis.csv_rows import Row, cell_place, number_table, read_rows
from phact.errors import ParameterError
from phact.units import unit_quantity, ureg
from phact.validation import positive

__all__ = [
    "CSV_HEADER",
    "MIN_POINTS",
    "FrequencyResponseData",
    "read_frequency_response",
]

#: The header :meth:`FrequencyResponseData.to_csv` writes (SI response, frequency in Hz).
CSV_HEADER: tuple[str, str, str] = ("frequency [Hz]", "magnitude [m/s/A]", "phase [deg]")

#: Fewest points a response may have: the largest fit (G_o, B_o and C_1) has three free
#: parameters, and one more point leaves a residual degree of freedom for its uncertainty.
MIN_POINTS = 4

_FREQUENCY_DIMENSION = "1/[time]"
_RESPONSE_DIMENSION = "[length]/([time]*[current])"
_RESPONSE_EXAMPLE = "a velocity per current such as m/s/A or ft/s/mA"
_HEADER_EXAMPLE = ",".join(CSV_HEADER)
_COLUMN = re.compile(r"^\s*(?P<name>[A-Za-z_ ]+?)\s*\[(?P<unit>[^\]]*)\]\s*$")
_DECIBEL = re.compile(r"^\s*dB(?:\s+re\s+(?P<reference>.+?))?\s*$", re.IGNORECASE)
_LEADING_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s+(.+)$")
_NAMES = {"frequency": "frequency", "magnitude": "magnitude", "phase": "phase",
          "real": "real", "imag": "imag", "imaginary": "imag"}
_LAYOUTS = ({"frequency", "magnitude", "phase"}, {"frequency", "real", "imag"})


@dataclass(frozen=True, eq=False)
class FrequencyResponseData:
    """A frequency response v/I: ``frequency`` [Hz] and complex ``response`` [(m/s)/A].

    On construction the points are checked (finite, frequency > 0 and unique, response
    non-zero, one response per frequency, at least :data:`MIN_POINTS`) and sorted by
    frequency; both arrays are then read-only. Raises :class:`ParameterError` otherwise.
    """

    frequency: np.ndarray
    response: np.ndarray
    label: str = ""

    def __post_init__(self) -> None:
        frequency = _checked_frequency(self.frequency)
        response = _checked_response(self.response, frequency.size)
        order = np.argsort(frequency, kind="stable")
        _check_unique(frequency[order])
        for name, values in (("frequency", frequency[order]), ("response", response[order])):
            values.setflags(write=False)
            object.__setattr__(self, name, values)

    def magnitude(self) -> np.ndarray:
        """|v/I| at each frequency, (m/s)/A."""
        return np.abs(self.response)

    def phase_deg(self) -> np.ndarray:
        """Phase of v/I at each frequency, degrees, unwrapped (no jumps of 360 deg)."""
        return np.degrees(np.unwrap(np.angle(self.response)))

    def to_csv(self, path: str | Path) -> Path:
        """Write the response to ``path`` with the header :data:`CSV_HEADER`; returns the path."""
        path = Path(path)
        with path.open("w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(CSV_HEADER)
            # 12 significant figures: a round trip through the file changes a value by 1e-12
            # relative at most, far below any measurement's resolution.
            for row in zip(self.frequency, self.magnitude(), self.phase_deg(), strict=True):
                writer.writerow([f"{value:.12g}" for value in row])
        return path


def _checked_frequency(values: object) -> np.ndarray:
    try:
        frequency = np.array(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError("frequency", values, "must be an array of numbers (Hz)") from exc
    if frequency.ndim != 1:
        raise ParameterError("frequency", frequency.shape, "must be a 1-D array (Hz)")
    if frequency.size < MIN_POINTS:
        raise ParameterError(
            "frequency", f"{frequency.size} points",
            f"need at least {MIN_POINTS} frequencies (up to 3 fitted parameters + 1): "
            "measure more frequencies",
        )
    for index, value in enumerate(frequency):
        positive(f"frequency[{index}]", float(value), "must be a finite frequency > 0 Hz")
    return frequency


def _checked_response(values: object, count: int) -> np.ndarray:
    try:
        response = np.array(values, dtype=complex)
    except (TypeError, ValueError) as exc:
        raise ParameterError("response", values, "must be an array of complex numbers") from exc
    if response.shape != (count,):
        raise ParameterError(
            "response", response.shape, f"must hold one value per frequency, shape ({count},)"
        )
    for index, value in enumerate(response):
        if not (math.isfinite(value.real) and math.isfinite(value.imag)) or value == 0.0:
            # The fit weighs each point by 1/|H|, so a zero response cannot be used.
            raise ParameterError(
                f"response[{index}]", complex(value), "must be finite and non-zero, (m/s)/A"
            )
    return response


def _check_unique(sorted_frequency: np.ndarray) -> None:
    repeated = np.nonzero(np.diff(sorted_frequency) == 0.0)[0]
    if repeated.size:
        raise ParameterError(
            "frequency", float(sorted_frequency[repeated[0]]),
            "appears more than once; average or drop the repeated points",
        )


def read_frequency_response(path: str | Path, label: str | None = None) -> FrequencyResponseData:
    """Read a frequency-response CSV (format in the module docstring) into SI data.

    Rows are numbered as lines of the file, the header being row 1.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    label : str, optional
        The data's label; default the file's stem.

    Returns
    -------
    FrequencyResponseData
        ``frequency`` [Hz] and the complex ``response`` v/I [(m/s)/A], sorted by frequency.

    Raises
    ------
    ParameterError
        Naming the file, column or row, for a missing or non-text file, a missing header,
        unknown, repeated or missing columns, a unit of the wrong dimension, a cell that is not
        a finite number, a frequency <= 0 or repeated, or a linear magnitude <= 0.
    """
    path = Path(path)
    header, rows = _read_rows(path)
    columns = _parse_header(header, path)
    # Units are checked before any cell, so a wrong unit is reported as such.
    to_si = {
        name: _converter(name, header[index], f"{path.name} column")
        for name, index in columns.items()
    }
    table = _numeric_table(rows, header, path)
    numbers = [number for number, _ in rows]

    def cell(name: str, row: int) -> str:
        return cell_place(path.name, row, header[columns[name]])

    values = {name: to_si[name](table[:, index]) for name, index in columns.items()}
    _check_frequency(values["frequency"], numbers, lambda row: cell("frequency", row))
    if "magnitude" in columns:
        if _DECIBEL.match(_unit_text(header[columns["magnitude"]])) is None:
            # A level in dB may be negative; a linear magnitude may not.
            _check_magnitude(values["magnitude"], numbers, lambda row: cell("magnitude", row))
        response = values["magnitude"] * np.exp(1j * values["phase"])
    else:
        response = values["real"] + 1j * values["imag"]
    return FrequencyResponseData(
        values["frequency"], response, path.stem if label is None else label
    )


def _read_rows(path: Path) -> tuple[list[str], list[Row]]:
    """The header and the (row number, cells) of every non-blank data row."""
    (line, header), rows = read_rows(path, "frequency-response file", _HEADER_EXAMPLE)
    if not all(_COLUMN.match(cell) for cell in header):
        raise ParameterError(
            "frequency-response file", str(path),
            f"row {line} must be a header of names with [units], such as {_HEADER_EXAMPLE}",
        )
    return header, rows


def _parse_header(header: list[str], path: Path) -> dict[str, int]:
    """Map each known column name (frequency, magnitude, phase, real, imag) to its index."""
    columns: dict[str, int] = {}
    for index, cell in enumerate(header):
        # Every header cell matched _COLUMN when the file was read (_read_rows refuses others).
        raw = _COLUMN.match(cell).group("name").strip().lower()  # type: ignore[union-attr]
        name = _NAMES.get(raw)
        if name is None:
            raise ParameterError(
                f"{path.name} column", cell,
                "unknown column; use frequency with magnitude and phase, or with real and imag",
            )
        if name in columns:
            raise ParameterError(f"{path.name} column", cell, f"a second {name} column")
        columns[name] = index
    names = set(columns)
    if names not in _LAYOUTS:
        closest = max(_LAYOUTS, key=lambda layout: len(layout & names))
        problems = [f"missing {name}" for name in sorted(closest - names)] + [
            f"{name} does not go with {', '.join(sorted(closest - {'frequency'}))}"
            for name in sorted(names - closest)
        ]
        raise ParameterError(
            f"{path.name} columns", ",".join(header),
            "need frequency with magnitude and phase, or with real and imag; "
            + "; ".join(problems),
        )
    return columns


def _numeric_table(rows: list[Row], header: list[str], path: Path) -> np.ndarray:
    """The data rows as floats; every cell must be a finite number."""
    if len(rows) < MIN_POINTS:
        raise ParameterError(
            "frequency-response file", str(path),
            f"has {len(rows)} data rows; need at least {MIN_POINTS} frequencies",
        )
    return number_table(rows, header, path.name, range(len(header)))


def _check_frequency(
    frequency: np.ndarray, numbers: list[int], field: Callable[[int], str]
) -> None:
    """Each frequency > 0 and none repeated; ``field(row)`` names the cell."""
    seen: dict[float, int] = {}
    for value, number in zip(frequency, numbers, strict=True):
        if value <= 0.0:
            raise ParameterError(field(number), float(value), "a frequency must be > 0")
        if value in seen:
            raise ParameterError(
                field(number), float(value), f"repeats the frequency of row {seen[value]}"
            )
        seen[value] = number


def _check_magnitude(
    magnitude: np.ndarray, numbers: list[int], field: Callable[[int], str]
) -> None:
    for value, number in zip(magnitude, numbers, strict=True):
        if value <= 0.0:
            raise ParameterError(
                field(number), float(value),
                "a magnitude must be > 0 (the sign belongs in the phase)",
            )


def _converter(name: str, column: str, field: str) -> Callable[[np.ndarray], np.ndarray]:
    """A function from the values of ``column`` (a known ``name``) to SI: Hz, rad, (m/s)/A."""
    unit = _unit_text(column)
    if name == "magnitude":
        return _magnitude_converter(column, unit, field)
    factors = {"frequency": _frequency_factor, "phase": _phase_factor}
    factor = factors.get(name, _response_factor)(column, unit, field)
    return lambda values: values * factor


def _unit_text(column: str) -> str:
    # A header cell, which matched _COLUMN when the file was read.
    return _COLUMN.match(column).group("unit").strip()  # type: ignore[union-attr]


def _unit(column: str, unit: str, dimension: str, expected: str, field: str) -> pint.Quantity:
    """One ``unit`` as a pint quantity, checked to have ``dimension``."""
    try:
        quantity = unit_quantity(unit, field, column) if unit else None
    except ParameterError:
        raise
    except Exception as exc:  # pint raises many kinds for unknown or malformed units
        raise ParameterError(field, column, f"cannot read the unit; must be {expected}") from exc
    if quantity is None or quantity.dimensionality != ureg.get_dimensionality(dimension):
        raise ParameterError(field, column, f"wrong unit; must be {expected}")
    return quantity


def _root(quantity: pint.Quantity) -> tuple[float, dict[str, float]]:
    """The factor to pint's root units and those units (radian kept as a unit of its own)."""
    root = quantity.to_root_units()
    # pint's exponents are numbers of any kind; those of SI units are floats.
    return float(root.magnitude), dict(root.unit_items())  # type: ignore[arg-type]


def _frequency_factor(column: str, unit: str, field: str) -> float:
    """Hz per one ``unit``: pint counts rad/s and rpm in radians, Hz in cycles."""
    quantity = _unit(column, unit, _FREQUENCY_DIMENSION, "a frequency such as Hz or rad/s", field)
    factor, units = _root(quantity)
    # pint's Hz is 1/s while its rad/s is also 1/s; a unit built on radians is angular.
    return factor / (2.0 * math.pi) if units.get("radian", 0) == 1 else factor


def _phase_factor(column: str, unit: str, field: str) -> float:
    """Radians per one ``unit``; only angles (deg, rad) are accepted."""
    quantity = _unit(column, unit, "", "an angle, deg or rad", field)
    factor, units = _root(quantity)
    if units != {"radian": 1}:
        raise ParameterError(field, column, "wrong unit; must be an angle, deg or rad")
    return factor


def _response_factor(column: str, unit: str, field: str) -> float:
    """(m/s)/A per one ``unit``."""
    quantity = _unit(column, unit, _RESPONSE_DIMENSION, _RESPONSE_EXAMPLE, field)
    return float(quantity.to("m/s/A").magnitude)


def _magnitude_converter(
    column: str, unit: str, field: str
) -> Callable[[np.ndarray], np.ndarray]:
    """A function from the column's values to |v/I| in (m/s)/A (linear or dB)."""
    decibel = _DECIBEL.match(unit)
    if decibel is None:
        factor = _response_factor(column, unit, field)
        return lambda values: values * factor
    reference = decibel.group("reference")
    # "dB re 1 ft/s/mA" and "dB re ft/s/mA" mean the same reference; a bare "dB" is re 1 SI.
    if reference is None:
        scale = 1.0
    else:
        number = _LEADING_NUMBER.match(reference)
        count, ref_unit = (float(number.group(1)), number.group(2)) if number else (1.0, reference)
        scale = count * _response_factor(column, ref_unit, field)
    return lambda values: scale * 10.0 ** (values / 20.0)
