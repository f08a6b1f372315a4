"""Position, velocity and force feedback (eq. B.1): the law as recorded, and its physics."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import find_peaks

from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import critical_gain
from phact.control import PositionFeedback, PositionVelocityForceFeedback
from phact.elements.chamber import leakage_flow
from phact.elements.orifice import orifice_volume_flow
from phact.engine import RK4, Recording
from phact.errors import ParameterError, ScenarioError
from phact.loads import Immobilized, RigidPayload
from phact.model.linear import closed_loop, loop_transfer_function
from phact.parameters import (
    ActuatorParameters,
    dimensionless_force_gain,
    dimensionless_position_gain,
    dimensionless_velocity_gain,
    load_payload,
    reference_variables,
)
from phact.parameters.linear import LinearParameters, load_linear_parameters
from phact.result import SimulationResult
from phact.scenario import parse_scenario
from phact.signals import Step
from phact.simulation import InitialState, Simulation

FOOT = 0.3048  # m
LBF = 4.4482216152605  # N


@pytest.fixture(scope="module")
def no_damper(thesis: ActuatorParameters) -> ActuatorParameters:
    """The thesis rig of Figs. 4-8/4-9: hydraulic damper removed, and (for the linear model's
    assumption 2, Section 4.2) no Coulomb friction."""
    return thesis.with_overrides(damper_installed=False).without_friction()


def _law(controller: PositionVelocityForceFeedback, result: SimulationResult) -> np.ndarray:
    """Eq. B.1 evaluated on the recorded command, x, v and F_td, A."""
    return (
        controller.position_gain * (result["command"] - result["position"])
        - controller.velocity_gain * result["velocity"]
        - controller.force_gain * result["sensor_force"]
    )


# --- the law -----------------------------------------------------------------------------------


def test_position_gain_alone_is_position_feedback(thesis, payload) -> None:
    """K_v = K_F = 0 gives PositionFeedback's trajectory: same kernel, same arithmetic.

    The thesis rig with friction and the damper, so stick-slip events are part of it."""
    ref = reference_variables(thesis)
    command = Step(0.1 * ref.position, 0.01)
    initial = InitialState.at_null(thesis)
    solver, recording = RK4(), Recording(interval=1e-3)
    old = Simulation(
        thesis, payload, PositionFeedback.from_dimensionless(command, 1.7, ref.position,
                                                             ref.current), initial,
    ).run(0.5, solver, recording)
    controller = PositionVelocityForceFeedback.from_dimensionless(command, 1.7, reference=ref)
    new = Simulation(thesis, payload, controller, initial).run(0.5, solver, recording)
    assert controller.velocity_gain == controller.force_gain == 0.0
    assert new.time.shape == old.time.shape
    for name in ("position", "velocity", "pressure_left", "pressure_right", "spool_position",
                 "current", "sensor_force", "friction_force"):
        scale = max(float(np.max(np.abs(old[name]))), 1e-300)
        assert np.max(np.abs(new[name] - old[name])) <= 1e-12 * scale, name
    assert np.ptp(new["position"]) > 0.05 * ref.position  # it did move


def test_recorded_current_is_the_law_on_the_recorded_measurements(thesis, payload) -> None:
    """Every sample's current is eq. B.1 on that sample's x, v and sensor force (eq. 4.8)."""
    ref = reference_variables(thesis)
    controller = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.1 * ref.position, 0.01), 1.7, kv=0.5, kf=0.5, reference=ref
    )
    result = Simulation(thesis, payload, controller, InitialState.at_null(thesis)).run(
        0.5, RK4(), Recording(interval=1e-3)
    )
    terms = np.abs(controller.position_gain * (result["command"] - result["position"]))
    terms += np.abs(controller.velocity_gain * result["velocity"])
    terms += np.abs(controller.force_gain * result["sensor_force"])
    error = np.abs(result["current"] - _law(controller, result))
    assert np.all(error <= 1e-9 * terms + 1e-300)
    # All three loops were active: each term reaches a sizeable share of I*.
    assert np.max(np.abs(controller.velocity_gain * result["velocity"])) > 0.01 * ref.current
    assert np.max(np.abs(controller.force_gain * result["sensor_force"])) > 0.01 * ref.current


def test_from_dimensionless_inverts_appendix_b(thesis) -> None:
    ref = reference_variables(thesis)
    controller = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.0), 1.7, 0.4, 0.3, reference=ref
    )
    assert dimensionless_position_gain(thesis, controller.position_gain) == pytest.approx(1.7)
    assert dimensionless_velocity_gain(thesis, controller.velocity_gain) == pytest.approx(0.4)
    assert dimensionless_force_gain(thesis, controller.force_gain) == pytest.approx(0.3)
    # The thesis: k_x = 1.7 is 37 mA/ft (Section 3.3.5.4), as for PositionFeedback.
    assert controller.position_gain * FOOT * 1e3 == pytest.approx(37.0, rel=0.02)
    np.testing.assert_array_equal(
        controller.parameters(),
        [controller.position_gain, controller.velocity_gain, controller.force_gain],
    )


# --- the physics: position and velocity feedback, damper removed (Figs. 4-8, 4-9) -------------


def _oscillation(
    actuator: ActuatorParameters, payload: RigidPayload, kx: float, kv: float
) -> tuple[float, float]:
    """(frequency Hz, amplitude ratio per cycle) of the ringing after a small position step.

    The step is 1 % of x* so that the loop stays near its linearization; cycles 2 to 5 are
    measured (the first holds the start-up transient of the step)."""
    ref = reference_variables(actuator)
    command = Step(0.01 * ref.position, 0.01)
    controller = PositionVelocityForceFeedback.from_dimensionless(command, kx, kv, reference=ref)
    result = Simulation(actuator, payload, controller, InitialState.at_null(actuator)).run(
        1.5, RK4(), Recording(interval=1e-3)
    )
    error = result["position"] - command.amplitude
    peaks, _ = find_peaks(error)
    first, last = peaks[2], peaks[5]
    frequency = 3.0 / (result.time[last] - result.time[first])
    ratio = (error[last] / error[first]) ** (1.0 / 3.0)
    return frequency, ratio


def _linear_prediction(
    actuator: ActuatorParameters, kx: float, kv: float
) -> tuple[float, float]:
    """(frequency Hz, amplitude ratio per cycle) of the dominant closed-loop poles of the
    model's own linearization at rest (Section 4.2; Fig. 4-7 with spool dynamics)."""
    lp = linearize(actuator, load_payload("thesis1983"))
    controller = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.0), kx, kv, reference=reference_variables(actuator)
    )
    poles = closed_loop(
        lp, controller.position_gain, controller.velocity_gain, controller.force_gain
    ).poles()
    dominant = max(poles, key=lambda pole: pole.real)
    return abs(dominant.imag) / (2.0 * math.pi), math.exp(
        2.0 * math.pi * dominant.real / abs(dominant.imag)
    )


