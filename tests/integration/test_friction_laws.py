"""The friction laws (Stribeck, LuGre) against their closed forms, and the systems that use them."""

from __future__ import annotations

import math
from importlib.resources import files

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from phact.control import OpenLoop
from phact.elements.air_spring import air_spring_stiffness
from phact.elements.chamber import chamber_volumes
from phact.elements.friction import bristle_rate, lugre_friction, stribeck_level
from phact.engine import RK4, Recording
from phact.errors import ParameterError
from phact.friction import CoulombFriction, LuGreFriction, StribeckFriction
from phact.friction.lugre import PAPER, lugre_force, lugre_rates
from phact.kernel_cache import plain_python
from phact.loads import ShakenPayload, TetheredPayload
from phact.parameters import load_parameter_set
from phact.parameters.export import parameter_set_toml
from phact.signals import Step
from phact.simulation import InitialState, Simulation

LEVEL = plain_python(stribeck_level)
RATE = plain_python(bristle_rate)
FRICTION = plain_python(lugre_friction)

# The paper's contact (Canudas de Wit et al. 1995): F_c = 1 N, F_s = 1.5 N, v_s = 1 mm/s.
FC, FS, VS = PAPER["coulomb"], PAPER["breakaway"], PAPER["stribeck_velocity"]
SIGMA0, SIGMA1, SIGMA2 = PAPER["stiffness"], PAPER["damping"], PAPER["viscous"]


def test_stribeck_curve_runs_from_breakaway_to_coulomb() -> None:
    """g(0) = F_s, g(v_s) = F_c + (F_s - F_c)/e, g(10 v_s) = F_c + (F_s - F_c) e^-100."""
    assert LEVEL(0.0, FS, FC, VS, 2.0) == FS
    assert LEVEL(-VS, FS, FC, VS, 2.0) == pytest.approx(FC + (FS - FC) / math.e, rel=1e-14)
    assert LEVEL(10 * VS, FS, FC, VS, 2.0) == pytest.approx(FC, rel=1e-14)


@pytest.mark.parametrize("velocity", [-0.2, -2e-3, 1e-4, 1e-3, 3e-3, 0.05])
def test_lugre_steady_sliding_is_the_stribeck_curve(velocity) -> None:
    """At constant v the deflection relaxes (a linear ODE, rate sigma_0 |v| / g) to z_ss =
    g(v) sgn(v) / sigma_0, where the friction is -(g(v) sgn(v) + sigma_2 v) (LuGre eq. 7);
    integrated from z = 0 by the kernel itself for 40 time constants."""
    level = LEVEL(velocity, FS, FC, VS, 2.0)
    tau = level / (SIGMA0 * abs(velocity))
    solution = solve_ivp(lambda t, z: [RATE(velocity, z[0], SIGMA0, level)], (0.0, 40 * tau),
                         [0.0], rtol=1e-12, atol=1e-16)
    deflection = solution.y[0, -1]
    expected = -(level * math.copysign(1.0, velocity) + SIGMA2 * velocity)
    assert deflection == pytest.approx(level * math.copysign(1.0, velocity) / SIGMA0, rel=1e-9)
    assert FRICTION(velocity, deflection, SIGMA0, SIGMA1, SIGMA2, level) == pytest.approx(
        expected, rel=1e-9)


def test_lugre_presliding_is_a_spring_of_stiffness_sigma0() -> None:
    """A contact moved x = A sin(w t) by A = F_s / (1000 sigma_0) never slides: z follows x
    (dz/dt = v less a term of relative size sigma_0 |z| / g <= 1e-3), so at the turning point,
    v = 0, the friction is -sigma_0 A to that order."""
    amplitude, omega = FS / (1000.0 * SIGMA0), 2.0 * math.pi * 5.0
    def rates(t, z):
        v = amplitude * omega * math.cos(omega * t)
        return [RATE(v, z[0], SIGMA0, LEVEL(v, FS, FC, VS, 2.0))]
    turning = 0.25 * 2.0 * math.pi / omega
    z = solve_ivp(rates, (0.0, turning), [0.0], rtol=1e-11, atol=1e-18).y[0, -1]
    force = FRICTION(0.0, z, SIGMA0, SIGMA1, SIGMA2, FS)
    assert force / amplitude == pytest.approx(-SIGMA0, rel=2e-3)


