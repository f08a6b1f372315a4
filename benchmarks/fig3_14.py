"""The benchmarks' one scenario, Fig. 3-14 built as phact builds it, and its batch spread.

Closed-loop position step, k_x = 1.7, damper installed, thesis payload, 2 s simulated, as
``phact.experiments.chapter3.position_closed_loop`` builds it. A batch varies the supply
pressure +-10 % and the payload mass +-20 % (uniform, seed 1983).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from phact.control import PositionFeedback
from phact.loads import RigidPayload
from phact.parameters import (
    THESIS_SET,
    ActuatorParameters,
    Payload,
    load_parameter_set,
    load_payload,
    reference_variables,
)
from phact.signals import Step
from phact.simulation import InitialState, Simulation

DURATION = 2.0
"""Simulated time of every run, s."""
GAIN = 1.7
"""Dimensionless position gain k_x of Fig. 3-14 (eq. 3.32)."""
COMMAND_FRACTION = 0.1
"""Command step, in units of the reference position x*."""
COMMAND_START = 0.01
"""Instant of the command step, s."""
SUPPLY_SPREAD = 0.10
"""Batch: supply pressure drawn uniformly within +-10 % of nominal."""
MASS_SPREAD = 0.20
"""Batch: payload mass drawn uniformly within +-20 % of nominal."""
BATCH_SEED = 1983
BATCH_RECORD_INTERVAL = 0.01
"""Batch runs record every 10 ms."""
SAMPLE_INTERVAL = 1e-3
"""Recording interval of the adaptive single runs (RK4's default: 2000 samples, also 1 ms)."""
ADAPTIVE_RTOL = 1e-6
"""Relative tolerance of the adaptive comparisons (atol = rtol x state scale)."""
REFERENCE_RTOL = 1e-10
"""Relative tolerance of the reference, ``ScipyReference`` (LSODA) on phact's kernels."""


@lru_cache(maxsize=1)
def thesis_set() -> tuple[ActuatorParameters, Payload]:
    """The thesis parameter set and payload, read once."""
    return load_parameter_set(THESIS_SET), load_payload(THESIS_SET)


def build_simulation(supply_scale: float = 1.0, mass_scale: float = 1.0) -> Simulation:
    """Fig. 3-14, k_x = 1.7, damper installed (as ``chapter3.position_closed_loop`` builds it).

    ``supply_scale`` and ``mass_scale`` scale the supply pressure (and with it the initial
    chamber pressures, 80 % of supply) and the payload mass, for the batch.
    """
    base, payload = thesis_set()
    params = base.with_overrides(
        damper_installed=True, supply_pressure=supply_scale * base.supply_pressure
    )
    ref = reference_variables(params)
    command = Step(amplitude=COMMAND_FRACTION * ref.position, start=COMMAND_START)
    controller = PositionFeedback.from_dimensionless(command, GAIN, ref.position, ref.current)
    load = RigidPayload(mass=mass_scale * payload.mass, damping=payload.damping)
    initial = InitialState.at_null(params)
    return Simulation(params, load, controller, initial)


def batch_scales(count: int) -> list[tuple[float, float]]:
    """(supply scale, payload mass scale) of each batch member, reproducible."""
    rng = np.random.default_rng(BATCH_SEED)
    supply = rng.uniform(1.0 - SUPPLY_SPREAD, 1.0 + SUPPLY_SPREAD, count)
    mass = rng.uniform(1.0 - MASS_SPREAD, 1.0 + MASS_SPREAD, count)
    return [(float(s), float(m)) for s, m in zip(supply, mass, strict=True)]


def spread_subset(scales: list, count: int) -> list:
    """``count`` members spread evenly over the batch."""
    picks = np.linspace(0, len(scales) - 1, count).round().astype(int)
    return [scales[i] for i in picks]


def spread_step() -> float:
    """The smallest default RK4 step anywhere in the spread (its four corners), s.

    A batch of any size drawn from the spread runs at or below every member's default step
    with it, so that batches of different sizes run at the same step.
    """
    corners = [
        (1.0 + ds * SUPPLY_SPREAD, 1.0 + dm * MASS_SPREAD) for ds in (-1, 1) for dm in (-1, 1)
    ]
    return min(build_simulation(s, m).default_step() for s, m in corners)
