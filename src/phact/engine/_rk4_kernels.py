"""Template of the compiled RK4 integrators of a system (see ``phact.engine.rk4``).

Never compiled as it stands: ``phact.engine.rk4`` writes this source out followed by the
bindings of one system (its ``rhs``, ``post_step``, ``outputs`` and ``guards`` kernels and its
number of guards), and that module is compiled and cached by numba. The number of states is
the length of the state array.

Events: the system's guard functions are evaluated after every step; if one changes sign,
the step is redone to the (linearly interpolated) crossing, ``post_step`` switches the modes
there, and the rest of the step is taken under the new modes. Without this a stick or
breakaway would only be noticed at the end of a step, an O(dt) timing error.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

EVENT_OVERSHOOT = 0.01
"""An event is placed this fraction of the remaining step past its interpolated instant, so
that the state handed to ``post_step`` lies just beyond the switching surface."""


def _unbound(*args):
    raise RuntimeError("template integrator called without the bindings of a system")


# ---- placeholders, rebound by the generated module ----
N_GUARDS = 1
rhs = post_step = write_row = guards = track = trace = close_summary = _unbound


@njit(error_model="numpy", cache=True, _nrt=False)
def advance(t, y0, y, mode, p, h, k1, k2, k3, k4, stage):
    """One RK4 step of ``h`` from (t, y0) into ``y``, with ``k1`` = rhs(t, y0) given."""
    n_states = y0.size
    half = 0.5 * h
    for j in range(n_states):
        stage[j] = y0[j] + half * k1[j]
    rhs(t + half, stage, mode, p, k2)
    for j in range(n_states):
        stage[j] = y0[j] + half * k2[j]
    rhs(t + half, stage, mode, p, k3)
    for j in range(n_states):
        stage[j] = y0[j] + h * k3[j]
    rhs(t + h, stage, mode, p, k4)
    sixth = h / 6.0
    for j in range(n_states):
        y[j] = y0[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])


# The stepping loop allocates nothing, so it is compiled without reference counting (numba's
# _nrt=False), and the step is a call, not inlined: arrays flowing through inlined code would
# be counted at every step. Each step's k1 = rhs(t, y) is evaluated at the end of the step
# before (after its events), where it also gives what is recorded its forces for free.
@njit(error_model="numpy", cache=True, _nrt=False)
def keep(t, y, p, current, command, force, friction, out, row, summarize, samples):
    """Record a sample: a row of ``out``, or (``summarize``) the summary's trace value."""
    if summarize:
        samples[row] = trace(y)
    else:
        write_row(t, y, p, current, command, force, friction, out, row)


@njit(error_model="numpy", cache=True, _nrt=False)
def steps(y, start, mode, p, t0, dt, n_steps, record_every, out, k1, k2, k3, k4, stage,
          before, after, summarize, summary, samples, band):
    n_states = y.size
    capacity = samples.size if summarize else out.shape[0]
    # The modes must agree with the initial state (a ram released at rest under a force above
    # breakaway slides from t0, as in the reference), or a stick lasts a whole first step.
    status = post_step(t0, y, mode, p)
    current, command, force, friction = rhs(t0, y, mode, p, k1)
    keep(t0, y, p, current, command, force, friction, out, 0, summarize, samples)
    if summarize:
        track(y, mode, current, force, summary, True)
    row = 1
    until_record = record_every
    guards(t0, y, mode, p, before)
    done = n_steps if status == 0.0 else 0
    for i in range(done):
        t = t0 + i * dt
        for j in range(n_states):
            start[j] = y[j]
        advance(t, start, y, mode, p, dt, k1, k2, k3, k4, stage)
        guards(t + dt, y, mode, p, after)
        fraction = 2.0
        for j in range(N_GUARDS):
            if (before[j] < 0.0) != (after[j] < 0.0):
                crossing = before[j] / (before[j] - after[j])
                if crossing < fraction:
                    fraction = crossing
        if fraction < 1.0:
            fraction += EVENT_OVERSHOOT * (1.0 - fraction)
            h = fraction * dt
            advance(t, start, y, mode, p, h, k1, k2, k3, k4, stage)
            status = post_step(t + h, y, mode, p)
            if status == 0.0:
                for j in range(n_states):
                    start[j] = y[j]
                rhs(t + h, start, mode, p, k1)
                advance(t + h, start, y, mode, p, dt - h, k1, k2, k3, k4, stage)
        status = post_step(t + dt, y, mode, p)
        current, command, force, friction = rhs(t + dt, y, mode, p, k1)
        if summarize:
            track(y, mode, current, force, summary, False)
        if status != 0.0:
            if row < capacity:
                keep(t + dt, y, p, current, command, force, friction, out, row, summarize,
                     samples)
                row += 1
            done = i + 1
            break
        guards(t + dt, y, mode, p, before)
        until_record -= 1
        if until_record == 0:
            until_record = record_every
            if row < capacity:
                keep(t + dt, y, p, current, command, force, friction, out, row, summarize,
                     samples)
                row += 1
    if summarize:
        close_summary(t0 + done * dt, y, current, force, summary, samples, row,
                      record_every * dt, band, status, done)
    return done


@njit(error_model="numpy", cache=True)
def integrate(y0, mode0, p, t0, dt, n_steps, record_every, out):
    n_states = y0.size
    y = y0.copy()
    mode = mode0.copy()
    done = steps(
        y, y0.copy(), mode, p, t0, dt, n_steps, record_every, out, np.zeros(n_states),
        np.zeros(n_states), np.zeros(n_states), np.zeros(n_states), np.empty(n_states),
        np.empty(N_GUARDS), np.empty(N_GUARDS), False, np.empty(0), np.empty(0), 0.0,
    )
    return y, mode, done


@njit(error_model="numpy", cache=True)
def summarize(y0, mode0, p, t0, dt, n_steps, record_every, samples, band, summary):
    """A run kept as its summary (``summary``, filled in), its position sampled into
    ``samples`` every ``record_every`` steps for the settling time."""
    n_states = y0.size
    y = y0.copy()
    mode = mode0.copy()
    steps(
        y, y0.copy(), mode, p, t0, dt, n_steps, record_every, np.empty((0, 0)),
        np.zeros(n_states), np.zeros(n_states), np.zeros(n_states), np.zeros(n_states),
        np.empty(n_states), np.empty(N_GUARDS), np.empty(N_GUARDS), True, summary, samples,
        band,
    )


@njit(parallel=True, cache=True)
def summarize_batch(y0s, mode0s, ps, t0, dt, n_steps, record_every, samples, band, summaries):
    """Every row's summary, in parallel; ``samples`` has one scratch row per member."""
    for b in prange(y0s.shape[0]):
        summarize(y0s[b], mode0s[b], ps[b], t0, dt, n_steps, record_every, samples[b], band,
                  summaries[b])


@njit(parallel=True, cache=True)
def integrate_batch(y0s, mode0s, ps, t0, dt, n_steps, record_every, outs, finals, modes, done):
    for b in prange(y0s.shape[0]):
        y, mode, steps = integrate(y0s[b], mode0s[b], ps[b], t0, dt, n_steps, record_every, outs[b])
        finals[b] = y
        modes[b] = mode
        done[b] = steps
