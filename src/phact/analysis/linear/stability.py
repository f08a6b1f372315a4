"""Where a feedback loop goes unstable: exact crossing gains, gain loci and parameter loci.

python-control draws root loci against the loop gain; this module adds the two things it
lacks for design: the exact gain at which a locus crosses into the right half plane (from the
characteristic polynomial on the imaginary axis, not read off a plot), and loci against a
physical parameter (supply pressure, payload mass, damper opening) rather than a gain.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control
import numpy as np

from phact.errors import ParameterError

__all__ = [
    "StabilityLimit",
    "critical_gain",
    "gain_locus",
    "is_stable",
    "marginal_poles",
    "parameter_locus",
]

STABILITY_TOLERANCE = 1e-9
"""Real part, relative to the fastest pole's magnitude, counted as on the imaginary axis."""


@dataclass(frozen=True)
class StabilityLimit:
    """The gains K >= 0 for which 1 + K L(s) = 0 has every (movable) root in the left half.

    ``stable_from`` is where the first stable range begins (0.0 if the loop is stable at
    small gains; larger when feedback must first stabilize it, e.g. velocity feedback at a
    position gain that alone is unstable, Fig. 4-9; ``math.inf`` if no gain is stable).
    ``gain`` is the critical gain where that range ends and a root enters the right half
    plane (``math.inf`` if none does), in the inverse unit of L (A/m for a position loop).
    ``frequency`` is that crossing's |Im s| [rad/s] (0.0 for a real root at the origin).
    """

    gain: float
    frequency: float
    loop: str
    stable_from: float = 0.0

    @property
    def finite(self) -> bool:
        """True if some finite gain destabilizes the loop."""
        return math.isfinite(self.gain)

    def as_dict(self) -> dict[str, float | str | None]:
        """JSON-ready record (SI); infinite gains are written as null."""
        def finite(value: float) -> float | None:
            return value if math.isfinite(value) else None

        return {
            "loop": self.loop,
            "stable_from": finite(self.stable_from),
            "critical_gain": finite(self.gain),
            "crossing_frequency": finite(self.frequency),
        }


