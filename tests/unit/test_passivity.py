"""Passivity and Z-width (phact.analysis.linear.passivity): the port impedance of the linear
closed loop, Colgate and Schenkel's sampled-data condition, the map."""

import math

import numpy as np
import pytest

from phact.analysis.linear.impedance import impedance_closed_loop
from phact.analysis.linear.passivity import (
    actuator_port,
    continuous_margin,
    continuous_passive,
    force_source_port,
    port_impedance,
    sampled_margin,
    sampled_passive,
    z_width,
)
from phact.errors import ParameterError
from phact.parameters import load_linear_parameters

PERIOD = 1e-3  # 1 kHz


@pytest.fixture(scope="module")
def table():
    return load_linear_parameters("thesis1983_linear", "no_damper")


def test_port_impedance_is_the_inverse_of_the_closed_loop_admittance(table):
    # Z(jw) from the split port (inner force loop, outer K + B s) against v/F_ext of the
    # whole eq. B.1 loop with the gains of eq. 5.11: the same system, so Z Y = 1 to rounding.
    stiffness, damping, force_gain = 5000.0, 200.0, 2e-6
    port = actuator_port(table, force_gain, spool_dynamics=True)
    omega = np.logspace(-1, 3, 7)
    loop = impedance_closed_loop(table, stiffness, damping, force_gain, spool_dynamics=True)
    admittance = np.array([complex(loop[["velocity"], ["external_force"]](1j * w)) for w in omega])
    product = port_impedance(port, stiffness, damping, omega) * admittance
    np.testing.assert_allclose(product, 1.0, rtol=1e-9)


def test_ideal_force_source_renders_spring_and_damper_on_its_mass():
    # Continuous: Z = m jw + b + B + K/(jw), Re Z = b + B exactly.
    port = force_source_port(2.0, 3.0)
    omega = np.array([0.5, 10.0, 300.0])
    z = port_impedance(port, 400.0, 5.0, omega)
    np.testing.assert_allclose(z.real, 8.0, rtol=1e-12)
    np.testing.assert_allclose(z.imag, 2.0 * omega - 400.0 / omega, rtol=1e-12)
    assert continuous_passive(port, 1e6, 0.0)


@pytest.mark.parametrize(("stiffness", "virtual_damping"), [(1000.0, 0.0), (3000.0, 0.5),
                                                          (500.0, 1.2)])
def test_sampled_force_source_is_colgate_and_schenkel(stiffness, virtual_damping):
    # Colgate and Schenkel (1997): with ZOH and no computation delay, passive iff
    # b > K T/2 + |B|. The margin is 1 - (K T/2 + |B|)/b; within 1 % of b at the boundary
    # (the alias sums are truncated at 400 terms, error ~1/400).
    needed = stiffness * PERIOD / 2.0 + abs(virtual_damping)
    for b in (1.02 * needed, 0.98 * needed):
        port = force_source_port(1.0, b)
        assert sampled_passive(port, stiffness, virtual_damping, PERIOD, delay=0) == (b > needed)
    port = force_source_port(1.0, 2.0 * needed)
    assert sampled_margin(port, stiffness, virtual_damping, PERIOD, delay=0) == pytest.approx(
        0.5, abs=2e-3
    )


def test_one_sample_of_delay_triples_the_spring_s_damping_need():
    # The same condition with a delay z^-1: b > (T/2) max Re[(1 - e^-jθ) e^-jθ K]/(1 - cos θ)
    # = (T/2) K max (1 + 2 cos θ) = 3 K T/2.
    stiffness = 1000.0
    needed = 1.5 * stiffness * PERIOD
    assert sampled_passive(force_source_port(1.0, 1.02 * needed), stiffness, 0.0, PERIOD, 1)
    assert not sampled_passive(force_source_port(1.0, 0.98 * needed), stiffness, 0.0, PERIOD, 1)


def test_actuator_z_width_sampling_only_shrinks_it(table):
    port = actuator_port(table, 2e-6)
    stiffness = np.logspace(2, 6, 6)
    damping = np.array([0.0, 100.0, 1000.0, 1e4])
    continuous = z_width(port, stiffness, damping)
    sampled = z_width(port, stiffness, damping, PERIOD, 1)
    slow = z_width(port, stiffness, damping, 2e-2, 1)
    # A sampled law renders nothing the continuous one cannot, and a slow one less.
    assert not np.any(sampled.passive & ~continuous.passive)
    assert not np.any(slow.passive & ~sampled.passive)
    assert slow.passive.sum() < sampled.passive.sum()
    # Soft springs are passive: the air spring (A_p^2/C_air, 7.5 kN/m) is a passive element.
    assert continuous.passive[0, 0] and sampled.passive[0, 0]
    # Stiff and heavily damped, the force loop goes unstable: margin -inf, not passive.
    assert np.max(port.loop_poles(1e6, 1e4).real) > 0.0
    assert continuous_margin(port, 1e6, 1e4) == -math.inf
    assert not continuous.passive[-1, -1]


def test_bad_sampling_is_named():
    port = force_source_port(1.0, 1.0)
    with pytest.raises(ParameterError, match="period"):
        sampled_margin(port, 1.0, 0.0, 0.0)
    with pytest.raises(ParameterError, match="delay"):
        sampled_margin(port, 1.0, 0.0, 1e-3, delay=-1)
    with pytest.raises(ParameterError, match="mass"):
        force_source_port(0.0, 1.0)


@pytest.mark.slow
def test_zwidth_command_matches_the_library(cli_json, table, tmp_path):
    plot = tmp_path / "z.png"
    doc = cli_json(["zwidth", "thesis1983_linear", "--case", "no_damper", "--force-gain",
                    "2e-6 A/N", "--rate", "1 kHz", "--plot", str(plot), "--json"])
    assert doc["rate"] == 1000.0 and doc["force_gain"] == pytest.approx(2e-6)
    port = actuator_port(table, 2e-6)
    sampled = doc["sampled"]
    assert sampled["period"] == pytest.approx(1e-3) and sampled["delay"] == 1
    again = z_width(port, sampled["stiffness"], sampled["damping"], 1e-3, 1)
    assert again.passive.tolist() == sampled["passive"]
    # The grid starts at 1 % of the air spring A_p^2/C_air (7.46 kN/m, Table 4-I).
    assert doc["continuous"]["stiffness"][0] == pytest.approx(0.01 * table.air_stiffness)
    assert plot.stat().st_size > 1000


def test_zwidth_without_a_force_gain_names_the_option():
    from typer.testing import CliRunner

    from phact.cli import app

    result = CliRunner().invoke(app, ["zwidth", "thesis1983_linear", "--case", "no_damper"])
    assert result.exit_code != 0 and "--force-gain" in result.output
