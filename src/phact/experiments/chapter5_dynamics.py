"""Section 5.5.2's dynamic tests of the impedance-controlled actuator: Figs. 5-6 to 5-8, tracking.

The non-linear model stands in for the lost hardware traces: the thesis1983 set with its
Coulomb friction and the damper removed (sec. 6.2.3.1: the actuator-side damper only degrades
force control; as for the loci of Figs. 5-5 and 6-1), driven by the impedance law of eq. 5.11
(``phact.control.impedance.ImpedanceController``). Where the text gives no setting (it gives
none of the gains, displacements or velocities), the choices are the module's constants below,
each checked against the linear model's stability limits (``phact.analysis.impedance_linear``).

- Fig. 5-6: the 10 lb payload rigidly on the ram, held 1 in from the set-point by the
  controller's own restoring force and released; the equivalent mass-spring-damper is fitted
  to each response (``phact.analysis.second_order_fit``).
- Tracking (no figure number, p. 97): the payload tied to ground by a bungee, the set-point
  moved slowly; the position error times K_x is the interaction force.
- Figs. 5-7 and 5-8: a free 0.53 slug mass strikes the ram through the load cell's stiffness;
  the open-loop air spring and the impedance controller at the same stiffness catch it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from phact.analysis.laws.air_spring import model_stiffness
from phact.analysis.linear.impedance import (
    critical_force_gain,
    impedance_closed_loop,
    static_stiffness,
)
from phact.analysis.linear.linearize import linearize
from phact.analysis.linear.stability import critical_gain
from phact.analysis.testbench.energy import mechanical_energy
from phact.analysis.testbench.second_order_fit import SecondOrderFit, fit_free_response
from phact.control import Controller, OpenLoop
from phact.control.impedance import ImpedanceController
from phact.engine import Recording
from phact.errors import ParameterError
from phact.experiments.base import Metric, Reproduction
from phact.experiments.base import thesis_metric as _metric
from phact.loads import RigidPayload
from phact.loads.free_mass import FreeMass
from phact.loads.tethered import TetheredPayload
from phact.model.linear import open_loop, to_transfer_function
from phact.model.orifice import NULL_PRESSURE_FRACTION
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
    "APPROACH_SPEED",
    "BUNGEE_REST_POSITION",
    "BUNGEE_STIFFNESS",
    "CATCH_FORCE_GAINS",
    "CATCH_MASS",
    "CONTACT_DAMPING_RATIO",
    "CONTACT_STIFFNESS",
    "RELEASE_DISPLACEMENT",
    "RESPONSE_FORCE_GAIN",
    "RESPONSE_SETTINGS",
    "CatchSummary",
    "TrackingSummary",
    "bungee_tracking",
    "catch_impedance",
    "catch_open_loop",
    "catch_simulation",
    "contact_damping_at_ratio",
    "dominant_equivalent",
    "environment_loop_transfer_function",
    "held_state",
    "initial_condition_responses",
    "release_simulation",
    "summarize_catch",
    "summarize_tracking",
    "tracking_simulation",
]



def _si(value: float, unit: str) -> float:
    return convert(value, unit, {"lbf/ft": "N/m", "lbf*s/ft": "N*s/m", "mA/lbf": "A/N",
                                 "in": "m", "ft/s": "m/s", "slug": "kg", "lbf/in": "N/m"}[unit])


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

CATCH_MASS = _si(0.53, "slug")
"""Sec. 5.5.2, p. 98: "the free mass (0.53 slugs)"."""

APPROACH_SPEED = _si(1.0, "ft/s")
"""The free mass's speed toward the ram, 1 ft/s (0.305 m/s; the text gives none): the air
spring stops it in about 0.26 in, well inside the 5 in half stroke."""

CONTACT_STIFFNESS = _si(500.0 / 0.005, "lbf/in")
"""The load cell's stiffness, 500 lbf at its 0.005 in maximum deflection (Section 2.4, the
Lebow 3132): 1.75e7 N/m."""

CONTACT_DAMPING_RATIO = 0.3
"""Damping of the mass-on-load-cell contact as a fraction of critical for the ram and the
mass on it, 2 zeta sqrt(k_c m M/(m + M)): a coefficient of restitution of about 0.37, a hard
but not elastic metal contact (the text gives none; zero would leave the contact chattering)."""

CONTACT_GAP = 1e-3
"""The mass starts 1 mm from the load cell, so the impact comes at about 3.3 ms."""

CATCH_DURATION = 0.3
CATCH_RECORD_INTERVAL = 2e-5
"""20 us samples: about 30 per contact of 0.65 ms, so the recorded spike is within 1 %."""

CATCH_FORCE_GAINS = (_si(0.1, "mA/lbf"), _si(1.0, "mA/lbf"))
"""Fig. 5-8's "different force gains", K_aK_F = 0.1 and 1.0 mA/lbf (k_f = 1.35 and 13.5):
a moderate one, stable with or without the mass, and a large one, beyond the linear model's
limit at this stiffness without velocity feedback (about 0.35 mA/lbf)."""


# ----- shared pieces --------------------------------------------------------------------


def _actuator() -> ActuatorParameters:
    """The thesis rig without its damper, friction kept: the stand-in for the hardware."""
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

    The load pressure P_L - P_R = F/A_p is split evenly about the null pressure (80 % of
    supply), as a critically lapped valve builds it by filling one chamber and emptying the
    other; the spool is at null. Raises ParameterError if a chamber would leave the range
    between atmospheric and supply pressure.
    """
    mean = NULL_PRESSURE_FRACTION * actuator.supply_pressure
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
                thesis=stiffness,
                note=f"{label}: K = M_L omega_n^2 of the fitted free response with "
                f"M = M_L = 0.32 slug; thesis column: the commanded K_x (eq. 5.13); "
                f"{linear_words}"),
        _metric(f"{prefix}.fitted_damping", fit.damping, "N*s/m", "lbf*s/ft", source,
                thesis=damping,
                note=f"{label}: B = 2 zeta omega_n M_L; thesis column: K_v + b_L (eq. 5.13, "
                "b_L = 0): the actuator's own damping b = 5.75 lbf s/ft lies inside the force "
                "loop and is largely cancelled; what is left, and the Coulomb friction, add "
                "to B"),
        Metric(f"{prefix}.fit_relative_rms_error", fit.relative_rms_error, "1", source,
               note=f"{label}: RMS of (response - fitted second order) over the largest "
                    "excursion from rest"),
        _metric(f"{prefix}.apparent_mass", apparent.mass, "kg", "slug", source,
                thesis=_payload().mass,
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
    actuator, payload = _actuator(), _payload()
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
        data={"fits": fits, "linear_equivalent": linear, "release": RELEASE_DISPLACEMENT,
              "families": _families(settings)},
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
                "N/m", "lbf/ft", source, thesis=stiffness,
                note=f"{label}: 1/slope of x_set - x against F_td (a velocity term fitted "
                "beside it); thesis column: K_x, as K_x (x_set - x) = F_td asks; the linear "
                f"model's static stiffness K_x G_o K_aK_F/(C_1 + G_o K_aK_F) is "
                f"{_lbf_ft(predicted):.4g} lbf/ft (the piston leakage C_1 softens the port "
                "at a small force gain)"),
        _metric(f"{prefix}.static_stiffness_linear", predicted, "N/m", "lbf/ft",
                "eq. 5.12 at s = 0", thesis=stiffness,
                note=f"{label}: the linear model's F_ext/x at s = 0 "
                "(phact.analysis.impedance_linear.static_stiffness)"),
        _metric(f"{prefix}.peak_position_error", summary.peak_error, "m", "in", source,
                note=f"{label}: largest |x_set - x| after the start-up"),
        _metric(f"{prefix}.peak_interaction_force", summary.peak_force, "N", "lbf", source,
                note=f"{label}: largest |F_td|"),
    ]


