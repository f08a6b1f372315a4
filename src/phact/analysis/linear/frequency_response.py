"""The frequency response of a linear python-control system: values, a table, units, a comparison.

:func:`frequency_response` evaluates a single-input single-output system at frequencies in
Hz; :func:`response_table` tabulates it on log-spaced frequencies with the phase unwrapped
continuously; :func:`response_units` names the unit of one of the linear model's outputs per
one of its inputs (eqs. 4.3-4.5); :func:`compare_with_data` sets the model against a measured
response.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    import control

    from phact.analysis.linear.frf_data import FrequencyResponseData

__all__ = [
    "PHASE_SUBSTEPS",
    "SIGNAL_UNITS",
    "DataComparison",
    "compare_with_data",
    "frequency_response",
    "response_table",
    "response_units",
    "unwrapped_phase_deg",
]

SIGNAL_UNITS = {
    "position": ("m", "ft"), "velocity": ("m/s", "ft/s"), "sensor_force": ("N", "lbf"),
    "current": ("A", "mA"), "external_force": ("N", "lbf"),
}
"""(SI unit, thesis unit) of each input and output of the open-loop linear model."""

PHASE_SUBSTEPS = 40
"""Frequencies evaluated between two table rows, so that the phase unwraps continuously."""


def response_units(output: str, input_: str) -> tuple[str, str]:
    """(SI unit, thesis unit) of ``output`` per ``input_``, e.g. ("(m/s)/A", "(ft/s)/mA")."""
    def per(numerator: str, denominator: str) -> str:
        return f"({numerator})/{denominator}" if "/" in numerator else f"{numerator}/{denominator}"

    (out_si, out_thesis), (in_si, in_thesis) = SIGNAL_UNITS[output], SIGNAL_UNITS[input_]
    return per(out_si, in_si), per(out_thesis, in_thesis)


def frequency_response(system: control.StateSpace, frequency_hz: np.ndarray) -> np.ndarray:
    """The complex response of a SISO ``system`` at ``frequency_hz`` [Hz], via python-control,
    in the unit of its output per its input."""
    import control

    omega = 2.0 * np.pi * np.asarray(frequency_hz, float)
    response = control.frequency_response(system, omega)
    return np.ravel(response.magnitude) * np.exp(1j * np.ravel(response.phase))


def unwrapped_phase_deg(response: np.ndarray) -> np.ndarray:
    """The phase [deg] of a complex response along increasing frequency, without 360 deg jumps."""
    return np.degrees(np.unwrap(np.angle(response)))


def response_table(
    system: control.StateSpace, low: float, high: float, points: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``points`` log-spaced frequencies [Hz] from ``low`` to ``high``, |H| and the phase [deg].

    The phase is unwrapped on a grid :data:`PHASE_SUBSTEPS` times finer: a sparse table's own
    points could jump by more than 180 deg between rows.
    """
    fine = np.geomspace(low, high, (points - 1) * PHASE_SUBSTEPS + 1)
    response = frequency_response(system, fine)
    phase = unwrapped_phase_deg(response)
    rows = slice(None, None, PHASE_SUBSTEPS)
    return fine[rows], np.abs(response[rows]), phase[rows]


class DataComparison(NamedTuple):
    """The model's response at a measurement's frequencies, and how far the data lies from it.

    ``rms_relative_difference`` is the rms over the points of |H_model - H_data| / |H_data|.
    """

    model: np.ndarray
    rms_relative_difference: float


def compare_with_data(system: control.StateSpace, data: FrequencyResponseData) -> DataComparison:
    """``system``'s response at the frequencies of ``data`` and its rms relative difference."""
    model = frequency_response(system, data.frequency)
    difference = np.abs(model - data.response) / np.abs(data.response)
    return DataComparison(model, float(np.sqrt(np.mean(difference**2))))
