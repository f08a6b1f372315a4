"""Section 5.5.2's impedance-controlled actuator released and tracking: Fig. 5-6, the bungee.

The non-linear model stands in for the lost hardware traces: the thesis1983 set with its
Coulomb friction and the damper removed (sec. 6.2.3.1: the actuator-side damper only degrades
force control; as for the loci of Figs. 5-5 and 6-1), driven by the impedance law of eq. 5.11
(``phact.control.impedance.ImpedanceController``). Where the text gives no setting (it gives
none of the gains, displacements or velocities), the choices are the module's constants below,
each checked against the linear model's stability limits (``phact.analysis.linear.impedance``).

- Fig. 5-6: the 10 lb payload rigidly on the ram, held 1 in from the set-point by the
  controller's own restoring force and released; the equivalent mass-spring-damper is fitted
  to each response (``phact.analysis.testbench.second_order_fit``).
- Tracking (no figure number, p. 97): the payload tied to ground by a bungee, the set-point
  moved slowly; the position error times K_x is the interaction force.

Catching a free mass on the same rig (Figs. 5-7 and 5-8) is ``chapter5_catch``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from phact.analysis.linear.impedance import (
    critical_force_gain,
    impedance_closed_loop,
    static_stiffness,
)
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import StabilityLimit, critical_gain
from phact.analysis.testbench.second_order_fit import SecondOrderFit, fit_free_response
from phact.control.impedance import ImpedanceController
from phact.engine import Recording
from phact.errors import ParameterError
from phact.experiments.base import FigureData, Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.loads import RigidPayload
from phact.loads.tethered import TetheredPayload
from phact.model.linear import open_loop, to_transfer_function
from phact.model.null import null_equilibrium_pressure
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    LinearParameters,
    load_parameter_set,
    load_payload,
)
from phact.parameters.reference import dimensionless_force_gain
from phact.result import SimulationResult
from phact.signals import Sine, Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.units import convert

__all__ = [
    "BUNGEE_REST_POSITION",
    "BUNGEE_STIFFNESS",
    "RELEASE_DISPLACEMENT",
    "RESPONSE_FORCE_GAIN",
    "RESPONSE_SETTINGS",
    "ReleaseResponses",
    "Tracking",
    "TrackingSummary",
    "bungee_tracking",
    "dominant_equivalent",
    "environment_loop_transfer_function",
    "held_state",
    "initial_condition_responses",
    "release_simulation",
    "stand_in_actuator",
    "summarize_tracking",
    "tracking_simulation",
]


def _si(value: float, unit: str) -> float:
    return convert(value, unit, {"lbf/ft": "N/m", "lbf*s/ft": "N*s/m", "mA/lbf": "A/N",
                                 "in": "m"}[unit])


# ----- the settings the text does not give ----------------------------------------------

RELEASE_DISPLACEMENT = _si(1.0, "in")
"""Fig. 5-6: the payload is held 1 in (25.4 mm) from the set-point, the controller already
pushing back with K_x x (spool at null), and released at rest. 1 in keeps the held load
pressure of the stiffest setting (600 lbf/ft: 46 psid) inside the supply's reach."""

RESPONSE_FORCE_GAIN = _si(1.0, "mA/lbf")
"""Fig. 5-6's force gain K_aK_F, 1.0 mA/lbf (k_f = K_aK_F A_p P*/I* = 13.5): large enough
that the linear model's dominant pair is within about 10 % of eq. 5.13's M_L s^2 + K_v s +
K_x, and stable at every setting of ``RESPONSE_SETTINGS`` (K_x = 300 lbf/ft without K_v is
stable at every force gain; 600 lbf/ft needs K_v > 0 above 0.2 mA/lbf)."""

RESPONSE_SETTINGS = ((150.0, 5.0), (300.0, 5.0), (600.0, 5.0), (300.0, 0.0), (300.0, 10.0))
"""Fig. 5-6's (K_x lbf/ft, K_v lbf s/ft): the stiffness at K_v = 5, then the damping at
K_x = 300 lbf/ft (the stiffness sec. 5.5.1 names)."""

