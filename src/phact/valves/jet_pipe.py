"""A jet-pipe servovalve: a steep flow gain at null that saturates at the valve's full opening.

The thesis's rig valve is an Atchley jet-pipe (Section 2.2): a deflected jet divides between
two receivers, so the opening it gives each chamber grows steeply near null and levels off as
the jet covers one receiver. A critically lapped spool (eq. 3.5) opens linearly, w z, so its
flow gain at null is the full flow over the full travel. Table 4-I's measured G_o is 2.6-2.7
times that (docs/rig.md), while the valve's flow still saturates near the full-travel value
(about 16 SCFM, Section 6.2.1). This valve opens, for a jet deflection z (the first-order lag
of eq. 3.22, as the thesis's spool),

    A(z) = w z_max tanh(k z / z_max) / tanh(k)   toward the side z points (0 on the other),

whose slope at null is ``null_gain`` = k / tanh(k) times the linear valve's w and whose opening
at z = +-z_max is the linear valve's w z_max. ``null_gain`` = 1 is the linear valve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from phact.components import Key
from phact.kernel_cache import plain_python
from phact.units import PRESSURE, RATIO
from phact.validation import non_negative, within
from phact.valves.base import Valve, pilot_scale
from phact.valves.spool import first_order_spool_rate

__all__ = ["JetPipeValve", "shape_constant"]


@njit(error_model="numpy", cache=True, inline="always")
def jet_pipe_openings(z: float, port_width: float, max_spool: float, states: tuple,
                      parameters: tuple) -> tuple:
    """(A_sL, A_Le, A_sR, A_Re), m^2: the openings at jet deflection z (m)."""
    shape = parameters[0]
    # k = 0 is the linear valve (the limit of tanh(k s)/tanh(k) as k -> 0).
    share = z / max_spool if shape == 0.0 else math.tanh(shape * z / max_spool) / math.tanh(shape)
    full = port_width * max_spool
    opening = full * abs(share)
    if z >= 0.0:
        return (opening, 0.0, 0.0, opening)
    return (0.0, opening, opening, 0.0)


def shape_constant(null_gain: float) -> float:
    """k with k / tanh(k) = ``null_gain`` (0 for a gain of 1: the linear valve)."""
    if null_gain == 1.0:
        return 0.0
    from scipy.optimize import brentq  # here: importing SciPy costs every command its start

    return brentq(lambda k: k / math.tanh(k) - null_gain, 1e-9, null_gain + 1.0, xtol=1e-14)


@dataclass(frozen=True)
class JetPipeValve(Valve):
    """A jet-pipe valve: the thesis's first-order lag T for the jet, and an opening of slope
    ``null_gain`` x w at null that saturates at w z_max (the linear valve's) at full
    deflection."""

    null_gain: float = 1.0
    pilot_pressure: float = 0.0

    KIND = "jet_pipe"
    KEYS = (
        Key("null_gain", RATIO, "flow gain at null over the linear valve's (full opening over "
            "full travel): 1 is the linear valve", 1.0),
        Key("pilot_pressure", PRESSURE, "the supply the jet's dynamics are rated at, when fed "
            "from the supply (speed ~ sqrt(P_s / P_pilot)); 0: a pilot fed separately", 0.0),
    )
    PACKED = ("shape", "pilot_pressure")
    openings = jet_pipe_openings
    spool_rate = first_order_spool_rate

    def __post_init__(self) -> None:
        within("valve.null_gain", self.null_gain, 1.0, 50.0,
               "must be a ratio from 1 (the linear valve) to 50, e.g. 2.7")
        non_negative("valve.pilot_pressure", self.pilot_pressure,
                     'must be an absolute pressure > 0, e.g. "125 psi", or 0 for a separate pilot')

    @property
    def shape(self) -> float:
        """k of the opening's tanh, from ``null_gain``."""
        return shape_constant(self.null_gain)

    def fastest_rate(self, spool_time_constant: float, supply_pressure: float) -> float:
        """1/T, faster with a supply-fed pilot above its rated supply, 1/s."""
        return plain_python(pilot_scale)(supply_pressure, self.pilot_pressure) / spool_time_constant