def bungee_tracking() -> Reproduction:
    """Sec. 5.5.2, p. 97: tracking a slow set-point against a bungee, stiff and compliant."""
    actuator = _actuator()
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
        data={"summaries": summaries, "limit": limit, "static_stiffness": static},
        settings={
            "bungee": f"K_e = {_lbf_ft(BUNGEE_STIFFNESS):g} lbf/ft, x_e = "
                      f"{convert(BUNGEE_REST_POSITION, 'm', 'in'):g} in",
            "set-point": f"{convert(SETPOINT_AMPLITUDE, 'm', 'in'):g} in sine at "
                         f"{SETPOINT_FREQUENCY:g} Hz",
            "actuator": f"{THESIS_SET}, damper removed, friction kept; 0.32 slug payload",
        },
    )


# ----- Figs. 5-7 and 5-8: catching a mass -----------------------------------------------


def contact_damping_at_ratio(actuator: ActuatorParameters, mass: float = CATCH_MASS,
                             ratio: float = CONTACT_DAMPING_RATIO,
                             stiffness: float = CONTACT_STIFFNESS) -> float:
    """The contact's damping [N s/m] at ``ratio`` of critical, 2 zeta sqrt(k_c m M/(m + M))."""
    reduced = actuator.actuator_mass * mass / (actuator.actuator_mass + mass)
    return 2.0 * ratio * math.sqrt(stiffness * reduced)


