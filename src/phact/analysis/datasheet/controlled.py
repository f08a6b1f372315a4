"""The datasheet's controlled figures on the linear model: the impedance law of eq. 5.11.

The linear model of eqs. 4.3-4.5 with the spool, linearized at rest with the set's payload,
under the impedance law's inner force loop I = K_aK_F (F_d - F_td) and its outer law F_d =
K_x (x_set - x) - K_v v: the setting (a force gain below every limit, half the largest stable
K_x, zeta = 0.7), the force loop's stability limit (none where the loop's root locus never
crosses into the right half plane), the stiffest stable port and the largest stable damping,
the force and position bandwidths (-3 dB, python-control's ``bandwidth``), and the Z-width
(:mod:`phact.analysis.linear.passivity`), continuous and sampled. Sets whose parts the
linear model does not describe get the same figures from the compiled system
(:mod:`phact.analysis.testbench.compiled_sheet`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from phact.analysis.linear.impedance import impedance_closed_loop, port_static_stiffness
from phact.analysis.linear.passivity import (
    actuator_port,
    least_impedance,
    least_resistance,
    sampled_margin,
    z_width,
)
from phact.analysis.linear.port_figures import stability_edge
from phact.analysis.linear.stability import critical_gain
from phact.errors import ParameterError
from phact.model.linear import open_loop
from phact.parameters import ActuatorParameters, LinearParameters
from phact.validation import non_negative, positive

from .quantities import Quantity

__all__ = [
    "GAIN_MARGIN",
    "ROUND_OFF",
    "Settings",
    "blocked_force_loop",
    "controlled_quantities",
    "default_force_gain",
    "force_loop_transfer",
    "largest_stable",
    "settings",
    "stiffest",
    "z_width_maps",
]

GAIN_MARGIN = 2.0
"""The factor (6 dB) kept below every critical gain when a default setting is chosen."""

ROUND_OFF = 1e-9
"""A loop transfer's numerator term smaller than this share of its largest, at the fastest
pole's frequency, is the round-off of the state-space conversion, not a zero of the model."""

_SEARCH_DECADES = 6
"""How far above its start :func:`largest_stable` looks for an unstable setting, decades."""

Z_WIDTH_DECADES = 4
"""How many tenths of the force gain the Z-width is looked for at, where it has none."""


def blocked_force_loop(lp: LinearParameters, force_gain: float) -> control.StateSpace:
    """F_td/F_d of the force loop I = K_aK_F (F_d - F_td) with the ram blocked (x = v = 0).

    Eqs. 4.4-4.5 with v = 0: C_air dP_pl/dt = C_z z - C_1 P_pl, T dz/dt = -z + K_s I, and the
    sensor reads F_td = A_p P_pl (eq. 4.8 at rest). ``force_gain`` K_aK_F [A/N].
    """
    positive("force_gain", force_gain, "must be a positive force gain K_aK_F in A/N")
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    keep = [plant.state_labels.index("load_pressure"), plant.state_labels.index("spool_position")]
    A = plant.A[np.ix_(keep, keep)]
    B = plant.B[keep, 0:1]
    C = np.array([[lp.piston_area, 0.0]])
    return control.ss(A - force_gain * B @ C, force_gain * B, C, 0.0,
                      inputs="desired_force", outputs="sensor_force", name="blocked_force_loop")


def _stable(lp: LinearParameters, stiffness: float, damping: float, force_gain: float) -> bool:
    """Every pole of the impedance loop (with the spool) in the left half plane; with K_x = 0
    the position is free, and its integrator's pole at the origin is not an instability."""
    system = impedance_closed_loop(lp, stiffness, damping, force_gain, spool_dynamics=True)
    poles = np.sort_complex(system.poles())
    if stiffness == 0.0:
        poles = poles[np.argsort(np.abs(poles))][1:]
    return bool(np.max(np.real(poles)) < 0.0)


