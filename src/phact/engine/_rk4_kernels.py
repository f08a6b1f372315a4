"""Template of the compiled RK4 integrators of a system (see ``phact.engine.rk4``).

Never compiled as it stands: ``phact.engine.rk4`` writes this source out followed by the
bindings of one system (its ``rhs``, ``post_step``, ``outputs`` and ``guards`` kernels and its
number of guards), and that module is compiled and cached by numba. The number of states is
the length of the state array.

Linear blocks: a run's *plan* (``phact.engine.exponential``) names blocks of states whose
stiff linear part the step propagates exactly (a pneumatic line's waves); with an empty plan
every step is the classical RK4 step, to the bit.

Events: the system's guard functions are evaluated after every step; if one changes sign,
the step is redone in three parts: up to just short of the crossing (bracketed by probes), so
that no stage of it sees the far side of a jump in the right-hand side (a contact closing,
whose damper force steps on), then across the crossing by a short step, where ``post_step``
switches the modes, and the rest of the step under the new modes. Without this a stick or
breakaway would only be noticed at the end of a step, and a jump stepped across would weigh
in a whole stage: O(dt) errors either way.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from phact.engine.exponential import stage_blocks, substeps

EVENT_RESOLUTION = 1e-3
"""An event is bracketed to this fraction of the step before it is stepped across."""

EVENT_TRIES = 24
"""Most probes spent bracketing one event (a guard that jumps halves the bracket each time:
ten probes reach ``EVENT_RESOLUTION``)."""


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


@njit(error_model="numpy", cache=True, _nrt=False)
def advance_exponential(t, y0, y, mode, p, h, k1, k2, k3, k4, stage, plan, sums):
    """One exponential RK4 step (ETDRK4, ``phact.engine.exponential``) of the run's step
    ``h`` from (t, y0) into ``y``, ``k1`` = rhs(t, y0) given: RK4's stages for the states
    outside the plan's blocks, the exponential ones (the plan's matrices) for those in them."""
    n_states = y0.size
    half = 0.5 * h
    # The stage's number as a variable, not a constant: numba would compile a copy of
    # stage_blocks for each constant it is called with.
    r = np.int64(0)
    for j in range(n_states):
        stage[j] = y0[j] + half * k1[j]
    stage_blocks(plan, r, k1, sums, y0, stage)
    rhs(t + half, stage, mode, p, k2)
    for j in range(n_states):
        stage[j] = y0[j] + half * k2[j]
    r += 1
    stage_blocks(plan, r, k2, sums, y0, stage)
    rhs(t + half, stage, mode, p, k3)
    for j in range(n_states):
        stage[j] = y0[j] + h * k3[j]
    r += 1
    stage_blocks(plan, r, k3, sums, y0, stage)
    rhs(t + h, stage, mode, p, k4)
    sixth = h / 6.0
    for j in range(n_states):
        y[j] = y0[j] + sixth * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    r += 1
    stage_blocks(plan, r, k4, sums, y0, y)


@njit(error_model="numpy", cache=True, _nrt=False)
def take_step(t, y0, y, mode, p, h, k1, k2, k3, k4, stage, plan, sums, spare, dt):
    """A step of ``h`` from (t, y0) into ``y``, ``k1`` = rhs(t, y0) given (and left as it
    is), where the plan has blocks: the exponential step at the run's step ``dt`` and, at
    another (event location's), RK4 in sub-steps short enough for the plan's waves
    (``spare``: two scratch rows, the sub-step's start and its k1); RK4's without blocks
    (the steps of event location: a run's own steps call ``advance`` themselves then, as
    before there were blocks, for the same speed)."""
    if plan[0] == 0.0:
        advance(t, y0, y, mode, p, h, k1, k2, k3, k4, stage)
        return
    if h == dt:
        advance_exponential(t, y0, y, mode, p, h, k1, k2, k3, k4, stage, plan, sums)
        return
    count = substeps(plan, h)
    sub = h / count
    start, rates = spare[0], spare[1]
    for j in range(y0.size):
        start[j] = y0[j]
        rates[j] = k1[j]
    for i in range(count):
        if i > 0:
            for j in range(y0.size):
                start[j] = y[j]
            rhs(t + i * sub, start, mode, p, rates)
        advance(t + i * sub, start, y, mode, p, sub, rates, k2, k3, k4, stage)


@njit(error_model="numpy", cache=True, _nrt=False)
def first_crossing(low, high, g_low, g_high):
    """Offset in (low, high] where the first guard to change sign between ``g_low`` (at
    ``low``) and ``g_high`` (at ``high``) crosses zero, linearly interpolated; ``high`` + 1
    if none does."""
    found = high + 1.0
    for j in range(N_GUARDS):
        if (g_low[j] < 0.0) != (g_high[j] < 0.0):
            crossing = low + (high - low) * g_low[j] / (g_low[j] - g_high[j])
            if crossing < found:
                found = crossing
    return found


@njit(error_model="numpy", cache=True, _nrt=False)
def step_to_event(t, start, y, mode, p, dt, crossing, k1, k2, k3, k4, stage, before, after,
                  probe, plan, sums, spare):
    """From (t, ``start``), with a guard crossing found at offset ``crossing`` of the step
    ``dt``, step into ``y`` just past the event and return the offset reached.

    The event is bracketed first, between a near-side offset (``start``, ``before`` and
    ``k1`` move up to it) and a far-side one: probes at the interpolated crossing, or, when
    one end of the bracket has moved twice running (the interpolation is poor, as for a guard
    that jumps), at its middle, until it is ``EVENT_RESOLUTION`` of ``dt`` wide. The step
    across is then that short, which is all that a jump in the right-hand side weighs in.
    """
    n_states = start.size
    low, high = 0.0, dt
    moved, stale = 0, 0
    for _ in range(EVENT_TRIES):
        width = high - low
        if width <= EVENT_RESOLUTION * dt:
            break
        if stale >= 2:
            trial = low + 0.5 * width
        else:
            trial = min(max(crossing, low + 0.01 * width), high - 0.01 * width)
        take_step(t + low, start, y, mode, p, trial - low, k1, k2, k3, k4, stage, plan, sums,
                  spare, dt)
        guards(t + trial, y, mode, p, probe)
        if first_crossing(low, trial, before, probe) <= trial:
            side = 1
            high = trial
            for j in range(N_GUARDS):
                after[j] = probe[j]
        else:
            side = -1
            low = trial
            for j in range(n_states):
                start[j] = y[j]
            for j in range(N_GUARDS):
                before[j] = probe[j]
            rhs(t + low, start, mode, p, k1)
        stale = stale + 1 if side == moved else 1
        moved = side
        crossing = first_crossing(low, high, before, after)
    reached = min(high + EVENT_RESOLUTION * dt, dt)
    take_step(t + low, start, y, mode, p, reached - low, k1, k2, k3, k4, stage, plan, sums,
              spare, dt)
    return reached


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
def steps(y, start, mode, p, plan, t0, dt, n_steps, record_every, out, k1, k2, k3, k4, stage,
          before, after, probe, summarize, summary, samples, band, sums, spare):
    n_states = y.size
    exponential = plan[0] != 0.0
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
        if exponential:
            take_step(t, start, y, mode, p, dt, k1, k2, k3, k4, stage, plan, sums, spare, dt)
        else:
            advance(t, start, y, mode, p, dt, k1, k2, k3, k4, stage)
        guards(t + dt, y, mode, p, after)
        crossing = first_crossing(0.0, dt, before, after)
        if crossing < dt:
            h = step_to_event(t, start, y, mode, p, dt, crossing, k1, k2, k3, k4, stage,
                              before, after, probe, plan, sums, spare)
            status = post_step(t + h, y, mode, p)
            if status == 0.0:
                for j in range(n_states):
                    start[j] = y[j]
                rhs(t + h, start, mode, p, k1)
                take_step(t + h, start, y, mode, p, dt - h, k1, k2, k3, k4, stage, plan, sums,
                          spare, dt)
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
    if (not summarize and status == 0.0 and done > 0 and until_record != record_every
            and row < capacity):
        # The record interval need not divide the run: its last step is kept too, so that a
        # run's record ends at its duration (plan() leaves a row for it).
        keep(t0 + (done - 1) * dt + dt, y, p, current, command, force, friction, out, row,
             summarize, samples)
        row += 1
    if summarize:
        close_summary(t0 + done * dt, y, current, force, summary, samples, row,
                      record_every * dt, band, status, done)
    return done


@njit(error_model="numpy", cache=True)
def _scratch(plan, n_states):
    """Scratch for the exponential step: its stages' sums, and two rows for sub-steps."""
    return np.zeros(max(4 * int(plan[0]) * int(plan[1]), 1)), np.zeros((2, n_states))


@njit(error_model="numpy", cache=True)
def integrate(y0, mode0, p, plan, t0, dt, n_steps, record_every, out):
    n_states = y0.size
    y = y0.copy()
    mode = mode0.copy()
    sums, spare = _scratch(plan, n_states)
    done = steps(
        y, y0.copy(), mode, p, plan, t0, dt, n_steps, record_every, out, np.zeros(n_states),
        np.zeros(n_states), np.zeros(n_states), np.zeros(n_states), np.empty(n_states),
        np.empty(N_GUARDS), np.empty(N_GUARDS), np.empty(N_GUARDS), False, np.empty(0),
        np.empty(0), 0.0, sums, spare,
    )
    return y, mode, done


@njit(error_model="numpy", cache=True)
def summarize(y0, mode0, p, plan, t0, dt, n_steps, record_every, samples, band, summary):
    """A run kept as its summary (``summary``, filled in), its position sampled into
    ``samples`` every ``record_every`` steps for the settling time."""
    n_states = y0.size
    y = y0.copy()
    mode = mode0.copy()
    sums, spare = _scratch(plan, n_states)
    steps(
        y, y0.copy(), mode, p, plan, t0, dt, n_steps, record_every, np.empty((0, 0)),
        np.zeros(n_states), np.zeros(n_states), np.zeros(n_states), np.zeros(n_states),
        np.empty(n_states), np.empty(N_GUARDS), np.empty(N_GUARDS), np.empty(N_GUARDS), True,
        summary, samples, band, sums, spare,
    )


# A batch is a slice of rows per call, the GIL released, so that threads take slices as they
# finish (``phact.engine.threads``) rather than splitting the rows in advance as prange does,
# which left the whole batch waiting on a thread the operating system held back.
@njit(cache=True, nogil=True)
def summarize_batch(y0s, mode0s, ps, plans, t0, dt, n_steps, record_every, samples, band,
                    summaries, start, stop):
    """The summaries of rows ``start`` to ``stop``; ``samples`` has one scratch row per row,
    ``plans`` one exponential-step plan per row."""
    for b in range(start, stop):
        summarize(y0s[b], mode0s[b], ps[b], plans[b], t0, dt, n_steps, record_every, samples[b],
                  band, summaries[b])


@njit(cache=True, nogil=True)
def integrate_batch(y0s, mode0s, ps, plans, t0, dt, n_steps, record_every, outs, finals, modes,
                    done, start, stop):
    """Rows ``start`` to ``stop`` of a batch: each one's recording, final state and modes."""
    for b in range(start, stop):
        y, mode, steps = integrate(y0s[b], mode0s[b], ps[b], plans[b], t0, dt, n_steps,
                                   record_every, outs[b])
        finals[b] = y
        modes[b] = mode
        done[b] = steps
