"""The comparisons: the hand-written SciPy model (in one process and in many), python-control.

The hand-written model (``handwritten_model.py``) is what a user would write without phact.
Its batch is run over the same members as phact's batch, all of them, measured: once in
this one process, and once over a pool of worker processes, one per core, spawned and
warmed (imports done, one run each) before the clock starts. python-control drives phact's
own compiled right-hand side, an approximation of the hybrid system (no events).
"""

from __future__ import annotations

import math
import multiprocessing
import time
from dataclasses import asdict

import handwritten_model as hand
import numpy as np
from fig3_14 import ADAPTIVE_RTOL, BATCH_RECORD_INTERVAL


def check_same_case(values: hand.Values, sim) -> None:
    """Raise if the hand-written model's numbers are not those of phact's ``sim``.

    The hand-written model derives its constants from the parameter fields itself; this
    checks them against the simulation phact builds, so that both run the same case.
    """
    a = sim.actuator
    pairs = {
        "moving_mass": sim.moving_mass(),
        "damper_coefficient": a.damper_force_coefficient,
        "slip": a.slip,
        "spool_gain": a.spool_gain,
        "position_gain": sim.controller.gain,
        "command": sim.controller.signal.amplitude,
        "command_start": sim.controller.signal.start,
        "supply_pressure": a.supply_pressure,
        "average_pressure": a.average_pressure,
        "average_density": a.average_density,
        "damping": a.viscous_damping + sim.load.damping,
    }
    own = asdict(values)
    for name, expected in pairs.items():
        if not math.isclose(own[name], expected, rel_tol=1e-12, abs_tol=0.0):
            raise RuntimeError(f"hand-written {name} = {own[name]!r}, phact's {expected!r}")
    initial = values.initial_state()
    if not np.allclose(initial, sim.state_vector()[:5], rtol=1e-12, atol=0.0):
        raise RuntimeError("hand-written initial state differs from phact's")


def handwritten_single(repeats: int, integrate=hand.simulate) -> tuple[float, hand.Run]:
    """Best wall time of ``repeats`` nominal runs (after one untimed), and the best run.

    ``integrate`` is ``hand.simulate`` (solve_ivp) or ``hand.simulate_odeint``.
    """
    values = hand.thesis_values()
    integrate(values)
    runs = [integrate(values) for _ in range(repeats)]
    best = min(runs, key=lambda run: run.wall)
    return best.wall, best


def handwritten_batch(values: list[hand.Values]) -> tuple[float, list[np.ndarray]]:
    """Wall time of every member run in turn in this process, and their positions."""
    start = time.perf_counter()
    positions = [hand.run_member(v, BATCH_RECORD_INTERVAL) for v in values]
    return time.perf_counter() - start, positions


def _warm_worker(barrier, values: hand.Values) -> None:
    """Pool initializer: import and run once, then wait until every worker is ready."""
    hand.run_member(values, BATCH_RECORD_INTERVAL)
    barrier.wait()


def _member(values: hand.Values) -> np.ndarray:
    return hand.run_member(values, BATCH_RECORD_INTERVAL)


def handwritten_batch_processes(
    values: list[hand.Values], processes: int
) -> tuple[float, float, list[np.ndarray]]:
    """The batch over ``processes`` spawned workers: (wall s, pool start-up s, positions).

    The wall time is that of ``Pool.map`` over every member on a pool whose workers have
    all imported their modules and run the model once; the start-up is reported apart.
    """
    context = multiprocessing.get_context("spawn")
    barrier = context.Barrier(processes)
    start = time.perf_counter()
    with context.Pool(processes, _warm_worker, (barrier, values[0])) as pool:
        pool.map(abs, range(processes))
        startup = time.perf_counter() - start
        start = time.perf_counter()
        positions = pool.map(_member, values)
        wall = time.perf_counter() - start
    return wall, startup, positions


def control_response(sim, sample_times: np.ndarray) -> tuple[float, object, int]:
    """Run ``sim`` with python-control's ``input_output_response``: wall s, response, calls.

    The update function calls the compiled ``rhs``. python-control has no events, so the
    stick/slip modes are refreshed by calling ``post_step`` on a copy of the state at every
    evaluation (and a stuck ram's velocity is taken as zero there): an approximation of the
    hybrid system, since the adaptive solver's trial evaluations switch the modes too.
    """
    import control

    from phact.model import actuator as model

    kernels = sim.kernels
    mode = sim.mode_vector()
    p = sim.parameter_vector()
    dy = np.empty(sim.n_states)
    calls = [0]

    def update(t, x, u, params):
        calls[0] += 1
        y = np.array(x, dtype=float)
        kernels.post_step(t, y, mode, p)
        if mode[model.MODE_STUCK] != 0.0:
            y[model.VELOCITY] = 0.0
        kernels.rhs(t, y, mode, p, dy)
        return dy.copy()

    system = control.nlsys(
        update,
        None,
        inputs=0,
        outputs=sim.n_states,
        states=sim.n_states,
        name="phact_fig3_14",
    )
    x0 = sim.state_vector()
    options = {"rtol": ADAPTIVE_RTOL, "atol": ADAPTIVE_RTOL * sim.state_scale()}
    start = time.perf_counter()
    response = control.input_output_response(
        system, sample_times, 0.0, x0, solve_ivp_method="RK45", solve_ivp_kwargs=options
    )
    wall = time.perf_counter() - start
    return wall, response, calls[0]