def test_the_damperless_position_limit_lies_between_kx_1_7_and_2_5(no_damper) -> None:
    """Where the position loop of Figs. 4-8/4-9 goes unstable, in k_x = K_aK_x x*/I*.

    The thesis's Table 4-I model puts it at k_x = 0.75 (Routh on s^3 + (B_o/M_T) s^2 +
    (A_p^2/(C_air M_T)) s + G_o K_x/(C_air M_T): K_x < B_o A_p^2/(M_T G_o) = 16 mA/ft), and
    its rig rang up at 1.7 (Fig. 4-8d). The non-linear model does not: its own flow gain at
    null, G_o = C_z K_s A_p = 6.39e-5 m^5/(s A) (eqs. 3.26, 4.1-4.2 at 0.8 P_s), is 0.37 of
    the fitted 6.6e-5 ft^5/(s mA) = 1.74e-4 m^5/(s A), so its limit is k_x = 1.82 (with the
    spool lag). Hence the test below it at 1.7 rings down and the one above it at 2.5 rings up.
    """

    def limit(lp: LinearParameters, spool_dynamics: bool) -> float:
        loop = loop_transfer_function(lp, "position", spool_dynamics=spool_dynamics)
        return dimensionless_position_gain(no_damper, critical_gain(loop).gain)

    table = load_linear_parameters("thesis1983_linear", "no_damper")
    own = linearize(no_damper, load_payload("thesis1983"))
    assert limit(table, spool_dynamics=False) == pytest.approx(0.75, abs=0.01)
    assert own.flow_gain / table.flow_gain == pytest.approx(0.37, abs=0.01)
    # Seen: 0.752, 0.368 and 1.816.
    assert limit(own, spool_dynamics=True) == pytest.approx(1.82, abs=0.02)