RESPONSE_DURATION = 1.5

BUNGEE_STIFFNESS = _si(100.0, "lbf/ft")
"""The bungee cord's stiffness K_e, 100 lbf/ft (the text gives none): between the compliant
and the stiff actuator settings, so the two extremes of p. 97 are far apart."""

BUNGEE_REST_POSITION = _si(-1.0, "in")
"""x_e, where the bungee is unstretched: 1 in behind the centre, so that the interaction force
is K_e (x - x_e), not K_e x."""

SETPOINT_AMPLITUDE = _si(2.0, "in")
SETPOINT_FREQUENCY = 0.05
"""The set-point x_set = 2 in sin(2 pi 0.05 Hz t) stands in for "manually varying the
controller's reference position". Slow enough to be nearly quasi-static at the stiff
setting, whose weak force loop needs a force error A_p^2 v/(G_o K_aK_F) to pass the flow
A_p v: a series damping of about 160 lbf s/ft, 8 lbf at the set-point's top speed against the
cord's 25 lbf, in quadrature with the position; the error/force fit takes it out with a
velocity term."""

TRACKING_DURATION = 20.0
"""One period of the set-point."""
TRACKING_SKIP = 2.0
"""The first 2 s (the start-up of the set-point) are left out of the error/force fit."""

STIFF_TRACKING = (2050.0, 10.0)
"""(K_x lbf/ft, K_v lbf s/ft) of the stiff setting: sec. 5.5.2's 2050 lbf/ft, with K_v to add
damping; its force gain is half the linear model's critical one (``_STIFF_GAIN_MARGIN``)."""

COMPLIANT_TRACKING = (50.0, 5.0, 1.0)
"""(K_x lbf/ft, K_v lbf s/ft, K_aK_F mA/lbf) of the compliant setting: K_x = K_e/2."""

_STIFF_GAIN_MARGIN = 0.5



# ----- shared pieces --------------------------------------------------------------------


def stand_in_actuator() -> ActuatorParameters:
    """The thesis rig without its damper, friction kept: the stand-in for the hardware of
    every dynamic test of Sec. 5.5.2 (here and in ``chapter5_catch``)."""
    return load_parameter_set(THESIS_SET).with_overrides(damper_installed=False)


def _payload() -> RigidPayload:
    """The 10 lb mass of Fig. 5-6: Table 4-I's M_L = 10.3 lb_m = 0.32 slug."""
    payload = load_payload(THESIS_SET)
    return RigidPayload(mass=payload.mass, damping=payload.damping)


def _lbf_ft(value: float) -> float:
    return convert(value, "N/m", "lbf/ft")


def _lbf_s_ft(value: float) -> float:
    return convert(value, "N*s/m", "lbf*s/ft")


def _milliamp_per_lbf(value: float) -> float:
    return convert(value, "A/N", "mA/lbf")


def held_state(actuator: ActuatorParameters, position: float, piston_force: float
               ) -> InitialState:
    """The ram at rest at ``position`` [m] with the piston pushing ``piston_force`` [N] (+x).

    The load pressure P_L - P_R = F/A_p is split evenly about the null pressure (the valve's
    own balance, or 80 % of supply), as a critically lapped valve builds it by filling one
    chamber and emptying the
    other; the spool is at null. Raises ParameterError if a chamber would leave the range
    between atmospheric and supply pressure.
    """
    mean = null_equilibrium_pressure(actuator)
    half = 0.5 * piston_force / actuator.piston_area
    left, right = mean + half, mean - half
    for name, value in (("pressure_left", left), ("pressure_right", right)):
        if not actuator.atmospheric_pressure < value < actuator.supply_pressure:
            raise ParameterError(
                "piston_force", piston_force,
                f"needs {name} = {value:.4g} Pa, outside atmospheric to supply pressure; hold "
                "a smaller force (a smaller displacement or stiffness)",
            )
    return InitialState(left, right, position=position)