def _spring_block(sigma2: float = 0.0, duration: float = 40.0):
    """The classic stick-slip rig: a 1 kg block on the LuGre contact, pulled through a 2 N/m
    spring whose end moves at V = 0.1 m/s (Canudas de Wit et al. 1995, Fig. 4)."""
    force, rates = plain_python(lugre_force), plain_python(lugre_rates)
    parameters = (SIGMA0, SIGMA1, sigma2, VS, 2.0)
    mass, stiffness, speed = 1.0, 2.0, 0.1

    def f(t, y):
        x, v, z = y
        friction = force(v, 1.0, FS, FC, (z,), parameters)
        return [v, (stiffness * (speed * t - x) + friction) / mass,
                rates(v, FS, FC, (z,), parameters)[0]]

    solution = solve_ivp(f, (0.0, duration), [0.0, 0.0, 0.0], method="LSODA", rtol=1e-9,
                         atol=[1e-9, 1e-9, 1e-12], max_step=0.01)
    spring = stiffness * (speed * solution.t - solution.y[0])
    return solution.t, solution.y[1], spring, mass, stiffness, speed


def test_lugre_spring_block_stick_slip_matches_the_coulomb_closed_form() -> None:
    """Coulomb friction (F_s to break away, F_c sliding) on the spring-pulled block: the block
    breaks away at a spring force F_s, slides harmonically about F_c / k for
    t_slip = (pi + 2 atan(V k / (w dF))) / w (w = sqrt(k/m), dF = F_s - F_c), and sticks
    again at 2 F_c - F_s: a drop of 2 dF. LuGre with v_s << V gives the same cycle; its
    breakaway and re-stick are spread over the Stribeck band (the period within 2.5 %, the
    extremes within 1.5 %), the slip's duration to 0.2 %."""
    t, velocity, spring, mass, stiffness, speed = _spring_block()
    late = t > 15.0
    omega, drop = math.sqrt(stiffness / mass), FS - FC
    slip = (math.pi + 2.0 * math.atan(speed * stiffness / (omega * drop))) / omega
    stick = 2.0 * drop / (stiffness * speed)
    assert np.max(spring[late]) == pytest.approx(FS, rel=0.015)
    assert np.min(spring[late]) == pytest.approx(2.0 * FC - FS, rel=0.015)
    change = np.diff((velocity > 2.0 * VS).astype(int))
    starts = t[1:][(change > 0) & (t[1:] > 15.0)]
    ends = np.array([t[1:][(change < 0) & (t[1:] > s)][0] for s in starts[:-1]])
    assert ends.size >= 2
    assert np.mean(ends - starts[:-1]) == pytest.approx(slip, rel=2e-3)
    assert np.mean(np.diff(starts)) == pytest.approx(stick + slip, rel=0.025)


def test_lugre_scaled_keeps_the_papers_presliding_and_damping_ratio() -> None:
    """sigma_0 F_s / sigma_0 stays 15 um; sigma_1 / (2 sqrt(sigma_0 m)) stays the paper's 0.5;
    sigma_2 scales with F_c."""
    law = LuGreFriction.scaled(stiction=31.2, slip=18.0, moving_mass=5.4)
    assert 31.2 / law.bristle_stiffness == pytest.approx(FS / SIGMA0, rel=1e-12)
    assert law.bristle_damping / (2.0 * math.sqrt(law.bristle_stiffness * 5.4)) == (
        pytest.approx(SIGMA1 / (2.0 * math.sqrt(SIGMA0 * 1.0)), rel=1e-12))
    assert law.viscous == pytest.approx(0.4 * 18.0, rel=1e-12)


# --- on the actuator --------------------------------------------------------------------------

def _pushed(params, push: float, duration: float, step: float):
    """The ram at rest at null (critically lapped valve shut, zero current) carrying the
    0.32 slug payload, pushed by a steady ``push`` N from t = 0."""
    sim = Simulation(params, ShakenPayload(mass=4.67, force_offset=push), OpenLoop(Step(0.0)),
                     InitialState.at_null(params))
    return sim.run(duration, RK4(step=step))


