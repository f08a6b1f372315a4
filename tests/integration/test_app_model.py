"""The interactive page's model (phact.app), without a browser: slider settings to numbers.

Every number the page shows is checked against phact's own functions called directly, or
against the closed form it comes from (eqs. 5.3, 5.6, 5.12-5.13).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from phact.analysis.linear.impedance import (
    critical_force_gain,
    impedance_closed_loop,
    static_stiffness,
)
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.passivity import actuator_port
from phact.analysis.testbench.compiled_sheet import FORCE_GAIN_SEARCH
from phact.analysis.testbench.impedance_test import (
    STABLE_VERDICTS,
    disturbance_for,
    measure_impedance,
    read_verdict,
)
from phact.analysis.testbench.port import rest_simulation
from phact.analysis.testbench.small_signal import stability_limit
from phact.app import (
    SCENARIOS,
    evaluate,
    load_page_set,
    page_sets,
    read_uploaded_set,
    scenario_settings,
)
from phact.app.model import HOLD_FORCE_FRACTION, actuator_for, release_displacement
from phact.control import ImpedanceController
from phact.elements.orifice import null_pressure
from phact.engine import Recording
from phact.errors import ParameterError
from phact.experiments.chapter5_catch import catch_simulation
from phact.experiments.chapter5_dynamics import release_simulation
from phact.loads import RigidPayload
from phact.parameters import available_parameter_sets, load_parameter_set
from phact.parameters.export import parameter_set_toml
from phact.signals import Step
from phact.units import convert

LBF_FT = convert(1.0, "lbf/ft", "N/m")


@pytest.fixture(scope="module")
def thesis_set():
    return load_page_set("thesis1983")


@pytest.fixture(scope="module")
def hold(thesis_set):
    """The page as it opens: hold a mass at the scenario's own setting (Fig. 5-6: K_x = 300
    lbf/ft, K_v = 5 lbf s/ft, K_aK_F = 1 mA/lbf), the thesis's 125 psia supply."""
    settings = scenario_settings("hold a mass", thesis_set.actuator.supply_pressure)
    return settings, evaluate(thesis_set, settings)


def test_the_page_offers_only_actuator_sets():
    # thesis1983_linear is Table 4-I's linear coefficients: no actuator to simulate.
    assert "thesis1983_linear" in available_parameter_sets()
    assert page_sets() == ["thesis1983", "thesis1983_rig"]
    with pytest.raises(ParameterError) as caught:
        load_page_set("thesis1983_linear")
    assert caught.value.field == "parameter_set"
    assert "thesis1983_rig" in str(caught.value)


def test_reached_impedance_is_the_impedance_test_of_phact(hold, thesis_set):
    settings, outcome = hold
    actuator = actuator_for(thesis_set, settings)
    controller = ImpedanceController(Step(0.0), stiffness=settings.stiffness,
                                     damping=settings.damping, force_gain=settings.force_gain)
    direct = measure_impedance(actuator, controller, payload_mass=thesis_set.payload.mass,
                               disturbance_force=disturbance_for(actuator, settings.stiffness))
    got = outcome.measurement
    assert got.verdict == direct.verdict == "settled"
    assert got.static_stiffness == pytest.approx(direct.static_stiffness, rel=1e-12)
    assert got.dynamic_stiffness == pytest.approx(direct.dynamic_stiffness, rel=1e-12)
    assert got.damping == pytest.approx(direct.damping, rel=1e-12)
    assert outcome.stable


def test_reached_static_stiffness_is_eq_5_12s(hold, thesis_set):
    # At s = 0 eq. 5.12 gives F/x = K_x G_o K_aK_F/(C_1 + G_o K_aK_F): 0.9986 K_x at 1 mA/lbf.
    # The non-linear ram reads it within 2 %: friction's band is a third of the deflection
    # at most and averages out over the settled window (measured: 0.8 % below).
    settings, outcome = hold
    lp = linearize(actuator_for(thesis_set, settings), thesis_set.payload)
    linear = static_stiffness(lp, settings.stiffness, settings.damping, settings.force_gain)
    assert linear == pytest.approx(300.0 * LBF_FT, rel=0.01)
    assert outcome.measurement.static_stiffness == pytest.approx(linear, rel=0.02)


def test_stiffness_slider_scales_the_reached_stiffness(hold, thesis_set):
    # Eq. 5.13: at a high force gain the port's static stiffness is K_x; doubling K_x
    # doubles it (within 2 %, as above).
    settings, outcome = hold
    stiffer = evaluate(thesis_set, dataclasses.replace(settings, stiffness=2 * settings.stiffness))
    ratio = stiffer.measurement.static_stiffness / outcome.measurement.static_stiffness
    assert ratio == pytest.approx(2.0, rel=0.02)