def dominant_equivalent(lp: LinearParameters, stiffness: float, damping: float,
                        force_gain: float) -> tuple[float, float]:
    """(K [N/m], B [N s/m]) of the mass-spring-damper with M = M_L whose poles are the slowest
    complex pair of the linear impedance loop (eq. 5.11; K_x N/m, K_v N s/m, K_aK_F A/N; spool
    lag included): the linear model's prediction of the fit of Fig. 5-6. NaN if no pair."""
    poles = impedance_closed_loop(lp, stiffness, damping, force_gain, spool_dynamics=True).poles()
    upper = poles[poles.imag > 0.0]
    if upper.size == 0:
        return math.nan, math.nan
    pole = complex(upper[np.argmin(np.abs(upper))])
    omega = abs(pole)
    return lp.payload_mass * omega**2, -2.0 * pole.real * lp.payload_mass


# ----- Fig. 5-6: initial condition responses ---------------------------------------------


@dataclass(frozen=True)
class ReleaseResponses(FigureData):
    """Fig. 5-6: the mass-spring-damper fitted to each released payload, grouped as drawn."""

    fits: dict[str, SecondOrderFit]
    """The fit with M = M_L to each run's position, by the run's label (drawn dashed)."""
    linear_equivalent: dict[str, tuple[float, float]]
    """(K [N/m], B [N s/m]) of the linear model's dominant pair for each run's setting."""
    families: dict[str, list[str]]
    """The panels: a title ("stiffness varied, K_v = 5 lbf s/ft") and the runs' labels."""


def release_simulation(
    actuator: ActuatorParameters,
    payload: RigidPayload,
    stiffness: float,
    damping: float,
    force_gain: float,
    displacement: float = RELEASE_DISPLACEMENT,
) -> Simulation:
    """The payload held ``displacement`` [m] from a set-point at 0 and released at t = 0.

    The controller (eq. 5.11, K_x ``stiffness`` N/m, K_v ``damping`` N s/m, K_aK_F
    ``force_gain`` A/N) is already holding the restoring force K_x x: the chambers carry it
    (:func:`held_state`) and the spool is at null, so the release is a pure initial-condition
    response x(0) = displacement, v(0) = 0.
    """
    controller = ImpedanceController(Step(0.0), stiffness=stiffness, force_gain=force_gain,
                                     damping=damping)
    initial = held_state(actuator, displacement, -stiffness * displacement)
    return Simulation(actuator, payload, controller, initial)


def _setting_label(stiffness_lbf_ft: float, damping_lbf_s_ft: float) -> str:
    return f"K_x = {stiffness_lbf_ft:g} lbf/ft, K_v = {damping_lbf_s_ft:g} lbf s/ft"


def _setting_key(stiffness_lbf_ft: float, damping_lbf_s_ft: float) -> str:
    return f"kx{stiffness_lbf_ft:g}_kv{damping_lbf_s_ft:g}"