def test_lugre_ram_creeps_by_the_push_over_sigma0_plus_the_air_spring(thesis) -> None:
    """A push of 1 % of breakaway on a LuGre ram: it does not slide but yields elastically, to
    x = F / (sigma_0 + k_air), the seals' bristles in parallel with the sealed chambers' air
    spring (eq. 5.3 at the mean pressure's compliance, k P_av), once the bristle mode (about
    100 Hz, damping ratio 0.5) has rung down. The bristles are a linear spring only while
    sigma_0 z << g (dz/dt = v (1 - sigma_0 z sgn(v) / g)): at 1 % of breakaway, with the
    ring's 16 % overshoot, that departs by about 1 %, hence the 2 % tolerance; leakage across
    the piston over 0.1 s moves it by well under 0.1 %. The thesis's Coulomb ram stays exactly
    where it was."""
    law = LuGreFriction.scaled(thesis.stiction, thesis.slip, thesis.actuator_mass + 4.67)
    push = 0.01 * thesis.stiction
    lugre = _pushed(thesis.with_parts(friction=law), push, 0.1, 1e-5)
    large, small = plain_python(chamber_volumes)(thesis.centre_chamber_volume,
                                                 thesis.piston_area, 0.0)
    air = air_spring_stiffness(thesis.heat_capacity_ratio, thesis.average_pressure,
                               thesis.piston_area, large, small)
    expected = push / (law.bristle_stiffness + air)
    assert lugre["position"][-1] == pytest.approx(expected, rel=0.02)
    assert lugre["bristle_deflection"][-1] == pytest.approx(lugre["position"][-1], rel=0.02)
    coulomb = _pushed(thesis, push, 0.1, 1e-5)
    assert np.all(coulomb["position"] == 0.0)


def test_stribeck_ram_slides_against_the_curve(thesis) -> None:
    """Twice the breakaway force breaks a Stribeck ram free; the friction it records while
    sliding is -g(v) sgn(v), row by row (the set's b acts apart)."""
    law = StribeckFriction(stribeck_velocity=0.01)
    result = _pushed(thesis.with_parts(friction=law), 2.0 * thesis.stiction, 0.02, 1e-5)
    v = np.asarray(result["velocity"])
    sliding = v > 0.0
    assert sliding.sum() > 100
    expected = -np.array([LEVEL(s, thesis.stiction, thesis.slip, 0.01, 2.0) for s in v[sliding]])
    assert np.max(np.abs(result["friction_force"][sliding] - expected)) < 1e-9 * thesis.stiction


def test_coulomb_part_is_the_thesis_default(thesis) -> None:
    assert thesis.friction == CoulombFriction()
    assert thesis.friction.is_thesis


def _set_with(tmp_path, table: str):
    text = files("phact.parameters").joinpath("sets/thesis1983.toml").read_text()
    path = tmp_path / "friction.toml"
    path.write_text(text + "\n" + table)
    return path


def test_parameter_file_chooses_a_friction_law_and_exports_it(tmp_path) -> None:
    path = _set_with(tmp_path, '[friction]\nkind = "lugre"\n'
                     'bristle_stiffness = { value = "2e6 N/m", source = "scaled" }\n'
                     'bristle_damping = { value = "3400 N*s/m", source = "scaled" }\n')
    params = load_parameter_set(path)
    assert params.friction == LuGreFriction(2e6, 3400.0)
    again = tmp_path / "again.toml"
    again.write_text(parameter_set_toml(params))
    assert load_parameter_set(again).friction == params.friction