def test_response_is_figure_5_6s_release(hold, thesis_set):
    settings, outcome = hold
    actuator = actuator_for(thesis_set, settings)
    payload = RigidPayload(mass=thesis_set.payload.mass, damping=thesis_set.payload.damping)
    direct = release_simulation(actuator, payload, settings.stiffness, settings.damping,
                                settings.force_gain).run(SCENARIOS["hold a mass"].duration)
    assert outcome.position[0] == pytest.approx(convert(1.0, "in", "m"), rel=1e-12)
    np.testing.assert_array_equal(outcome.position, direct["position"])
    np.testing.assert_array_equal(outcome.sensor_force, direct["sensor_force"])
    assert np.all(outcome.setpoint == 0.0)
    # 300 lbf/ft with 5 lbf s/ft damps the 0.32 slug payload (zeta ~ 0.3): it settles
    # within 5 % of the 1 in release in the 1.5 s shown.
    assert abs(outcome.position[-1]) < 0.05 * outcome.position[0]
    assert outcome.run_error is None and not outcome.end_stop


def test_small_signal_limit_is_the_linear_models_with_the_spool_lag(thesis_set):
    # On thesis1983 the compiled system's port at rest is the linear model of eqs. 4.3-4.5
    # with the spool's lag: the page's limit at the bungee's K_x = 2050 lbf/ft, K_v = 10
    # lbf s/ft is critical_force_gain(spool_dynamics=True) within the 0.1 % the page's
    # bisection resolves (measured 0.06 %).
    settings = scenario_settings("track against a bungee", thesis_set.actuator.supply_pressure)
    outcome = evaluate(thesis_set, settings)
    lp = linearize(actuator_for(thesis_set, settings), thesis_set.payload)
    limit = critical_force_gain(lp, settings.stiffness, settings.damping,
                                spool_dynamics=True).gain
    model = outcome.small_signal
    assert model.critical_force_gain == pytest.approx(limit, rel=0.002)
    # The spool's lag lowers the limit below the no-lag one (0.0302 mA/lbf): the example's
    # 0.0147 mA/lbf is still below both.
    no_lag = critical_force_gain(lp, settings.stiffness, settings.damping).gain
    assert limit < no_lag and settings.force_gain < limit
    assert model.stable
    # The verdict from the loop's poles changes sides at the limit (1 % either way).
    below = evaluate(thesis_set, dataclasses.replace(settings, force_gain=0.99 * limit))
    above = evaluate(thesis_set, dataclasses.replace(settings, force_gain=1.01 * limit))
    assert below.small_signal.stable and not above.small_signal.stable
    # The map's cells are the same model: each growth is the largest pole real part of the
    # linear port (actuator_port with the spool's lag) under F_d = -K_x x - K_v v.
    for i, j in ((0, 0), (20, 30), (40, 40), (25, 12)):
        port = actuator_port(lp, model.map_force_gain[i], spool_dynamics=True)
        poles = port.loop_poles(model.map_stiffness[j], settings.damping)
        assert model.map_growth[i, j] == pytest.approx(np.max(poles.real), rel=1e-5, abs=1e-6)


def test_at_1430_lbf_ft_and_1_ma_lbf_the_map_the_verdict_and_the_test_agree(thesis_set):
    """The issue's case: the map shaded it unstable, the table said "stable" (a no-lag model)
    and the step-force test found a limit cycle. With the spool's lag the small-signal model
    is unstable there (a pair growing at 2.2 1/s), as its map cell and the test say."""
    settings = dataclasses.replace(
        scenario_settings("hold a mass", thesis_set.actuator.supply_pressure),
        stiffness=1430.0 * LBF_FT, force_gain=convert(1.0, "mA/lbf", "A/N"))
    outcome = evaluate(thesis_set, settings)
    model = outcome.small_signal
    assert not model.stable and model.growth > 0.0
    lp = linearize(actuator_for(thesis_set, settings), thesis_set.payload)
    loop = impedance_closed_loop(lp, settings.stiffness, settings.damping, settings.force_gain,
                                 spool_dynamics=True)
    assert model.growth == pytest.approx(np.max(loop.poles().real), rel=1e-4)
    i = int(np.argmin(np.abs(np.log(model.map_force_gain / settings.force_gain))))
    j = int(np.argmin(np.abs(np.log(model.map_stiffness / settings.stiffness))))
    assert model.map_growth[i, j] > 0.0  # the cell the point sits in is shaded
    assert outcome.measurement.verdict not in STABLE_VERDICTS
    # The run shown (the hold) is read by the same rules, and oscillates as the test does.
    assert outcome.run.verdict not in STABLE_VERDICTS