def _siso(loop: control.TransferFunction) -> tuple[np.ndarray, np.ndarray, str]:
    if not isinstance(loop, control.TransferFunction):
        loop = control.ss2tf(loop)
    if loop.ninputs != 1 or loop.noutputs != 1:
        raise ParameterError(
            "loop", loop.name, "must be a single-input single-output loop transfer function"
        )
    num = np.trim_zeros(np.atleast_1d(np.asarray(loop.num[0][0], float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(loop.den[0][0], float)), "f")
    if num.size == 0:
        raise ParameterError("loop", loop.name, "has a zero numerator: no gain moves its poles")
    return num, den, loop.output_labels[0]


def _strip_common_origin(num: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Remove the factors s^k shared by numerator and denominator (poles no gain moves)."""
    shared = 0
    while num.size > 1 and den.size > 1 and num[-1] == 0.0 and den[-1] == 0.0:
        num, den, shared = num[:-1], den[:-1], shared + 1
    return num, den, shared


def marginal_poles(loop: control.TransferFunction) -> int:
    """How many poles at the origin no gain of ``loop`` moves (a free position, Fig. 4-11)."""
    num, den, _ = _siso(loop)
    return _strip_common_origin(num, den)[2]


def _closed_loop_roots(num: np.ndarray, den: np.ndarray, gain: float) -> np.ndarray:
    width = max(num.size, den.size)
    char = np.pad(den, (width - den.size, 0)) + gain * np.pad(num, (width - num.size, 0))
    return np.roots(np.trim_zeros(char, "f"))


def is_stable(
    poles: Sequence[complex] | np.ndarray, tolerance: float = STABILITY_TOLERANCE
) -> bool:
    """True if every pole has a real part below ``-tolerance`` times the fastest pole's size."""
    poles = np.asarray(poles, complex)
    if poles.size == 0:
        return True
    scale = max(1.0, float(np.max(np.abs(poles))))
    return bool(np.all(poles.real < -tolerance * scale))


def _unstable(num: np.ndarray, den: np.ndarray, gain: float) -> bool:
    roots = _closed_loop_roots(num, den, gain)
    scale = max(1.0, float(np.max(np.abs(roots)))) if roots.size else 1.0
    return bool(np.any(roots.real > STABILITY_TOLERANCE * scale))


def _axis_crossings(num: np.ndarray, den: np.ndarray) -> list[tuple[float, float]]:
    """(K, w) with K > 0 for which D(jw) + K N(jw) = 0, w >= 0: the imaginary-axis roots."""
    def on_axis(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # p(jw) = sum c_k (jw)^k, split into real and imaginary polynomials in w.
        powers = np.arange(poly.size - 1, -1, -1)
        rotation = (1j) ** powers
        return np.real(poly * rotation), np.imag(poly * rotation)

    d_re, d_im = on_axis(den)
    n_re, n_im = on_axis(num)
    # Im(D conj N) = D_im N_re - D_re N_im = 0 where K = -D/N is real.
    condition: np.ndarray = np.polysub(np.polymul(d_im, n_re), np.polymul(d_re, n_im))
    condition = np.trim_zeros(condition, "f")
    frequencies = [0.0]
    if condition.size > 1:
        frequencies += [r.real for r in np.roots(condition)
                        if abs(r.imag) <= 1e-9 * max(1.0, abs(r)) and r.real > 0.0]
    crossings = []
    for w in frequencies:
        n_value = np.polyval(num, 1j * w)
        if abs(n_value) == 0.0:
            continue
        gain = -np.polyval(den, 1j * w) / n_value
        if gain.real > 0.0 and abs(gain.imag) <= 1e-6 * abs(gain):
            crossings.append((float(gain.real), float(w)))
    return sorted(crossings)


def critical_gain(loop: control.TransferFunction) -> StabilityLimit:
    """The exact gains where 1 + K L(s) = 0 gains or loses stability (see StabilityLimit).

    The candidates are the K > 0 for which the characteristic polynomial D + K N has a root
    on the imaginary axis (solved as polynomials in w); the stable ranges lie between them
    and are found by testing one gain inside each. Poles at the origin that no gain moves
    (shared s factors, as in the force loop of Fig. 4-11) are left out and counted by
    :func:`marginal_poles`.

    Parameters
    ----------
    loop : control.TransferFunction
        The loop gain L(s) (SISO), such as :func:`phact.loop_transfer_function` gives.

    Returns
    -------
    StabilityLimit
        ``stable_from`` and ``gain``, where the first stable range of K begins and ends (in
        the inverse unit of L: A/m for a position loop; ``math.inf`` where none begins or
        none ends), and ``frequency``, the crossing's |Im s| in rad/s.
    """
    num, den, label = _siso(loop)
    num, den, _ = _strip_common_origin(num, den)
    crossings = _axis_crossings(num, den)
    edges = [0.0] + [gain for gain, _ in crossings] + [math.inf]
    for index in range(len(edges) - 1):
        low, high = edges[index], edges[index + 1]
        if high <= low:
            continue
        inside = (
            2.0 * low + 1.0 if math.isinf(high) and low > 0 else
            (low * high) ** 0.5 if low > 0 else
            high * 1e-3 if math.isfinite(high) else 1.0
        )
        if not _unstable(num, den, inside):
            frequency = next((w for g, w in crossings if g == high), math.inf)
            return StabilityLimit(high, frequency, label, stable_from=low)
    return StabilityLimit(math.inf, math.inf, label, stable_from=math.inf)


def gain_locus(loop: control.TransferFunction, gains: Sequence[float] | np.ndarray) -> np.ndarray:
    """Closed-loop poles of 1 + K L(s) = 0 for each gain (rows), via python-control's
    ``root_locus_map``; shape (len(gains), number of poles)."""
    gains = np.asarray(gains, float)
    if gains.ndim != 1 or gains.size == 0 or np.any(~np.isfinite(gains)) or np.any(gains < 0):
        raise ParameterError("gains", gains, "must be a non-empty list of finite gains >= 0")
    return np.asarray(control.root_locus_map(loop, gains=gains).loci)


def parameter_locus(
    build: Callable[[float], control.StateSpace | control.TransferFunction],
    values: Sequence[float] | np.ndarray,
) -> np.ndarray:
    """Poles of ``build(value)`` for each value of a physical parameter, rows in order.

    Columns are matched from one value to the next (nearest pole), so each column traces
    one branch of the locus.
    """
    values = np.asarray(values, float)
    if values.ndim != 1 or values.size == 0 or np.any(~np.isfinite(values)):
        raise ParameterError("values", values, "must be a non-empty list of finite numbers")
    rows = [np.sort_complex(np.asarray(build(float(values[0])).poles(), complex))]
    for value in values[1:]:
        poles = list(np.asarray(build(float(value)).poles(), complex))
        ordered = []
        for previous in rows[-1]:
            nearest = min(range(len(poles)), key=lambda i: abs(poles[i] - previous))
            ordered.append(poles.pop(nearest))
        rows.append(np.array(ordered + poles))
    return np.vstack(rows)