def _response_metrics(key: str, label: str, fit: SecondOrderFit, apparent: SecondOrderFit,
                      stiffness: float, damping: float, linear: tuple[float, float]
                      ) -> list[Metric]:
    source = "Sec. 5.5.2, p. 96: 'very nearly like a simple second order spring-mass-damper'"
    prefix = f"fig5_6.{key}"
    linear_words = (f"the linear model's dominant pair (spool lag included) gives "
                    f"K = {_lbf_ft(linear[0]):.4g} lbf/ft, B = {_lbf_s_ft(linear[1]):.3g} "
                    "lbf s/ft with M = M_L")
    return [
        _metric(f"{prefix}.fitted_stiffness", fit.stiffness, "N/m", "lbf/ft", source,
                expected=stiffness,
                expected_formula="the commanded K_x (eq. 5.13: the port is a spring K_x)",
                note=f"{label}: K = M_L omega_n^2 of the fitted free response with "
                f"M = M_L = 0.32 slug; {linear_words}"),
        _metric(f"{prefix}.fitted_damping", fit.damping, "N*s/m", "lbf*s/ft", source,
                expected=damping,
                expected_formula="the commanded K_v + b_L (eq. 5.13, b_L = 0)",
                note=f"{label}: B = 2 zeta omega_n M_L; the actuator's own damping b = 5.75 "
                "lbf s/ft lies inside the force loop and is largely cancelled; what is left, "
                "and the Coulomb friction, add to B"),
        Metric(f"{prefix}.fit_relative_rms_error", fit.relative_rms_error, "1", source,
               note=f"{label}: RMS of (response - fitted second order) over the largest "
                    "excursion from rest"),
        _metric(f"{prefix}.apparent_mass", apparent.mass, "kg", "slug", source,
                expected=_payload().mass,
                expected_formula="M_L = 0.32 slug, the payload (Table 4-I): eq. 5.13 leaves "
                "it alone",
                note=f"{label}: M = K_x/omega_n^2, the moving mass that the fitted frequency "
                "implies if the stiffness is the commanded one; eq. 5.13 leaves M_L alone"),
    ]


def _families(settings: tuple[tuple[float, float], ...]) -> dict[str, list[str]]:
    """The runs grouped as the figure shows them: K_x varied at one K_v, K_v at one K_x."""
    stiffnesses = [kx for kx, _ in settings]
    dampings = [kv for _, kv in settings]
    common_kv = max(set(dampings), key=dampings.count)
    common_kx = max(set(stiffnesses), key=stiffnesses.count)
    return {
        f"stiffness varied, K_v = {common_kv:g} lbf s/ft": [
            _setting_label(kx, kv) for kx, kv in settings if kv == common_kv],
        f"damping varied, K_x = {common_kx:g} lbf/ft": [
            _setting_label(kx, kv) for kx, kv in settings if kx == common_kx],
    }


def initial_condition_responses(
    settings: tuple[tuple[float, float], ...] = RESPONSE_SETTINGS,
    force_gain: float = RESPONSE_FORCE_GAIN,
) -> Reproduction:
    """Fig. 5-6: released-payload responses at several (K_x, K_v) [lbf/ft, lbf s/ft], each
    with its fitted mass-spring-damper."""
    actuator, payload = stand_in_actuator(), _payload()
    lp = linearize(actuator, payload)
    sims, labels = [], []
    for stiffness_lbf_ft, damping_lbf_s_ft in settings:
        stiffness, damping = _si(stiffness_lbf_ft, "lbf/ft"), _si(damping_lbf_s_ft, "lbf*s/ft")
        sims.append(release_simulation(actuator, payload, stiffness, damping, force_gain))
        labels.append((stiffness_lbf_ft, damping_lbf_s_ft, stiffness, damping))
    results = run_batch(sims, RESPONSE_DURATION, recording=Recording(interval=1e-3))
    runs, fits, metrics, linear = {}, {}, [], {}
    for (kx_t, kv_t, stiffness, damping), result in zip(labels, results, strict=True):
        label = _setting_label(kx_t, kv_t)
        fit = fit_free_response(result.time, result["position"], mass=payload.mass)
        apparent = fit_free_response(result.time, result["position"], stiffness=stiffness)
        limit = critical_force_gain(lp, stiffness, damping, spool_dynamics=True)
        linear[label] = dominant_equivalent(lp, stiffness, damping, force_gain)
        runs[label], fits[label] = result, fit
        metrics += _response_metrics(_setting_key(kx_t, kv_t), label, fit, apparent,
                                     stiffness, damping, linear[label])
        metrics.append(_metric(
            f"fig5_6.{_setting_key(kx_t, kv_t)}.critical_force_gain", limit.gain, "A/N",
            "mA/lbf", "Sec. 5.5.2, p. 96: 'all well within the system's stability limits'",
            note=f"{label}: linear model (spool lag included); infinite = stable at every "
            f"force gain; the runs use {_milliamp_per_lbf(force_gain):.3g} mA/lbf",
        ))
    return Reproduction(
        "fig5_6", "Initial condition responses of the impedance-controlled actuator",
        "Figure 5-6: Initial condition response of the impedance controlled actuator.",
        "The 10 lb (0.32 slug) payload rigidly on the ram is held 1 in from the set-point by "
        "the controller's own restoring force and released at rest; the non-linear model "
        "(thesis1983 with friction, damper removed) stands in for the hardware. Dashed: the "
        "mass-spring-damper fitted to each response with M = M_L (eq. 5.13), whose K and B "
        "are compared with the commanded K_x and K_v. (The caption printed in the text body "
        "reads 'Figure 5-8'; the List of Figures numbers it 5-6.)",
        runs=runs, metrics=metrics,
        data=ReleaseResponses(fits, linear, _families(settings)),
        settings={
            "actuator": f"{THESIS_SET}, damper removed, friction kept",
            "payload": "0.32 slug (Table 4-I M_L), rigid",
            "release": "held 1 in from x_set = 0 with the spool at null, released at rest",
            "force gain": f"K_aK_F = {_milliamp_per_lbf(force_gain):.3g} mA/lbf "
                          f"(k_f = {dimensionless_force_gain(actuator, force_gain):.3g})",
        },
    )


