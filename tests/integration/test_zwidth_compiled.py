"""`phact zwidth` on any actuator set: the compiled system's port where the linear model stops.

On thesis1983 the linear model of eqs. 4.3-4.5 and the compiled system linearized numerically
are the same equations, so both ports must give the same maps; on thesis1983_rig (a two-stage
valve and lines, which ``linearize`` refuses) the compiled port must report what
docs/chapter6.md says of item 0: nothing passive at 0.1 mA/lbf, the line's resonance near
202 Hz making the force-controlled port active (Re Z_p = -186 N s/m).
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from phact.cli import app

GAIN = ["--force-gain", "0.1 mA/lbf", "--rate", "1 kHz", "--json"]


def test_both_models_give_the_same_map_on_the_thesis_set(cli_json):
    linear = cli_json(["zwidth", "thesis1983", "--model", "linear", *GAIN])
    compiled = cli_json(["zwidth", "thesis1983", "--model", "compiled", *GAIN])
    assert (linear["model"], compiled["model"]) == ("linear", "compiled")
    for key in ("continuous", "sampled"):
        assert compiled[key]["stiffness"] == pytest.approx(linear[key]["stiffness"], rel=1e-12)
        assert compiled[key]["passive"] == linear[key]["passive"]
    # The map is not trivially empty or full: at 0.1 mA/lbf the thesis's model renders the soft
    # end passively and not the stiff end (docs/chapter6.md, item 0).
    passive = linear["continuous"]["passive"]
    assert passive[0][0] and not any(passive[-1])
    # Re Z_p of the force-controlled port: the same number from both Jacobians (central
    # differences of the compiled system agree with the analytic model to far below 1 %).
    assert compiled["force_controlled_port"]["least_resistance"] == pytest.approx(
        linear["force_controlled_port"]["least_resistance"], rel=0.01)
    # auto picks the linear model for a set whose parts it describes.
    assert cli_json(["zwidth", "thesis1983", *GAIN])["model"] == "linear"


@pytest.mark.slow
def test_the_rig_set_gets_the_compiled_port_damped_at_its_lines_resonance(cli_json):
    """The rig set's parts need the compiled system's port. Its force-controlled port's least
    resistance is at the lines' resonance near 202 Hz (docs/chapter6.md), within a few N s/m of
    zero: the valve's leakage at null damps the mode a closed-centre valve leaves at -90 N s/m
    (tests/integration/test_chapter6_items.py), so the continuous Z-width has passive settings,
    where the commanded damping covers what is left."""
    doc = cli_json(["zwidth", "thesis1983_rig", *GAIN])
    assert doc["model"] == "compiled" and "compiled system" in doc["source"]
    port = doc["force_controlled_port"]
    assert 180.0 < port["frequency"] < 230.0
    assert port["least_resistance"] > -5.0
    assert any(any(row) for row in doc["continuous"]["passive"])


@pytest.mark.parametrize(("extra", "named"), [
    (["--pressure", "100 psi"], "--pressure"),
    (["--no-spool"], "--no-spool"),
    ([], "--force-gain"),
])
def test_linear_only_options_are_refused_on_the_compiled_port(extra, named):
    gain = [] if named == "--force-gain" else ["--force-gain", "0.1 mA/lbf"]
    result = CliRunner().invoke(app, ["zwidth", "thesis1983_rig", *gain, *extra])
    assert result.exit_code != 0 and named in result.output
    assert "Traceback" not in result.output


def test_compiled_on_a_linear_set_names_the_model_option():
    result = CliRunner().invoke(app, ["zwidth", "thesis1983_linear", "--model", "compiled",
                                      "--force-gain", "2e-6 A/N"])
    assert result.exit_code != 0 and "--model" in result.output
