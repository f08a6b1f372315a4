"""The impedance controller (eqs. 5.11-5.13) on the linear model: port impedance, force-gain loci.

The control law I = -K_aK_F [K_x (x - x_set) + K_v (v - v_set) + F_td] (eq. 5.11 with the sign
of B.4) is eq. B.1 with the gains (K_aK_F K_x, K_aK_F K_v, K_aK_F), so the closed loop is
:func:`phact.model.linear.closed_loop` with those gains. What the impedance view adds:

- the thesis's closed form, eq. 5.12, whose printed left side is x(s), not v(s) (the
  numerator lacks the factor s a velocity output carries once position is fed back);
- the impedance the environment feels at the port: static stiffness F_ext/x at s = 0 is
  K_x G_o K_aK_F/(C_1 + G_o K_aK_F), exactly K_x only if C_1 = 0 or K_aK_F -> infinity, and
  as K_aK_F -> infinity the port obeys eq. 5.13, F_ext = [M_L s^2 + (b_L + K_v) s + K_x] x;
- the root locus against the force gain (Figs. 5-5, 6-1): the loop gain K_aK_F multiplies
  L(s) = [K_x x + K_v v + F_td](s)/I(s) = G_o [M_L s^2 + (b_L + K_v) s + K_x]/(s D(s)), with
  D(s) = (M_T s + B_o)(C_air s + C_1) + A_p^2 (eq. 4.7's denominator), so the dominant poles
  end on the zeros M_L s^2 + (b_L + K_v) s + K_x = 0 (purely imaginary, +-j sqrt(K_x/M_L),
  with K_v = b_L = 0). Without spool dynamics the Routh condition of the
  cubic gives the critical force gain in closed form; stiffnesses up to
  :func:`marginal_stiffness` are stable at every force gain.

All SI: stiffness K_x in N/m, damping K_v in N s/m, force gain K_aK_F in A/N.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control
import numpy as np

from phact.analysis.linear.stability import StabilityLimit, critical_gain, gain_locus
from phact.errors import ParameterError
from phact.model.linear import closed_loop, open_loop, to_transfer_function
from phact.parameters.linear import LinearParameters
from phact.validation import non_negative, positive

__all__ = [
    "breakaway_gains",
    "critical_force_gain",
    "force_gain_locus",
    "impedance_closed_loop",
    "impedance_gains",
    "impedance_loop_transfer_function",
    "limit_compliance",
    "marginal_stiffness",
    "port_compliance",
    "port_static_stiffness",
    "routh_critical_force_gain",
    "static_stiffness",
    "thesis_transfer_function_5_12",
]

_OUTPUTS = ("velocity", "position")


def _check_impedance(stiffness: float, damping: float) -> None:
    for name, value, unit in (("stiffness", stiffness, "N/m"), ("damping", damping, "N s/m")):
        non_negative(
            name, value,
            f"must be a finite desired {name} >= 0 in {unit}; a negative one asks the "
            "controller to feed the motion it measures",
        )


def _check_force_gain(force_gain: float) -> None:
    positive(
        "force_gain", force_gain,
        "must be a positive force gain K_aK_F in A/N (e.g. 2e-6 A/N = 0.009 mA/lbf); "
        "without the inner force loop the stiffness and damping have no effect",
    )


def impedance_gains(
    stiffness: float, damping: float, force_gain: float
) -> tuple[float, float, float]:
    """The eq. B.1 gains (K_aK_x [A/m], K_aK_v [A s/m], K_aK_F [A/N]) equal to eq. 5.11.

    ``stiffness`` K_x [N/m], ``damping`` K_v [N s/m], ``force_gain`` K_aK_F [A/N].
    """
    _check_impedance(stiffness, damping)
    _check_force_gain(force_gain)
    return force_gain * stiffness, force_gain * damping, force_gain


def impedance_closed_loop(
    lp: LinearParameters,
    stiffness: float,
    damping: float,
    force_gain: float,
    spool_dynamics: bool = False,
) -> control.StateSpace:
    """The linear model under the impedance law, eq. 5.11 (v_set = 0), as a StateSpace.

    Without ``spool_dynamics`` this is the third-order model of eq. 5.12.

    Parameters
    ----------
    lp : LinearParameters
        The linear model's coefficients, SI.
    stiffness : float
        K_x, the stiffness the law commands, N/m.
    damping : float
        K_v, the damping it commands, N s/m.
    force_gain : float
        K_aK_F, the inner force loop's gain, A/N.
    spool_dynamics : bool, optional
        Keep the spool's lag (eq. 4.5); default False.

    Returns
    -------
    control.StateSpace
        Inputs ``position_command`` x_set [m] and ``external_force`` F_ext [N]; outputs
        ``position`` [m], ``velocity`` [m/s], ``sensor_force`` F_td [N] and ``current`` [A].
    """
    gains = impedance_gains(stiffness, damping, force_gain)
    system = closed_loop(lp, *gains, spool_dynamics=spool_dynamics)
    return control.ss(
        system.A, system.B, system.C, system.D, states=system.state_labels,
        inputs=system.input_labels, outputs=system.output_labels,
        name=system.name.replace("closed loop", "impedance loop"),
    )


def static_stiffness(
    lp: LinearParameters, stiffness: float, damping: float, force_gain: float
) -> float:
    """F_ext/x at s = 0 under the impedance law [N/m]: K_x G_o K_aK_F/(C_1 + G_o K_aK_F).

    From eq. 5.12 at s = 0: x/F_ext = (C_1 + G_o K_F)/(G_o K_F K_x). It is K_x exactly when
    C_1 = 0 (Table 4-I) and tends to K_x as K_aK_F grows; the leakage C_1 softens the port
    because part of the servovalve flow the force error calls for leaks away instead of
    holding the load pressure. ``damping`` does not enter (nor do B_o, b_L or the spool,
    which are all still at s = 0); it is checked and accepted for a uniform signature. The
    value means something only where the loop is stable (:func:`critical_force_gain`).
    """
    _check_impedance(stiffness, damping)
    _check_force_gain(force_gain)
    flow = lp.flow_gain * force_gain
    return stiffness * flow / (lp.leakage + flow)


def port_static_stiffness(system: control.StateSpace) -> float:
    """F_ext/x at s = 0 of any closed loop with inputs ``external_force`` and output ``position``.

    Parameters
    ----------
    system : control.StateSpace
        A closed loop with an ``external_force`` input [N] and a ``position`` output [m].

    Returns
    -------
    float
        The static stiffness, N/m; ``math.inf`` when a steady force moves the ram not at all.
    """
    compliance = float(np.real(system[["position"], ["external_force"]].dcgain()))
    if compliance == 0.0:
        return math.inf
    return 1.0 / compliance


def port_compliance(
    lp: LinearParameters,
    stiffness: float,
    damping: float,
    force_gain: float,
    spool_dynamics: bool = False,
) -> control.TransferFunction:
    """x(s)/F_ext(s) under the impedance law [m/N], from the state-space model."""
    system = impedance_closed_loop(lp, stiffness, damping, force_gain, spool_dynamics)
    return to_transfer_function(system[["position"], ["external_force"]])


def limit_compliance(
    lp: LinearParameters, stiffness: float, damping: float
) -> control.TransferFunction:
    """The K_aK_F -> infinity port compliance of eq. 5.13, 1/(M_L s^2 + (b_L + K_v) s + K_x)
    [m/N]: the payload on a spring K_x and dashpot b_L + K_v, the actuator gone."""
    _check_impedance(stiffness, damping)
    return control.tf(
        [1.0], [lp.payload_mass, lp.payload_damping + damping, stiffness],
        inputs="external_force", outputs="position", name="eq 5_13",
    )


def thesis_transfer_function_5_12(
    lp: LinearParameters,
    stiffness: float,
    damping: float,
    force_gain: float,
    output: str = "velocity",
) -> control.TransferFunction:
    """Eq. 5.12 in closed form (no spool dynamics), inputs ``setpoint_current``, ``external_force``.

    ``setpoint_current`` I(s) is the part of the current the set-points give,
    K_aK_F (K_x x_set + K_v v_set) [A]: eq. 5.12 feeds the loop through it as eq. 4.7 does
    through the servo current. The printed polynomials are x(s), not v(s): ``output =
    "position"`` returns them as printed ([m/A], [m/N]); ``"velocity"`` (default) returns
    s times them ([m/s per A], [m/s per N]), the v(s) the left side names. With K_F meaning
    K_aK_F, as the printed G_o K_F products imply.
    """
    if output not in _OUTPUTS:
        raise ParameterError("output", output, f"must be one of {', '.join(_OUTPUTS)}")
    _check_impedance(stiffness, damping)
    _check_force_gain(force_gain)
    G, C1, B, M = lp.flow_gain, lp.leakage, lp.damping, lp.total_mass
    C, A, ML, bL = lp.air_compliance, lp.piston_area, lp.payload_mass, lp.payload_damping
    flow = G * force_gain
    denominator = [
        1.0,
        C1 / C + B / M + flow * ML / (C * M),
        (C1 * B + A**2 + flow * (damping + bL)) / (C * M),
        flow * stiffness / (C * M),
    ]
    from_current = [G / (C * M)]
    from_force = [1.0 / M, (C1 + flow) / (C * M)]
    if output == "velocity":
        from_current, from_force = [*from_current, 0.0], [*from_force, 0.0]
    return control.tf(
        [[from_current, from_force]], [[denominator, denominator]],
        inputs=["setpoint_current", "external_force"], outputs=[output], name="eq 5_12",
    )


def impedance_loop_transfer_function(
    lp: LinearParameters,
    stiffness: float,
    damping: float = 0.0,
    spool_dynamics: bool = False,
) -> control.TransferFunction:
    """L(s) of 1 + K_aK_F L(s) = 0: the transfer from a servo current to the law's bracket
    K_x x + K_v v + F_td [N/A], open loop. Its zeros M_L s^2 + (b_L + K_v) s + K_x = 0 are
    where the dominant poles go as K_aK_F grows (eq. 5.13)."""
    _check_impedance(stiffness, damping)
    plant = open_loop(lp, spool_dynamics, with_position=True)
    measured = plant[["position", "velocity", "sensor_force"], ["current"]]
    bracket = np.array([[stiffness, damping, 1.0]])
    loop = control.ss(measured.A, measured.B, bracket @ measured.C, bracket @ measured.D,
                      inputs="current", outputs="impedance_force_error", name="L_impedance")
    return to_transfer_function(loop)


def force_gain_locus(
    lp: LinearParameters,
    stiffness: float,
    damping: float,
    spool_dynamics: bool,
    gains: Sequence[float] | np.ndarray,
) -> np.ndarray:
    """Closed-loop poles [1/s] for each force gain K_aK_F [A/N] (rows), Figs. 5-5 and 6-1."""
    return gain_locus(impedance_loop_transfer_function(lp, stiffness, damping, spool_dynamics),
                      gains)


def critical_force_gain(
    lp: LinearParameters, stiffness: float, damping: float = 0.0, spool_dynamics: bool = False
) -> StabilityLimit:
    """The force gain K_aK_F [A/N] at which the impedance loop first goes unstable.

    Exact, by :func:`phact.analysis.linear.stability.critical_gain` on the loop of eq. 5.11.

    Parameters
    ----------
    lp : LinearParameters
        The linear model's coefficients, SI.
    stiffness : float
        K_x, N/m.
    damping : float, optional
        K_v, N s/m (default 0).
    spool_dynamics : bool, optional
        Keep the spool's lag (eq. 4.5); default False (eq. 5.12's third order).

    Returns
    -------
    StabilityLimit
        Its ``gain`` in A/N, ``math.inf`` if no gain destabilizes the loop.
    """
    return critical_gain(impedance_loop_transfer_function(lp, stiffness, damping,
                                                          spool_dynamics))


def _routh_terms(lp: LinearParameters, stiffness: float, damping: float
                 ) -> tuple[float, float, float, float, float]:
    """(alpha, beta, gamma, delta, epsilon) of eq. 5.12's cubic with g = G_o K_aK_F:
    s^3 + (alpha + beta g) s^2 + (gamma + delta g) s + epsilon g."""
    C, M = lp.air_compliance, lp.total_mass
    alpha = lp.leakage / C + lp.damping / M
    beta = lp.payload_mass / (C * M)
    gamma = (lp.leakage * lp.damping + lp.piston_area**2) / (C * M)
    delta = (damping + lp.payload_damping) / (C * M)
    epsilon = stiffness / (C * M)
    return alpha, beta, gamma, delta, epsilon


def routh_critical_force_gain(
    lp: LinearParameters, stiffness: float, damping: float = 0.0
) -> tuple[float, float]:
    """(critical K_aK_F [A/N], crossing frequency [rad/s]) of eq. 5.12 (no spool) by Routh.

    The cubic is stable while (alpha + beta g)(gamma + delta g) > epsilon g (see
    ``_routh_terms``). With delta = 0 (no velocity feedback, b_L = 0) it fails for
    g > alpha gamma/(epsilon - beta gamma) when K_x exceeds :func:`marginal_stiffness`, and
    the poles cross at sqrt(gamma) = sqrt((C_1 B_o + A_p^2)/(C_air M_T)), the open-loop pair's
    frequency, whatever K_x. With delta > 0 an unstable band of gains may open between the
    two roots of the quadratic; the first is returned. ``(math.inf, math.inf)`` if none.
    """
    _check_impedance(stiffness, damping)
    alpha, beta, gamma, delta, epsilon = _routh_terms(lp, stiffness, damping)
    # beta delta g^2 + (alpha delta + beta gamma - epsilon) g + alpha gamma < 0 is unstable.
    quadratic = [beta * delta, alpha * delta + beta * gamma - epsilon, alpha * gamma]
    roots = np.roots(np.trim_zeros(quadratic, "f"))
    positive = sorted(r.real for r in roots if abs(r.imag) <= 1e-12 * abs(r) and r.real > 0.0)
    if not positive:
        return math.inf, math.inf
    g = positive[0]
    return g / lp.flow_gain, math.sqrt(gamma + delta * g)


def marginal_stiffness(lp: LinearParameters, damping: float = 0.0) -> float:
    """The largest desired stiffness K_x [N/m] stable at every force gain (no spool dynamics).

    The double root of the Routh quadratic: K_x = C_air M_T (sqrt(beta gamma) +
    sqrt(alpha delta))^2, which with K_v = b_L = 0 is M_L (C_1 B_o + A_p^2)/(C_air M_T),
    the payload's share of the air-column stiffness; B_o does not enter then.
    """
    _check_impedance(0.0, damping)
    alpha, beta, gamma, delta, _ = _routh_terms(lp, 0.0, damping)
    return lp.air_compliance * lp.total_mass * (math.sqrt(beta * gamma)
                                                + math.sqrt(alpha * delta)) ** 2


def breakaway_gains(loop: control.TransferFunction) -> list[tuple[float, float]]:
    """(gain, real s [1/s]) where two branches of 1 + K L(s) = 0 meet on the real axis and
    leave it (or join it), K > 0: the real roots of N D' - N' D = 0 (dK/ds = 0)."""
    num = np.trim_zeros(np.asarray(loop.num[0][0], float), "f")
    den = np.trim_zeros(np.asarray(loop.den[0][0], float), "f")
    condition: np.ndarray = np.polysub(np.polymul(num, np.polyder(den)),
                                       np.polymul(np.polyder(num), den))
    points = []
    for root in np.roots(np.trim_zeros(condition, "f")):
        if abs(root.imag) > 1e-9 * max(1.0, abs(root)):
            continue
        s = root.real
        n_value = np.polyval(num, s)
        if n_value == 0.0:
            continue
        gain = -np.polyval(den, s) / n_value
        if gain > 0.0:
            points.append((float(gain), float(s)))
    return sorted(points)