@pytest.mark.parametrize(("table", "field", "words"), [
    ('[friction]\nkind = "dahl"\n', "friction.kind", "known"),
    ('[friction]\nkind = "lugre"\n', "friction.bristle_stiffness", "required"),
    ('[friction]\nkind = "stribeck"\nstribeck_velocity = { value = "0 m/s", source = "x" }\n',
     "friction.stribeck_velocity", "> 0"),
    ('[friction]\nkind = "lugre"\nbristle_stiffness = { value = "-1 N/m", source = "x" }\n'
     'bristle_damping = { value = "1 N*s/m", source = "x" }\n', "friction.bristle_stiffness",
     "> 0"),
])
def test_bad_friction_tables_name_the_field(tmp_path, table, field, words) -> None:
    with pytest.raises(ParameterError) as caught:
        load_parameter_set(_set_with(tmp_path, table))
    assert field in str(caught.value)
    assert words in str(caught.value)


def test_engine_stick_slip_of_a_released_spring_block_matches_the_coulomb_closed_form(thesis):
    """The ram as the classic block: 5.40 kg (ram and 0.32 slug payload) on a 1e5 N/m spring
    stretched 5 mm, released from rest, the valve shut at null (sealed chambers: their air
    spring k_air of eq. 5.3 adds to the spring), no viscous damping, no leakage, the damper
    removed. Coulomb friction (F_s = 5.94 lbf, F_c = 2.16 lbf): each half swing takes pi/w and
    ends 2 F_c / K nearer the spring's equilibrium (K = k + k_air), and the block sticks at
    the first turning point where K |d| <= F_s. The engine's located stick/slip events give
    the number of swings exactly, the first half swing's time to 0.2 % and the resting place
    to 0.2 % of the release (the air spring's cubic term, (A x / V*)^2 / 3 ~ 4e-4, aside)."""
    actuator = thesis.with_overrides(damper_installed=False, viscous_damping=0.0,
                                     leakage_coefficient=0.0)
    mass, spring, stretch = 4.67, 1e5, 5e-3
    large, small = plain_python(chamber_volumes)(actuator.centre_chamber_volume,
                                                 actuator.piston_area, 0.0)
    air = air_spring_stiffness(actuator.heat_capacity_ratio, actuator.average_pressure,
                               actuator.piston_area, large, small)
    total = spring + air
    moving = mass + actuator.actuator_mass
    omega = math.sqrt(total / moving)
    equilibrium = -spring * stretch / total
    distance = -equilibrium  # from the equilibrium at release
    swings = 0
    while total * distance > actuator.stiction:
        distance -= 2.0 * actuator.slip / total
        swings += 1
    rest = equilibrium + (-1.0) ** swings * distance
    load = TetheredPayload(mass=mass, stiffness=spring, rest_position=-stretch)
    sim = Simulation(actuator, load, OpenLoop(Step(0.0)), InitialState.at_null(actuator))
    result = sim.run((swings + 3) * math.pi / omega, RK4(step=2e-5), Recording(interval=2e-5))
    v = np.asarray(result["velocity"])
    turning = np.flatnonzero((v[:-1] != 0.0) & (v[1:] * np.sign(v[:-1]) <= 0.0))
    assert turning.size == swings
    assert result.time[turning[0] + 1] == pytest.approx(math.pi / omega, rel=2e-3)
    assert result["position"][-1] == pytest.approx(rest, abs=2e-3 * stretch)
    assert v[-1] == 0.0


def test_the_bristles_scale_stands_at_their_state_with_a_damper_that_has_states() -> None:
    """An adaptive solver's absolute tolerance per state: LuGre's deflection at breakaway,
    F_s / sigma_0, at the bristles' own state, wherever state_parts puts it (a semi-active
    damper's opening follows it, at scale 1)."""
    from phact.dampers import SemiActiveDamper
    from phact.loads import RigidPayload

    thesis = load_parameter_set("thesis1983")
    params = thesis.with_parts(friction=LuGreFriction(bristle_stiffness=1e6, bristle_damping=300.0),
                               damper=SemiActiveDamper())
    sim = Simulation(params, RigidPayload(mass=1.0), OpenLoop(Step(0.0)),
                     InitialState.at_null(params))
    names = sim.output_names()[len(sim.output_names()) - sim.n_states + 5:]
    scale = dict(zip(names, sim.state_scale()[5:], strict=True))
    assert scale["bristle_deflection"] == max(params.stiction, 1e-3) / 1e6
    assert scale["damper_opening"] == 1.0
