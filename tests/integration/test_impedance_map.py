"""The step-force impedance test, its sweeps, Table 5-I's reproduction and its two commands.

Every number is checked against the physics it should obey: the commanded spring K_x, the
static stiffness eq. 5.12 predicts at s = 0 with the piston leakage C_1, the model's own air
spring k P_av A_p^2 (1/V_L + 1/V_R), eq. 5.3 at 80 % of supply, or the linear model's poles.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import metric
from typer.testing import CliRunner

from phact.analysis.laws.air_spring import natural_stiffness
from phact.analysis.linear.linearize import linearize
from phact.analysis.testbench import impedance_test as im
from phact.analysis.testbench.coast_test import PUSH_VELOCITY, coast
from phact.analysis.testbench.impedance_map import END_FRACTION, impedance_map
from phact.cli import app
from phact.cli.impedance import parse_list
from phact.control import ImpedanceController, OpenLoop
from phact.errors import ParameterError
from phact.experiments.chapter5_map import ReachableImpedance, reachable_impedance
from phact.loads import RigidPayload
from phact.model.linear import closed_loop
from phact.parameters import load_payload
from phact.report.figures_map import plot_impedance_map
from phact.signals import Step
from phact.units import convert

runner = CliRunner()

K_300 = convert(300.0, "lbf/ft", "N/m")
K_2050 = convert(2050.0, "lbf/ft", "N/m")


def _gain(ma_per_lbf: float) -> float:
    return convert(ma_per_lbf, "mA/lbf", "A/N")


def _test(actuator, stiffness, gain, mass, position=0.0, sign=1.0):
    controller = ImpedanceController(Step(0.0, offset=position), stiffness=stiffness,
                                     force_gain=gain)
    force = sign * im.disturbance_for(actuator, stiffness)
    return im.ImpedanceTest(actuator, controller, mass, force, position)


@pytest.fixture(scope="module")
def mass() -> float:
    """The 0.32 slug (10.3 lb) payload of Table 4-I."""
    return load_payload("thesis1983").mass


LEAKAGE_GAINS = (0.01, 0.1, 0.3)
"""K_aK_F (mA/lbf) of the leakage test: the static shortfall C_1/(G K_F) from 80 % to 3 %."""


@pytest.fixture(scope="module")
def measured(thesis, frictionless, mass):
    """Every closed-loop test of this file, run as one batch (one composition)."""
    end = END_FRACTION * thesis.half_stroke
    tests = {
        "modest": _test(thesis, K_300, _gain(0.3), mass),
        "unstable": _test(thesis, K_2050, _gain(0.3), mass),
        "end_low": _test(thesis, K_300, _gain(0.3), mass, -end, +1.0),
        "end_high": _test(thesis, K_300, _gain(0.3), mass, +end, -1.0),
    }
    for kf in LEAKAGE_GAINS:
        tests[f"smooth_{kf}"] = _test(frictionless, K_300, _gain(kf), mass)
    results = im.measure_impedances(list(tests.values()))
    return dict(zip(tests, results, strict=True))


# ----- the measurement -----------------------------------------------------------------------


def test_modest_gain_measures_the_commanded_stiffness(measured):
    # 300 lbf/ft at 0.3 mA/lbf: stable (Table 4-I and phact's linearization agree). The static
    # stiffness falls short of K_x only by the leakage, K_x G K_F/(G K_F + C_1) = 0.97 K_x
    # (eq. 5.12 at s = 0); stiction (7 lbf against the 21 lbf push) can leave the ram stuck up
    # to a third of the deflection away, but the force loop keeps integrating until it breaks
    # free, so 15 % is a generous band, and the measurement may not exceed K_x by more than 2 %.
    m = measured["modest"]
    assert m.verdict == "settled"
    assert 0.85 * K_300 <= m.static_stiffness <= 1.02 * K_300
    assert m.settling_time < 2.0


def test_static_stiffness_approaches_k_x_as_the_force_gain_grows(measured, frictionless, mass):
    # Friction off, leakage on: each static stiffness is eq. 5.12's DC value
    # K_x G K_F/(G K_F + C_1) with G and C_1 of the model linearized at rest, within 3 %,
    # and the shortfall shrinks as K_F grows.
    lp = linearize(frictionless, RigidPayload(mass))
    shortfalls = []
    for kf in LEAKAGE_GAINS:
        m = measured[f"smooth_{kf}"]
        loop = lp.flow_gain * _gain(kf)
        predicted = K_300 * loop / (loop + lp.leakage)
        assert m.settled
        assert m.static_stiffness == pytest.approx(predicted, rel=0.03)
        shortfalls.append(1.0 - m.static_stiffness / K_300)
    assert shortfalls[0] > 0.3
    assert shortfalls[0] > shortfalls[1] > shortfalls[2] > 0.0


def test_a_strongly_unstable_setting_is_classified_unstable(measured, thesis, mass):
    # 2050 lbf/ft at 0.3 mA/lbf without velocity feedback breaks the Routh limit
    # K_x < (M_L/M_T) A_p^2/C_air + (B/M_T) A_p^2/(G K_F) of eq. 5.12 by far: the linear
    # model's dominant pair grows at more than 5 1/s.
    lp = linearize(thesis, RigidPayload(mass))
    gain = _gain(0.3)
    growth = float(np.max(closed_loop(lp, gain * K_2050, 0.0, gain).poles().real))
    assert growth > 5.0
    m = measured["unstable"]
    assert not m.stable
    assert m.verdict in ("limit cycle", "grows", "end stop", "chamber emptied")
    assert math.isnan(m.static_stiffness)


def test_controlled_stiffness_does_not_vary_with_ram_position(measured):
    # Sec. 5.5.1: unlike the air spring (several times stiffer near the stops), the
    # controlled stiffness is K_x wherever the ram is: within 5 % at +-0.8 half stroke.
    centre = measured["modest"].static_stiffness
    for key in ("end_low", "end_high"):
        m = measured[key]
        assert m.settled
        assert m.static_stiffness == pytest.approx(centre, rel=0.05)


def test_open_loop_air_spring_matches_the_models_stiffness(thesis, mass):
    # The model's chambers use k P_av (not their own pressure) in dP/dt, so its air spring is
    # k P_av A_p^2 (1/V_L + 1/V_R) = 518 lbf/ft centred; the dynamic fit (creep term for the
    # leakage) finds it within 10 % despite stiction stopping the swing.
    model = natural_stiffness(thesis, chamber_pressure=thesis.average_pressure)
    assert convert(model, "N/m", "lbf/ft") == pytest.approx(518.4, rel=1e-3)
    force = im.disturbance_for(thesis, model, through_valve=False)
    m = im.measure_impedance(thesis, OpenLoop(Step(0.0)), payload_mass=mass,
                             disturbance_force=force, duration=1.0)
    assert m.stable
    assert m.dynamic_stiffness == pytest.approx(model, rel=0.10)
    assert m.creep_velocity > 0.0  # leakage: the ram creeps the way it is pushed


def test_pure_force_control_lets_the_payload_coast(thesis, mass):
    # Open loop, the air spring stops the pushed payload within v0 sqrt(M/K) (friction only
    # shortens it); pure force control (K_x = K_v = 0) at 3 mA/lbf cancels spring and friction
    # so that the payload's inertia carries it more than five times as far (Sec. 4.4.2).
    closed, opened = coast(thesis, force_gains=[_gain(3.0), 0.0], payload_mass=mass)
    moving = thesis.actuator_mass + mass
    spring = natural_stiffness(thesis, chamber_pressure=thesis.average_pressure)
    reach = PUSH_VELOCITY * math.sqrt(moving / spring)
    assert 0.0 < opened.coast_distance <= reach
    assert closed.coast_distance > 5.0 * reach


# ----- the verdict and the fit on records with known answers ----------------------------------


def _record(shape):
    time = np.linspace(0.0, 3.0, 3001)
    return time, shape(time)


@pytest.mark.parametrize(("shape", "verdict"), [
    # 1 - e^{-2t} cos: 0.25 % of the peak left after 2.1 s: settled.
    (lambda t: 1.0 - np.exp(-2.0 * t) * np.cos(30.0 * t), "settled"),
    # Amplitude e^{-0.4 t}: late/mid swing = e^{-0.4 x 0.9} = 0.70 < 0.8: still decaying.
    (lambda t: 0.2 + np.exp(-0.4 * t) * np.sin(30.0 * t), "still ringing"),
    # Constant amplitude: late/mid = 1, within [0.8, 1.1].
    (lambda t: 0.2 + np.sin(30.0 * t), "limit cycle"),
    # Amplitude e^{+0.4 t}: late/mid = 1.43 > 1.1.
    (lambda t: np.exp(0.4 * t) * np.sin(30.0 * t), "grows"),
    # A straight drift with no oscillation: stable but not settled.
    (lambda t: 0.1 + 0.3 * t, "still drifting"),
])
def test_verdicts_of_known_records(shape, verdict):
    time, deflection = _record(shape)
    assert im.read_verdict(time, deflection, hit_stop=False)[0] == verdict


def test_a_record_that_touches_a_stop_is_an_end_stop():
    time, deflection = _record(lambda t: 1.0 - np.exp(-2.0 * t))
    assert im.read_verdict(time, deflection, hit_stop=True)[0] == "end stop"


def test_disturbance_is_three_times_stiction_or_capped(thesis):
    # 300 lbf/ft x 0.5 in is only 12.5 lbf: raised to 3 x 7.02 lbf stiction. 2050 lbf/ft x
    # 0.5 in = 85 lbf exceeds a quarter of A_p (P_s - P_atm) = 29.8 lbf: capped there.
    assert im.disturbance_for(thesis, K_300) == pytest.approx(3.0 * thesis.stiction)
    span = thesis.piston_area * (thesis.supply_pressure - thesis.atmospheric_pressure)
    assert im.disturbance_for(thesis, K_2050) == pytest.approx(0.25 * span)
    # The sealed cylinder needs no valve cap: 0.1 half stroke of 2050 lbf/ft.
    assert im.disturbance_for(thesis, K_2050, through_valve=False) == pytest.approx(
        0.1 * thesis.half_stroke * K_2050)


# ----- bad input --------------------------------------------------------------------------------


def _grid(thesis, **changes):
    grid = {"stiffnesses": [K_300], "dampings": [0.0], "force_gains": [_gain(0.3)],
            "supply_pressures": [thesis.supply_pressure], "payload_mass": 4.0}
    grid.update(changes)
    return grid


@pytest.mark.parametrize(("changes", "field"), [
    ({"stiffnesses": []}, "stiffnesses"),
    ({"stiffnesses": [-K_300]}, "stiffnesses"),
    ({"dampings": [float("nan")]}, "dampings"),
    ({"force_gains": [0.0]}, "force_gains"),
    ({"supply_pressures": [convert(10.0, "psi", "Pa")]}, "supply_pressures"),
    ({"payload_mass": -1.0}, "payload_mass"),
])
def test_bad_grids_name_their_field(thesis, changes, field):
    with pytest.raises(ParameterError) as raised:
        impedance_map(thesis, **_grid(thesis, **changes))
    assert raised.value.field == field


def test_supply_below_atmosphere_is_refused(thesis):
    # Below atmospheric is refused like any supply whose mean pressure 0.64 P_s would be
    # below atmospheric (23 psia for thesis1983).
    with pytest.raises(ParameterError, match="23 psia") as raised:
        impedance_map(thesis, **_grid(thesis, supply_pressures=[0.9e5]))
    assert raised.value.field == "supply_pressures"


def test_bad_single_tests_name_their_field(thesis):
    controller = ImpedanceController(Step(0.0), stiffness=K_300, force_gain=_gain(0.3))
    for kwargs, field in (
        ({"disturbance_force": 0.0}, "disturbance_force"),
        ({"disturbance_force": 10.0, "position": 0.2}, "position"),
        ({"disturbance_force": 10.0, "duration": 0.05}, "duration"),
    ):
        with pytest.raises(ParameterError) as raised:
            im.measure_impedance(thesis, controller, payload_mass=4.0, **kwargs)
        assert raised.value.field == field


# ----- the reproduction -------------------------------------------------------------------------


@pytest.mark.slow
def test_reproduction_reports_table5_1_metrics(tmp_path):
    rep = reachable_impedance(stiffnesses=(300.0, 2050.0), dampings=(0.0,),
                              force_gains=(0.01, 0.3), supplies=(125.0, 24.7), plane_points=2)
    top = metric(rep, "impedance.max_stable_stiffness")
    # 2050 lbf/ft at 0.01 mA/lbf settles, at about half of K_x: the leakage shortfall of
    # eq. 5.12 at that gain, G K_F/(G K_F + C_1) = 0.55.
    assert top.thesis_in_thesis_unit == pytest.approx(2050.0)
    assert 0.4 * 2050.0 < top.ours_in_thesis_unit < 0.7 * 2050.0
    # "more than three times the natural stiffness" (p. 93), scored as the claim it is: 1 if
    # the stiffest stable setting is, else 0, the ratio itself in the note (here about 1.6).
    ratio = metric(rep, "impedance.stiffness_ratio_to_natural")
    assert ratio.thesis == 1.0
    assert ratio.ours == float(top.ours_in_thesis_unit > 3.0 * 648.0) == 0.0
    assert f"{top.ours_in_thesis_unit / 648.0:.2g}" in ratio.note
    centred = metric(rep, "impedance.natural.centred_stiffness").ours_in_thesis_unit
    assert centred == pytest.approx(518.4, rel=0.10)
    assert rep.key == "table5_1"
    plane = rep.figure_data(ReachableImpedance).plane
    assert len(plane.rows) == 4 and {r["damping"] for r in plane.rows} == {0.0}
    path = plot_impedance_map(rep, tmp_path / "table5_1.png")
    assert path.stat().st_size > 10_000


@pytest.mark.parametrize("points", [1, 2.5, "100"])
def test_the_fine_plane_needs_a_whole_number_of_points(points):
    with pytest.raises(ParameterError, match="plane_points"):
        reachable_impedance(plane_points=points)


def test_a_dense_full_grid_is_drawn_as_cells_and_a_sparse_one_as_markers():
    """20 x 20 tests on every combination of their K_x and K_aK_F: an image, each cell at its
    test, settled cells carrying their static stiffness; 19 x 20 of them: markers."""
    from phact.report.figures_map import VERDICT_STYLE, _as_image

    stiffnesses, gains = np.geomspace(1e3, 1e5, 20), np.geomspace(1e-6, 1e-3, 20)
    rows = [{"stiffness": k, "force_gain": g, "verdict": "settled" if g < 1e-4 else "grows",
             "settled": g < 1e-4, "measured_stiffness": 0.5 * k}
            for k in stiffnesses for g in gains]
    axis_k, axis_g, verdicts, stiffness = _as_image(rows)
    np.testing.assert_array_equal(axis_k, stiffnesses)
    np.testing.assert_array_equal(axis_g, gains)
    assert np.isnan(stiffness[gains >= 1e-4]).all()
    codes = list(VERDICT_STYLE)
    assert (verdicts[gains >= 1e-4] == codes.index("grows")).all()
    assert (verdicts[gains < 1e-4] == codes.index("settled")).all()
    np.testing.assert_allclose(stiffness[gains < 1e-4], 0.5 * np.tile(stiffnesses, (13, 1)))
    assert _as_image(rows[20:]) is None


def test_a_dense_maps_legend_shows_the_colours_its_cells_are_drawn_in(tmp_path, monkeypatch):
    """Settled cells are shaded in Blues by their stiffness, so the legend's "settled" is a
    blue square, not the green dot of a sparse panel's marker (issue 23, item 6)."""
    from matplotlib.colors import to_rgba

    from phact.analysis.testbench.impedance_map import ImpedanceMap
    from phact.report import figures_map
    from phact.report.figures_map import SETTLED_CELL, VERDICT_STYLE

    stiffnesses, gains = np.geomspace(1e3, 1e5, 20), np.geomspace(1e-6, 1e-3, 20)
    rows = [{"stiffness": k, "force_gain": g, "damping": 0.0, "supply_pressure": 8.6e5,
             "verdict": "settled" if g < 1e-4 else "grows", "settled": g < 1e-4,
             "measured_stiffness": 0.5 * k} for k in stiffnesses for g in gains]
    captured = {}
    original = figures_map._region_legend

    def spy(fig, rows, width, cells=False, markers=True):
        original(fig, rows, width, cells, markers)
        captured["handles"] = {h.get_label(): h for h in fig.legends[-1].legend_handles}

    monkeypatch.setattr(figures_map, "_region_legend", spy)
    figures_map.plot_map_grid(ImpedanceMap(rows=rows, payload_mass=4.67, duration=3.0),
                              tmp_path / "map.png")
    handles = captured["handles"]
    settled = [h for label, h in handles.items() if label.startswith("settled")]
    assert len(settled) == 1
    assert to_rgba(settled[0].get_color()) == pytest.approx(to_rgba(SETTLED_CELL))
    assert to_rgba(settled[0].get_color()) != to_rgba(VERDICT_STYLE["settled"]["color"])
    grows = [h for label, h in handles.items() if label.startswith("grows")]
    assert [to_rgba(h.get_color()) for h in grows] == [to_rgba(VERDICT_STYLE["grows"]["color"])]