def largest_stable(
    lp: LinearParameters, force_gain: float, start: float, *, vary: str,
) -> float:
    """The largest K_x (``vary = "stiffness"``, K_v = 0) or K_v (``"damping"``, K_x = 0)
    keeping the impedance loop with the spool (eqs. 4.3-4.5, 5.11) stable at ``force_gain``,
    found by bisection in log from ``start`` (SI); ``math.inf`` if it stays stable over
    ``_SEARCH_DECADES`` decades, 0.0 if even ``start`` is unstable."""
    def stable(value: float) -> bool:
        gains = (value, 0.0) if vary == "stiffness" else (0.0, value)
        return _stable(lp, *gains, force_gain)

    return stability_edge(stable, start, _SEARCH_DECADES)


def stiffest(lp: LinearParameters, force_gain: float) -> float:
    """The static port stiffness F/x [N/m] at the largest stable K_x (K_v = 0) at
    ``force_gain``: K_x G_o K_aK_F/(C_1 + G_o K_aK_F) (eq. 5.12 at s = 0), read off the
    closed loop; ``math.inf`` if every K_x is stable."""
    top = largest_stable(lp, force_gain, 0.01 * lp.air_stiffness, vary="stiffness")
    if not math.isfinite(top) or top == 0.0:
        return top
    return port_static_stiffness(impedance_closed_loop(lp, top, 0.0, force_gain, True))


def default_force_gain(actuator: ActuatorParameters, lp: LinearParameters) -> tuple[float, str]:
    """(K_aK_F [A/N], why): the least of three limits.

    - C_air/(G_o T): the blocked force loop g/((C_air s + C_1)(T s + 1) + g) crosses over at
      the spool's corner 1/T, where its damping ratio is about 0.5 (a faster loop only
      rings on the spool's lag);
    - I*/F_stat: past it a force error of the stiction level alone asks for more than the
      rated current, and the valve saturates on friction;
    - half the pure force loop's critical gain with the payload free (6 dB of margin), where
      the linear model with the spool has one.
    """
    candidates = {
        "C_air/(G_o T): the blocked force loop's crossover at the spool's corner 1/T":
            lp.air_compliance / (lp.flow_gain * lp.spool_time_constant),
        "I*/F_stat: the rated current for a force error of the stiction level":
            actuator.rated_current / actuator.stiction if actuator.stiction > 0 else math.inf,
    }
    try:
        limit = critical_gain(force_loop_transfer(lp)).gain
    except ParameterError:  # no payload: the sensor reads nothing of the free ram's motion
        limit = math.inf
    candidates["half the force loop's critical gain, payload free"] = limit / GAIN_MARGIN
    why, gain = min(candidates.items(), key=lambda item: item[1])
    return gain, why


def force_loop_transfer(lp: LinearParameters) -> control.TransferFunction:
    """L(s) = F_td(s)/I(s) with the payload free: the pure force loop's loop transfer.

    The state-space model's conversion to polynomials leaves round-off where the model has
    no term (a -2e-12 s^3 beside 1.1e8 s^2 for thesis1983), which would put a spurious zero
    near 1e19 rad/s and with it a "limit" at 7e13 A/N; such terms (:data:`ROUND_OFF`) are
    dropped, so the loop keeps its true relative degree (two: its root locus's asymptotes
    stay in the left half plane, and the thesis's model has no limit, Sec. 4.4.2)."""
    plant = open_loop(lp, spool_dynamics=True, with_position=True)
    loop = control.ss2tf(plant[["sensor_force"], ["current"]])
    numerator = np.atleast_1d(np.squeeze(loop.num[0][0])).astype(float)
    denominator = np.atleast_1d(np.squeeze(loop.den[0][0])).astype(float)
    poles = np.abs(np.roots(denominator))
    scale = float(np.max(poles)) if poles.size and np.max(poles) > 0.0 else 1.0
    size = np.abs(numerator) * scale ** np.arange(numerator.size - 1, -1, -1.0)
    kept = np.where(size > ROUND_OFF * np.max(size), numerator, 0.0)
    kept = np.trim_zeros(kept, "f")
    return control.tf(kept if kept.size else [0.0], denominator)


