"""The coast test (Section 4.4.2's "push of the hand"): how far a pushed payload coasts.

Backdrivability: the centred payload is pushed to a speed and let go, no force applied, under
pure force control (eq. 5.11 with K_x = K_v = 0) or open loop; the distance it coasts gives
the viscous damping that would stop it as soon.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from phact.analysis.testbench.impedance_map import sweep_values
from phact.analysis.testbench.impedance_test import (
    PAYLOAD_MASS_ALLOWED,
    RECORD_INTERVAL,
    check_duration,
)
from phact.control import ImpedanceController, OpenLoop
from phact.engine import Executor, Recording
from phact.loads import RigidPayload
from phact.parameters import ActuatorParameters
from phact.signals import Step
from phact.simulation import InitialState, Simulation, run_batch
from phact.validation import non_negative, positive

__all__ = ["PUSH_VELOCITY", "CoastMeasurement", "coast", "coast_batch"]

PUSH_VELOCITY = 0.3
"""Speed of the coast test's push, m/s (1 ft/s: a push of the hand)."""


@dataclass(frozen=True)
class CoastMeasurement:
    """How far a pushed payload coasts (Section 4.4.2's "push of the hand"), SI.

    ``coast_distance`` m: travel until the ram first stops or reverses (or strikes a stop:
    ``reached_stop``, or the window ends); ``equivalent_damping`` = M v_0 / distance, N s/m:
    the viscous damping that would stop the mass M in that distance (an upper bound when the
    stop was reached); ``force_gain`` A/N (0: open loop, the air spring).
    """

    supply_pressure: float
    force_gain: float
    push_velocity: float
    coast_distance: float
    coast_time: float
    equivalent_damping: float
    reached_stop: bool


def coast(
    actuator: ActuatorParameters,
    *,
    force_gains: Sequence[float],
    payload_mass: float,
    push_velocity: float = PUSH_VELOCITY,
    duration: float = 1.0,
) -> list[CoastMeasurement]:
    """Push the centred payload to ``push_velocity`` m/s and let it coast, no force applied.

    Each of ``force_gains`` (A/N) is pure force control (eq. 5.11 with K_x = K_v = 0: the
    controller tries to make the ram vanish); a gain of 0 is the open-loop actuator (zero
    current). The thesis's backdrivability test: at about 10 psig supply and the highest
    stable gain "the inertia of the payload alone is enough to sustain motion" (p. 80).
    """
    gains = sweep_values("force_gains", force_gains, '"3 mA/lbf" (0 for open loop)')
    return coast_batch([(actuator, gain, payload_mass) for gain in gains],
                       push_velocity=push_velocity, duration=duration)


def coast_batch(
    cases: Sequence[tuple[ActuatorParameters, float, float]],
    *,
    push_velocity: float = PUSH_VELOCITY,
    duration: float = 1.0,
    executor: Executor | None = None,
) -> list[CoastMeasurement]:
    """:func:`coast` for many ``(actuator, force_gain [A/N], payload_mass [kg])`` cases at
    once, each a run of the engine's batches (closed loops and open loops apart, on
    ``executor``: this process by default, or a Dask cluster's)."""
    positive("push_velocity", push_velocity, 'must be a speed > 0, e.g. "1 ft/s"')
    check_duration(duration)
    simulations = []
    for actuator, gain, payload_mass in cases:
        non_negative("payload_mass", payload_mass, PAYLOAD_MASS_ALLOWED)
        non_negative("force_gain", gain, 'must be a force gain >= 0 in A/N (0: open loop)')
        load = RigidPayload(mass=payload_mass)
        initial = InitialState.at_null(actuator, velocity=push_velocity)
        simulations.append(
            Simulation(actuator, load, ImpedanceController(Step(0.0), 0.0, gain), initial)
            if gain > 0.0 else Simulation(actuator, load, OpenLoop(Step(0.0)), initial))
    recording = Recording(interval=RECORD_INTERVAL)
    closed = [i for i, (_, g, _) in enumerate(cases) if g > 0.0]
    opened = [i for i, (_, g, _) in enumerate(cases) if g == 0.0]
    runs: dict[int, Any] = {}
    for members in (closed, opened):
        if members:
            batch = run_batch([simulations[i] for i in members], duration, recording=recording,
                              executor=executor)
            runs.update(zip(members, batch, strict=True))
    return [_measured(runs[index], actuator, gain, payload_mass, push_velocity)
            for index, (actuator, gain, payload_mass) in enumerate(cases)]


def _measured(run, actuator: ActuatorParameters, gain: float, payload_mass: float,
              push_velocity: float) -> CoastMeasurement:
    """How far the run coasted before it first stopped or reversed."""
    mass = actuator.actuator_mass + payload_mass
    velocity, position = np.asarray(run["velocity"]), np.asarray(run["position"])
    stopped = np.nonzero(velocity <= 0.0)[0]
    end = int(stopped[0]) if stopped.size else velocity.size - 1
    distance = float(position[end])
    reached = bool(abs(distance) >= actuator.half_stroke * (1.0 - 1e-9))
    return CoastMeasurement(
        supply_pressure=actuator.supply_pressure, force_gain=gain,
        push_velocity=push_velocity, coast_distance=distance,
        coast_time=float(run.time[end]),
        equivalent_damping=mass * push_velocity / distance if distance > 0 else math.inf,
        reached_stop=reached,
    )