# ----- bungee tracking ------------------------------------------------------------------


def tracking_simulation(
    actuator: ActuatorParameters,
    stiffness: float,
    damping: float,
    force_gain: float,
    environment_stiffness: float = BUNGEE_STIFFNESS,
    rest_position: float = BUNGEE_REST_POSITION,
    amplitude: float = SETPOINT_AMPLITUDE,
    frequency: float = SETPOINT_FREQUENCY,
) -> Simulation:
    """The payload on a bungee (``environment_stiffness`` N/m, unstretched at
    ``rest_position`` m) following x_set = ``amplitude`` sin(2 pi ``frequency`` t) [m, Hz].

    It starts at rest where controller and bungee balance with x_set = 0: the static
    K_x (x_set - x) = K_e (x - x_e) at x = K_e x_e/(K_x + K_e), the force in the chambers.
    """
    payload = load_payload(THESIS_SET)
    load = TetheredPayload(mass=payload.mass, stiffness=environment_stiffness,
                           rest_position=rest_position, damping=payload.damping)
    controller = ImpedanceController(Sine(amplitude=amplitude, frequency=frequency),
                                     stiffness=stiffness, force_gain=force_gain,
                                     damping=damping)
    start = environment_stiffness * rest_position / (stiffness + environment_stiffness)
    bungee_force = environment_stiffness * (start - rest_position)
    return Simulation(actuator, load, controller, held_state(actuator, start, bungee_force))


@dataclass(frozen=True)
class Tracking(FigureData):
    """Tracking against a bungee: the error/force relation of each setting."""

    summaries: dict[str, TrackingSummary]
    """The fitted quasi-static relation of each run, by the run's label."""
    static_stiffness: dict[str, float]
    """The linear model's F_ext/x at s = 0 [N/m] for each run's setting (eq. 5.12), drawn as
    the dotted slope 1/K_static."""
    limit: StabilityLimit
    """The stiff setting's stability limit against K_aK_F [A/N], bungee included."""


@dataclass(frozen=True)
class TrackingSummary:
    """The quasi-static relation of p. 97 measured on a tracking run, SI.

    ``stiffness_from_slope`` is 1/a of the least-squares fit x_set - x = a F_td + c v + d:
    the stiffness the environment feels, K_x if K_x (x_set - x) = F_td + K_v v holds.
    """

    stiffness_from_slope: float
    """1/a [N/m]."""
    peak_error: float
    """Largest |x_set - x| [m]."""
    peak_force: float
    """Largest |F_td| [N]."""
    rms_residual: float
    """RMS of the error the fit does not explain [m]."""


