"""`phact datasheet` on sets the linear model refuses: the compiled system's small-signal model.

On thesis1983 the compiled system linearized numerically is eqs. 4.3-4.5 again, so every
controlled number of the sheet must agree with the linear path's; on thesis1983_rig (a
two-stage valve and lines) the sheet must come out whole and its force loop's limit be the
0.11 mA/lbf that ``phact reproduce``'s ``rig_force_loop`` measures (docs/rig.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from phact.analysis.datasheet import datasheet
from phact.parameters import load_parameter_set, load_payload
from phact.units import convert

# Quantities read off the loop's poles or its static gain: the compiled Jacobian (central
# differences, relative step 1e-6) matches the analytic one to about 1e-7 in them.
EXACT = ("setting_stiffness", "setting_damping", "controlled_stiffness_max",
         "controlled_damping_max", "z_width_force_gain", "z_width_stiffness_continuous",
         "z_width_stiffness_sampled")
# -3 dB points: python-control's exact bandwidth on the linear path against the first grid
# crossing (400 points a decade, interpolated) of the numerical model's magnitude: 1 %.
BANDWIDTHS = ("force_bandwidth", "position_bandwidth")


@pytest.fixture(scope="module")
def sheets():
    actuator, payload = load_parameter_set("thesis1983"), load_payload("thesis1983")
    return (datasheet(actuator, payload, measure=False, model="linear"),
            datasheet(actuator, payload, measure=False, model="compiled"))


def test_both_models_give_the_thesis_sets_controlled_numbers(sheets):
    linear, compiled = sheets
    assert (linear.model, compiled.model) == ("linear", "compiled")
    assert compiled.value("force_gain") == pytest.approx(linear.value("force_gain"), rel=1e-9)
    for name in EXACT:
        assert compiled.value(name) == pytest.approx(linear.value(name), rel=1e-5), name
    for name in BANDWIDTHS:
        assert compiled.value(name) == pytest.approx(linear.value(name), rel=0.01), name
    # The thesis's model has no force-loop limit (Sec. 4.4.2: the oscillation is "not
    # predicted by the linear model"): neither model prints one, the linear one because the
    # loop's root locus never crosses, the compiled one finding none up to 1000 mA/lbf.
    assert linear.value("force_gain_limit") is None
    assert linear.quantity("force_gain_limit").method.startswith("none: stable at every gain")
    assert compiled.value("force_gain_limit") is None
    # Each number says which model it came from.
    assert "compiled system" in compiled.quantity("controlled_stiffness_max").method
    assert "linear" in linear.quantity("controlled_stiffness_max").method
    # auto is the linear model for a set whose parts it describes.
    assert datasheet(load_parameter_set("thesis1983"), load_payload("thesis1983"),
                     measure=False).model == "linear"


@pytest.mark.slow
def test_the_rig_sets_sheet_is_whole_and_its_force_loop_limit_is_reproduces(cli_json,
                                                                              tmp_path):
    page = tmp_path / "rig.html"
    doc = cli_json(["datasheet", "thesis1983_rig", "--json", "--out", str(page)])
    assert doc["model"] == "compiled"
    assert "Controlled numbers from the compiled system" in page.read_text()
    quantities = doc["quantities"]
    # Every entry has a value: the Z-width maps are null only where nothing is passive, and
    # the stiffness changes with the supply, since the two-stage valve leaks at null.
    for name, entry in quantities.items():
        assert entry["value"] is not None and math.isfinite(entry["value"]), name
    assert 0.0 < quantities["stiffness_change_time"]["value"] < 10.0
    # rig_force_loop: pure force feedback at the compliant end goes unstable at 0.965 mA/lbf
    # (a pair at 59 Hz); the sheet's search ends within its 1 %.
    limit = quantities["force_gain_limit"]
    assert limit["thesis_unit"] == "mA/lbf"
    assert limit["thesis_value"] == pytest.approx(0.965, rel=0.03)
    assert "compiled system" in limit["method"]
    # The default force gain is half that limit (6 dB of margin), the least of the three.
    assert quantities["force_gain"]["value"] == pytest.approx(limit["value"] / 2.0, rel=1e-9)
    # The stiffest stable port: eq. 5.12's K_x G K_aK_F / (C_1 + G K_aK_F) below the largest
    # stable K_x (twice the setting's), since the valve's own C_1 at null is not zero; and the
    # same within 5 % as the non-linear model's step-force map at that force gain measures.
    largest = 2.0 * quantities["setting_stiffness"]["value"]
    stiffest = quantities["controlled_stiffness_max"]["value"]
    assert 0.8 * largest < stiffest < largest
    assert stiffest == pytest.approx(quantities["measured_stiffness_max"]["value"], rel=0.05)
    # The Z-width is read at a tenth of it, and the sheet says why: at the force gain itself
    # the port gives energy back in a band no outer law can make passive.
    assert quantities["z_width_force_gain"]["value"] == pytest.approx(
        quantities["force_gain"]["value"] / 10.0, rel=1e-9)
    assert "1/10 of the force gain" in quantities["z_width_force_gain"]["method"]
    assert (quantities["z_width_stiffness_sampled"]["value"]
            <= quantities["z_width_stiffness_continuous"]["value"])


@pytest.mark.slow
def test_the_rig_sampled_z_width_tends_to_the_continuous():
    """At the Z-width's force gain of the rig's sheet (0.048 mA/lbf), the law sampled at
    10 kHz, its hold and delay a twentieth of the 1 kHz law's, renders nothing beyond the
    continuous law: the sampled law tends to it. And the force-controlled port at the sheet's
    own gain (0.48 mA/lbf) is active, the reason the sheet reads the Z-width at a tenth."""
    from phact.analysis.linear.linearize import linearize
    from phact.analysis.linear.passivity import least_impedance, z_width
    from phact.analysis.testbench.port import numerical_port

    actuator, payload = load_parameter_set("thesis1983_rig"), load_payload("thesis1983_rig")
    port = numerical_port(actuator, convert(0.04823, "mA/lbf", "A/N"), payload.mass)
    lp = linearize(actuator.with_thesis_parts(), payload)
    stiffness = lp.air_stiffness * np.logspace(-2, 3, 16)
    damping = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, 9)])
    continuous = z_width(port, stiffness, damping)
    assert continuous.passive.any()
    fast = z_width(port, stiffness, damping, 1e-4, 1)
    assert not np.any(fast.passive & ~continuous.passive)
    at_sheet_gain = numerical_port(actuator, convert(0.4823, "mA/lbf", "A/N"), payload.mass)
    margin, _ = least_impedance(at_sheet_gain, 0.0, 0.0)
    assert margin < 0.0