def catch_simulation(
    actuator: ActuatorParameters,
    controller: Controller,
    approach_speed: float = APPROACH_SPEED,
    mass: float = CATCH_MASS,
    contact_stiffness: float = CONTACT_STIFFNESS,
    contact_damping: float | None = None,
) -> Simulation:
    """A free ``mass`` [kg] moving at ``approach_speed`` [m/s] toward the ram at rest, centred,
    chambers at the null pressure; ``controller`` drives the valve (e.g. ``OpenLoop`` at zero
    current). The mass starts ``CONTACT_GAP`` from the load cell on the +x side; the contact
    is ``contact_stiffness`` [N/m] with ``contact_damping`` [N s/m] (default: the
    ``CONTACT_DAMPING_RATIO`` of critical, :func:`contact_damping_at_ratio`)."""
    if not math.isfinite(approach_speed) or approach_speed <= 0.0:
        raise ParameterError("approach_speed", approach_speed,
                             "must be a positive speed toward the ram, m/s (e.g. 0.3)")
    damping = (contact_damping_at_ratio(actuator, mass, stiffness=contact_stiffness)
               if contact_damping is None else contact_damping)
    load = FreeMass(mass=mass, position=CONTACT_GAP, velocity=-approach_speed,
                    contact_stiffness=contact_stiffness, contact_damping=damping, side=1)
    return Simulation(actuator, load, controller, InitialState.at_null(actuator))


@dataclass(frozen=True)
class CatchSummary:
    """What a catch did, SI: forces, travel, impacts and the energy the mass took away."""

    peak_force: float
    """Largest interaction force F_td (the spike at impact) [N]."""
    peak_displacement: float
    """Farthest the ram was pushed from where it started [m]."""
    impact_times: tuple[float, ...]
    """Times at which the mass and the load cell came into contact [s]."""
    impact_speeds: tuple[float, ...]
    """Closing speed of mass and ram at each contact's first sample [m/s]."""
    impact_peaks: tuple[float, ...]
    """Largest interaction force of each contact [N]: the spike each impact makes."""
    separation_time: float
    """When the last contact ended [s] (NaN if still in contact at the end)."""
    energy_returned: float
    """Kinetic energy the mass leaves with over what it came with [-] (NaN if in contact)."""
    departure_velocity: float
    """The mass's velocity at the end, + away from the ram [m/s]."""
    energy_lost: float
    """Initial minus final total mechanical energy (``phact.analysis.energy``) [J]."""

    @property
    def impacts(self) -> int:
        """Number of contact onsets."""
        return len(self.impact_times)