def test_kx_1_7_without_damper_rings_down_and_velocity_feedback_damps_it_more(
    no_damper, payload
) -> None:
    """At k_x = 1.7 (below the model's limit of 1.82) the ringing decays 0.91 per cycle at
    5.6 Hz; velocity feedback k_v = 0.5 makes it 0.86 at 6.2 Hz. The simulation follows its
    linearization (Fig. 4-7, with the model's own coefficients) on both counts."""
    ratios = []
    for kv in (0.0, 0.5):
        frequency, ratio = _oscillation(no_damper, payload, 1.7, kv)
        linear_frequency, linear_ratio = _linear_prediction(no_damper, 1.7, kv)
        # Seen: 5.63 Hz / 0.912 (linear 5.62 / 0.913) and 6.24 Hz / 0.859 (6.23 / 0.857).
        # The tolerances cover what the 1 % step's amplitude and the chambers' drift away
        # from 0.8 P_s (where the model is linearized) do.
        assert frequency == pytest.approx(linear_frequency, rel=0.02), kv
        assert ratio == pytest.approx(linear_ratio, abs=0.01), kv
        ratios.append(ratio)
    assert ratios[1] < ratios[0] < 1.0


def test_velocity_feedback_slows_the_growth_of_an_unstable_position_loop(
    no_damper, payload
) -> None:
    """Above the limit (k_x = 2.5) the step response rings up; each step of velocity gain
    slows the growth, but with the spool lag k_v = 1 does not stop it: velocity feedback is
    "marginally successful" (Section 4.4.1)."""
    ratios = []
    for kv in (0.0, 0.5, 1.0):
        frequency, ratio = _oscillation(no_damper, payload, 2.5, kv)
        linear_frequency, linear_ratio = _linear_prediction(no_damper, 2.5, kv)
        # Seen: 1.52, 1.33, 1.24 per cycle at 5.76, 6.29, 6.80 Hz; linear 1.59, 1.35, 1.25 at
        # 5.77, 6.29, 6.80 Hz. The fastest-growing run reaches several % of x* within the cycles
        # measured, where the orifices' square roots already soften it (0.07 below linear).
        assert frequency == pytest.approx(linear_frequency, rel=0.02), kv
        assert ratio == pytest.approx(linear_ratio, abs=0.08), kv
        ratios.append(ratio)
    assert ratios[0] > ratios[1] > ratios[2] > 1.1


# --- the physics: force feedback on an immobilized ram -----------------------------------------


def _held_force(actuator: ActuatorParameters, controller: PositionVelocityForceFeedback,
                position: float) -> float:
    """The sensor force the loop holds an immobilized ram at, N, in steady state.

    At rest the valve must keep feeding the air that leaks past the piston, R_al (P_L - P_R)
    (eq. 3.20), into the left chamber and out of the right one. Equal flows through the two
    orifices (eq. 3.26, area w z) need P_s - P_L = P_R - P_atm, so the mean pressure is
    (P_s + P_atm)/2; the spool sits at z = leak / (flow per spool travel), which takes the
    current I = z/K_s (eq. 3.22). The law (B.1, v = 0) then holds F_td = (K_x (x_set - x) - I)
    / K_F: short of K_x (x_set - x)/K_F by I/K_F, the droop of a loop without integral action.
    """
    mean = 0.5 * (actuator.supply_pressure + actuator.atmospheric_pressure)

    def residual(force: float) -> float:
        left = mean + 0.5 * force / actuator.piston_area
        right = left - force / actuator.piston_area
        per_travel = orifice_volume_flow(
            actuator.discharge_coefficient, actuator.port_width, actuator.average_density,
            actuator.supply_pressure, left,
        )
        spool = leakage_flow(actuator.leakage_coefficient, left, right) / per_travel
        demanded = controller.position_gain * (0.0 - position) - controller.force_gain * force
        return spool / actuator.spool_gain - demanded

    target = controller.position_gain * (0.0 - position) / controller.force_gain
    return brentq(residual, 0.0, target, xtol=1e-12)


