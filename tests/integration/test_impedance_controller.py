"""The impedance controller (eq. 5.11/B.4) and the loads it meets: the law, the loads, the files."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from phact.control import ImpedanceController, PositionVelocityForceFeedback
from phact.engine import RK4, Recording
from phact.errors import ParameterError, ScenarioError
from phact.loads import FreeMass, RigidPayload, TetheredPayload
from phact.parameters import ActuatorParameters, reference_variables
from phact.scenario import parse_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.units import convert

TEN_POUNDS = convert(10.0, "lb", "kg")
LOAD_CELL = convert(500.0 / 0.005, "lbf/in", "N/m")  # Section 2.4
STIFFNESS = convert(300.0, "lbf/ft", "N/m")
FORCE_GAIN = convert(1.0, "mA/lbf", "A/N")


def _controller(**changes: float) -> ImpedanceController:
    values = {"stiffness": STIFFNESS, "force_gain": FORCE_GAIN, "damping": 40.0} | changes
    return ImpedanceController(Step(0.01, start=0.02), **values)


# --- the law -----------------------------------------------------------------------------------


def test_recorded_current_is_the_law(thesis: ActuatorParameters) -> None:
    """I = -K_aK_F [K_x (x - x_set) + K_v (v - v_set) + F_td] on every recorded sample."""
    controller = _controller(velocity_setpoint=0.002)
    load = RigidPayload(mass=TEN_POUNDS, external_force=30.0)
    result = Simulation(thesis, load, controller, InitialState.at_null(thesis)).run(0.3)
    law = -controller.force_gain * (
        controller.stiffness * (result["position"] - result["command"])
        + controller.damping * (result["velocity"] - controller.velocity_setpoint)
        + result["sensor_force"]
    )
    np.testing.assert_allclose(result["current"], law, rtol=1e-12, atol=1e-15)


def test_linearly_it_is_b1_with_product_gains(thesis: ActuatorParameters) -> None:
    """With v_set = 0 the law is eq. B.1 with (K_aK_F K_x, K_aK_F K_v, K_aK_F): same run."""
    impedance = _controller()
    feedback = PositionVelocityForceFeedback(impedance.signal, *impedance.loop_gains)
    load = RigidPayload(mass=TEN_POUNDS, external_force=30.0)
    initial = InitialState.at_null(thesis)
    ours = Simulation(thesis, load, impedance, initial).run(0.2)
    theirs = Simulation(thesis, load, feedback, initial).run(0.2)
    np.testing.assert_allclose(ours["position"], theirs["position"], rtol=1e-9, atol=1e-12)


def test_static_stiffness_is_the_commanded_one_without_friction(
    frictionless: ActuatorParameters,
) -> None:
    """A 20 lbf push on a 10 lb payload settles at F/K_x: the force loop makes the spring.

    Without friction the only departure is the leakage the force loop must make up through a
    steady position error; at K_aK_F = 1 mA/lbf the linear model's static stiffness
    (G_o K_F K_x / (C_1 + G_o K_F), from eq. 5.12 at s = 0) is within 1 % of K_x.
    """
    push = convert(20.0, "lbf", "N")
    controller = ImpedanceController(Step(0.0), stiffness=STIFFNESS, force_gain=FORCE_GAIN,
                                     damping=convert(5.0, "lbf*s/ft", "N*s/m"))
    load = RigidPayload(mass=TEN_POUNDS, external_force=push)
    result = Simulation(frictionless, load, controller, InitialState.at_null(frictionless)).run(
        3.0, RK4(), Recording(interval=0.01)
    )
    assert push / result["position"][-1] == pytest.approx(STIFFNESS, rel=0.02)
    # The sensor reads the whole push once the payload is still (F_td = -F_ext).
    assert result["sensor_force"][-1] == pytest.approx(-push, rel=1e-3)


def test_loop_gains_and_dimensionless_form(thesis: ActuatorParameters) -> None:
    ref = reference_variables(thesis)
    controller = ImpedanceController.from_dimensionless(
        Step(0.0), kx=2.0, kf=3.0, kv=0.5, reference=ref
    )
    # B.5: k_x s_x and k_v s_v are forces over A_p P*, so k_x = K_x/K*, k_v = K_v/b*.
    assert controller.stiffness == pytest.approx(2.0 * ref.stiffness)
    assert controller.damping == pytest.approx(0.5 * ref.damping)
    assert controller.force_gain * ref.force / ref.current == pytest.approx(3.0)
    kx, kv, kf = controller.loop_gains
    assert (kx, kv, kf) == pytest.approx(
        (controller.force_gain * controller.stiffness,
         controller.force_gain * controller.damping, controller.force_gain)
    )


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"stiffness": -1.0}, "control.stiffness"),
        ({"damping": -1.0}, "control.damping"),
        ({"force_gain": 0.0}, "control.force_gain"),
        ({"force_gain": math.nan}, "control.force_gain"),
        ({"velocity_setpoint": math.inf}, "control.velocity_setpoint"),
    ],
)
def test_bad_gains_name_their_field(changes: dict[str, float], field: str) -> None:
    with pytest.raises(ParameterError) as caught:
        _controller(**changes)
    assert caught.value.field == field


# --- loads -------------------------------------------------------------------------------------


def test_tethered_payload_settles_where_spring_and_push_balance(
    frictionless: ActuatorParameters,
) -> None:
    """Open loop, ports at null: the air spring and the bungee in parallel hold the push.

    With leakage the air's share decays (Section 5.2.1), so the payload ends where the tether
    alone balances it, x = x_e + F/K_e, within the slow leakage drift left after 20 s.
    """
    from phact.control import OpenLoop

    tether = convert(100.0, "lbf/ft", "N/m")
    push = convert(10.0, "lbf", "N")
    load = TetheredPayload(mass=TEN_POUNDS, stiffness=tether, rest_position=0.01,
                           damping=200.0, external_force=push)
    result = Simulation(frictionless, load, OpenLoop(Step(0.0)),
                        InitialState.at_null(frictionless, position=0.01)).run(
        20.0, RK4(), Recording(interval=0.05)
    )
    assert result["position"][-1] == pytest.approx(0.01 + push / tether, rel=0.02)


def test_free_mass_shortens_the_default_step(thesis: ActuatorParameters) -> None:
    """The load cell's contact (1.75e7 N/m) is the fastest mode: 5 steps per 1/rate."""
    load = FreeMass(mass=convert(0.53, "slug", "kg"), position=0.002, velocity=-0.3,
                    contact_stiffness=LOAD_CELL)
    sim = Simulation(thesis, load, _controller(), InitialState.at_null(thesis))
    rate = math.sqrt(LOAD_CELL * (1.0 / thesis.actuator_mass + 1.0 / load.mass))
    assert sim.default_step() == pytest.approx(1.0 / (5.0 * rate), rel=1e-12)
    assert sim.output_units()[-2:] == ("m", "m/s")


