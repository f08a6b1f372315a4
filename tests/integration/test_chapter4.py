"""Chapter 4 in the report: Table 4-I metrics, loci and frequency-response reproductions."""

from __future__ import annotations

import math

import pytest
from conftest import metric

from phact.experiments import chapter4_frequency, chapter4_loci
from phact.parameters import load_linear_parameters
from phact.report.metrics import write_metrics_json
from phact.reproduce import REGISTRY
from phact.units import convert

CASES = ("no_damper", "damper_1.0", "damper_0.63")


@pytest.fixture(scope="module")
def table():
    return chapter4_loci.table4_1()


def test_chapter_4_is_registered_in_thesis_order():
    keys = [entry.key for entry in REGISTRY]
    for key in ("fig4_3", "fig4_4", "fig4_5", "fig4_6", "table4_1", "fig4_8", "fig4_9",
                "fig4_10", "fig4_11"):
        assert key in keys
    assert keys.index("fig4_3") < keys.index("fig4_8") < keys.index("fig4_11")


def test_metrics_json_has_the_table4_1_records(table, tmp_path):
    path = write_metrics_json(tmp_path / "metrics.json", [table])
    for case in CASES:
        for quantity, unit in (("natural_frequency", "rad/s"), ("damping_ratio", "1"),
                               ("critical_position_gain", "A/m"),
                               ("critical_position_gain_with_spool", "A/m")):
            record = metric(path, "table4_1", case, quantity)
            assert record.unit == unit
            assert math.isfinite(record.ours)


def test_table4_1_numbers_follow_the_printed_coefficients(table):
    for case in CASES:
        lp = load_linear_parameters("thesis1983_linear", case)
        omega = math.sqrt(lp.piston_area**2 / (lp.air_compliance * lp.total_mass))
        assert metric(table, "table4_1", case, "natural_frequency").ours == pytest.approx(omega)
        zeta = lp.damping / lp.total_mass / (2 * omega)
        assert metric(table, "table4_1", case, "damping_ratio").ours == pytest.approx(zeta)
        routh = lp.damping * lp.piston_area**2 / (lp.total_mass * lp.flow_gain)
        critical = metric(table, "table4_1", case, "critical_position_gain").ours
        assert critical == pytest.approx(routh)
        assert metric(table, "table4_1", case, "critical_position_gain_with_spool").ours < critical
    # k_x = K x*/I*: the damper-less limit is 0.75, below the thesis's unstable 1.7 (Fig. 4-8d)
    no_damper = metric(table, "table4_1.no_damper.critical_position_gain")
    assert convert(no_damper.ours, "A/m", "mA/ft") * 0.4667 / 10 == pytest.approx(0.752, abs=2e-3)


def test_thesis_8_hz_claim_is_flagged_against_table4_1(table):
    # Sec. 4.3 quotes an 8 Hz bandwidth for M_L = 0; Table 4-I's eq. 4.6 (C_air and m put the
    # air-spring pair at 16.1 Hz, B_o = 7.0 lbf s/ft and the spool's lag T pull the -3 dB
    # point down) gives 13.1 Hz (errata item 32), set against the 8 Hz as the same test.
    bandwidth = metric(table, "table4_1.bandwidth_without_payload")
    assert bandwidth.ours == pytest.approx(13.14, abs=0.05)
    assert bandwidth.thesis == 8.0
    assert bandwidth.relative_difference > 0.6
    assert "16.1 Hz" in bandwidth.note


def test_force_locus_numbers():
    rep = chapter4_loci.force_locus()
    assert metric(rep, "fig4_11.immobile_poles").ours == 1.0
    assert math.isinf(metric(rep, "fig4_11.critical_force_gain").ours)


@pytest.mark.slow
def test_damping_family_fits_see_the_damper():
    # The fitted B_o must grow as the damper valve closes (eq. 5.7: b_h ~ 1/a_d^2), as Table
    # 4-I's 7.0 < 11.8 < 16.7 lbf s/ft do; friction halts the ram by 20 Hz at 2 mA.
    rep = chapter4_frequency.damping_family()
    damping = [metric(rep, "fig4_5", tag, "fitted_damping").ours
               for tag in ("damperremoved", "a_d_1.0", "a_d_0.63")]
    assert damping[0] < damping[1] < damping[2]
    for tag in ("damperremoved", "a_d_1.0", "a_d_0.63"):
        assert metric(rep, "fig4_5", tag, "lowest_halted_frequency").ours <= 20.0
