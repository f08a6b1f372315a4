"""The linear model of eqs. 4.3-4.5 and its feedback loops (eq. B.1) as python-control systems.

States (SI): position x [m], velocity v [m/s], pneumatic load pressure P_pl = P_L - P_R [Pa]
and spool position z [m]; inputs: servo current I [A] and external force F_ext [N]; outputs:
position, velocity and the force sensor's reading F_td [N] (eq. 4.8). Without spool dynamics
z = K_s I is algebraic (the thesis's eq. 4.7); without position the model is the thesis's
velocity model (third or second order).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

import control
import numpy as np
from scipy.signal import BadCoefficients

from phact.errors import ParameterError
from phact.parameters.linear import LinearParameters
from phact.validation import non_negative

__all__ = [
    "FEEDBACK_INPUTS",
    "FEEDBACK_OUTPUTS",
    "PLANT_INPUTS",
    "PLANT_OUTPUTS",
    "closed_loop",
    "loop_transfer_function",
    "open_loop",
    "tidy",
    "to_transfer_function",
    "velocity_transfer_function",
]

PLANT_INPUTS = ("current", "external_force")
PLANT_OUTPUTS = ("position", "velocity", "sensor_force")
FEEDBACK_INPUTS = ("position_command", "external_force")
FEEDBACK_OUTPUTS = ("position", "velocity", "sensor_force", "current")

_LOOPS = ("position", "velocity", "force")


def _system_name(lp: LinearParameters, what: str) -> str:
    # python-control reserves "." in system names for subsystem paths.
    return f"{lp.name} {what}".replace(".", "_")


def _matrices(lp: LinearParameters, spool_dynamics: bool, with_position: bool
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """(A, B, C, D, state names) of eqs. 4.3-4.5 with outputs [x, v, F_td]."""
    mass, area, comp = lp.total_mass, lp.piston_area, lp.air_compliance
    c_z = lp.flow_coefficient
    names = ["position"] if with_position else []
    names += ["velocity", "load_pressure"] + (["spool_position"] if spool_dynamics else [])
    n = len(names)
    index = {name: i for i, name in enumerate(names)}
    iv, ip = index["velocity"], index["load_pressure"]
    A, B = np.zeros((n, n)), np.zeros((n, 2))
    if with_position:
        A[index["position"], iv] = 1.0
    # eq. 4.3: M_T dv/dt = A_p P_pl - B_o v + F_ext
    A[iv, ip], A[iv, iv], B[iv, 1] = area / mass, -lp.damping / mass, 1.0 / mass
    # eq. 4.4: C_air dP_pl/dt = C_z z - A_p v - C_1 P_pl
    A[ip, iv], A[ip, ip] = -area / comp, -lp.leakage / comp
    if spool_dynamics:
        # eq. 4.5: T dz/dt = -z + K_s I
        iz = index["spool_position"]
        A[ip, iz] = c_z / comp
        A[iz, iz], B[iz, 0] = -1.0 / lp.spool_time_constant, lp.spool_gain / lp.spool_time_constant
    else:
        B[ip, 0] = c_z * lp.spool_gain / comp  # z = K_s I: G_o/(A_p C_air)
    # Outputs: x, v, and eq. 4.8, F_td = A_p P_pl - (b + b_h) v - m dv/dt.
    C, D = np.zeros((3, n)), np.zeros((3, 2))
    if with_position:
        C[0, index["position"]] = 1.0
    C[1, iv] = 1.0
    m = lp.actuator_mass
    C[2] = -m * A[iv]
    C[2, ip] += area
    C[2, iv] -= lp.actuator_damping
    D[2] = -m * B[iv]
    return A, B, C, D, names


def open_loop(
    lp: LinearParameters, spool_dynamics: bool = True, with_position: bool = True
) -> control.StateSpace:
    """The open-loop linear actuator, eqs. 4.3-4.5, as a named python-control StateSpace.

    Parameters
    ----------
    lp : LinearParameters
        The linear model's coefficients, SI.
    spool_dynamics : bool, optional
        Keep the spool's first-order lag (eq. 4.5, state ``spool_position`` [m]); False: the
        spool follows the current at once, z = K_s I.
    with_position : bool, optional
        Keep the ``position`` state and output [m]; False leaves the velocity model.

    Returns
    -------
    control.StateSpace
        Inputs ``current`` [A], ``external_force`` [N]; outputs ``position`` [m] (only with
        ``with_position``), ``velocity`` [m/s], ``sensor_force`` [N] (eq. 4.8); states
        ``position``, ``velocity``, ``load_pressure`` [Pa] and, with ``spool_dynamics``,
        ``spool_position``.
    """
    A, B, C, D, states = _matrices(lp, spool_dynamics, with_position)
    outputs = list(PLANT_OUTPUTS)
    if not with_position:
        C, D, outputs = C[1:], D[1:], outputs[1:]
    return control.ss(
        A, B, C, D, states=states, inputs=list(PLANT_INPUTS), outputs=outputs,
        name=_system_name(lp, "open loop"),
    )


TIDY_TOLERANCE = 1e-10
"""Relative size below which a polynomial term is rounding noise of the state-space to
transfer-function conversion (compared at the system's fastest pole frequency)."""


def _tidy(coefficients: np.ndarray, frequency: float) -> np.ndarray:
    """Drop the terms of a polynomial (highest power first) that are rounding noise.

    A term c_k s^k is noise when |c_k| w^k is below ``TIDY_TOLERANCE`` times the largest
    term at s = w, w the fastest pole's frequency: comparing raw coefficients would mix
    units (s^k carries rad^k/s^k), comparing terms at the system's own frequency does not.
    """
    c = np.array(coefficients, dtype=float)
    powers = np.arange(c.size - 1, -1, -1)
    terms = np.abs(c) * frequency**powers
    if terms.max() == 0.0:
        return np.array([0.0])
    c[terms < TIDY_TOLERANCE * terms.max()] = 0.0
    nonzero = np.flatnonzero(c)
    return c[nonzero[0]:]


@contextmanager
def _quiet_conversion() -> Iterator[None]:
    # scipy warns of "badly conditioned" numerators because of exactly the rounding-noise
    # terms that tidy() removes; the warning says nothing once they are gone.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BadCoefficients)
        yield


def _ss2tf(system: control.StateSpace) -> control.TransferFunction:
    with _quiet_conversion():
        return control.ss2tf(system)


def tidy(system: control.TransferFunction) -> control.TransferFunction:
    """``system`` with rounding-noise terms removed from every numerator and denominator."""
    roots = [np.roots(system.den[i][j]) for i in range(system.noutputs)
             for j in range(system.ninputs) if len(system.den[i][j]) > 1]
    fastest = max((float(np.max(np.abs(r))) for r in roots if r.size), default=1.0)
    frequency = max(1.0, fastest)
    num = [[_tidy(system.num[i][j], frequency) for j in range(system.ninputs)]
           for i in range(system.noutputs)]
    den = [[_tidy(system.den[i][j], frequency) for j in range(system.ninputs)]
           for i in range(system.noutputs)]
    with _quiet_conversion():
        return control.tf(
            num, den, inputs=system.input_labels, outputs=system.output_labels,
            name=system.name,
        )


def to_transfer_function(system: control.StateSpace) -> control.TransferFunction:
    """``system`` as a python-control TransferFunction, with its signal names, rounding noise
    of the conversion removed (see :func:`tidy`)."""
    converted = _ss2tf(system)
    with _quiet_conversion():
        named = control.tf(
            converted.num, converted.den, inputs=system.input_labels,
            outputs=system.output_labels, name=system.name,
        )
    return tidy(named)


def velocity_transfer_function(
    lp: LinearParameters, spool_dynamics: bool = True
) -> control.TransferFunction:
    """v(s) against I(s) and F_ext(s): eq. 4.6 (with spool dynamics) or eq. 4.7 (without).

    Units: (m/s)/A from current, (m/s)/N from external force.
    """
    plant = open_loop(lp, spool_dynamics, with_position=False)
    return to_transfer_function(plant[["velocity"], list(PLANT_INPUTS)])


def _check_gains(position_gain: float, velocity_gain: float, force_gain: float) -> None:
    for name, value in (("position_gain", position_gain), ("velocity_gain", velocity_gain),
                        ("force_gain", force_gain)):
        non_negative(
            name, value,
            "must be a finite, non-negative feedback gain (A/m, A/(m/s), A/N): a negative "
            "gain is positive feedback",
        )


def _check_bandwidth(name: str, value: float) -> None:
    if value != math.inf and not (math.isfinite(value) and value > 0.0):
        raise ParameterError(
            name, value, "must be a positive frequency in Hz, or inf for the ideal element"
        )


def closed_loop(
    lp: LinearParameters,
    position_gain: float,
    velocity_gain: float = 0.0,
    force_gain: float = 0.0,
    spool_dynamics: bool = True,
    *,
    velocity_filter: float = math.inf,
    force_filter: float = math.inf,
    amplifier_bandwidth: float = math.inf,
) -> control.StateSpace:
    """The loop closed by I = K_aK_x (x_cmd - x) - K_aK_v v - K_aK_F F_td (eq. B.1, Fig. 4-7).

    A zero position gain leaves the position free (the force loop of Fig. 4-11). The rig's
    signal path (``phact.control.signal_path``) adds a state per element that is not ideal
    (inf); their states ``measured_velocity``, ``measured_force``, ``amplifier_current``
    follow the actuator's.

    Parameters
    ----------
    lp : LinearParameters
        The linear model's coefficients, SI.
    position_gain : float
        K_a K_x, A/m.
    velocity_gain : float, optional
        K_a K_v, A/(m/s) (default 0).
    force_gain : float, optional
        K_a K_F, A/N (default 0).
    spool_dynamics : bool, optional
        Keep the spool's lag (eq. 4.5).
    velocity_filter : float, optional
        f_d, Hz: the differentiator's low-pass, the law seeing v_m with
        v_m' = 2 pi f_d (v - v_m); inf (default): none.
    force_filter : float, optional
        f_f, Hz: F_m' = 2 pi f_f (F_td - F_m); inf (default): none.
    amplifier_bandwidth : float, optional
        f_a, Hz: I' = 2 pi f_a (I_d - I) with I_d the law's current; inf (default): none.

    Returns
    -------
    control.StateSpace
        Inputs ``position_command`` [m] and ``external_force`` [N]; outputs ``position`` [m],
        ``velocity`` [m/s], ``sensor_force`` [N] and ``current`` [A].

    Raises
    ------
    ParameterError
        For a negative or non-finite gain, or a bandwidth neither > 0 Hz nor inf.
    """
    _check_gains(position_gain, velocity_gain, force_gain)
    path = {"velocity_filter": velocity_filter, "force_filter": force_filter,
            "amplifier_bandwidth": amplifier_bandwidth}
    for name, value in path.items():
        _check_bandwidth(name, value)
    if any(value != math.inf for value in path.values()):
        return _closed_loop_with_signal_path(
            lp, (position_gain, velocity_gain, force_gain), spool_dynamics, **path
        )
    A, B, C, D, states = _matrices(lp, spool_dynamics, with_position=True)
    gains = np.array([[position_gain, velocity_gain, force_gain]])
    b_current, b_force = B[:, [0]], B[:, [1]]
    # I = K_x x_cmd - K y with y = C x + D F_ext; D has no current column entries (F_td does
    # not depend on I instantly), so there is no algebraic loop.
    A_cl = A - b_current @ gains @ C
    B_cl = np.hstack([b_current * position_gain, b_force - b_current @ gains @ D[:, [1]]])
    C_cl = np.vstack([C, -gains @ C])
    D_cl = np.vstack([
        np.hstack([np.zeros((3, 1)), D[:, [1]]]),
        [[position_gain, -(gains @ D[:, [1]]).item()]],
    ])
    return control.ss(
        A_cl, B_cl, C_cl, D_cl, states=states, inputs=list(FEEDBACK_INPUTS),
        outputs=list(FEEDBACK_OUTPUTS), name=_system_name(lp, "closed loop"),
    )


def _closed_loop_with_signal_path(
    lp: LinearParameters,
    gains: tuple[float, float, float],
    spool_dynamics: bool,
    velocity_filter: float,
    force_filter: float,
    amplifier_bandwidth: float,
) -> control.StateSpace:
    """:func:`closed_loop` with the signal path's filter and amplifier states appended.

    State z = [plant | v_m | F_m | I] (each only if its element is not ideal), inputs
    u = [x_cmd, F_ext]. The measurements the law sees are m = M_z z + M_u u (x; v or v_m;
    F_td or F_m), its current I_d = K_x x_cmd - K m, and the current reaching the valve I =
    I_d or the amplifier's state.
    """
    A, B, C, D, plant_states = _matrices(lp, spool_dynamics, with_position=True)
    n = A.shape[0]
    extra = [(name, 2.0 * math.pi * f) for name, f in (
        ("measured_velocity", velocity_filter), ("measured_force", force_filter),
        ("amplifier_current", amplifier_bandwidth),
    ) if f != math.inf]
    at = {name: n + i for i, (name, _) in enumerate(extra)}
    rate = dict(extra)
    size = n + len(extra)
    gain_row = np.array(gains)
    # The true measurements y = [x, v, F_td] as maps of z and u (D has only F_ext entries).
    Y_z = np.hstack([C, np.zeros((3, len(extra)))])
    Y_u = np.hstack([np.zeros((3, 1)), D[:, [1]]])
    M_z, M_u = Y_z.copy(), Y_u.copy()
    for row, name in ((1, "measured_velocity"), (2, "measured_force")):
        if name in at:
            M_z[row], M_u[row] = 0.0, 0.0
            M_z[row, at[name]] = 1.0
    demand_z = -gain_row @ M_z
    demand_u = np.array([gains[0], 0.0]) - gain_row @ M_u
    if "amplifier_current" in at:
        current_z, current_u = np.zeros(size), np.zeros(2)
        current_z[at["amplifier_current"]] = 1.0
    else:
        current_z, current_u = demand_z, demand_u
    A_cl, B_cl = np.zeros((size, size)), np.zeros((size, 2))
    A_cl[:n, :n] = A
    A_cl[:n] += np.outer(B[:, 0], current_z)
    B_cl[:n] = np.outer(B[:, 0], current_u)
    B_cl[:n, 1] += B[:, 1]
    # Each element: state' = rate (input - state).
    inputs = {"measured_velocity": (Y_z[1], Y_u[1]), "measured_force": (Y_z[2], Y_u[2]),
              "amplifier_current": (demand_z, demand_u)}
    for name, index in at.items():
        into_z, into_u = inputs[name]
        A_cl[index] = rate[name] * into_z
        A_cl[index, index] -= rate[name]
        B_cl[index] = rate[name] * into_u
    C_cl = np.vstack([Y_z, current_z])
    D_cl = np.vstack([Y_u, current_u])
    return control.ss(
        A_cl, B_cl, C_cl, D_cl, states=plant_states + list(at), inputs=list(FEEDBACK_INPUTS),
        outputs=list(FEEDBACK_OUTPUTS), name=_system_name(lp, "closed loop"),
    )


def loop_transfer_function(
    lp: LinearParameters,
    loop: str,
    position_gain: float = 0.0,
    velocity_gain: float = 0.0,
    force_gain: float = 0.0,
    spool_dynamics: bool = True,
) -> control.TransferFunction:
    """The loop gain L(s) whose root locus 1 + K L(s) = 0 moves one gain of eq. B.1.

    Parameters
    ----------
    lp : LinearParameters
        The linear model's coefficients, SI.
    loop : str
        "position", "velocity" or "force": L is the transfer from an added servo current to
        that loop's measurement (x, v or F_td).
    position_gain, velocity_gain, force_gain : float, optional
        K_a K_x [A/m], K_a K_v [A/(m/s)], K_a K_F [A/N] at which the other two loops are
        closed (the gain of ``loop`` itself is ignored); default 0.
    spool_dynamics : bool, optional
        Keep the spool's lag (eq. 4.5).

    Returns
    -------
    control.TransferFunction
        L(s) from ``current`` to ``loop``, in m/A, (m/s)/A or N/A.

    Raises
    ------
    ParameterError
        For an unknown ``loop``, or a negative or non-finite gain.
    """
    if loop not in _LOOPS:
        raise ParameterError("loop", loop, f"must be one of {', '.join(_LOOPS)}")
    _check_gains(position_gain, velocity_gain, force_gain)
    gains = {"position": position_gain, "velocity": velocity_gain, "force": force_gain}
    gains[loop] = 0.0
    A, B, C, _, _ = _matrices(lp, spool_dynamics, with_position=True)
    row = np.array([[gains["position"], gains["velocity"], gains["force"]]])
    A_inner = A - B[:, [0]] @ row @ C
    measured = C[[_LOOPS.index(loop)]]
    system = control.ss(A_inner, B[:, [0]], measured, np.zeros((1, 1)))
    tf = _ss2tf(system)
    return tidy(control.tf(
        tf.num[0][0], tf.den[0][0], inputs="current", outputs=loop, name=f"L_{loop}"
    ))
