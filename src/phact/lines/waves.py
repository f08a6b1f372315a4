"""A lumped line's lossless waves as modes: the linear part the engine propagates exactly.

Without friction, and with the valve's flow into its first segment and the chamber's pressure
at its far end taken as inputs, the N-segment line of :mod:`phact.lines.lumped` is linear with
constant coefficients. In the flow scaled as a pressure, q_i = m_i c / A, and the time as
tau = t c / l (the segment's crossing time l / c), its 2N states [P_1..P_N, q_1..q_N] obey

    dP_i/dtau = q_(i-1) - q_i   (q_0 an input),
    dq_i/dtau = (l / l_i) (P_i - P_(i+1))   (P_(N+1) an input; l_N = l / 2),

an operator that depends on N alone. Its energy sum P_i^2 + (l_i / l) q_i^2 is conserved, so
in the coordinates that make that sum Euclidean the operator is skew-symmetric: its real
Schur form is 2 x 2 blocks [[0, b_j], [-b_j, 0]] with orthogonal modes, |b_j| =
2 sin((2j - 1) pi / 4N), the ladder's resonances in units of c / l (closed at the valve, open
into the chamber: the first is c / (4 L) as N grows). A line of any length, bore and gas
speed is this operator scaled, so its modes cost nothing more than a product: a sweep over
lengths needs one decomposition per segment count.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

__all__ = ["ladder_operator", "wave_modes"]

_BLOCK_TOLERANCE = 1e-12
"""The real Schur form of a skew-symmetric matrix is block-diagonal to rounding: what is left
off the blocks, relative to the largest entry, must be below this."""


def ladder_operator(segments: int) -> np.ndarray:
    """The dimensionless line operator (2N x 2N) on [P_1..P_N, q_1..q_N], tau = t c / l."""
    n = segments
    operator = np.zeros((2 * n, 2 * n))
    for i in range(n):
        operator[i, n + i] = -1.0
        if i > 0:
            operator[i, n + i - 1] = 1.0
        reach = 2.0 if i == n - 1 else 1.0  # the last face is half a segment from the chamber
        operator[n + i, i] = reach
        if i < n - 1:
            operator[n + i, i + 1] = -reach
    return operator


@cache
def wave_modes(segments: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(b_j, modes, inverse) of the N-segment operator: ``ladder_operator = modes @ Omega @
    inverse``, Omega block-diagonal with [[0, b_j], [-b_j, 0]] blocks (b_j in units of c/l,
    sorted by |b_j|), each array read-only."""
    # Imported here: loading a parameter set builds its line, and needs no SciPy.
    from scipy.linalg import schur

    n = segments
    weights = np.concatenate([np.ones(n), np.sqrt([1.0] * (n - 1) + [0.5])])
    skew = weights[:, None] * ladder_operator(n) / weights[None, :]
    form, orthogonal = schur(skew, output="real")
    off_blocks = form.copy()
    for j in range(n):
        off_blocks[2 * j:2 * j + 2, 2 * j:2 * j + 2] = 0.0
    diagonal = np.abs(np.diag(form)).max()
    scale = np.abs(form).max()
    if np.abs(off_blocks).max() > _BLOCK_TOLERANCE * scale or diagonal > _BLOCK_TOLERANCE * scale:
        raise ArithmeticError(f"the {n}-segment line operator has no lossless real Schur form")
    frequencies = np.array([0.5 * (form[2 * j, 2 * j + 1] - form[2 * j + 1, 2 * j])
                            for j in range(n)])
    order = np.argsort(np.abs(frequencies), kind="stable")
    columns = np.concatenate([[2 * j, 2 * j + 1] for j in order])
    frequencies, orthogonal = frequencies[order], orthogonal[:, columns]
    expected = 2.0 * np.sin((2 * np.arange(1, n + 1) - 1) * math.pi / (4 * n))
    if not np.allclose(np.abs(frequencies), expected, rtol=1e-10, atol=0.0):
        raise ArithmeticError(f"the {n}-segment line's modes are not the ladder's resonances")
    modes = orthogonal / weights[:, None]
    inverse = orthogonal.T * weights[None, :]
    for array in (frequencies, modes, inverse):
        array.setflags(write=False)
    return frequencies, modes, inverse
