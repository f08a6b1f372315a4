"""Passivity and Z-width: the port impedance Z(jw) = F/v, continuous or sampled.

The port is where the environment meets the ram: it imposes the velocity v [m/s] and feels
the force F = F_ext [N] it must push with. A port is *passive* when the environment can
never take out more energy than it put in: for a linear port, when the loop is stable and
Re Z(jw) >= 0 at every frequency. The *Z-width* is the set of target stiffnesses K [N/m]
and dampings B [N s/m] a controller renders passively (Colgate and Brown, 1994).

The controller studied is the impedance law of Section 5.4 split as the hardware would be:
the inner force loop I = K_aK_F (F_d - F_td) (eq. 5.11) around the actuator of eqs. 4.3-4.5,
and the outer law F_d = -K x - B v that asks for the stiffness and damping. With v imposed,
the inner loop leaves a :class:`PortModel`

    F = Z_p(s) v + G(s) F_d,

Z_p the port impedance with the outer law off and G the force the port feels per unit of
desired force (-1 for an ideal force source). Continuously, F_d = -(K + B s) x with x = v/s,
so Z(s) = Z_p - G (K/s + B): with the force loop ideal (G = -1) this is eq. 5.13's
K/s + B + Z_p.

Sampled at period T, the outer law sees x_n = x(nT), computes u_n = -H(z) z^-d x_n with
H(z) = K + B (1 - 1/z)/T (velocity as a backward difference) and d samples of computation
delay, and holds u between samples (zero-order hold). The port is then linear but not
time-invariant; lifted to one base frequency w in (0, pi/T] and its aliases w_k = w + 2 pi
k/T, the energy the environment puts in is the quadratic form of D + a c^T, D = diag Re
Z_p(jw_k), a_k = -G(jw_k) ZOH(jw_k) H z^-d, c_k = 1/(T j w_k), ZOH(jw) = (1 - e^-jwT)/(jw).
Its Hermitian part is diagonal plus rank two, so the least eigenvalue is in closed form:
passive iff, at every w, 1 + (Re p - sqrt(|alpha|^2 |beta|^2 - (Im p)^2))/2 >= 0, alpha =
a/sqrt(D), beta = c/sqrt(D), p = sum alpha_k beta_k (the alias sums truncated, see
``ALIASES``). For an ideal force source with physical damping b (Z_p = m s + b) and d = 0
this is Colgate and Schenkel's (1997) condition b > K T/2 + |B|, which the tests check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from phact.errors import ParameterError
from phact.model.linear import open_loop
from phact.parameters.linear import LinearParameters
from phact.validation import non_negative, positive

__all__ = [
    "ALIASES",
    "PortModel",
    "ZWidth",
    "actuator_port",
    "check_force_loop",
    "continuous_margin",
    "continuous_passive",
    "force_source_port",
    "least_impedance",
    "least_resistance",
    "port_impedance",
    "sampled_margin",
    "sampled_passive",
    "z_width",
]

ALIASES = 400
"""Aliases w + 2 pi k/T (k = -ALIASES..ALIASES) summed in the sampled condition. The sums'
terms fall as 1/k^2 or faster, so the truncation error of the margin is about 1/ALIASES."""

_FREQUENCIES = np.logspace(-2, 5, 600)
"""Angular frequencies [rad/s] on which the continuous Re Z(jw) >= 0 is checked: from well
below the air spring's corner to far above the spool's (Table 4-I, T of order 1 ms)."""

RESOLVED = 1e6
"""How much faster than a port's own fastest pole the analysis follows anything: an inner
force loop's poles, or a sample rate. Past it the answer is rounding (at 1e8 times, the
thesis's port under K_aK_F = 1e12 A/N or sampled at 10 GHz gives maps that no longer agree
with 1e9 A/N or 1 GHz), and no servovalve or controller is that fast."""

_BASE = 240
"""Evenly spaced base frequencies in (0, pi/T] at which the sampled condition is checked."""

_LOW_BASE = 40
"""Log-spaced base frequencies below the even grid's first, down to ``_FREQUENCIES[0]``."""


