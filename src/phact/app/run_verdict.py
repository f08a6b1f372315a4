"""The verdict of the run shown: the step-force test's rules read on the scenario's own run.

The page's first verdict is that of the run on its screen, whichever scenario it is, read by
:func:`~phact.analysis.testbench.impedance_test.read_verdict` (the rules of the step-force test
of Section 5.5.1: the last 30 % of the window against the 30 % before it):

- a run about a fixed set-point (hold a mass, catch a mass, the step force): its deflection
  from the set-point, settled once the late swing is within 5 % of its peak, exactly as the
  step-force test reads its own run;
- a run tracking a moving set-point (against the bungee): the motion left once the periodic
  response to the drive is taken out (a least-squares fit of a constant, the drive's
  frequency and its harmonics up to :data:`DRIVE_HARMONICS`, all far below the loop's own
  oscillations, Hz to tens of Hz), settled once that late swing is within 5 % of the travel
  (half the position's peak-to-peak): the tracking itself is not a limit cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from phact.analysis.testbench.impedance_test import read_verdict
from phact.analysis.testbench.verdicts import VERDICTS

__all__ = ["DRIVE_HARMONICS", "RunVerdict", "run_verdict"]

DRIVE_HARMONICS = 5
"""Harmonics of the drive taken out of a tracking run (0.05 to 0.25 Hz for the bungee's
0.05 Hz set-point): the valve's and friction's distortion of the periodic response."""


@dataclass(frozen=True)
class RunVerdict:
    """How the run shown ended: its ``verdict`` (a word of ``VERDICTS``), why
    (``reason``), the late half-amplitude (m) it was read from, the ``scale`` (m) it was
    measured against, and whether the run tracked a moving set-point (``tracking``)."""

    verdict: str
    reason: str
    late_amplitude: float
    scale: float
    tracking: bool


def _periodic_part(time: np.ndarray, position: np.ndarray, frequency: float) -> np.ndarray:
    columns = [np.ones_like(time)]
    for harmonic in range(1, DRIVE_HARMONICS + 1):
        phase = 2.0 * math.pi * harmonic * frequency * time
        columns += [np.sin(phase), np.cos(phase)]
    basis = np.column_stack(columns)
    coefficients, *_ = np.linalg.lstsq(basis, position, rcond=None)
    return basis @ coefficients


def run_verdict(time: np.ndarray, position: np.ndarray, setpoint: np.ndarray, hit_stop: bool,
                drive_frequency: float | None = None) -> RunVerdict:
    """The verdict of a run's record (time s, position and set-point m), about its fixed
    set-point, or tracking a set-point driven at ``drive_frequency`` Hz (see the module)."""
    if drive_frequency is None:
        deflection = position - setpoint
        verdict, late = read_verdict(time, deflection, hit_stop)
        return RunVerdict(verdict, VERDICTS[verdict], late, float(np.max(np.abs(deflection))),
                          False)
    travel = 0.5 * float(np.ptp(position))
    residual = position - _periodic_part(time, position, drive_frequency)
    verdict, late = read_verdict(time, residual, hit_stop, scale=travel)
    reason = (f"{VERDICTS[verdict]}; read on the motion left once the periodic response to "
              f"the {drive_frequency:g} Hz set-point is taken out, against the travel")
    return RunVerdict(verdict, reason, late, travel, True)