def summarize_catch(result: SimulationResult) -> CatchSummary:
    """Impacts, spike, travel and energy of a catch run (a ``FreeMass`` load)."""
    load = result.simulation.load
    if not isinstance(load, FreeMass):
        raise ParameterError("result.simulation.load", type(load).__name__,
                             "must be a FreeMass: only a free mass can be caught")
    t = np.asarray(result.time)
    x = np.asarray(result["position"])
    compression = load.side * (x - np.asarray(result["mass_position"]))
    touching = compression > 0.0
    onsets = np.nonzero(touching[1:] & ~touching[:-1])[0] + 1
    if touching[0]:
        onsets = np.concatenate([[0], onsets])
    ends = np.nonzero(~touching[1:] & touching[:-1])[0] + 1
    in_contact_at_end = bool(touching[-1])
    force = np.asarray(result["sensor_force"])
    closing = load.side * (np.asarray(result["velocity"]) - np.asarray(result["mass_velocity"]))
    bounds = [*onsets[1:], t.size]
    departure = load.side * float(result["mass_velocity"][-1])
    incoming = load.kinetic_energy()
    energy = mechanical_energy(result).total
    return CatchSummary(
        peak_force=float(np.max(force)),
        peak_displacement=float(np.max(np.abs(x - x[0]))),
        impact_times=tuple(float(v) for v in t[onsets]),
        impact_speeds=tuple(float(v) for v in closing[onsets]),
        impact_peaks=tuple(float(np.max(force[a:b])) for a, b in zip(onsets, bounds,
                                                                      strict=True)),
        separation_time=math.nan if in_contact_at_end or ends.size == 0 else float(t[ends[-1]]),
        energy_returned=math.nan if in_contact_at_end
        else 0.5 * load.mass * departure**2 / incoming,
        departure_velocity=departure,
        energy_lost=float(energy[0] - energy[-1]),
    )


def _catch_metrics(key: str, label: str, summary: CatchSummary, source: str) -> list[Metric]:
    prefix = f"{key}.{label}" if label else key
    impacts = "; ".join(
        f"{1e3 * t:.1f} ms at {convert(v, 'm/s', 'ft/s'):.2f} ft/s, "
        f"{convert(f, 'N', 'lbf'):.0f} lbf"
        for t, v, f in list(zip(summary.impact_times, summary.impact_speeds,
                                summary.impact_peaks, strict=True))[:6])
    return [
        _metric(f"{prefix}.peak_force", summary.peak_force, "N", "lbf", source,
                note="the spike as the ram, piston and load cell are accelerated by the impact"),
        _metric(f"{prefix}.peak_displacement", summary.peak_displacement, "m", "in", source,
                note="farthest the mass pushed the ram"),
        Metric(f"{prefix}.impacts", float(summary.impacts), "1", source,
               note=f"contact onsets (time, closing speed, spike): {impacts}"),
        _metric(f"{prefix}.reimpact_peak_force",
                max(summary.impact_peaks[1:], default=0.0), "N", "lbf", source,
                note="largest spike of the impacts after the first: the ram bounced or "
                "'jumped' ahead of the mass and was struck again"),
        Metric(f"{prefix}.energy_returned", summary.energy_returned, "1", source,
               note="kinetic energy the mass leaves with over what it came with "
               f"(departing at {convert(summary.departure_velocity, 'm/s', 'ft/s'):.3g} ft/s)"),
    ]


def _catch_settings(actuator: ActuatorParameters) -> dict[str, str]:
    return {
        "actuator": f"{THESIS_SET}, damper removed, friction kept; ram centred, chambers at "
                    "80 % of supply",
        "mass": f"{convert(CATCH_MASS, 'kg', 'slug'):g} slug at "
                f"{convert(APPROACH_SPEED, 'm/s', 'ft/s'):g} ft/s toward the ram",
        "contact": f"load cell {convert(CONTACT_STIFFNESS, 'N/m', 'lbf/in'):.4g} lbf/in, "
                   f"{CONTACT_DAMPING_RATIO:g} of critical damping "
                   f"({contact_damping_at_ratio(actuator):.4g} N s/m)",
    }


