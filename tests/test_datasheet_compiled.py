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
    # Z-width entries are null only where nothing is passive; here each has a value. The
    # stiffness-change time alone does not exist: the jet pipe seals the chambers at null.
    for name, entry in quantities.items():
        if name == "stiffness_change_time":
            assert entry["value"] is None and entry["method"].startswith("none: the valve")
            continue
        assert entry["value"] is not None and math.isfinite(entry["value"]), name
    # rig_force_loop: pure force feedback at the compliant end goes unstable at 0.11 mA/lbf
    # (a pair near 200 Hz, the line's resonance); the sheet's search ends within its 1 %.
    limit = quantities["force_gain_limit"]
    assert limit["thesis_unit"] == "mA/lbf"
    assert limit["thesis_value"] == pytest.approx(0.11, rel=0.03)
    assert "compiled system" in limit["method"]
    # The default force gain is half that limit (6 dB of margin), the least of the three.
    assert quantities["force_gain"]["value"] == pytest.approx(limit["value"] / 2.0, rel=1e-9)
    # The Z-width is read at a tenth of it, and the sheet says why: at the force gain itself
    # the port gives energy back in a band no outer law can make passive.
    assert quantities["z_width_force_gain"]["value"] == pytest.approx(
        quantities["force_gain"]["value"] / 10.0, rel=1e-9)
    assert "1/10 of the force gain" in quantities["z_width_force_gain"]["method"]
    # The sampled law reaches further than the continuous one at 1 kHz; the sheet names the
    # setting and the band where the continuous law is active, and that four times as fast
    # the same setting is active too (see test_the_rig_sampled_z_width_beyond_continuous).
    sampled = quantities["z_width_stiffness_sampled"]
    assert sampled["value"] > quantities["z_width_stiffness_continuous"]["value"]
    assert "beyond the continuous map" in sampled["method"]
    assert "4000 Hz the same setting is active" in sampled["method"]


@pytest.mark.slow
def test_the_rig_sampled_z_width_beyond_continuous():
    # The rig's port at a tenth of the sheet's force gain (0.0055 mA/lbf): its continuous
    # law is active at B = 2484 N s/m only in a band narrower than 2 Hz at the 86 Hz
    # resonance of the port (a pole pair at 542 rad/s), where the force loop's G has turned
    # in phase with the push; the 1 kHz law's hold and one sample of delay (1.5 ms, 46 deg
    # there) turn the virtual damper's force out of that phase. Faster, the sampled law
    # tends to the continuous one and renders nothing beyond it.
    from phact.analysis.linear.linearize import linearize
    from phact.analysis.linear.passivity import least_impedance, z_width
    from phact.analysis.testbench.port import numerical_port

    actuator, payload = load_parameter_set("thesis1983_rig"), load_payload("thesis1983_rig")
    port = numerical_port(actuator, convert(0.005471, "mA/lbf", "A/N"), payload.mass)
    lp = linearize(actuator.with_thesis_parts(), payload)
    stiffness = lp.air_stiffness * np.logspace(-2, 3, 16)
    damping = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, 9)])
    continuous = z_width(port, stiffness, damping)
    fast = z_width(port, stiffness, damping, 1e-4, 1)
    assert not np.any(fast.passive & ~continuous.passive)
    sampled = z_width(port, stiffness, damping, 1e-3, 1)
    beyond = np.argwhere(sampled.passive & ~continuous.passive)
    assert beyond.size and set(beyond[:, 1]) == {6}  # one damping only
    k, b = stiffness[beyond[-1, 0]], damping[6]
    margin, omega = least_impedance(port, k, b)
    poles = np.linalg.eigvals(port.A)
    resonance = np.min(np.abs(np.abs(poles.imag) - omega)) / omega
    assert margin < 0.0 and resonance < 0.02