# ----- the commands ---------------------------------------------------------------------------


def test_parse_list_reads_an_axis_as_the_sweep_writes_it():
    """The 100 x 100 map's axes: loggrid gives log-spaced K_x, values a list; a random law
    is no axis."""
    axis = parse_list("loggrid(30 lbf/ft, 6000 lbf/ft, 100)", "[mass]/[time]**2",
                      "--stiffness")
    assert axis == pytest.approx(np.geomspace(convert(30.0, "lbf/ft", "N/m"),
                                              convert(6000.0, "lbf/ft", "N/m"), 100))
    dampings = parse_list("values(0 lbf*s/ft, 5 lbf*s/ft)", "[mass]/[time]", "--damping")
    assert dampings == pytest.approx([0.0, convert(5.0, "lbf*s/ft", "N*s/m")])
    with pytest.raises(ParameterError, match="--force-gain") as caught:
        parse_list("uniform(0.1 mA/lbf, 1 mA/lbf)", "[current]/[force]", "--force-gain")
    assert "must be an axis" in caught.value.allowed


def test_parse_list_reads_one_unit_for_all_or_each_its_own():
    assert parse_list("100,300 lbf/ft", "[mass]/[time]**2", "--stiffness") == pytest.approx(
        [convert(100.0, "lbf/ft", "N/m"), convert(300.0, "lbf/ft", "N/m")])
    assert parse_list("1 kN/m, 300 lbf/ft", "[mass]/[time]**2", "--stiffness") == pytest.approx(
        [1000.0, convert(300.0, "lbf/ft", "N/m")])


