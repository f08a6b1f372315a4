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
from phact.model.null import null_equilibrium_pressure
from phact.parameters import load_parameter_set
from phact.valves import TwoStageValve


@pytest.fixture(scope="module")
def rig_set():
    return load_parameter_set(RIG_SET)


def _identified(rig_set, name: str) -> float:
    if "." in name:
        part, key = name.split(".")
        return getattr(getattr(rig_set, part), key)
    return getattr(rig_set, name)


def test_rig_set_carries_each_identified_value_with_its_uncertainty(rig_set) -> None:
    thesis = load_parameter_set("thesis1983")
    identified = [name for name in FREE if name != "amplitude"]
    assert sorted(rig_set.uncertainties) == sorted(identified)
    for name in identified:
        assert "identified" in rig_set.sources[name]
        assert rig_set.uncertainties[name] > 0.0
        assert _identified(rig_set, name) > 0.0
    # Everything else is the thesis's, to the bit.
    for name in ("piston_area", "supply_pressure", "stiction_with_damper", "spool_time_constant",
                 "port_width", "max_spool_position", "leakage_coefficient"):
        assert getattr(rig_set, name) == getattr(thesis, name)
    # The valve as Section 2.2 describes it, its pilot fed from the supply it is rated at.
    assert isinstance(rig_set.valve, TwoStageValve) and rig_set.valve.edge == "underlap"
    assert rig_set.valve.pilot_rated_supply == pytest.approx(rig_set.supply_pressure, rel=1e-6)
    assert rig_set.orifice.KIND == "iso6358" and rig_set.chamber.KIND == "polytropic"
    assert rig_set.line.length == 1.0 and rig_set.line.diameter == 4e-3
    assert rig.sine_test_amplitude("thesis1983") == 2e-3


def test_rig_set_rests_at_its_valves_null_balance(rig_set) -> None:
    """Section 3.3.5.2: the blocked, unpowered chambers settle 'approximately 80% of the supply
    pressure' (0.72-0.88) where the valve's leaking edges balance."""
    assert 0.72 < null_equilibrium_pressure(rig_set) / rig_set.supply_pressure < 0.88


RESIDUALS = {
    "no_damper.flow_gain": -0.97, "no_damper.damping": 1.26, "damper_1.0.flow_gain": -0.52,
    "damper_1.0.damping": 0.96, "damper_0.63.flow_gain": -0.47, "damper_0.63.damping": -0.52,
    "null_pressure_ratio": 0.52, "steady_force": -0.57, "bandwidth": 5.05,
    "halting_frequency": -1.26, "saturation_flow": 2.16, "rest_kx_1.3": 0.0, "rest_kx_1.7": 0.0,
}
"""The residuals, in sigmas, that docs/rig.md's table says the fit left on the shipped set."""


@pytest.mark.slow
def test_rig_set_gives_the_thesis_measurements_it_was_fitted_to(rig_set) -> None:
    """The set and the procedure that made it cannot drift apart: the thesis's tests run on
    the shipped set give Table 4-I within 15 % (the rig issue's bound), Fig. 3-14 at rest
    (under 1 mm peak to peak), and every target's residual the one docs/rig.md lists, within
    0.1 sigma (the bandwidth's +5 sigma and the saturation's +2.2 among them: the targets the
    fit could not meet together with the others, stated, not loosened)."""
    measured = measure(rig_set, rig.sine_test_amplitude())
    assert set(RESIDUALS) == {target.name for target in TARGETS}
    for target in TARGETS:
        value = measured[target.name]
        if target.at_most:
            assert value < 1e-3, target.name
        elif target.name.endswith(("flow_gain", "damping")):
            assert value == pytest.approx(target.thesis, rel=0.15), target.name
        assert target.residual(value) == pytest.approx(RESIDUALS[target.name], abs=0.1), (
            target.name)


def test_target_residuals_are_in_sigmas() -> None:
    relative = Target("g", 2.0, "1", 0.1, None, "")
    assert relative.residual(2.0 * math.exp(0.1)) == pytest.approx(1.0)
    absolute = Target("f", 0.82, "1", None, 0.01, "")
    assert absolute.residual(0.80) == pytest.approx(-2.0)
    assert relative.residual(math.nan) == 10.0 and relative.residual(-1.0) == 10.0
    # A ram 'at rest': 0 at rest, 1 sigma at 0.5 mm, 3 at the thesis model's 2.8 mm cycle.
    rest = Target("r", 1e-3, "m", None, None, "", at_most=True)
    assert rest.residual(0.0) == 0.0
    assert rest.residual(0.5e-3) == pytest.approx(1.0)
    assert rest.residual(2.8e-3) == pytest.approx(3.0, abs=0.02)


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