def catch_open_loop() -> Reproduction:
    """Fig. 5-7: the sealed, open-loop air spring catches the free mass."""
    actuator = _actuator()
    result = catch_simulation(actuator, OpenLoop(Step(0.0))).run(
        CATCH_DURATION, recording=Recording(interval=CATCH_RECORD_INTERVAL))
    summary = summarize_catch(result)
    natural = model_stiffness(actuator)
    source = "Sec. 5.5.2, p. 99 (Fig. 5-7)"
    metrics = [
        *_catch_metrics("fig5_7", "", summary, source),
        _metric("fig5_7.natural_stiffness", natural, "N/m", "lbf/ft",
                "Sec. 5.2.1, eq. 5.3 with the model's k P_av",
                note="A_p^2/C_air = 2 k P_av A_p^2/V*: the air spring the mass meets (eq. 5.3 "
                "at the 100 psia chamber pressure instead of P_av = 80 psia: 648 lbf/ft)"),
    ]
    return Reproduction(
        "fig5_7", "The open-loop actuator catching a mass",
        "Figure 5-7: Open-loop actuator catching a mass.",
        "A free 0.53 slug mass at 1 ft/s strikes the load cell of the open-loop actuator "
        "(zero current: the critically lapped spool at null seals the chambers). The force "
        "spikes as the ram, piston and load cell are accelerated, the two masses then move "
        "together on the air spring and part when the ram, slowed by friction and damping "
        "near its equilibrium, can no longer keep up with the mass.",
        runs={"open loop (zero current)": result}, metrics=metrics,
        data={"summaries": {"open loop (zero current)": summary},
              "approach_speed": APPROACH_SPEED},
        settings=_catch_settings(actuator),
    )


def catch_impedance(force_gains: tuple[float, ...] = CATCH_FORCE_GAINS) -> Reproduction:
    """Fig. 5-8: the impedance controller, tuned to the natural stiffness with K_v = 0,
    catches the same mass at each force gain [A/N]."""
    actuator = _actuator()
    stiffness = model_stiffness(actuator)
    free_ram = linearize(actuator)
    with_mass = linearize(actuator, RigidPayload(mass=CATCH_MASS))
    sims, labels = [], []
    for gain in force_gains:
        controller = ImpedanceController(Step(0.0), stiffness=stiffness, force_gain=gain)
        sims.append(catch_simulation(actuator, controller))
        labels.append(f"K_aK_F = {_milliamp_per_lbf(gain):.3g} mA/lbf")
    results = run_batch(sims, CATCH_DURATION, recording=Recording(interval=CATCH_RECORD_INTERVAL))
    runs, summaries, metrics = {}, {}, []
    source = "Sec. 5.5.2, pp. 99-100 (Fig. 5-8)"
    for label, gain, result in zip(labels, force_gains, results, strict=True):
        summary = summarize_catch(result)
        runs[label], summaries[label] = result, summary
        key = f"kf{_milliamp_per_lbf(gain):.3g}".replace(".", "p")  # dots split metric names
        metrics += _catch_metrics("fig5_8", key, summary, source)
    for name, lp in (("free_ram", free_ram), ("with_mass", with_mass)):
        limit = critical_force_gain(lp, stiffness, 0.0, spool_dynamics=True)
        words = ("the ram alone (after the mass has left)" if name == "free_ram"
                 else "the ram carrying the 0.53 slug mass rigidly")
        metrics.append(_metric(
            f"fig5_8.critical_force_gain_{name}", limit.gain, "A/N", "mA/lbf",
            "Sec. 5.5.2, p. 100: the large gain 'actually degrades performance'",
            note=f"linear model, spool lag included, K_x = {_lbf_ft(stiffness):.4g} lbf/ft, "
            f"K_v = 0, {words}",
        ))
    return Reproduction(
        "fig5_8", "The impedance-controlled actuator catching a mass",
        "Figure 5-8: Impedance controlled actuator catching a mass.",
        "The same catch with the impedance controller at the open loop's natural stiffness "
        f"({_lbf_ft(stiffness):.0f} lbf/ft), no velocity feedback, at a moderate and a large "
        "force gain. The spike is set by the load cell and the ram's mass within 0.7 ms, "
        "faster than the 8 ms spool can answer, so the force loop cannot lower it (the text "
        "reports it 'slightly' lower). In both runs, as in the open loop, the ram is thrown "
        "ahead of the mass and struck again; at the large gain the ram stays away longer "
        "(second impact at 12.5 ms instead of 8.6 ms) but is struck more softly, so the "
        "model shows the text's 'jump' only weakly. The large gain lies beyond the linear "
        "model's stability limit: it returns most of the energy and leaves the ram "
        "oscillating once the mass has gone.",
        runs=runs, metrics=metrics,
        data={"summaries": summaries, "approach_speed": APPROACH_SPEED,
              "stiffness": stiffness},
        settings={**_catch_settings(actuator),
                  "controller": f"K_x = {_lbf_ft(stiffness):.4g} lbf/ft (natural), K_v = 0"},
    )