def test_impedance_map_command_json_out_and_plot(tmp_path, cli_json):
    doc = cli_json(["impedance-map", "--stiffness", "300 lbf/ft", "--force-gain", "0.3 mA/lbf",
                    "--json", "--out", str(tmp_path), "--plot", str(tmp_path / "map.png")])
    (row,) = doc["rows"]
    assert doc["units"]["measured_stiffness"] == "N/m"
    assert row["verdict"] == "settled"
    assert row["measured_stiffness"] == pytest.approx(K_300, rel=0.15)
    assert doc["summary"]["max_stable_stiffness"]["stiffness"] == pytest.approx(K_300)
    assert (tmp_path / "map.csv").read_text().startswith("stiffness_n_per_m,")
    assert (tmp_path / "map.png").stat().st_size > 5_000


@pytest.mark.parametrize(("args", "expected"), [
    (["--stiffness", "-3 lbf/ft"], ["--stiffness", "> 0"]),
    (["--stiffness", "300 psi"], ["--stiffness"]),
    (["--supply", "10 psi"], ["--supply", "23 psia"]),
    (["--force-gain", ""], ["--force-gain", "comma-separated"]),
    (["--position", "6 in"], ["--position", "stroke"]),
])
def test_impedance_map_command_errors_name_the_option(args, expected, assert_user_error):
    assert_user_error(runner.invoke(app, ["impedance-map", *args]), *expected)


