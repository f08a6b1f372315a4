"""The page's small-signal model: the compiled system's port at rest, over the map and here.

One model gives the map's shading, its limit line and the page's small-signal verdict: the
impedance law's port read off the compiled system itself
(:func:`~phact.analysis.testbench.port.numerical_port`: the inner force loop closed at
K_aK_F, every part the set has in it, the spool's lag included; friction removed, the ram
centred and at rest, the chambers at the null pressure 0.8 P_s), closed by the outer law
F_d = -K_x x - K_v v (:meth:`~phact.analysis.linear.passivity.PortModel.loop_poles`, eq. 5.11).
On ``thesis1983`` that port is the linear model of eqs. 4.3-4.5 with the spool's lag
(``actuator_port``; the tests hold the two to each other); on a set with lines or a jet-pipe
valve (``thesis1983_rig``) it is the only linear model there is, as for ``phact zwidth
--model compiled`` and ``phact datasheet``. Its stability is the sign of the loop's largest
pole real part (the "growth", 1/s), read on a grid of K_x by K_aK_F (Table 5-I's plane) and
at the setting itself. The ports depend on the actuator, its payload and K_aK_F only, so the
grid's are kept per actuator: moving K_x, K_v or K_aK_F costs eigenvalues, not Jacobians.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from phact.analysis.linear.passivity import PortModel
from phact.analysis.testbench.port import numerical_port
from phact.parameters import ActuatorParameters
from phact.units import convert

__all__ = [
    "MAP_FORCE_GAINS",
    "MAP_STIFFNESSES",
    "MODEL",
    "SmallSignal",
    "small_signal",
]

MAP_STIFFNESSES = np.geomspace(convert(10.0, "lbf/ft", "N/m"), convert(10_000.0, "lbf/ft", "N/m"),
                               41)
"""The map's stiffnesses K_x, N/m: 10 to 10,000 lbf/ft, past the thesis's 2050 lbf/ft
(Section 5.5.2) at both ends, ten a decade."""

MAP_FORCE_GAINS = np.geomspace(convert(1e-3, "mA/lbf", "A/N"), convert(10.0, "mA/lbf", "A/N"),
                               41)
"""The map's force gains K_aK_F, A/N: 0.001 to 10 mA/lbf (Table 5-I's 0.001 to 3 and beyond),
ten a decade."""

MODEL = ("the compiled system linearized at rest (every part of the set, the spool's lag "
         "included; no friction)")
"""How the page names this model."""

_BISECTIONS = 8
"""Halvings (in log) of the grid cell that brackets the limit at the setting's K_x: a
1.26 times wide cell becomes 1.001 times wide."""

_KEPT_ACTUATORS = 8
"""Actuators (set, supply, damper) whose grid of ports is kept."""

_GRIDS: OrderedDict[tuple, list[PortModel]] = OrderedDict()


@dataclass(frozen=True)
class SmallSignal:
    """The small-signal model's verdict at one setting, and over the map, SI.

    ``stable``: every pole of the loop in the left half-plane; ``growth`` the largest real
    part (1/s, > 0 unstable) and ``frequency`` (Hz) the imaginary part of that pole over
    2 pi (0 for a real one). ``critical_force_gain`` (A/N) is the first K_aK_F along the map's
    range at this K_x and K_v where the loop is unstable: ``math.inf`` if none up to the
    map's top, the map's lowest gain if it is unstable already there (``unstable_below``). A
    band of stable gains may lie above it; the map shows it. ``map_growth[i, j]`` is the
    growth at ``MAP_FORCE_GAINS[i]``, ``MAP_STIFFNESSES[j]``.
    """

    model: str
    stable: bool
    growth: float
    frequency: float
    critical_force_gain: float
    unstable_below: bool
    map_stiffness: np.ndarray = field(repr=False)
    map_force_gain: np.ndarray = field(repr=False)
    map_growth: np.ndarray = field(repr=False)


def _key(actuator: ActuatorParameters, payload_mass: float) -> tuple:
    return (repr(actuator), float(payload_mass))


def _grid_ports(actuator: ActuatorParameters, payload_mass: float) -> list[PortModel]:
    key = _key(actuator, payload_mass)
    if key in _GRIDS:
        _GRIDS.move_to_end(key)
        return _GRIDS[key]
    ports = [numerical_port(actuator, gain, payload_mass) for gain in MAP_FORCE_GAINS]
    _GRIDS[key] = ports
    while len(_GRIDS) > _KEPT_ACTUATORS:
        _GRIDS.popitem(last=False)
    return ports


def _poles(port: PortModel, stiffnesses: np.ndarray, damping: float) -> np.ndarray:
    """Loop poles (rows: the stiffnesses) of F_d = -K_x x - K_v v on ``port``, all at once."""
    rows = stiffnesses[:, None] * port.C[0] + damping * port.C[1]
    closed = port.A[None, :, :] - port.B[None, :, 0, None] * rows[:, None, :]
    return np.linalg.eigvals(closed)


def _growth(poles: np.ndarray) -> np.ndarray:
    return np.max(poles.real, axis=-1)


def _limit(actuator: ActuatorParameters, payload_mass: float, stiffness: float,
           damping: float, along: np.ndarray) -> tuple[float, bool]:
    """(first unstable K_aK_F along the map at this K_x and K_v, unstable at the lowest)."""
    unstable = np.nonzero(along > 0.0)[0]
    if unstable.size == 0:
        return math.inf, False
    first = int(unstable[0])
    if first == 0:
        return float(MAP_FORCE_GAINS[0]), True
    low, high = float(MAP_FORCE_GAINS[first - 1]), float(MAP_FORCE_GAINS[first])
    for _ in range(_BISECTIONS):
        middle = math.sqrt(low * high)
        port = numerical_port(actuator, middle, payload_mass)
        if _growth(_poles(port, np.array([stiffness]), damping))[0] > 0.0:
            high = middle
        else:
            low = middle
    return high, False


def small_signal(actuator: ActuatorParameters, payload_mass: float, stiffness: float,
                 damping: float, force_gain: float) -> SmallSignal:
    """The small-signal model of ``actuator`` carrying ``payload_mass`` [kg] under eq. 5.11
    at K_x = ``stiffness`` [N/m], K_v = ``damping`` [N s/m], K_aK_F = ``force_gain`` [A/N],
    and over the map's grid; ParameterError if the compiled system has no finite Jacobian
    at rest."""
    ports = _grid_ports(actuator, payload_mass)
    growth = np.array([_growth(_poles(port, MAP_STIFFNESSES, damping)) for port in ports])
    along = np.array([_growth(_poles(port, np.array([stiffness]), damping))[0]
                      for port in ports])
    here = _poles(numerical_port(actuator, force_gain, payload_mass), np.array([stiffness]),
                  damping)[0]
    worst = here[np.argmax(here.real)]
    critical, below = _limit(actuator, payload_mass, stiffness, damping, along)
    return SmallSignal(
        model=MODEL, stable=bool(worst.real < 0.0), growth=float(worst.real),
        frequency=abs(float(worst.imag)) / (2.0 * math.pi), critical_force_gain=critical,
        unstable_below=below, map_stiffness=MAP_STIFFNESSES, map_force_gain=MAP_FORCE_GAINS,
        map_growth=growth,
    )