def summarize_tracking(result: SimulationResult, skip: float = TRACKING_SKIP) -> TrackingSummary:
    """Fit x_set - x against the interaction force F_td and the velocity after ``skip`` s."""
    t = np.asarray(result.time)
    keep = t >= skip
    if np.count_nonzero(keep) < 10:
        raise ParameterError("skip", skip, "leaves fewer than 10 samples of the run to fit")
    error = (np.asarray(result["command"]) - np.asarray(result["position"]))[keep]
    force = np.asarray(result["sensor_force"])[keep]
    velocity = np.asarray(result["velocity"])[keep]
    columns = np.column_stack([force, velocity, np.ones_like(force)])
    coefficients, *_ = np.linalg.lstsq(columns, error, rcond=None)
    residual = error - columns @ coefficients
    return TrackingSummary(
        stiffness_from_slope=1.0 / coefficients[0],
        peak_error=float(np.max(np.abs(error))),
        peak_force=float(np.max(np.abs(force))),
        rms_residual=float(np.sqrt(np.mean(residual**2))),
    )


def environment_loop_transfer_function(
    lp: LinearParameters, stiffness: float, damping: float, environment_stiffness: float
) -> control.TransferFunction:
    """L(s) of 1 + K_aK_F L = 0 [N/A] for the impedance loop (K_x N/m, K_v N s/m) with a
    spring ``environment_stiffness`` K_e [N/m] from the payload to ground, spool lag included:
    the plant's F_ext = -K_e x closed first, then the bracket K_x x + K_v v + F_td read."""
    plant = open_loop(lp, spool_dynamics=True)
    force_in, position = plant.B[:, [1]], plant.C[[0]]
    a = plant.A - environment_stiffness * force_in @ position
    sensor = plant.C[2] - environment_stiffness * plant.D[2, 1] * plant.C[0]
    bracket = stiffness * plant.C[0] + damping * plant.C[1] + sensor
    loop = control.ss(a, plant.B[:, [0]], bracket.reshape(1, -1), [[0.0]])
    return to_transfer_function(loop)


def _tracking_settings(lp: LinearParameters):
    """{name: (K_x N/m, K_v N s/m, K_aK_F A/N)} and the stiff setting's StabilityLimit."""
    stiff_k, stiff_b = _si(STIFF_TRACKING[0], "lbf/ft"), _si(STIFF_TRACKING[1], "lbf*s/ft")
    limit = critical_gain(
        environment_loop_transfer_function(lp, stiff_k, stiff_b, BUNGEE_STIFFNESS))
    settings = {
        "stiff": (stiff_k, stiff_b, _STIFF_GAIN_MARGIN * limit.gain),
        "compliant": (_si(COMPLIANT_TRACKING[0], "lbf/ft"),
                      _si(COMPLIANT_TRACKING[1], "lbf*s/ft"),
                      _si(COMPLIANT_TRACKING[2], "mA/lbf")),
    }
    return settings, limit


def _tracking_metrics(name: str, label: str, summary: TrackingSummary, predicted: float,
                      stiffness: float) -> list[Metric]:
    source = ("Sec. 5.5.2, p. 97: 'the product of the position error and the actuator "
              "stiffness' and the interaction force")
    prefix = f"tracking_5_5_2.{name}"
    return [
        _metric(f"{prefix}.stiffness_from_error_force_slope", summary.stiffness_from_slope,
                "N/m", "lbf/ft", source, expected=stiffness,
                expected_formula="the commanded K_x, as K_x (x_set - x) = F_td asks (p. 97)",
                note=f"{label}: 1/slope of x_set - x against F_td (a velocity term fitted "
                "beside it); the linear "
                f"model's static stiffness K_x G_o K_aK_F/(C_1 + G_o K_aK_F) is "
                f"{_lbf_ft(predicted):.4g} lbf/ft (the piston leakage C_1 softens the port "
                "at a small force gain)"),
        _metric(f"{prefix}.static_stiffness_linear", predicted, "N/m", "lbf/ft",
                "eq. 5.12 at s = 0", expected=stiffness,
                expected_formula="the commanded K_x",
                note=f"{label}: the linear model's F_ext/x at s = 0 "
                "(phact.analysis.linear.impedance.static_stiffness)"),
        _metric(f"{prefix}.peak_position_error", summary.peak_error, "m", "in", source,
                note=f"{label}: largest |x_set - x| after the start-up"),
        _metric(f"{prefix}.peak_interaction_force", summary.peak_force, "N", "lbf", source,
                note=f"{label}: largest |F_td|"),
    ]