def _bandwidth_hz(system: control.StateSpace) -> float:
    """python-control's -3 dB bandwidth [Hz] (its rad/s over 2 pi); inf if never reached."""
    value = float(control.bandwidth(system))
    return value / (2.0 * math.pi) if math.isfinite(value) else math.inf


def _relative_magnitude(system: control.StateSpace, frequency: np.ndarray) -> np.ndarray:
    response = system(2j * math.pi * frequency)
    return np.abs(np.asarray(response).reshape(-1)) / abs(float(np.real(system.dcgain())))


@dataclass(frozen=True)
class Settings:
    """The controller setting the controlled numbers are read at (SI), and why each."""

    force_gain: float
    stiffness: float
    damping: float
    why: dict[str, str]


def settings(actuator: ActuatorParameters, lp: LinearParameters, force_gain: float | None,
             stiffness: float | None, damping: float | None) -> Settings:
    """The setting the controlled numbers are read at: each given one as given (SI), else
    :func:`default_force_gain`, half the largest stable K_x (at most 100 times the air
    spring), and zeta = 0.7 of eq. 5.13's mass-spring-damper if that is stable, else 0."""
    why = {}
    if force_gain is None:
        force_gain, why["force_gain"] = default_force_gain(actuator, lp)
    else:
        positive("force_gain", force_gain, 'must be a positive K_aK_F in A/N, e.g. "2e-6 A/N"')
        why["force_gain"] = "given"
    if stiffness is None:
        top = largest_stable(lp, force_gain, 0.01 * lp.air_stiffness, vary="stiffness")
        stiffness = min(top / GAIN_MARGIN, 100.0 * lp.air_stiffness)
        why["stiffness"] = "half the largest stable K_x (linear model with the spool)"
    else:
        non_negative("stiffness", stiffness, "must be a stiffness K_x >= 0 in N/m")
        why["stiffness"] = "given"
    if damping is None:
        # The target of eq. 5.13 damped at zeta = 0.7 on the moving mass, if that is stable.
        damping = max(2.0 * 0.7 * math.sqrt(stiffness * lp.total_mass) - lp.payload_damping, 0.0)
        if not _stable(lp, stiffness, damping, force_gain):
            damping = 0.0
        why["damping"] = "zeta = 0.7 of eq. 5.13's mass-spring-damper, if stable, else 0"
    else:
        non_negative("damping", damping, "must be a damping K_v >= 0 in N s/m")
        why["damping"] = "given"
    return Settings(force_gain, stiffness, damping, why)