@dataclass(frozen=True)
class PortModel:
    """The port with the outer law off: dx/dt = A x + B [F_d, F_ext], [x, v] = C x.

    ``A``, ``B``, ``C`` are SI state-space matrices; inputs the desired force F_d [N] and the
    external force F_ext [N]; outputs the ram position [m] and velocity [m/s].
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    name: str

    def responses(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Z_p(jw) [N s/m], G(jw) [1]) at angular frequencies ``omega`` [rad/s, any shape]."""
        w = np.asarray(omega, float)
        n = self.A.shape[0]
        s = 1j * w.reshape(-1)
        resolvent = s[:, None, None] * np.eye(n) - self.A
        response = self.C[1] @ np.linalg.solve(resolvent, self.B.astype(complex))
        # v = Y_d F_d + Y_e F_ext, solved for F_ext with v imposed.
        admittance_desired, admittance_external = response[:, 0], response[:, 1]
        impedance = 1.0 / admittance_external
        gain = -admittance_desired / admittance_external
        return impedance.reshape(w.shape), gain.reshape(w.shape)

    def loop_poles(self, stiffness: float, damping: float) -> np.ndarray:
        """Poles of the continuous loop F_d = -K x - B v with the port free (F_ext = 0)."""
        row = stiffness * self.C[0] + damping * self.C[1]
        return np.linalg.eigvals(self.A - np.outer(self.B[:, 0], row))

    def _held(self, period: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # The plant's zero-order-hold discretization, the same for every (K, B) of a map:
        # kept per period (outside the dataclass's fields, which stay frozen).
        held = self.__dict__.setdefault("_held_cache", {})
        if period not in held:
            plant = control.ss(self.A, self.B[:, [0]], self.C[[0]], np.zeros((1, 1)))
            discrete = control.c2d(plant, period, method="zoh")
            held[period] = (discrete.A, discrete.B[:, 0], discrete.C[0])
        return held[period]

    def sampled_loop_poles(
        self, stiffness: float, damping: float, period: float, delay: int
    ) -> np.ndarray:
        """Poles (z plane) of the sampled loop u_n = -H(z) z^-d x_n, port free, ZOH."""
        Ad, Bd, Cd = self._held(period)
        n = Ad.shape[0]
        # The law's memory: x_{k-1} .. x_{k-1-d}, shifted each sample (a register of d + 1).
        size = n + delay + 1
        M = np.zeros((size, size))
        M[n, :n] = Cd
        for i in range(1, delay + 1):
            M[n + i, n + i - 1] = 1.0
        # u_k = -[(K + B/T) x_{k-d} - (B/T) x_{k-d-1}], x_{k-j} the register's (j-1)th entry
        # or, for j = 0, the plant's output now.
        law = np.zeros(size)
        now = (stiffness + damping / period)
        previous = -damping / period
        for j, weight in ((delay, now), (delay + 1, previous)):
            if j == 0:
                law[:n] += weight * Cd
            else:
                law[n + j - 1] += weight
        M[:n, :n] = Ad
        M[:n] -= np.outer(Bd, law)
        return np.linalg.eigvals(M)


def force_source_port(mass: float, damping: float) -> PortModel:
    """An ideal force source on a mass ``mass`` [kg] with physical damping ``damping`` [N s/m]:
    m dv/dt = F_d - b v + F_ext, so Z_p = m s + b and G = -1 (Colgate and Schenkel's device)."""
    positive("mass", mass, "must be a positive mass in kg")
    non_negative("damping", damping, "must be a finite physical damping >= 0 in N s/m")
    A = np.array([[0.0, 1.0], [0.0, -damping / mass]])
    B = np.array([[0.0, 0.0], [1.0 / mass, 1.0 / mass]])
    return PortModel(A, B, np.eye(2), f"force source m={mass:g} kg, b={damping:g} N s/m")


def actuator_port(
    lp: LinearParameters, force_gain: float, spool_dynamics: bool = True
) -> PortModel:
    """The actuator of eqs. 4.3-4.5 under the inner force loop I = K_aK_F (F_d - F_td), eq. 5.11.

    The port force is F_ext, the environment's push on the ram along +x (eq. 4.3), so F_ext v
    is the power it puts in; with the loop ideal the ram pushes back with F_td = F_d and G = -1.

    Parameters
    ----------
    lp : LinearParameters
        The linear model's coefficients, SI.
    force_gain : float
        K_aK_F, A/N.
    spool_dynamics : bool, optional
        Keep the spool's lag (eq. 4.5); default True.

    Returns
    -------
    PortModel
        The port with the outer law off: inputs F_d and F_ext [N], outputs x [m] and
        v [m/s].
    """
    positive(
        "force_gain", force_gain,
        "must be a positive inner force-loop gain K_aK_F in A/N (e.g. 2e-6 A/N)",
    )
    plant = open_loop(lp, spool_dynamics=spool_dynamics, with_position=True)
    own = _fastest(plant.A)
    A, B, C, D = plant.A, plant.B, plant.C, plant.D
    current, external = B[:, 0], B[:, 1]
    sensor, sensor_external = C[2], D[2, 1]
    A_cl = A - force_gain * np.outer(current, sensor)
    B_cl = np.column_stack(
        [force_gain * current, external - force_gain * current * sensor_external]
    )
    check_force_loop(A_cl, own, force_gain)
    return PortModel(A_cl, B_cl, C[:2], f"{lp.name}, K_aK_F = {force_gain:g} A/N")


def _fastest(A: np.ndarray) -> float:
    """The largest pole magnitude of ``A`` [rad/s], at least 1 rad/s."""
    return max(float(np.max(np.abs(np.linalg.eigvals(A)))), 1.0)


def check_force_loop(closed: np.ndarray, own: float, force_gain: float) -> None:
    """ParameterError(``force_gain``) if the inner force loop's state matrix ``closed`` has a
    pole more than :data:`RESOLVED` times faster than ``own`` [rad/s], the actuator's own
    fastest: what such a port answers is rounding (1e30 A/N: a pole at 1.7e19 rad/s)."""
    fastest = _fastest(closed) if np.all(np.isfinite(closed)) else math.inf
    if not fastest <= RESOLVED * own:
        raise ParameterError(
            "force_gain", force_gain,
            f"puts the inner force loop's fastest pole at {fastest:.3g} rad/s, more than "
            f"{RESOLVED:.0e} times the actuator's own fastest ({own:.3g} rad/s): no valve is "
            "that fast, and the port's response there is rounding; give a gain such as "
            "2e-6 A/N (the thesis's are about 1e-6 to 1e-4 A/N)",
        )


def port_impedance(
    port: PortModel, stiffness: float, damping: float, omega: np.ndarray
) -> np.ndarray:
    """The continuous port impedance Z(jw) = Z_p - G (K/(jw) + B) [N s/m] at ``omega`` [rad/s].

    ``stiffness`` K [N/m] and ``damping`` B [N s/m] are the outer law's. Re Z is the power
    the environment puts in per unit of mean square velocity.
    """
    omega = np.asarray(omega, float)
    if np.any(omega <= 0.0):
        raise ParameterError("omega", "<= 0", "must be angular frequencies > 0 in rad/s")
    impedance, gain = port.responses(omega)
    return impedance - gain * (stiffness / (1j * omega) + damping)


_NEAR_POLES = np.array([0.95, 0.98, 0.99, 0.995, 1.0, 1.005, 1.01, 1.02, 1.05])
"""Where, about each lightly damped pole's frequency, Re Z is checked besides the log grid:
a resonance narrower than the grid's spacing (a line's, Q of several hundred) would else
hide a band where the port is active."""


def _check_frequencies(port: PortModel, loop_poles: np.ndarray) -> np.ndarray:
    # Re Z dips where the port's admittance peaks (the loop's poles) or its own impedance
    # does (the port's poles with the outer law off).
    poles = np.concatenate([loop_poles, np.linalg.eigvals(port.A)])
    resonant = np.abs(poles.imag[poles.imag > 0.0])
    return np.union1d(_FREQUENCIES, np.outer(resonant, _NEAR_POLES).ravel())


def continuous_margin(port: PortModel, stiffness: float, damping: float) -> float:
    """min over w of Re Z(jw) [N s/m] (continuous law); -inf if the free loop is unstable.

    The continuous outer law is F_d = -(K x + B v).

    Checked on a log grid (0.01 to 1e5 rad/s) and about the frequency of every pole of the
    loop and of the port, so that a narrow resonance cannot slip between grid points.

    Parameters
    ----------
    port : PortModel
        The port, from :func:`actuator_port`.
    stiffness : float
        K, the outer law's stiffness, N/m.
    damping : float
        B, its damping, N s/m.

    Returns
    -------
    float
        The least real part of the port's impedance, N s/m (>= 0: passive); ``-math.inf`` if
        the free loop is unstable.
    """
    poles = port.loop_poles(stiffness, damping)
    if np.max(poles.real) >= 0.0:
        return -math.inf
    omega = _check_frequencies(port, poles)
    return float(np.min(port_impedance(port, stiffness, damping, omega).real))


def least_impedance(port: PortModel, stiffness: float, damping: float) -> tuple[float, float]:
    """(min over w of Re Z(jw) [N s/m] with the continuous law K = ``stiffness``, B =
    ``damping``, the w [rad/s] where it is least), on :func:`continuous_margin`'s frequencies
    (the loop's stability aside): where a setting is most active."""
    omega = _check_frequencies(port, port.loop_poles(stiffness, damping))
    resistance = port_impedance(port, stiffness, damping, omega).real
    least = int(np.argmin(resistance))
    return float(resistance[least]), float(omega[least])


def least_resistance(port: PortModel) -> tuple[float, float]:
    """(min over w of Re Z_p(jw) [N s/m], the w [rad/s] where it is least) of the
    force-controlled port (the outer law off, the port's velocity imposed), on
    :func:`continuous_margin`'s frequencies. Negative: an active band, where the port gives
    energy back and an outer law with B = 0 cannot render anything passively."""
    omega = _check_frequencies(port, np.array([]))
    resistance = port.responses(omega)[0].real
    least = int(np.argmin(resistance))
    return float(resistance[least]), float(omega[least])


def continuous_passive(port: PortModel, stiffness: float, damping: float) -> bool:
    """Stable and Re Z(jw) >= 0 at every frequency, the law continuous."""
    return continuous_margin(port, stiffness, damping) >= 0.0


@dataclass(frozen=True)
class _AliasSums:
    """The stiffness-free alias sums at each base frequency (see the module docstring)."""

    theta: np.ndarray      # w T in (0, pi]
    cross: np.ndarray      # sum_k -G_k ZOH_k c_k / D_k
    gain_norm: np.ndarray  # sum_k |G_k ZOH_k|^2 / D_k
    measure_norm: np.ndarray  # sum_k |c_k|^2 / D_k
    lossless: bool         # some Re Z_p(jw_k) <= 0


def _base_frequencies(port: PortModel, period: float) -> np.ndarray:
    """theta = w T in (0, pi] where the sampled condition is checked: an even grid, a log
    grid below its first point down to the continuous check's lowest frequency (where a
    force loop's lag makes a stiff spring active), and about every lightly damped pole of
    the port folded into (0, pi] (a resonance narrower than the grid's spacing, such as a
    line's, would else hide an active band, as it would from the continuous check)."""
    even = np.linspace(math.pi / _BASE, math.pi, _BASE)
    low = np.geomspace(_FREQUENCIES[0] * period, even[0], _LOW_BASE, endpoint=False)
    low = low[low < even[0]]
    poles = np.linalg.eigvals(port.A)
    resonant = np.abs(poles.imag[poles.imag > 0.0])
    near = np.outer(resonant, _NEAR_POLES).ravel() * period
    folded = np.mod(near, 2.0 * math.pi)
    folded = np.where(folded > math.pi, 2.0 * math.pi - folded, folded)
    folded = folded[folded > 0.0]
    return np.union1d(np.union1d(low, even), folded)


def _alias_sums(port: PortModel, period: float, aliases: int) -> _AliasSums:
    theta = _base_frequencies(port, period)
    k = np.arange(-aliases, aliases + 1)
    omega = (theta[:, None] + 2.0 * math.pi * k[None, :]) / period
    impedance, gain = port.responses(omega)
    resistance = impedance.real
    hold = (1.0 - np.exp(-1j * omega * period)) / (1j * omega)
    measure = 1.0 / (period * 1j * omega)
    driven = -gain * hold
    lossless = bool(np.any(resistance <= 0.0))
    weight = 1.0 / np.where(resistance > 0.0, resistance, np.inf)
    return _AliasSums(
        theta,
        np.sum(driven * measure * weight, axis=1),
        np.sum(np.abs(driven) ** 2 * weight, axis=1),
        np.sum(np.abs(measure) ** 2 * weight, axis=1),
        lossless,
    )


def _sampled_margin_from(
    sums: _AliasSums, stiffness: float, damping: float, period: float, delay: int
) -> float:
    if sums.lossless:
        return -math.inf
    z = np.exp(1j * sums.theta)
    law = (stiffness + damping * (1.0 - 1.0 / z) / period) * z ** (-delay)
    cross = law * sums.cross
    product = np.abs(law) ** 2 * sums.gain_norm * sums.measure_norm
    root = np.sqrt(np.maximum(product - cross.imag**2, 0.0))
    return float(np.min(1.0 + 0.5 * (cross.real - root)))


def _check_sampling(period: float, delay: int, port: PortModel | None = None) -> None:
    positive("period", period, "must be a positive sample period in s (e.g. 1e-3 for 1 kHz)")
    if port is not None:
        fastest = _fastest(port.A) / (2.0 * math.pi)
        if 1.0 / period > RESOLVED * fastest:
            raise ParameterError(
                "period", period,
                f"is a sample rate of {1.0 / period:.3g} Hz, more than {RESOLVED:.0e} times the "
                f"port's fastest pole ({fastest:.3g} Hz): sampled that fast the law is the "
                "continuous one (whose map is beside it), and the sampled condition is "
                f"rounding; give a rate of at most {RESOLVED * fastest:.3g} Hz",
            )
    if not isinstance(delay, int) or delay < 0:
        raise ParameterError("delay", delay, "must be a whole number of samples >= 0")


def sampled_margin(
    port: PortModel, stiffness: float, damping: float, period: float, delay: int = 1,
    aliases: int = ALIASES,
) -> float:
    """The least eigenvalue, scaled by Re Z_p, of the lifted energy form (>= 0: passive) [1].

    ``period`` T [s], ``delay`` d samples of computation delay; -inf where the sampled loop
    with the port free is unstable, or the port alone is lossless at some alias.
    """
    _check_sampling(period, delay, port)
    poles = port.sampled_loop_poles(stiffness, damping, period, delay)
    if np.max(np.abs(poles)) >= 1.0:
        return -math.inf
    sums = _alias_sums(port, period, aliases)
    return _sampled_margin_from(sums, stiffness, damping, period, delay)


def sampled_passive(
    port: PortModel, stiffness: float, damping: float, period: float, delay: int = 1,
    aliases: int = ALIASES,
) -> bool:
    """Stable and passive with the outer law sampled every ``period`` s, ZOH, ``delay`` samples."""
    return sampled_margin(port, stiffness, damping, period, delay, aliases) >= 0.0


@dataclass(frozen=True)
class ZWidth:
    """The Z-width map: ``passive[i, j]`` for ``stiffness[i]`` [N/m] and ``damping[j]``
    [N s/m]; ``period`` [s] and ``delay`` [samples] of the sampled law, None if continuous."""

    stiffness: np.ndarray
    damping: np.ndarray
    passive: np.ndarray
    period: float | None
    delay: int

    def largest_stiffness(self) -> float:
        """The largest stiffness [N/m] rendered passively at some damping of the grid (0 if
        none)."""
        rows = np.flatnonzero(self.passive.any(axis=1))
        return float(self.stiffness[rows[-1]]) if rows.size else 0.0

    def as_dict(self) -> dict:
        """JSON-ready: SI grids and the passive map (rows: stiffness)."""
        return {
            "stiffness": self.stiffness.tolist(), "damping": self.damping.tolist(),
            "passive": self.passive.tolist(), "period": self.period, "delay": self.delay,
            "largest_stiffness": self.largest_stiffness(),
        }


def z_width(
    port: PortModel,
    stiffness: np.ndarray,
    damping: np.ndarray,
    period: float | None = None,
    delay: int = 1,
    aliases: int = ALIASES,
) -> ZWidth:
    """The passive region (Z-width) over the grid ``stiffness`` x ``damping``.

    Parameters
    ----------
    port : PortModel
        The port, from :func:`actuator_port`.
    stiffness : numpy.ndarray
        The outer law's stiffnesses K, N/m, finite and >= 0.
    damping : numpy.ndarray
        Its dampings B, N s/m, finite and >= 0.
    period : float, optional
        The sample period T of the outer law, s; None (default): the continuous law.
    delay : int, optional
        The law's computation delay d, in samples (default 1).
    aliases : int, optional
        How many aliases on each side the sampled condition sums (default ``ALIASES``).

    Returns
    -------
    ZWidth
        ``passive[i, j]`` for ``stiffness[i]`` and ``damping[j]``, with the grid and the
        sampling.

    Raises
    ------
    ParameterError
        For a grid that is empty or has a negative or non-finite value, or a period that is
        not > 0 s or samples far faster than the port's fastest pole.
    """
    stiffness, damping = np.asarray(stiffness, float), np.asarray(damping, float)
    for name, grid in (("stiffness", stiffness), ("damping", damping)):
        if grid.ndim != 1 or grid.size == 0 or not np.all(np.isfinite(grid)) or np.any(grid < 0):
            raise ParameterError(name, grid.tolist()[:4], "must be a list of finite values >= 0")
    passive = np.zeros((stiffness.size, damping.size), bool)
    if period is None:
        for i, k in enumerate(stiffness):
            for j, b in enumerate(damping):
                passive[i, j] = continuous_passive(port, float(k), float(b))
        return ZWidth(stiffness, damping, passive, None, 0)
    _check_sampling(period, delay, port)
    sums = _alias_sums(port, period, aliases)
    for i, k in enumerate(stiffness):
        for j, b in enumerate(damping):
            poles = port.sampled_loop_poles(float(k), float(b), period, delay)
            passive[i, j] = bool(np.max(np.abs(poles)) < 1.0) and (
                _sampled_margin_from(sums, float(k), float(b), period, delay) >= 0.0
            )
    return ZWidth(stiffness, damping, passive, period, delay)