def _hold(actuator: ActuatorParameters, kf: float) -> tuple[float, float, float]:
    """(target K_x(x_set - x)/K_F, predicted held force, simulated force after 1 s), N.

    The ram is clamped at x = -x*/2 with the command at 0 and k_x = 1, so the position loop
    asks for +I*/2 and the force loop must balance it. The chambers start at the mean pressure
    of the steady state, (P_s + P_atm)/2: that mean settles on a slow mode (seconds), while the
    force settles within some 0.1 s (crossover K_F G_o/C_air = 28 rad/s at k_f = 2)."""
    ref = reference_variables(actuator)
    position = -0.5 * ref.position
    controller = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.0), 1.0, kf=kf, reference=ref
    )
    mean = 0.5 * (actuator.supply_pressure + actuator.atmospheric_pressure)
    result = Simulation(
        actuator, Immobilized(), controller, InitialState.at_pressure(mean, position=position)
    ).run(1.0, RK4(), Recording(interval=1e-2))
    target = controller.position_gain * (0.0 - position) / controller.force_gain
    return target, _held_force(actuator, controller, position), float(result["sensor_force"][-1])


@pytest.mark.parametrize(("kf", "droop"), [(2.0, 0.0574), (8.0, 0.0133)])
def test_force_feedback_holds_the_force_the_leakage_allows(thesis, kf, droop) -> None:
    """An immobilized ram under force feedback holds K_x(x_set - x)/K_F less a leakage droop
    that shrinks as the force gain grows (5.7 % at k_f = 2, 1.3 % at k_f = 8)."""
    target, predicted, held = _hold(thesis.without_friction(), kf)
    assert 1.0 - predicted / target == pytest.approx(droop, rel=0.02)
    # Seen: 0.19 % (k_f = 2) and 0.012 % (k_f = 8) short of the prediction after 1 s, the rest
    # of the mean pressure's slow settling; the droop itself is 5.7 % and 1.3 %.
    assert held == pytest.approx(predicted, rel=0.005)
    assert abs(held - target) > 0.5 * droop * target


def test_force_feedback_without_leakage_holds_the_target_itself(thesis) -> None:
    """With R_al = 0 nothing leaks, the spool can close, and the held force is the law's
    K_x(x_set - x)/K_F exactly (a pure integrator, the chamber, lies inside the loop)."""
    target, predicted, held = _hold(
        thesis.without_friction().with_overrides(leakage_coefficient=0.0), 2.0
    )
    assert predicted == pytest.approx(target, rel=1e-9)
    assert held == pytest.approx(target, rel=1e-3)


# --- bad gains ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("gains", "field"),
    [
        ({"position_gain": 0.0}, "control.position_gain"),
        ({"position_gain": -0.1}, "control.position_gain"),
        ({"position_gain": math.nan}, "control.position_gain"),
        ({"position_gain": math.inf}, "control.position_gain"),
        ({"velocity_gain": -1e-3}, "control.velocity_gain"),
        ({"velocity_gain": math.nan}, "control.velocity_gain"),
        ({"force_gain": -1e-5}, "control.force_gain"),
        ({"force_gain": math.inf}, "control.force_gain"),
    ],
)
def test_bad_gain_is_named(gains: dict[str, float], field: str) -> None:
    values = {"position_gain": 0.1, **gains}
    with pytest.raises(ParameterError) as info:
        PositionVelocityForceFeedback(Step(0.0), **values)
    assert info.value.field == field
    assert "positive feedback" in str(info.value)


@pytest.mark.parametrize(
    ("gains", "field", "said"),
    [
        ({"kx": 0.0}, "control.kx", "positive"),
        ({"kx": -1.7}, "control.kx", "positive feedback"),
        ({"kv": -0.5}, "control.kv", "positive feedback of velocity"),
        ({"kf": -0.1}, "control.kf", "positive feedback of the sensor force"),
        ({"kf": math.nan}, "control.kf", "finite"),
    ],
)
def test_bad_dimensionless_gain_is_named(thesis, gains: dict[str, float], field: str,
                                         said: str) -> None:
    values = {"kx": 1.7, **gains}
    with pytest.raises(ParameterError) as info:
        PositionVelocityForceFeedback.from_dimensionless(
            Step(0.0), **values, reference=reference_variables(thesis)
        )
    assert info.value.field == field
    assert said in str(info.value)


# --- scenario files ----------------------------------------------------------------------------


def _scenario(**control: Any) -> dict[str, Any]:
    """A position step of the thesis payload under [control] kind = "feedback"."""
    return {
        "duration": "0.3 s",
        "actuator": {"parameters": "thesis1983"},
        "load": {"kind": "mass", "mass": "thesis"},
        "control": {"kind": "feedback", "command": "1 in", **control},
    }