def controlled_quantities(lp: LinearParameters, setting: Settings, rate: float):
    """(the controlled group's quantities, the Z-width maps, the two magnitude curves, their
    frequencies [Hz], the port the Z-width was read on) on the linear model at ``setting``,
    the sampled Z-width's outer law at ``rate`` Hz."""
    q = []
    gain = setting.force_gain
    q.append(Quantity("force_gain", "force gain K_aK_F", gain, "A/N", "controlled",
                      setting.why["force_gain"]))
    try:
        limit = critical_gain(force_loop_transfer(lp))
        limit_gain = limit.gain if math.isfinite(limit.gain) else None
        words = ("the pure force loop's critical gain, payload free, a pair at "
                 f"{limit.frequency / (2.0 * math.pi):.3g} Hz (linear, with the spool)"
                 if limit_gain is not None else
                 "none: stable at every gain (linear, with the spool; the loop's root locus "
                 "never crosses into the right half plane, Sec. 4.4.2)")
    except ParameterError:  # no payload: the sensor reads nothing of the free ram's motion
        limit_gain, words = None, "none: no payload, the loop sees no motion (linear model)"
    q.append(Quantity("force_gain_limit", "force loop's stability limit K_aK_F", limit_gain,
                      "A/N", "controlled", words))
    q.append(Quantity("setting_stiffness", "setting: stiffness K_x", setting.stiffness, "N/m",
                      "controlled", setting.why["stiffness"]))
    q.append(Quantity("setting_damping", "setting: damping K_v", setting.damping, "N*s/m",
                      "controlled", setting.why["damping"]))
    q.append(Quantity("controlled_stiffness_max", "controlled stiffness, stable, greatest",
                      stiffest(lp, gain), "N/m", "controlled",
                      "static F/x at the largest stable K_x, K_v = 0, at K_aK_F (linear, with "
                      "the spool)"))
    q.append(Quantity("controlled_stiffness_min", "controlled stiffness, least", 0.0, "N/m",
                      "controlled", "K_x = 0: pure force control, F/x = 0"))
    top_damping = largest_stable(lp, gain, max(lp.damping, 1.0) * 0.01, vary="damping")
    q.append(Quantity("controlled_damping_max", "controlled damping K_v, stable, greatest",
                      top_damping, "N*s/m", "controlled", "largest stable K_v at K_x = 0 "
                      "(linear, with spool)"))
    blocked = blocked_force_loop(lp, gain)
    position = impedance_closed_loop(lp, setting.stiffness, setting.damping, gain, True)
    position = position[["position"], ["position_command"]]
    q.append(Quantity("force_bandwidth", "force bandwidth (-3 dB), ram blocked",
                      _bandwidth_hz(blocked), "Hz", "controlled",
                      "python-control bandwidth() of F_td/F_d, K_aK_F as above"))
    q.append(Quantity("position_bandwidth", "position bandwidth (-3 dB)",
                      _bandwidth_hz(position) if setting.stiffness > 0 else None, "Hz",
                      "controlled", "python-control bandwidth() of x/x_set at the setting"))
    highest = max(10.0 * _bandwidth_hz(blocked), 10.0) if math.isfinite(
        _bandwidth_hz(blocked)) else 1000.0
    frequency = np.logspace(-1, math.log10(highest), 300)
    magnitudes = (_relative_magnitude(blocked, frequency),
                  _relative_magnitude(position, frequency) if setting.stiffness > 0
                  else np.full_like(frequency, np.nan))
    zw_gain, maps, port = z_width_maps(lp, gain, rate)
    q.append(Quantity("z_width_force_gain", "Z-width: force gain K_aK_F", zw_gain, "A/N",
                      "controlled", z_width_gain_method(gain, zw_gain, port_at_gain(lp, gain),
                                                        "linear, with the spool")))
    for key, (label, zw) in zip(("continuous", "sampled"), maps, strict=True):
        largest = zw.largest_stiffness() if zw.passive.any() else None
        q.append(Quantity(f"z_width_stiffness_{key}", f"Z-width: stiffness, {label}", largest,
                          "N/m", "controlled", z_width_method(port, maps, key, rate)))
    q.append(Quantity("sample_rate", "outer law's sample rate", rate, "Hz", "controlled",
                      "zero-order hold, one sample of delay"))
    return q, maps, magnitudes, frequency, port


def port_at_gain(lp: LinearParameters, force_gain: float):
    """The linear model's port under the inner force loop at ``force_gain`` [A/N]."""
    return actuator_port(lp, float(force_gain), spool_dynamics=True)


