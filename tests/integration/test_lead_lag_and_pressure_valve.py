"""Chapter 6's lead-lag force loop (6.3.2.1) and pressure-control valve (6.2.1), closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from phact.control import ImpedanceController, ImpedanceLeadLag, OpenLoop
from phact.control.lead_lag import lead_lag_current, lead_lag_for_phase, lead_lag_rates
from phact.engine import RK4
from phact.errors import ParameterError
from phact.kernel_cache import plain_python
from phact.loads import Immobilized, RigidPayload
from phact.parameters.reference import reference_variables
from phact.signals import Step
from phact.simulation import InitialState, Simulation
from phact.valves import PressureControlValve


@pytest.mark.parametrize("ratio", [pytest.param(10.0, marks=pytest.mark.slow), 0.2])
def test_lead_lag_kernels_realise_the_transfer_function(ratio) -> None:
    """The force error e = sin(w t) through the controller's own kernels: at the centre
    frequency sqrt(f_z f_p) the steady output leads by asin((a - 1)/(a + 1)) with gain sqrt(a)
    (a = f_p / f_z; a lag for a < 1), the closed form of (1 + s/w_z)/(1 + s/w_p)."""
    centre = 85.0
    zero, pole = lead_lag_for_phase(centre, ratio)
    parameters = (0.0, 0.0, 1.0, 0.0, zero, pole)  # K_x = K_v = 0, K_aK_F = 1: I = C e
    current, rates = plain_python(lead_lag_current), plain_python(lead_lag_rates)
    omega = 2.0 * math.pi * centre

    def error(t):
        return math.sin(omega * t)

    def f(t, w):
        # the sensor force is -e, so that the law's force error is e
        return [rates(t, 0.0, 0.0, 0.0, -error(t), 0.0, 0.0, (w[0],), parameters)[0]]

    cycles = 40
    t = np.linspace(0.0, cycles / centre, cycles * 400 + 1)
    w = solve_ivp(f, (t[0], t[-1]), [0.0], t_eval=t, rtol=1e-11, atol=1e-13).y[0]
    out = np.array([current(s, 0.0, 0.0, 0.0, -error(s), 0.0, 0.0, (ws,), parameters)
                    for s, ws in zip(t, w, strict=True)])
    last = t >= (cycles - 10) / centre  # ten cycles after thirty of settling
    basis = np.column_stack([np.sin(omega * t[last]), np.cos(omega * t[last])])
    (a, b), *_ = np.linalg.lstsq(basis, out[last], rcond=None)
    assert math.hypot(a, b) == pytest.approx(math.sqrt(ratio), rel=1e-6)
    assert math.atan2(b, a) == pytest.approx(math.asin((ratio - 1.0) / (ratio + 1.0)),
                                             abs=1e-6)
    law = ImpedanceLeadLag(Step(0.0), 0.0, 1.0, zero, pole)
    assert law.phase(centre) == pytest.approx(math.asin((ratio - 1.0) / (ratio + 1.0)),
                                              rel=1e-12)
    assert law.high_frequency_gain == pytest.approx(ratio, rel=1e-12)


def test_lead_lag_with_its_zero_on_its_pole_is_the_impedance_controller(thesis) -> None:
    """C(s) = 1 when f_z = f_p: the same run as eq. 5.11's controller, to rounding."""
    ref = reference_variables(thesis)
    payload = RigidPayload(mass=4.67)
    start = InitialState.at_null(thesis, position=0.01)
    args = (Step(0.0), 4000.0, 0.5 * ref.current / ref.force)
    plain = Simulation(thesis.without_friction(), payload, ImpedanceController(*args),
                       start).run(0.3, RK4(step=1e-4))
    filtered = Simulation(thesis.without_friction(), payload,
                          ImpedanceLeadLag(*args, 50.0, 50.0), start).run(0.3, RK4(step=1e-4))
    assert np.max(np.abs(filtered["position"] - plain["position"])) < 1e-12
    assert np.max(np.abs(filtered["current"] - plain["current"])) < 1e-12 * ref.current


@pytest.mark.parametrize(("field", "kwargs"), [
    ("control.lead_frequency", {"lead_frequency": 0.0}),
    ("control.lag_frequency", {"lag_frequency": -5.0}),
    ("control.force_gain", {"force_gain": 0.0}),
])
def test_lead_lag_refuses_impossible_values_by_name(field, kwargs) -> None:
    values = {"signal": Step(0.0), "stiffness": 0.0, "force_gain": 1e-3,
              "lead_frequency": 30.0, "lag_frequency": 240.0} | kwargs
    with pytest.raises(ParameterError) as caught:
        ImpedanceLeadLag(**values)
    assert field in str(caught.value)


def _blocked(params, current: float, duration: float = 1.0):
    start = 0.5 * (params.supply_pressure + params.atmospheric_pressure)
    sim = Simulation(params, Immobilized(), OpenLoop(Step(current)),
                     InitialState.at_pressure(start))
    return sim.run(duration, RK4(step=2e-5))


@pytest.mark.parametrize("fraction", [0.1, -0.3])
def test_pressure_control_valve_sets_the_load_pressure_of_a_blocked_ram(thesis, fraction):
    """Ports blocked (an immobilized ram, no leak across the piston): the flows stop only with
    the spool at null, where the fed-back load pressure cancels the current: P_L - P_R =
    G_p I. G_p = (P_s - P_atm)/I*, so a tenth of the rated current holds a tenth of the
    supply's gauge pressure across the piston. The thesis's flow valve, given the same
    current, keeps filling one side and venting the other until one chamber reaches supply."""
    sealed = thesis.with_overrides(leakage_coefficient=0.0)
    valve = PressureControlValve.rated(sealed.supply_pressure, sealed.atmospheric_pressure,
                                       sealed.rated_current)
    current = fraction * sealed.rated_current
    held = _blocked(sealed.with_parts(valve=valve), current)
    load = held["pressure_left"][-1] - held["pressure_right"][-1]
    gauge = sealed.supply_pressure - sealed.atmospheric_pressure
    assert load == pytest.approx(fraction * gauge, rel=1e-6)
    flow = _blocked(sealed, current)
    flow_load = flow["pressure_left"][-1] - flow["pressure_right"][-1]
    assert abs(flow_load) > 0.9 * gauge


def test_pressure_control_valve_refuses_a_zero_gain() -> None:
    with pytest.raises(ParameterError) as caught:
        PressureControlValve(pressure_gain=0.0)
    assert "valve.pressure_gain" in str(caught.value)
