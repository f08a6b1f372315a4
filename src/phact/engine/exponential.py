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
method whose ten coefficients are functions of ``h L`` (:func:`fill_coefficients`). So an
equilibrium of ``f`` is one of the step, exactly, whatever the step, and ``L`` itself is
never needed: only its real modal form. ``L = T Omega T^-1``, ``Omega`` block-diagonal with
``[[0, beta_j], [-beta_j, 0]]`` blocks, on which a function ``g`` of ``h L`` acts as
``[[Re g, Im g], [-Im g, Re g]]`` of ``g(i h beta_j)``. A step of the run's own length
applies the coefficients as matrices on the rates (``fill_matrices`` once a run, then
``spread`` and ``finish`` at each stage); a step of another length (event location's) fills
the coefficients for it, a few complex numbers per mode, and goes mode by mode (``to_modal``,
``block_stage``): the same arithmetic to rounding.

The plan of one run (``plan_of``: the system's linear part, at the run's step) is one float
array:
``[blocks, size, offset_1 .. offset_blocks, beta_1 .. beta_(size/2), T (size x size, by
rows), T^-1 (size x size)]``: ``blocks`` blocks of ``size`` states starting at the offsets,
every block with the same operator. An empty plan (``blocks = 0``) is plain RK4, to the bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import njit

__all__ = [
    "FIRST_COEFFICIENT",
    "N_COEFFICIENTS",
    "RK4_ACCURATE_PHASE",
    "RK4_STABLE_PHASE",
    "TARGETS",
    "TARGETS_AT",
    "block_stage",
    "empty_plan",
    "fill_coefficients",
    "fill_matrices",
    "finish",
    "linear_plan",
    "plan_blocks",
    "plan_of",
    "rk4_suffices",
    "spread",
    "stacked_plans",
    "to_modal",
]

N_COEFFICIENTS = 10
"""Coefficient functions of the step: A_an; A_bn, A_ba; A_cn, A_ca, A_cb (the stages a, b,
c on the rates at the start and at the stages before) and D_n, D_a, D_b, D_c (the step)."""

FIRST_COEFFICIENT = (0, 1, 3, 6)
"""Where each stage's coefficients start (stage a: A_an; b: A_bn, A_ba; c: A_cn, A_ca,
A_cb; the step: D_n .. D_c), in the order of ``N_COEFFICIENTS``."""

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


def empty_plan() -> np.ndarray:
    """The plan of a system with no linear block: plain RK4."""
    return np.zeros(2)


def linear_plan(offsets: Sequence[int], frequencies: np.ndarray, modes: np.ndarray,
                inverse: np.ndarray) -> np.ndarray:
    """The plan of blocks at state ``offsets`` sharing one lossless operator ``L = modes
    Omega inverse``, ``Omega`` block-diagonal with ``[[0, beta_j], [-beta_j, 0]]``,
    ``frequencies`` the beta_j (rad/s)."""
    size = modes.shape[0]
    if size % 2 or modes.shape != (size, size) or inverse.shape != (size, size) \
            or frequencies.shape != (size // 2,):
        raise ValueError("a linear block needs size/2 frequencies and size x size modes")
    return np.concatenate([[float(len(offsets)), float(size)], np.asarray(offsets, float),
                           frequencies, modes.ravel(), inverse.ravel()])


def rk4_suffices(frequencies: np.ndarray, resolved: int, step: float) -> bool:
    """Whether RK4 itself integrates modes of ``frequencies`` (rad/s, by size) well enough at
    ``step`` s: the first ``resolved`` advancing at most ``RK4_ACCURATE_PHASE`` rad a step,
    every one at most ``RK4_STABLE_PHASE``."""
    phases = np.abs(np.asarray(frequencies)) * step
    return bool(np.all(phases <= RK4_STABLE_PHASE)
                and np.all(phases[:resolved] <= RK4_ACCURATE_PHASE))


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
    return linear_plan(offsets, frequencies, modes, inverse)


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


@njit(error_model="numpy", cache=True)
def phi_functions(z: complex) -> tuple[complex, complex, complex, complex]:
    """(e^z, phi_1, phi_2, phi_3) of z: phi_k(z) = sum_j z^j / (j + k)!, the closed forms
    (e^z - 1)/z, (e^z - 1 - z)/z^2, (e^z - 1 - z - z^2/2)/z^3 away from 0."""
    exponential = np.exp(z)
    if abs(z) >= SERIES_RADIUS:
        return (exponential, (exponential - 1.0) / z, (exponential - 1.0 - z) / (z * z),
                (exponential - 1.0 - z - 0.5 * z * z) / (z * z * z))
    first = 0.0 + 0.0j
    second = 0.0 + 0.0j
    third = 0.0 + 0.0j
    # The j-th terms z^j/(j+1)!, z^j/(j+2)!, z^j/(j+3)!, each from the one before.
    term_first = 1.0 + 0.0j
    term_second = 0.5 + 0.0j
    term_third = 1.0 / 6.0 + 0.0j
    for j in range(_SERIES_TERMS):
        first += term_first
        second += term_second
        third += term_third
        term_first *= z / (j + 2.0)
        term_second *= z / (j + 3.0)
        term_third *= z / (j + 4.0)
    return exponential, first, second, third


@njit(error_model="numpy", cache=True)
def fill_coefficients(plan: np.ndarray, h: float, out: np.ndarray) -> None:
    """The ten coefficients of a step of ``h`` s for each mode of ``plan``'s operator, into
    ``out`` (``N_COEFFICIENTS`` x size): row k, columns 2j and 2j + 1, Re and Im of the k-th
    function at z = i h beta_j (their order is ``N_COEFFICIENTS``'s).

    Cox and Matthews's stages, a = e^(z/2) y + Q N_n, b = e^(z/2) y + Q N_a,
    c = e^(z/2) a + Q (2 N_b - N_n), with Q = h (e^(z/2) - 1)/z, and the step
    e^z y + h [f1 N_n + 2 f2 (N_a + N_b) + f3 N_c], f1 = phi_1 - 3 phi_2 + 4 phi_3,
    f2 = phi_2 - 2 phi_3, f3 = 4 phi_3 - phi_2, with N = f - L y substituted."""
    blocks, size = int(plan[0]), int(plan[1])
    for j in range(size // 2):
        z = 1j * h * plan[2 + blocks + j]
        half, quarter_first, _, _ = phi_functions(0.5 * z)
        _, first, second, third = phi_functions(z)
        q = 0.5 * h * quarter_first
        a_an = q
        a_bn = q * (1.0 - half)
        a_ba = q
        a_cn = (1.0 - 2.0 * half) * q * (1.0 - half)
        a_ca = 2.0 * q * (1.0 - half)
        a_cb = 2.0 * q
        f1 = first - 3.0 * second + 4.0 * third
        f2 = second - 2.0 * third
        f3 = 4.0 * third - second
        d_n = h * f1 - z * (2.0 * f2 * (a_an + a_bn) + f3 * a_cn)
        d_a = 2.0 * h * f2 - z * (2.0 * f2 * a_ba + f3 * a_ca)
        d_b = 2.0 * h * f2 - z * f3 * a_cb
        d_c = h * f3
        values = (a_an, a_bn, a_ba, a_cn, a_ca, a_cb, d_n, d_a, d_b, d_c)
        for k in range(N_COEFFICIENTS):
            out[k, 2 * j] = values[k].real
            out[k, 2 * j + 1] = values[k].imag


@njit(error_model="numpy", cache=True, _nrt=False)
def to_modal(plan, rates, hat, row):
    """``hat[row]``: T^-1 times each block's share of ``rates`` (its modal coordinates)."""
    blocks, size = int(plan[0]), int(plan[1])
    inverse_at = 2 + blocks + size // 2 + size * size
    for b in range(blocks):
        start = int(plan[2 + b])
        for i in range(size):
            total = 0.0
            for k in range(size):
                total += plan[inverse_at + i * size + k] * rates[start + k]
            hat[row, b * size + i] = total


@njit(error_model="numpy", cache=True, _nrt=False)
def block_stage(plan, coefficients, first, count, hat, y0, out):
    """Each block's share of ``out``: ``y0`` plus T times the sum over r < ``count`` of the
    coefficient ``first + r`` applied to ``hat[r]`` (mode by mode, as 2 x 2 rotations-and-
    scalings); ``hat``'s last row is the scratch for the modal sum."""
    blocks, size = int(plan[0]), int(plan[1])
    modes_at = 2 + blocks + size // 2
    work = hat.shape[0] - 1
    for b in range(blocks):
        start = int(plan[2 + b])
        column = b * size
        for j in range(size // 2):
            one = 0.0
            two = 0.0
            for r in range(count):
                real = coefficients[first + r, 2 * j]
                imaginary = coefficients[first + r, 2 * j + 1]
                u = hat[r, column + 2 * j]
                w = hat[r, column + 2 * j + 1]
                one += real * u + imaginary * w
                two += real * w - imaginary * u
            hat[work, 2 * j] = one
            hat[work, 2 * j + 1] = two
        for i in range(size):
            total = 0.0
            for k in range(size):
                total += plan[modes_at + i * size + k] * hat[work, k]
            out[start + i] = y0[start + i] + total


TARGETS = (0, 1, 3, 6, 2, 4, 7, 5, 8, 9)
"""The coefficients each of the step's four rates enters, in the order of the stages they
make (a, b, c, the step), rate after rate: f_n in A_an, A_bn, A_cn, D_n; f_a in A_ba, A_ca,
D_a; f_b in A_cb, D_b; f_c in D_c (rate r's are the 4 - r from ``TARGETS_AT[r]``)."""

TARGETS_AT = (0, 4, 7, 9)
"""Where each rate's coefficients start in ``TARGETS``."""

@njit(error_model="numpy", cache=True, _nrt=False)
def fill_matrices(plan, coefficients, matrices):
    """Each coefficient of ``coefficients`` (``fill_coefficients``) as the matrix it is on a
    block's states, T g(h Omega) T^-1, into ``matrices``: for each rate r in turn (f_n, f_a,
    f_b, f_c), the matrices of the coefficients it enters (``TARGETS``) stacked row-wise,
    column by column, so that a rate's share of every later stage is one product with long
    columns (``spread``). What a step of the run's own length applies to the rates directly,
    without their modal coordinates."""
    blocks, size = int(plan[0]), int(plan[1])
    modes_at = 2 + blocks + size // 2
    inverse_at = modes_at + size * size
    at = 0
    for r in range(4):
        count = 4 - r
        rows = count * size
        for k in range(size):
            for t in range(count):
                c = TARGETS[TARGETS_AT[r] + t]
                for i in range(size):
                    total = 0.0
                    for j in range(size // 2):
                        real = coefficients[c, 2 * j]
                        imaginary = coefficients[c, 2 * j + 1]
                        one = plan[inverse_at + 2 * j * size + k]
                        two = plan[inverse_at + (2 * j + 1) * size + k]
                        total += (plan[modes_at + i * size + 2 * j] * (real * one + imaginary * two)
                                  + plan[modes_at + i * size + 2 * j + 1]
                                  * (real * two - imaginary * one))
                    matrices[at + k * rows + t * size + i] = total
        at += size * rows


@njit(error_model="numpy", cache=True, _nrt=False, inline="always")
def spread(plan, matrices, r, rates, sums):
    """Add rate ``r``'s share (``rates``, of ``f_n``, ``f_a``, ``f_b``, ``f_c`` the r-th) to
    the sums of the stages it enters: ``sums[(4 b + t) size + i]`` is the increment of block
    b's i-th state at stage t (a, b, c, the step), from the matrices of ``fill_matrices``."""
    blocks, size = int(plan[0]), int(plan[1])
    rows = (4 - r) * size
    # Where rate r's stacked matrices start: after those of the rates before it.
    at = size * size * (N_COEFFICIENTS - (4 - r) * (5 - r) // 2)
    for b in range(blocks):
        start = int(plan[2 + b])
        first = (4 * b + r) * size
        for k in range(size):
            value = rates[start + k]
            base = at + k * rows
            for i in range(rows):
                sums[first + i] += matrices[base + i] * value


@njit(error_model="numpy", cache=True, _nrt=False, inline="always")
def finish(plan, sums, t, y0, out):
    """Each block's share of ``out``: ``y0`` plus its increment at stage ``t``."""
    blocks, size = int(plan[0]), int(plan[1])
    for b in range(blocks):
        start = int(plan[2 + b])
        first = (4 * b + t) * size
        for i in range(size):
            out[start + i] = y0[start + i] + sums[first + i]