def test_stiffness_command_is_eq_5_3(cli_json):
    # 1.4 x 100 psia x (7.5e-3 ft^2)^2 x 2/3.5e-3 ft^3 = 648 lbf/ft; the model's own, with
    # P_av = 80 psia, 518.4 lbf/ft.
    doc = cli_json(["stiffness", "--json"])
    assert doc["stiffness_lbf_per_ft"] == pytest.approx(648.0, rel=1e-3)
    assert doc["model_stiffness_lbf_per_ft"] == pytest.approx(518.4, rel=1e-3)
    # Isothermal at 4 in from centre and 60 psia: n P_i A_p^2 (1/V_L + 1/V_R) by hand.
    doc = cli_json(["stiffness", "--position", "4 in", "--pressure", "60 psi", "--exponent", "1",
                    "--json"])
    area, volume = convert(7.5e-3, "ft**2", "m**2"), convert(3.5e-3, "ft**3", "m**3")
    offset = area * convert(4.0, "in", "m")
    expected = convert(60.0, "psi", "Pa") * area**2 * (1 / (volume + offset)
                                                       + 1 / (volume - offset))
    assert doc["stiffness"] == pytest.approx(expected, rel=1e-9)


def test_stiffness_command_errors_name_the_option(assert_user_error):
    assert_user_error(runner.invoke(app, ["stiffness", "--exponent", "2"]), "--exponent",
                      "isentropic")
    assert_user_error(runner.invoke(app, ["stiffness", "--pressure", "-5 psi"]), "--pressure")
    # 3 lbf is below the thesis set's stiction (7.02 lbf with the damper): the ram never
    # slides, so there is no displacement to measure a stiffness from.
    assert_user_error(runner.invoke(app, ["stiffness", "--measure", "--force", "3 lbf"]),
                      "--force", "friction holds the ram")