def test_the_verdict_shown_is_that_of_the_run_shown(thesis_set):
    # Catching a mass at its own setting (518 lbf/ft, K_v = 0, 0.1 mA/lbf): the caught mass
    # is brought to rest, while the step-force test with the set's 0.32 slug payload (another
    # run) ends in a limit cycle. The page's first verdict is the catch's.
    settings = scenario_settings("catch a mass", thesis_set.actuator.supply_pressure)
    outcome = evaluate(thesis_set, settings)
    assert outcome.run.verdict == "settled"
    assert outcome.measurement.verdict == "limit cycle"
    verdict, late = read_verdict(outcome.time, outcome.position - outcome.setpoint, False)
    assert (outcome.run.verdict, outcome.run.late_amplitude) == (verdict, late)
    # The step-force scenario's run is the test's own: one verdict for both.
    step = evaluate(thesis_set, scenario_settings("step force",
                                                  thesis_set.actuator.supply_pressure))
    assert step.run.verdict == step.measurement.verdict == "settled"


def test_a_tracking_runs_verdict_is_read_about_its_periodic_response(thesis_set):
    # Against the bungee the set-point sweeps +-2 in at 0.05 Hz: that motion is no limit
    # cycle. Taken out (a constant and five harmonics of 0.05 Hz), what is left late is
    # within 5 % of the travel at the example's setting; at 0.2 mA/lbf, far above the
    # small-signal limit (0.025), the loop oscillates over the whole travel.
    settings = scenario_settings("track against a bungee", thesis_set.actuator.supply_pressure)
    outcome = evaluate(thesis_set, settings)
    assert outcome.run.tracking
    assert outcome.run.scale == pytest.approx(0.5 * np.ptp(outcome.position), rel=1e-12)
    assert outcome.run.verdict in STABLE_VERDICTS
    assert outcome.run.late_amplitude < 0.05 * outcome.run.scale
    wild = evaluate(thesis_set, dataclasses.replace(settings,
                                                    force_gain=convert(0.2, "mA/lbf", "A/N")))
    assert wild.run.verdict not in STABLE_VERDICTS
    assert not wild.small_signal.stable


def test_the_rig_sets_limit_comes_from_the_compiled_port():
    # thesis1983_rig's two-stage valve and lines are outside eqs. 4.3-4.5: the page's model
    # is the compiled system's port. At K_x = 10 lbf/ft and no K_v the loop is nearly pure
    # force feedback, whose limit at rest phact reproduce finds at 0.109 mA/lbf, 85 Hz
    # (rig_force_loop, Section 4.4.2): the map's limit there agrees within that search's 1 %.
    rig = load_page_set("thesis1983_rig")
    settings = dataclasses.replace(
        scenario_settings("step force", rig.actuator.supply_pressure),
        stiffness=10.0 * LBF_FT, damping=0.0)
    outcome = evaluate(rig, settings)
    model = outcome.small_signal
    assert model is not None and outcome.linear_note is None
    actuator = actuator_for(rig, settings)
    force_loop = stability_limit(
        lambda gain: rest_simulation(actuator, ImpedanceController(Step(0.0), 0.0, gain),
                                     rig.payload.mass), *FORCE_GAIN_SEARCH, rtol=0.01)
    assert force_loop.found
    assert model.critical_force_gain == pytest.approx(force_loop.gain, rel=0.015)
    # A limit curve across the map: finite at every stiffness up to 10,000 lbf/ft.
    assert np.all(np.any(model.map_growth > 0.0, axis=0))
    assert np.all(np.isfinite(model.map_growth))


def test_no_force_gain_on_the_map_destabilizes_the_hold(hold, thesis_set):
    # 300 lbf/ft with 5 lbf s/ft on the 0.32 slug payload: with the spool's lag too, the
    # dominant poles go to the zeros of eq. 5.13 as K_aK_F grows; the linear model finds no
    # critical gain at all, and the page none up to the map's 10 mA/lbf.
    settings, outcome = hold
    lp = linearize(actuator_for(thesis_set, settings), thesis_set.payload)
    assert math.isinf(critical_force_gain(lp, settings.stiffness, settings.damping,
                                          spool_dynamics=True).gain)
    assert math.isinf(outcome.small_signal.critical_force_gain)
    assert outcome.small_signal.stable
    assert np.all(outcome.small_signal.map_growth[:, 0] < 0.0)  # 10 lbf/ft: every gain


