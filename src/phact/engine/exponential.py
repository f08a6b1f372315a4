"""The exponential RK4 step: a system's stiff linear blocks propagated exactly, the rest by RK4.

A system may declare blocks of its states whose right-hand side is ``f = L y + N(y)`` with a
linear part ``L`` that is lossless and fast (a pneumatic line's waves, ``phact.lines``): its
modes are pure oscillations ``+-i beta_j``, and an explicit RK4 step would have to resolve the
fastest of them. The engine integrates those blocks with Cox and Matthews's fourth-order
exponential time-differencing Runge-Kutta method, ETDRK4 (S. M. Cox and P. C. Matthews,
"Exponential time differencing for stiff systems", J. Comput. Phys. 176, 430-455, 2002):
``L`` is propagated exactly (``exp(h L)`` and its phi-functions), the remainder ``N`` (here
the valve's flow into the line, the chamber's pressure at its far end, the wall friction) by
four stages at the instants RK4 uses. Where ``L = 0`` its coefficients are RK4's, so the
other states get RK4's own arithmetic. A run takes it only where RK4 would not keep the
modes at the run's step (``rk4_suffices``: the line's own resonances within 0.2 % of their
frequency, every mode stable): RK4 is the cheaper of the two.

Written for the rates ``f`` (what the system's ``rhs`` gives) instead of ``N``, each stage
is ``Y_i = y + sum_j A_ij(h L) f_j`` and the step ``y + sum_j D_j(h L) f_j``: a Runge-Kutta
method whose ten coefficients are functions of ``h L`` (:func:`coefficients`). So an
equilibrium of ``f`` is one of the step, exactly, whatever the step. Only the real modal form
of ``L`` is needed: ``L = T Omega T^-1``, ``Omega`` block-diagonal with ``[[0, beta_j],
[-beta_j, 0]]`` blocks, on which a function ``g`` of ``h L`` acts as ``[[Re g, Im g],
[-Im g, Re g]]`` of ``g(i h beta_j)``. The coefficients are made once a run, as matrices on a
block's rates (:func:`step_matrices`, NumPy), and the compiled step only multiplies
(``spread``, ``finish``). A step of another length (event location's) is RK4's, in sub-steps
short enough that no wave advances more than ``RK4_ACCURATE_PHASE`` rad in one: so little of
a run that its cost does not matter, and nothing more to compile.

The plan of one run (``plan_of``: the system's linear part at the run's step) is one float
array: ``[blocks, size, offset_1 .. offset_blocks, substeps_per_second, matrices]``, the
blocks of ``size`` states starting at the offsets sharing one operator, ``matrices`` laid out
as ``step_matrices`` says. An empty plan (``blocks = 0``) is plain RK4, to the bit.
"""

from __future__ import annotations

import cmath
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from numba import njit

__all__ = [
    "N_COEFFICIENTS",
    "RK4_ACCURATE_PHASE",
    "RK4_STABLE_PHASE",
    "TARGETS",
    "coefficients",
    "empty_plan",
    "finish",
    "linear_plan",
    "phi_functions",
    "plan_blocks",
    "plan_of",
    "rk4_suffices",
    "spread",
    "stacked_plans",
    "stage_blocks",
    "step_matrices",
]

N_COEFFICIENTS = 10
"""Coefficient functions of the step: A_an; A_bn, A_ba; A_cn, A_ca, A_cb (the stages a, b,
c on the rates at the start and at the stages before) and D_n, D_a, D_b, D_c (the step)."""

RK4_ACCURATE_PHASE = 0.75
"""The most phase, rad a step, at which RK4 keeps a mode accurate: at 0.75 its frequency
0.21 % low and a damping ratio of 0.15 % added (|R(i theta)| = 1 - theta^6/144 a step); at
1.5 these are 1.4 % and 4 %."""

RK4_STABLE_PHASE = 2.0
"""The most phase, rad a step, RK4 is trusted to keep a mode stable with what is coupled to
it (its own limit on a pure oscillation is 2.83); such a mode, not one of the line's own
resonances, is damped (by a quarter a step at 2 rad)."""

SERIES_RADIUS = 1.0
"""Below this |z| the phi-functions are summed as their series (their closed forms lose
digits to cancellation there); 20 terms leave under 1e-18."""

_SERIES_TERMS = 20

TARGETS = ((0, 1, 3, 6), (2, 4, 7), (5, 8), (9,))
"""The coefficients each of the step's four rates enters, in the order of the stages they
make (a, b, c, the step): f_n in A_an, A_bn, A_cn, D_n; f_a in A_ba, A_ca, D_a; f_b in A_cb,
D_b; f_c in D_c."""

_HEADER = 3
"""Plan entries before the offsets: blocks, size; and after them: sub-steps per second."""


def empty_plan() -> np.ndarray:
    """The plan of a system with no linear block: plain RK4."""
    return np.zeros(2)


