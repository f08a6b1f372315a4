"""Appendix A's dimensionless equations (A.1-A.10), integrated as printed, give the model's
trajectories: the one dimensional model and its dimensionless reading are the same model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from phact.control import OpenLoop
from phact.engine import Recording, ScipyReference
from phact.loads import RigidPayload
from phact.parameters.reference import dimensionless_parameters, reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation


def appendix_a_rhs(groups, ref, current_ratio):
    """A.1-A.10 with the Table 3-III groups; state (s_x, s_v, p_L, p_R, a_s), time tau."""
    length_ratio = ref.position * ref.natural_frequency / ref.velocity  # x* omega_n*/v*
    inertia = groups.r_m / (2.0 * ref.damping_ratio)  # r_m / (2 zeta*)

    def flow(area, supply, pressure):  # A.9 / A.10, with eq. 3.26's square root
        difference = supply - pressure
        return groups.c_d * abs(area) * math.sqrt(abs(difference) / groups.r_rho) * np.sign(
            difference
        )

    def rhs(tau, state):
        s_x, s_v, p_l, p_r, a_s = state
        volume_l, volume_r = 1.0 + s_x, 1.0 - s_x  # A.6, A.7
        p_hl = abs(s_v) * s_v / (groups.c_do * groups.a_d) ** 2  # A.8
        if a_s > 0.0:
            supply_l, supply_r = 1.0, groups.p_atm
        else:
            supply_l, supply_r = groups.p_atm, 1.0
        q_l, q_r = flow(a_s, supply_l, p_l), flow(a_s, supply_r, p_r)
        leak = groups.l_a * (p_l - p_r)
        return [
            s_v / length_ratio,  # A.1
            (p_l - p_r - groups.r_b * groups.delta_b * s_v - groups.delta_h * p_hl) / inertia,
            (q_l - s_v - leak) * groups.k * groups.p_av / (volume_l * length_ratio),  # A.3
            (q_r + s_v + leak) * groups.k * groups.p_av / (volume_r * length_ratio),  # A.4
            (-a_s + current_ratio) / groups.t_omega,  # A.5
        ]

    return rhs


@pytest.mark.parametrize("opening", [1.0, 0.63])
def test_appendix_a_gives_the_models_trajectories(frictionless, opening) -> None:
    params = frictionless.with_overrides(damper_opening=opening)
    load = RigidPayload(mass=4.67, damping=30.0)
    ref = reference_variables(params)
    groups = dimensionless_parameters(params, payload_mass=load.mass, payload_damping=load.damping)
    current_ratio = 0.4
    initial = InitialState(
        pressure_left=0.82 * params.supply_pressure,
        pressure_right=0.78 * params.supply_pressure,
        position=-0.2 * ref.position,
        velocity=0.02 * ref.velocity,
    )
    sim = Simulation(params, load, OpenLoop(Step(current_ratio * ref.current)), initial)
    model = sim.run(0.2, ScipyReference(rtol=1e-11), Recording(interval=2e-3)).dimensionless()

    start = [
        initial.position / ref.position,
        initial.velocity / ref.velocity,
        initial.pressure_left / ref.pressure,
        initial.pressure_right / ref.pressure,
        0.0,
    ]
    taus = model["tau"].to_numpy()
    printed = solve_ivp(
        appendix_a_rhs(groups, ref, current_ratio), (0.0, taus[-1]), start,
        method="DOP853", rtol=1e-12, atol=1e-12, t_eval=taus,
    )
    assert printed.success
    for row, column in enumerate(("s_x", "s_v", "p_L", "p_R", "a_s")):
        assert np.allclose(printed.y[row], model[column].to_numpy(), rtol=1e-7, atol=1e-8), column
    # The run is not trivial: the ram moved a good part of x* and the pressures split.
    assert np.ptp(model["s_x"]) > 0.1
    assert np.ptp(model["p_L"] - model["p_R"]) > 0.1
