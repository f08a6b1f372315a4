"""The calibrated rig set: its identified values, the fit it came from, and the rig's measures."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from phact.experiments import rig
from phact.experiments.rig_calibration import (
    FREE,
    RIG_SET,
    TARGETS,
    Target,
    halting_frequency,
    measure,
)
from phact.parameters import load_parameter_set


@pytest.fixture(scope="module")
def rig_set():
    return load_parameter_set(RIG_SET)


def test_rig_set_carries_each_identified_value_with_its_uncertainty(rig_set) -> None:
    thesis = load_parameter_set("thesis1983")
    identified = [name for name in FREE if name != "amplitude"]
    assert sorted(rig_set.uncertainties) == sorted(identified)
    for name in identified:
        value = (rig_set.valve.null_gain if name == "valve.null_gain"
                 else getattr(rig_set, name))
        assert "identified" in rig_set.sources[name]
        assert 0.0 < rig_set.uncertainties[name] < value
    # Everything else is the thesis's, to the bit.
    for name in ("piston_area", "supply_pressure", "stiction_with_damper", "spool_time_constant",
                 "port_width", "max_spool_position", "leakage_coefficient"):
        assert getattr(rig_set, name) == getattr(thesis, name)
    # Table 4-I's G_o is 2.6-2.7x the linear valve's: the jet's null gain is about 3.
    assert 2.5 < rig_set.valve.null_gain < 4.0
    assert rig_set.line.length == 1.0 and rig_set.line.diameter == 4e-3
    assert rig.sine_test_amplitude() == pytest.approx(1.39e-3, rel=0.05)
    assert rig.sine_test_amplitude("thesis1983") == 2e-3


@pytest.mark.slow
def test_rig_set_gives_the_thesis_measurements_it_was_fitted_to(rig_set) -> None:
    """The set and the procedure that made it cannot drift apart: the thesis's identification
    run on the shipped set lands within 2 sigma of every target (the fit left each within
    1.6 sigma)."""
    measured = measure(rig_set, rig.sine_test_amplitude())
    for target in TARGETS:
        assert abs(target.residual(measured[target.name])) < 2.0, target.name


def test_target_residuals_are_in_sigmas() -> None:
    relative = Target("g", 2.0, "1", 0.1, None, "")
    assert relative.residual(2.0 * math.exp(0.1)) == pytest.approx(1.0)
    absolute = Target("f", 0.82, "1", None, 0.01, "")
    assert absolute.residual(0.80) == pytest.approx(-2.0)
    assert relative.residual(math.nan) == 10.0 and relative.residual(-1.0) == 10.0


def test_halting_frequency_interpolates_the_stuck_fraction_in_log_frequency() -> None:
    response = SimpleNamespace(frequency=np.array([10.0, 20.0, 40.0]),
                               stuck_fraction=np.array([0.1, 0.5, 1.3]))
    # 0.9 lies halfway from 0.5 to 1.3: halfway in log f between 20 and 40 Hz.
    assert halting_frequency(response) == pytest.approx(math.sqrt(20.0 * 40.0))
    response.stuck_fraction = np.array([0.0, 0.1, 0.2])
    assert halting_frequency(response) == math.inf


def test_oscillation_frequency_finds_the_dominant_one() -> None:
    time = np.linspace(0.0, 3.0, 30001)
    force = 2.0 * np.sin(2 * np.pi * 85.0 * time) + 5.0 * np.sin(2 * np.pi * 3.0 * time) + time
    # The 3 Hz swing is larger, but below the 20 Hz the measure looks above.
    assert rig.oscillation_frequency(_Run(time, force)) == pytest.approx(85.0, abs=0.05)


class _Run:
    def __init__(self, time, force):
        self.time, self._force = time, force

    def __getitem__(self, name):
        assert name == "sensor_force"
        return self._force