def test_scenario_dimensional_gains_reach_si() -> None:
    controller = parse_scenario(
        _scenario(position_gain="28 mA/ft", velocity_gain="0.5 mA/(ft/s)",
                  force_gain="0.1 mA/lbf")
    ).simulation.controller
    assert isinstance(controller, PositionVelocityForceFeedback)
    assert controller.position_gain == pytest.approx(0.028 / FOOT, rel=1e-12)
    assert controller.velocity_gain == pytest.approx(0.5e-3 / FOOT, rel=1e-12)
    assert controller.force_gain == pytest.approx(0.1e-3 / LBF, rel=1e-12)
    assert controller.signal == Step(0.0254)


def test_scenario_dimensionless_gains_match_from_dimensionless() -> None:
    sim = parse_scenario(_scenario(kx=1.7, kv=0.5, kf=0.2)).simulation
    expected = PositionVelocityForceFeedback.from_dimensionless(
        Step(0.0254), 1.7, 0.5, 0.2, reference=reference_variables(sim.actuator)
    )
    assert sim.controller == expected


def test_scenario_loops_may_mix_and_may_be_left_out() -> None:
    controller = parse_scenario(_scenario(position_gain="28 mA/ft", kv=0.5)).simulation.controller
    ref = reference_variables(parse_scenario(_scenario(kx=1.0)).simulation.actuator)
    assert controller.position_gain == pytest.approx(0.028 / FOOT, rel=1e-12)
    assert controller.velocity_gain == pytest.approx(0.5 * ref.current / ref.velocity, rel=1e-12)
    assert controller.force_gain == 0.0
    alone = parse_scenario(_scenario(kx=1.0)).simulation.controller
    assert (alone.velocity_gain, alone.force_gain) == (0.0, 0.0)


FEEDBACK_ERRORS = [
    ("both position gains", {"position_gain": "28 mA/ft", "kx": 1.3}, "control.kx",
     "exactly one"),
    ("both velocity gains", {"kx": 1.3, "velocity_gain": "0.5 mA/(ft/s)", "kv": 0.5},
     "control.kv", "at most one"),
    ("both force gains", {"kx": 1.3, "force_gain": "0.1 mA/lbf", "kf": 0.1}, "control.kf",
     "at most one"),
    ("no position loop", {"kv": 0.5}, "control.position_gain", "exactly one"),
    ("velocity gain as a position gain", {"kx": 1.3, "velocity_gain": "0.5 mA/ft"},
     "control.velocity_gain", "velocity gain"),
    ("force gain as a position gain", {"kx": 1.3, "force_gain": "0.1 mA/ft"},
     "control.force_gain", "force gain"),
    ("position gain in wrong unit", {"position_gain": "28 mA"}, "control.position_gain",
     "28 mA/ft"),
    ("kv with a unit", {"kx": 1.3, "kv": "0.5 mA"}, "control.kv", "dimensionless"),
    ("negative position gain", {"position_gain": "-28 mA/ft"}, "control.position_gain",
     "positive feedback"),
    ("negative velocity gain", {"kx": 1.3, "velocity_gain": "-0.5 mA/(ft/s)"},
     "control.velocity_gain", "positive feedback of velocity"),
    ("negative force gain", {"position_gain": "28 mA/ft", "force_gain": "-0.1 mA/lbf"},
     "control.force_gain", "positive feedback of the sensor force"),
    ("negative kv", {"kx": 1.3, "kv": -0.5}, "control.kv", "positive feedback"),
    ("zero kx", {"kx": 0.0}, "control.kx", "positive"),
    ("gain of the position kind", {"gain": "28 mA/ft"}, "control.gain", "position_gain"),
    ("misspelt key", {"kx": 1.3, "velocity_gian": "1 mA/(ft/s)"}, "control.velocity_gian",
     "'velocity_gain'"),
]


@pytest.mark.parametrize(
    ("control", "key", "said"), [e[1:] for e in FEEDBACK_ERRORS],
    ids=[e[0] for e in FEEDBACK_ERRORS],
)
def test_feedback_scenario_mistake_names_its_key(control: dict[str, Any], key: str,
                                                 said: str) -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(_scenario(**control))
    assert info.value.field == key
    assert said.lower() in str(info.value).lower()


def test_feedback_scenario_needs_a_command() -> None:
    data = _scenario(kx=1.3)
    del data["control"]["command"]
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert info.value.field == "control.command"
