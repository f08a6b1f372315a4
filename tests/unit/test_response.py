"""Features of a time response read from a record: crossings between samples."""

from __future__ import annotations

import math

import numpy as np
import pytest

from phact.analysis.testbench.response import (
    crossing_time,
    deceleration_time,
    response_time,
)


def test_a_crossing_is_interpolated_between_samples():
    """A straight line crosses its level exactly where the interpolation puts it, however
    coarse the record; falling and never-reached levels too."""
    time = np.linspace(0.0, 1.0, 11)
    assert crossing_time(time, 3.0 * time, 1.0, rising=True) == pytest.approx(1.0 / 3.0)
    assert crossing_time(time, 1.0 - time, 0.25, rising=False) == pytest.approx(0.75)
    assert math.isnan(crossing_time(time, time, 2.0, rising=True))


@pytest.mark.parametrize("samples", [301, 61])
def test_the_response_time_does_not_depend_on_the_record_spacing(samples):
    """1 - exp(-t/tau) reaches 90 % at tau ln 10: to 1e-3 of it with samples 0.02 tau apart
    and 0.1 tau apart (the error of linear interpolation, (dt/tau)^2/8 at most); picking the
    first sample past the crossing would be up to a whole spacing late."""
    tau = 0.05
    time = np.linspace(0.0, 6.0 * tau, samples)
    force = 100.0 * (1.0 - np.exp(-time / tau))
    # The steady value is the record's last 50 ms: 99.3 % of 100 here, so the 90 % target is
    # that fraction of it.
    final = float(np.mean(force[time >= time[-1] - 0.05]))
    expected = -tau * math.log(1.0 - 0.9 * final / 100.0)
    assert response_time(time, force, 0.9) == pytest.approx(expected, rel=1e-3)


def test_deceleration_ends_where_the_velocity_crosses_zero():
    time = np.linspace(0.0, 1.0, 21)
    velocity = 0.42 - time  # stops at 0.42 s, between samples 0.05 s apart
    assert deceleration_time(time, velocity, after=0.1) == pytest.approx(0.32)