def test_air_column_stiffness_follows_the_supply_slider(hold, thesis_set):
    # Eq. 5.3: 1.4 x 14400 lbf/ft^2 x (7.5e-3 ft^2)^2 x 2/3.5e-3 ft^3 = 648 lbf/ft centred;
    # it is proportional to P_av, which the supply slider scales with P_s.
    settings, outcome = hold
    assert outcome.natural_stiffness == pytest.approx(648.0 * LBF_FT, rel=0.005)
    half = evaluate(thesis_set, dataclasses.replace(
        settings, supply_pressure=0.5 * settings.supply_pressure))
    assert half.natural_stiffness == pytest.approx(0.5 * outcome.natural_stiffness, rel=1e-12)


def test_damper_opening_slider_is_eq_5_6(hold, thesis_set):
    # c = rho A_h^3/(2 (C_do a_d A_d*)^2): halving the opening quadruples it; no damper, none.
    settings, outcome = hold
    assert outcome.damper_coefficient == 0.0
    fitted = dataclasses.replace(settings, scenario="step force", damper_installed=True)
    full = evaluate(thesis_set, fitted)
    half = evaluate(thesis_set, dataclasses.replace(fitted, damper_opening=0.5))
    assert full.damper_coefficient > 0.0
    assert half.damper_coefficient == pytest.approx(4.0 * full.damper_coefficient, rel=1e-12)
    assert full.linear_note is not None and "damper" in full.linear_note
    assert full.small_signal is not None  # said, not refused


def test_hold_releases_nearer_where_the_chambers_cannot_hold_one_inch(thesis_set):
    # Holding K_x x needs P_L - P_R = K_x x/A_p split about 0.8 P_s; at 1030 lbf/ft, 1 in
    # asks 86 lbf, more than the 2 A_p x 0.2 P_s = 54 lbf the chambers carry.
    actuator = thesis_set.actuator
    stiffness = 1030.0 * LBF_FT
    mean = null_pressure(actuator.supply_pressure)
    reach = 2.0 * actuator.piston_area * (actuator.supply_pressure - mean)
    assert release_displacement(actuator, stiffness) == pytest.approx(
        HOLD_FORCE_FRACTION * reach / stiffness, rel=1e-12)
    assert release_displacement(actuator, 300.0 * LBF_FT) == convert(1.0, "in", "m")
    settings = dataclasses.replace(
        scenario_settings("hold a mass", actuator.supply_pressure), stiffness=stiffness)
    outcome = evaluate(thesis_set, settings)
    assert outcome.run_error is None
    assert outcome.position[0] == pytest.approx(release_displacement(actuator, stiffness))


def test_catch_is_figure_5_8s_run(thesis_set):
    settings = scenario_settings("catch a mass", thesis_set.actuator.supply_pressure)
    outcome = evaluate(thesis_set, settings)
    controller = ImpedanceController(Step(0.0), stiffness=settings.stiffness,
                                     damping=settings.damping, force_gain=settings.force_gain)
    direct = catch_simulation(actuator_for(thesis_set, settings), controller).run(
        SCENARIOS["catch a mass"].duration, recording=Recording(interval=1e-4))
    np.testing.assert_array_equal(outcome.sensor_force, direct["sensor_force"])
    # The mass's 0.53 slug x 1 ft/s of momentum must be taken by the load cell's push:
    # the impact shows as a force pushing the ram toward -x (F_td < 0 in this sign).
    assert np.max(np.abs(outcome.sensor_force)) > convert(1.0, "lbf", "N")


def test_step_force_scenario_is_the_tests_own_run(thesis_set):
    settings = scenario_settings("step force", thesis_set.actuator.supply_pressure)
    outcome = evaluate(thesis_set, settings)
    force = outcome.measurement.disturbance_force
    late = outcome.time >= 0.7 * outcome.time[-1]
    # Settled, the deflection is F / (static stiffness), the number the page shows.
    assert np.mean(outcome.position[late]) == pytest.approx(
        force / outcome.measurement.static_stiffness, rel=1e-9)