def phi_functions(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(e^z, phi_1, phi_2, phi_3) of complex ``z`` (an array of a block's few modes):
    phi_k(z) = sum_j z^j / (j + k)!, the closed forms (e^z - 1)/z, (e^z - 1 - z)/z^2,
    (e^z - 1 - z - z^2/2)/z^3 away from 0."""
    values = np.array([_phi(complex(value)) for value in np.ravel(z)]).reshape(
        (*np.shape(z), 4))
    return values[..., 0], values[..., 1], values[..., 2], values[..., 3]


def _phi(z: complex) -> tuple[complex, complex, complex, complex]:
    exponential = cmath.exp(z)
    if abs(z) >= SERIES_RADIUS:
        return (exponential, (exponential - 1.0) / z, (exponential - 1.0 - z) / z**2,
                (exponential - 1.0 - z - 0.5 * z * z) / z**3)
    sums, terms = [0j, 0j, 0j], [1.0 + 0j, 0.5 + 0j, 1.0 / 6.0 + 0j]
    for j in range(_SERIES_TERMS):
        for k in range(3):
            sums[k] += terms[k]
            terms[k] *= z / (j + 2.0 + k)
    return exponential, sums[0], sums[1], sums[2]


def coefficients(frequencies: np.ndarray, h: float) -> np.ndarray:
    """The ten coefficients of a step of ``h`` s at each mode i beta_j (rad/s) of
    ``frequencies``: ``N_COEFFICIENTS`` x modes, complex, at z = i h beta_j.

    Cox and Matthews's stages, a = e^(z/2) y + Q N_n, b = e^(z/2) y + Q N_a,
    c = e^(z/2) a + Q (2 N_b - N_n), with Q = h (e^(z/2) - 1)/z, and the step
    e^z y + h [f1 N_n + 2 f2 (N_a + N_b) + f3 N_c], f1 = phi_1 - 3 phi_2 + 4 phi_3,
    f2 = phi_2 - 2 phi_3, f3 = 4 phi_3 - phi_2, with N = f - L y substituted."""
    z = 1j * h * np.asarray(frequencies, dtype=float)
    half, quarter_first, _, _ = phi_functions(0.5 * z)
    _, first, second, third = phi_functions(z)
    q = 0.5 * h * quarter_first
    a_an, a_bn, a_ba = q, q * (1.0 - half), q
    a_cn, a_ca, a_cb = (1.0 - 2.0 * half) * q * (1.0 - half), 2.0 * q * (1.0 - half), 2.0 * q
    f1 = first - 3.0 * second + 4.0 * third
    f2 = second - 2.0 * third
    f3 = 4.0 * third - second
    d_n = h * f1 - z * (2.0 * f2 * (a_an + a_bn) + f3 * a_cn)
    d_a = 2.0 * h * f2 - z * (2.0 * f2 * a_ba + f3 * a_ca)
    d_b = 2.0 * h * f2 - z * f3 * a_cb
    d_c = h * f3
    return np.array([a_an, a_bn, a_ba, a_cn, a_ca, a_cb, d_n, d_a, d_b, d_c])


def step_matrices(frequencies: np.ndarray, modes: np.ndarray, inverse: np.ndarray,
                  h: float) -> np.ndarray:
    """Each coefficient of a step of ``h`` s as the matrix it is on a block's states,
    T g(h Omega) T^-1 (``modes`` T, ``inverse`` T^-1), laid out for ``spread``: for each rate r
    in turn (f_n, f_a, f_b, f_c), the matrices of the coefficients it enters (``TARGETS[r]``)
    stacked row-wise, column by column, so that a rate's share of every later stage is one
    product with long columns."""
    values = coefficients(frequencies, h)
    real, imaginary = values.real[:, :, None], values.imag[:, :, None]
    even, odd = inverse[0::2], inverse[1::2]
    scaled = np.empty((N_COEFFICIENTS, *inverse.shape))
    scaled[:, 0::2] = real * even + imaginary * odd
    scaled[:, 1::2] = real * odd - imaginary * even
    matrices = modes @ scaled  # [coefficient, row i, column k]
    # For rate r: [column k, target t, row i], flattened.
    return np.concatenate([matrices[list(targets)].transpose(2, 0, 1).ravel()
                           for targets in TARGETS])


def linear_plan(offsets: Sequence[int], frequencies: np.ndarray, modes: np.ndarray,
                inverse: np.ndarray, step: float) -> np.ndarray:
    """The plan of blocks at state ``offsets`` sharing one lossless operator ``L = modes
    Omega inverse`` (Omega block-diagonal with ``[[0, beta_j], [-beta_j, 0]]``,
    ``frequencies`` the beta_j, rad/s) for a run at ``step`` s."""
    size = modes.shape[0]
    if size % 2 or modes.shape != (size, size) or inverse.shape != (size, size) \
            or np.shape(frequencies) != (size // 2,):
        raise ValueError("a linear block needs size/2 frequencies and size x size modes")
    substeps = np.max(np.abs(frequencies)) / RK4_ACCURATE_PHASE
    return np.concatenate([[float(len(offsets)), float(size)], np.asarray(offsets, float),
                           [substeps], step_matrices(frequencies, modes, inverse, step)])


def rk4_suffices(frequencies: np.ndarray, resolved: int, step: float) -> bool:
    """Whether RK4 itself integrates modes of ``frequencies`` (rad/s, by size) well enough at
    ``step`` s: the first ``resolved`` advancing at most ``RK4_ACCURATE_PHASE`` rad a step,
    every one at most ``RK4_STABLE_PHASE``."""
    phases = [abs(float(frequency)) * step for frequency in frequencies]
    return (all(phase <= RK4_STABLE_PHASE for phase in phases)
            and all(phase <= RK4_ACCURATE_PHASE for phase in phases[:resolved]))


def plan_of(part, step: float, forced: bool = False) -> np.ndarray:
    """The plan of a system's linear part (``SystemKernels.linear_part``: ``(offsets,
    frequencies, modes, inverse, resolved)``, or None) for a run at ``step`` s: empty (plain
    RK4) where RK4 integrates its modes well enough (``rk4_suffices``) unless ``forced``, the
    exponential step where it would not."""
    if part is None:
        return empty_plan()
    offsets, frequencies, modes, inverse, resolved = part
    if not forced and rk4_suffices(frequencies, resolved, step):
        return empty_plan()
    return _cached_plan(tuple(offsets), frequencies.tobytes(), modes.tobytes(), inverse.tobytes(),
                        modes.shape[0], step).copy()


@lru_cache(maxsize=1024)
def _cached_plan(offsets: tuple[int, ...], frequencies: bytes, modes: bytes, inverse: bytes,
                 size: int, step: float) -> np.ndarray:
    """``linear_plan`` of the operator given by its arrays' bytes: once per line and step, so
    that runs of one line (a sweep over anything else) pay for the matrices once."""
    square = (size, size)
    return linear_plan(offsets, np.frombuffer(frequencies), np.frombuffer(modes).reshape(square),
                       np.frombuffer(inverse).reshape(square), step)


def stacked_plans(parts: Sequence, step: float, forced: bool = False) -> np.ndarray:
    """Plans of a batch's rows (their linear parts) at ``step`` s, one row each, zero-padded
    to the longest (``forced`` as ``plan_of``'s)."""
    if all(part is None for part in parts):
        return np.zeros((len(parts), empty_plan().size))
    plans = [plan_of(part, step, forced) for part in parts]
    width = max(plan.size for plan in plans)
    return np.stack([np.pad(plan, (0, width - plan.size)) for plan in plans])


def plan_blocks(plan: np.ndarray) -> int:
    """The number of blocks of ``plan`` (0: plain RK4)."""
    return int(plan[0])


@njit(error_model="numpy", cache=True, _nrt=False)
def substeps(plan, h):
    """RK4 sub-steps for a step of ``h`` s that no wave of ``plan`` crosses at more than
    ``RK4_ACCURATE_PHASE`` rad each (at least one)."""
    count = int(np.ceil(h * plan[2 + int(plan[0])]))
    return max(count, 1)


@njit(error_model="numpy", cache=True, _nrt=False, inline="always")
def spread(plan, r, rates, sums, blocks, size):
    """Add rate ``r``'s share (``rates``, of ``f_n``, ``f_a``, ``f_b``, ``f_c`` the r-th) to
    the sums of the stages it enters: ``sums[(4 b + t) size + i]`` is the increment of block
    b's i-th state at stage t (a, b, c, the step), from the plan's matrices (``blocks``
    blocks of ``size`` states)."""
    rows = (4 - r) * size
    # Where rate r's stacked matrices start: after those of the rates before it.
    at = _HEADER + blocks + size * size * (N_COEFFICIENTS - (4 - r) * (5 - r) // 2)
    for b in range(blocks):
        start = int(plan[2 + b])
        first = (4 * b + r) * size
        for k in range(size):
            value = rates[start + k]
            base = at + k * rows
            for i in range(rows):
                sums[first + i] += plan[base + i] * value


@njit(error_model="numpy", cache=True, _nrt=False, inline="always")
def finish(plan, sums, t, y0, out, blocks, size):
    """Each block's share of ``out``: ``y0`` plus its increment at stage ``t``."""
    for b in range(blocks):
        start = int(plan[2 + b])
        first = (4 * b + t) * size
        for i in range(size):
            out[start + i] = y0[start + i] + sums[first + i]


@njit(error_model="numpy", cache=True, _nrt=False)
def stage_blocks(plan, r, rates, sums, y0, out):
    """The plan's blocks' share of stage ``r`` (a, b, c, the step), now that its rates
    ``rates`` (the r-th of the step) are known: ``y0`` plus the plan's matrices on the rates
    so far, their sums kept in ``sums``. A function of its own, called rather than inlined at
    each stage: one copy to compile. Two lines of two segments (the rig's) have a copy with
    their sizes as constants, which the compiler unrolls: three times faster."""
    blocks, size = int(plan[0]), int(plan[1])
    if r == 0:
        for i in range(sums.size):
            sums[i] = 0.0
    if blocks == 2 and size == 4:
        spread(plan, r, rates, sums, 2, 4)
        finish(plan, sums, r, y0, out, 2, 4)
    else:
        spread(plan, r, rates, sums, blocks, size)
        finish(plan, sums, r, y0, out, blocks, size)
