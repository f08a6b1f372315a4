"""Chapter 6's items 6 and 7 as measured: Fig. 3-14 with each friction law, the lead-lag loop."""

from __future__ import annotations

import pytest

from phact.analysis.testbench.small_signal import stability_limit
from phact.control import PositionFeedback
from phact.engine import RK4
from phact.experiments.chapter6 import RECOMMENDATIONS
from phact.experiments.chapter6.friction import (
    LUGRE_STEP,
    cycle_amplitude,
    fig3_14_run,
    laws_for,
)
from phact.experiments.chapter6.lead_lag import _builder
from phact.experiments.chapter6.merit import PAYLOAD, limit_cycle_amplitude
from phact.loads import ShakenPayload
from phact.parameters import load_parameter_set
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert


def test_fig3_14_run_is_merits_with_coulomb_friction(thesis) -> None:
    """The item's own run (kept for its figure) is merit's limit-cycle run, number for number."""
    assert cycle_amplitude(fig3_14_run(thesis, 1.3)) == limit_cycle_amplitude(thesis, 1.3)


@pytest.mark.slow
def test_lugre_limit_cycle_is_converged_at_the_items_step(thesis) -> None:
    """The LuGre runs' step (20 us, a third of the default's size) against a quarter of it:
    the k_x = 1.7 cycle, whose amplitude is a few mm, agrees to 0.1 %."""
    actuator = thesis.with_parts(friction=laws_for(thesis)["lugre"])
    coarse = cycle_amplitude(fig3_14_run(actuator, 1.7))
    ref = reference_variables(actuator)
    controller = PositionFeedback.from_dimensionless(
        Step(amplitude=0.1 * ref.position, start=0.01), 1.7, ref.position, ref.current)
    fine = Simulation(actuator, ShakenPayload(mass=PAYLOAD), controller,
                      InitialState.at_null(actuator)).run(4.0, RK4(step=LUGRE_STEP / 4))
    assert coarse > 1e-3
    assert cycle_amplitude(fine) == pytest.approx(coarse, rel=1e-3)


def test_lead_lag_with_zero_on_pole_has_the_plain_loops_force_gain_limit() -> None:
    """C(s) = 1 (f_z = f_p): the rig set's soft impedance loop goes unstable at the same force
    gain as without the filter (Sec. 4.4.2's 85 Hz oscillation), to the search's 1 %."""
    rig = load_parameter_set("thesis1983_rig")
    low, high = (convert(g, "mA/lbf", "A/N") for g in (1e-3, 1e3))
    plain = stability_limit(_builder(rig, None), low, high)
    unity = stability_limit(_builder(rig, (85.0, 85.0)), low, high)
    assert plain.found and unity.found
    assert unity.gain == pytest.approx(plain.gain, rel=0.02)
    assert unity.frequency == pytest.approx(plain.frequency, rel=0.02)


def test_items_are_in_the_recommendations_in_the_thesiss_order() -> None:
    keys = [r.key for r in RECOMMENDATIONS]
    assert keys.index("valves") < keys.index("friction") < keys.index("lead_lag")
