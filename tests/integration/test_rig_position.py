"""The rig set's position loop: its small-signal limit by hand from the valve, and the lines."""

from __future__ import annotations

import pytest

from phact.analysis.linear.stability import critical_gain
from phact.experiments import rig_position
from phact.experiments.rig_calibration import RIG_SET
from phact.lines import NoLine
from phact.model.linear import loop_transfer_function
from phact.parameters import load_parameter_set, load_payload


@pytest.fixture(scope="module")
def payload() -> float:
    return load_payload(RIG_SET).mass


@pytest.mark.parametrize("parameter_set", [RIG_SET, "thesis1983"])
def test_position_limit_is_eqs_4_3_to_4_5_of_the_valve_by_hand(parameter_set, payload) -> None:
    """Without lines the compiled equations at the null rest state are eqs. 4.3-4.5 with the
    valve linearized as eqs. 4.1-4.2 (C_z, C_P at null through the set's orifice law) and the
    chamber's compliance at its own pressure: the Jacobian's limit is the exact crossing of
    Fig. 4-7's fourth-order polynomial. The search stops within 1 % above the crossing."""
    actuator = load_parameter_set(parameter_set).with_overrides(
        damper_installed=False).with_parts(line=NoLine())
    hand = critical_gain(loop_transfer_function(rig_position.by_hand(actuator, payload),
                                                "position", spool_dynamics=True))
    limit = rig_position.position_limit(actuator, payload)
    assert limit.gain == pytest.approx(hand.gain, rel=0.012)
    assert limit.frequency == pytest.approx(hand.frequency / (2 * 3.141592653589793), rel=0.02)


def test_by_hand_the_leaking_valve_damps_at_rest(payload) -> None:
    """The rig set's valve is open at null: its load-pressure sensitivity C_P adds to the
    piston's leakage in C_1 (eq. 4.4), where the thesis's closed-centre valve has none."""
    rig = rig_position.by_hand(load_parameter_set(RIG_SET), payload)
    thesis = rig_position.by_hand(load_parameter_set("thesis1983"), payload)
    assert thesis.leakage == pytest.approx(load_parameter_set("thesis1983").leakage_coefficient)
    assert rig.leakage > 2.0 * thesis.leakage