def test_bad_settings_name_the_field(thesis_set):
    good = scenario_settings("hold a mass", thesis_set.actuator.supply_pressure)
    with pytest.raises(ParameterError) as caught:
        evaluate(thesis_set, dataclasses.replace(good, scenario="juggle"))
    assert caught.value.field == "scenario" and "catch a mass" in str(caught.value)
    # P_av = 0.8 P_s must stay above atmospheric: 14.7/0.8 = 18.4 psia at the least.
    with pytest.raises(ParameterError) as caught:
        evaluate(thesis_set, dataclasses.replace(good, supply_pressure=convert(15, "psi", "Pa")))
    assert caught.value.field == "supply_pressure"
    with pytest.raises(ParameterError) as caught:
        evaluate(thesis_set, dataclasses.replace(good, damping=-1.0))
    assert caught.value.field == "dampings"


def test_an_uploaded_set_is_validated_by_phacts_loader():
    thesis = load_parameter_set("thesis1983")
    text = parameter_set_toml(thesis)
    uploaded = read_uploaded_set(text.encode(), "my_actuator.toml")
    assert uploaded.label == "my_actuator.toml"
    assert uploaded.actuator.piston_area == pytest.approx(thesis.piston_area, rel=1e-12)
    # The export writes 10 significant figures.
    assert uploaded.actuator.supply_pressure == pytest.approx(thesis.supply_pressure, rel=1e-9)
    assert "no [payload]" in uploaded.payload_source  # the thesis's payload is used
    settings = scenario_settings("hold a mass", thesis.supply_pressure)
    assert evaluate(uploaded, settings).measurement.static_stiffness == pytest.approx(
        evaluate(load_page_set("thesis1983"), settings).measurement.static_stiffness, rel=1e-9)


@pytest.mark.parametrize(("content", "field"), [
    (b"not = [toml", None),
    (parameter_set_toml(load_parameter_set("thesis1983")).replace(
        'discharge_coefficient = {value = "0.65"', 'discharge_coefficient = {value = "1.5"')
     .encode(), "discharge_coefficient"),
    (b"x" * 1_000_001, "file"),
])
def test_a_bad_upload_is_refused_naming_the_field(content, field):
    with pytest.raises(ParameterError) as caught:
        read_uploaded_set(content, "../../etc/mine.toml")
    message = str(caught.value)
    if field is not None:
        assert caught.value.field == field
    assert "phact-upload-" not in message  # the private copy's path is never shown
    assert "mine.toml" in message or field == "discharge_coefficient"



# ----- uploads under the same limits, off the server's thread (issue 19) ---------------------

_THESIS_TOML = parameter_set_toml(load_parameter_set("thesis1983"))
_HANGING = re.sub(r'(supply_pressure\s*=\s*\{\s*value\s*=\s*")[^"]*"',
                  r'\g<1>125 psi*(m/m)**(9**9**9)"', _THESIS_TOML, count=1)
assert "9**9**9" in _HANGING


@pytest.mark.parametrize(("content", "said"), [
    # The 5 KB file: pint would compute 9**387420489 for minutes, on the server.
    (_HANGING.encode(), "9**9**9"),
    (b"a = " + b"[" * 100_000 + b"]" * 100_000, "nest deeper than"),
    (b"a = \"\xff\xfe\"", "not UTF-8"),
])
def test_a_hostile_upload_is_refused_as_the_command_line_refuses_it(content, said):
    with pytest.raises(ParameterError) as caught:
        read_uploaded_set(content, "mine.toml")
    assert said in str(caught.value)
    assert "phact-upload-" not in str(caught.value)  # the private copy's path is never shown


def test_an_upload_is_parsed_off_the_event_loop_which_goes_on_meanwhile():
    """The server answers every session from one event loop: an upload parsed on it would
    hold up every other session's sliders for as long as it takes."""
    import asyncio
    import threading

    from phact.app.sets import read_upload

    big = (_THESIS_TOML + "".join(f"# {i}\n" for i in range(20_000))).encode()
    threads: list[str] = []

    def watch(*args):
        threads.append(threading.current_thread().name)
        return read_uploaded_set(*args)

    async def session() -> tuple[int, object]:
        ticks = 0
        task = asyncio.ensure_future(read_upload(big, "mine.toml"))
        while not task.done():
            ticks += 1  # another session's work, done while the upload is read
            await asyncio.sleep(0)
        return ticks, task.result()

    import phact.app.sets as sets

    original = sets.read_uploaded_set
    sets.read_uploaded_set = watch
    try:
        ticks, uploaded = asyncio.run(session())
    finally:
        sets.read_uploaded_set = original
    assert uploaded.label == "mine.toml"
    assert threads and threads[0].startswith("phact-upload")  # not the loop's own thread
    assert ticks > 1