def z_width_gain_method(force_gain: float, z_width_gain: float, port_at_force_gain,
                        model: str) -> str:
    """Why the Z-width is read at ``z_width_gain`` [A/N]: the sheet's ``force_gain`` itself,
    or a tenth of it (or less) because at the force gain the port is active somewhere
    whatever the outer law (``port_at_force_gain``'s least Re Z_p is negative)."""
    if z_width_gain == force_gain:
        return f"the force gain above: its port renders some K, B passively ({model})"
    resistance, omega = least_resistance(port_at_force_gain)
    ratio = force_gain / z_width_gain
    return (f"1/{ratio:.0f} of the force gain: at K_aK_F itself the force-controlled port "
            f"gives energy back near {omega / (2.0 * math.pi):.3g} Hz (least Re Z_p "
            f"{resistance:.3g} N s/m), which no outer law can make passive; the first tenth "
            f"of it whose port renders some K, B passively, continuous ({model})")


def _reached_at(zw) -> str:
    """The damping [N s/m] at which a map's largest stiffness is rendered, in words."""
    if not zw.passive.any():
        return "nothing is rendered passively"
    top = np.flatnonzero(zw.passive.any(axis=1))[-1]
    dampings = zw.damping[zw.passive[top]]
    return "at B = " + ", ".join(f"{b:.4g}" for b in dampings) + " N s/m"


def z_width_method(port, maps, key: str, rate: float) -> str:
    """How the Z-width row ``key`` ("continuous" or "sampled") was found, and, where the
    sampled law reaches a K the continuous one does not, why: the cells it gains, where the
    continuous law is active there, and the same cells sampled four times as fast."""
    (_, continuous), (_, sampled) = maps
    zw = continuous if key == "continuous" else sampled
    words = ("largest K of the grid (1e-2..1e3 A_p^2/C_air) rendered passively at some B "
             f"(passivity.z_width), at the Z-width's force gain, {_reached_at(zw)}")
    beyond = sampled.passive & ~continuous.passive
    if key == "continuous" or not beyond.any() or (
            sampled.largest_stiffness() <= continuous.largest_stiffness()):
        return words
    top = int(np.flatnonzero(sampled.passive.any(axis=1))[-1])
    column = int(np.flatnonzero(beyond[top])[0]) if beyond[top].any() else int(
        np.flatnonzero(sampled.passive[top])[0])
    k, b = float(sampled.stiffness[top]), float(sampled.damping[column])
    period = 1.0 / rate
    margin, omega = least_impedance(port, k, b)
    unstable = bool(np.max(port.loop_poles(k, b).real) >= 0.0)
    lag = math.degrees(1.5 * omega * period)
    faster = sampled_margin(port, k, b, period / 4.0, 1)
    why = ("the continuous loop is unstable there" if unstable else
           f"the continuous law is active only near {omega / (2.0 * math.pi):.3g} Hz (Re Z "
           f"= {margin:.3g} N s/m), where the hold and the sample's delay (1.5 samples, "
           f"{lag:.0f} deg) turn the outer law's force out of the active phase")
    check = (f"sampled at {4.0 * rate:g} Hz the same setting is "
             + ("active" if faster < 0.0 else "passive"))
    return (f"{words}; beyond the continuous map at K = {k:.4g} N/m, B = {b:.4g} N s/m: "
            f"{why}; {check} (docs/datasheet.md)")


def z_width_maps(lp: LinearParameters, force_gain: float, rate: float):
    """(force gain [A/N], [(label, ZWidth) continuous, sampled], the port): at ``force_gain``
    or, where the port is passive nowhere there, at the first of its tenths (down to 1e-4 of
    it) where it is, the grid about the actuator's own scales as ``phact zwidth``'s."""
    stiffnesses = lp.air_stiffness * np.logspace(-2, 3, 16)
    dampings = np.concatenate([[0.0], max(lp.damping, 1.0) * np.logspace(-1, 3, 9)])
    for gain in force_gain * 10.0 ** -np.arange(Z_WIDTH_DECADES + 1):
        port = port_at_gain(lp, float(gain))
        continuous = z_width(port, stiffnesses, dampings)
        if continuous.passive.any():
            break
    sampled = z_width(port, stiffnesses, dampings, 1.0 / rate, 1)
    return float(gain), [("continuous", continuous), (f"sampled {rate:g} Hz", sampled)], port