def test_free_mass_coasts_until_contact(thesis: ActuatorParameters) -> None:
    """Before it reaches the sensor the mass keeps its velocity and the sensor reads zero."""
    gap, speed = 0.01, -0.5
    load = FreeMass(mass=5.0, position=gap, velocity=speed, contact_stiffness=LOAD_CELL)
    from phact.control import OpenLoop

    result = Simulation(thesis, load, OpenLoop(Step(0.0)), InitialState.at_null(thesis)).run(
        0.015, RK4(), Recording(interval=1e-3)
    )
    np.testing.assert_allclose(result["mass_velocity"], speed, rtol=1e-12)
    np.testing.assert_allclose(result["mass_position"], gap + speed * result.time, atol=1e-12)
    assert np.all(result["sensor_force"] == 0.0)


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: TetheredPayload(mass=1.0, stiffness=-5.0), "load.stiffness"),
        (lambda: TetheredPayload(mass=1.0, rest_position=math.nan), "load.rest_position"),
        (lambda: FreeMass(mass=0.0, position=0.0, velocity=0.0, contact_stiffness=1e6),
         "load.mass"),
        (lambda: FreeMass(mass=1.0, position=0.0, velocity=0.0, contact_stiffness=0.0),
         "load.contact_stiffness"),
        (lambda: FreeMass(mass=1.0, position=0.0, velocity=0.0, contact_stiffness=1e6,
                          side=0), "load.side"),
    ],
)
def test_bad_loads_name_their_field(build: Any, field: str) -> None:
    with pytest.raises(ParameterError) as caught:
        build()
    assert caught.value.field == field


# --- scenario files ----------------------------------------------------------------------------


def _document(load: dict[str, Any], control: dict[str, Any]) -> dict[str, Any]:
    return {"duration": "0.1 s", "actuator": {"parameters": "thesis1983"}, "load": load,
            "control": control}