def bungee_tracking() -> Reproduction:
    """Sec. 5.5.2, p. 97: tracking a slow set-point against a bungee, stiff and compliant."""
    actuator = stand_in_actuator()
    lp = linearize(actuator, _payload())
    settings, limit = _tracking_settings(lp)
    sims = [tracking_simulation(actuator, *gains) for gains in settings.values()]
    results = run_batch(sims, TRACKING_DURATION, recording=Recording(interval=1e-2))
    runs, summaries, static, metrics = {}, {}, {}, []
    for (name, (stiffness, damping, gain)), result in zip(settings.items(), results,
                                                           strict=True):
        label = (f"{name}: K_x = {_lbf_ft(stiffness):.4g} lbf/ft, K_v = "
                 f"{_lbf_s_ft(damping):.3g} lbf s/ft, "
                 f"K_aK_F = {_milliamp_per_lbf(gain):.3g} mA/lbf")
        summary = summarize_tracking(result)
        runs[label], summaries[label] = result, summary
        static[label] = predicted = static_stiffness(lp, stiffness, damping, gain)
        metrics += _tracking_metrics(name, label, summary, predicted, stiffness)
    metrics.append(_metric(
        "tracking_5_5_2.stiff.critical_force_gain", limit.gain, "A/N", "mA/lbf",
        "Sec. 5.5.2, p. 97: 'tuning the actuator stiffness as high as stability will allow "
        "(2050 lbf/ft)'",
        note=f"linear model with the bungee, spool lag included, K_x = 2050 lbf/ft, K_v = "
        f"{STIFF_TRACKING[1]:g} lbf s/ft: 2050 lbf/ft is stable below this force gain; the "
        f"run uses {_STIFF_GAIN_MARGIN:g} of it",
    ))
    return Reproduction(
        "tracking_5_5_2", "Tracking a slow set-point against a bungee cord",
        "Section 5.5.2, p. 97: tracking with a bungee cord between payload and ground (no "
        "figure in the text)",
        "The payload on the ram is tied to ground by a 100 lbf/ft bungee (unstretched 1 in "
        "behind centre) and the set-point moves as 2 in sin(2 pi 0.05 Hz t). Stiff: 2050 "
        "lbf/ft, the text's highest stable stiffness, at half the linear model's critical "
        "force gain; compliant: 50 lbf/ft. Right: the position error against the interaction "
        "force, with lines of slope 1/K_x: quasi-statically K_x (x_set - x) = F_td = "
        "K_e (x - x_e). At the stiff setting's small force gain the piston leakage makes the "
        "port softer than K_x (eq. 5.12 at s = 0), and the slope follows that. The text's "
        "sentence says the product of error and actuator stiffness is the bungee force at "
        "zero error less the actual interaction force; statics gives K_e, not K_x, times the "
        "error for that difference.",
        runs=runs, metrics=metrics,
        data=Tracking(summaries, static, limit),
        settings={
            "bungee": f"K_e = {_lbf_ft(BUNGEE_STIFFNESS):g} lbf/ft, x_e = "
                      f"{convert(BUNGEE_REST_POSITION, 'm', 'in'):g} in",
            "set-point": f"{convert(SETPOINT_AMPLITUDE, 'm', 'in'):g} in sine at "
                         f"{SETPOINT_FREQUENCY:g} Hz",
            "actuator": f"{THESIS_SET}, damper removed, friction kept; 0.32 slug payload",
        },
    )