IMPEDANCE = {"kind": "impedance", "command": "0 in", "stiffness": "300 lbf/ft",
             "damping": "5 lbf*s/ft", "force_gain": "1 mA/lbf"}


def test_impedance_scenario_converts_to_si() -> None:
    load = {"kind": "tethered", "mass": "10 lb", "stiffness": "100 lbf/ft",
            "rest_position": "1 in"}
    sim = parse_scenario(_document(load, IMPEDANCE)).simulation
    assert sim.controller == ImpedanceController(
        Step(0.0, start=0.0), stiffness=STIFFNESS, damping=convert(5.0, "lbf*s/ft", "N*s/m"),
        force_gain=FORCE_GAIN,
    )
    assert sim.load.stiffness == pytest.approx(convert(100.0, "lbf/ft", "N/m"))
    assert sim.load.rest_position == pytest.approx(0.0254)


def test_impedance_scenario_dimensionless_gains(thesis: ActuatorParameters) -> None:
    ref = reference_variables(thesis)
    control = {"kind": "impedance", "command": "0 in", "kx": 2.0, "kf": 3.0}
    controller = parse_scenario(_document({"kind": "mass", "mass": "10 lb"}, control)).simulation
    assert controller.controller == ImpedanceController.from_dimensionless(
        Step(0.0, start=0.0), kx=2.0, kf=3.0, reference=ref
    )


def test_free_mass_scenario() -> None:
    load = {"kind": "free_mass", "mass": "0.53 slug", "mass_position": "0.1 in",
            "mass_velocity": "-1 ft/s", "contact_stiffness": "1e5 lbf/in"}
    sim = parse_scenario(_document(load, IMPEDANCE)).simulation
    assert isinstance(sim.load, FreeMass)
    assert (sim.load.mass, sim.load.position, sim.load.velocity) == pytest.approx(
        (convert(0.53, "slug", "kg"), 0.00254, -0.3048)
    )
    assert sim.load.contact_stiffness == pytest.approx(LOAD_CELL)
    assert sim.load.side == 1


@pytest.mark.parametrize(
    ("load", "control", "key"),
    [
        ({"kind": "mass", "mass": "10 lb"}, {**IMPEDANCE, "stiffness": "300 lbf"},
         "control.stiffness"),
        ({"kind": "mass", "mass": "10 lb"}, {**IMPEDANCE, "stiffness": "-3 lbf/ft"},
         "control.stiffness"),
        ({"kind": "mass", "mass": "10 lb"},
         {k: v for k, v in IMPEDANCE.items() if k != "force_gain"}, "control.force_gain"),
        ({"kind": "mass", "mass": "10 lb"}, {**IMPEDANCE, "kx": 2.0}, "control.kx"),
        ({"kind": "mass", "mass": "10 lb"}, {**IMPEDANCE, "kf": -1.0, "force_gain": None},
         "control.kf"),
        ({"kind": "free_mass", "mass": "1 kg", "contact_stiffness": "1e6 N/m", "side": 2},
         IMPEDANCE, "load.side"),
        ({"kind": "free_mass", "mass": "1 kg"}, IMPEDANCE, "load.contact_stiffness"),
        ({"kind": "tethered", "mass": "1 kg", "stiffness": "-1 N/m"}, IMPEDANCE,
         "load.stiffness"),
    ],
)
def test_impedance_scenario_mistakes_name_their_key(
    load: dict[str, Any], control: dict[str, Any], key: str
) -> None:
    control = {k: v for k, v in control.items() if v is not None}
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(_document(load, control))
    assert caught.value.field == key


def test_unstable_impedance_is_predicted_in_its_own_words(thesis: ActuatorParameters) -> None:
    """2050 lbf/ft without velocity feedback lies beyond the marginal stiffness (M_L/M_T)
    A_p^2/C_air of the linearized rig at K_aK_F = 1 mA/lbf; 300 lbf/ft lies below it."""
    from phact.analysis.linear.simulation_stability import predicted_instability

    load = RigidPayload(mass=TEN_POUNDS)
    initial = InitialState.at_null(thesis)
    stiff = _controller(stiffness=convert(2050.0, "lbf/ft", "N/m"), damping=0.0)
    warning = predicted_instability(Simulation(thesis, load, stiff, initial))
    assert warning is not None and "force gain must stay below" in warning
    assert predicted_instability(Simulation(thesis, load, _controller(), initial)) is None
