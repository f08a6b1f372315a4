"""A lumped-segment line: each tube split into N segments, each a volume and an inertance.

Each of the two lines (valve port to chamber, length L, bore D, area A = pi D^2 / 4) is cut
into N segments of length l = L / N: a finite-volume form of the line equations of
:mod:`phact.elements.line`, on a staggered grid. Segment i holds the gas of its volume A l at
the pressure P_i of its centre; the mass flow m_i crosses the face between centres i and i + 1,
and the last one, m_N, the face between the last centre and the chamber, half a segment away:

    dP_i/dt = (n R T / (A l)) (m_(i-1) - m_i),          m_0 = rho_av Q_valve,
    dm_i/dt = (A / l_i) (P_i - P_(i+1)) - f(Re) |m_i| m_i / (2 rho_i A D),
    l_i = l (i < N), l / 2 (i = N, P_(N+1) = the chamber's pressure),

with rho_i = (P_i + P_(i+1)) / (2 R T) at the face. The valve's openings see P_1 and the chamber
receives m_N / rho_av. This is the lumped counterpart of Richer and Hurmuzlu's line (ASME J.
Dyn. Syst. Meas. Control 122, 2000): a wave takes L / c to cross it, c = sqrt(n R T), the friction
attenuates it, and closed at the valve (a shut or choked opening) and open into a large
chamber it rings at c / (4 L) (N = 8: 0.16 % low, (2 N c / L) sin(pi / 4N)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from phact.components import Key
from phact.elements.line import bore_area, friction_rate, sound_speed
from phact.kernel_cache import plain_python
from phact.lines.base import Line
from phact.units import LENGTH, RATIO, QuantityKind
from phact.validation import non_negative, positive, whole_number, within

__all__ = ["AIR_VISCOSITY", "VISCOSITY", "LumpedLine", "ladder_frequency"]

VISCOSITY = QuantityKind("[pressure]*[time]", 'a dynamic viscosity such as "1.8e-5 Pa*s"')

AIR_VISCOSITY = 1.8e-5
"""Dynamic viscosity of air at 15-20 degC, Pa s (Sutherland's law gives 1.79e-5 at the
thesis's 60 degF supply, 1.81e-5 at 20 degC)."""


@njit(error_model="numpy", cache=True, inline="always")
def lumped_valve_pressures(pressure_left, pressure_right, y, offset, p, at):
    """(P_1 of the left line, P_1 of the right), Pa: what the valve's openings see."""
    segments = int(p[at + 2])
    return y[offset], y[offset + 2 * segments]


@njit(error_model="numpy", cache=True, inline="always")
def lumped_chamber_inflows(valve_left, valve_right, density, y, offset, p, at):
    """(m_N / rho_av of the left line, of the right), m^3/s: what the chambers receive."""
    segments = int(p[at + 2])
    return y[offset + 2 * segments - 1] / density, y[offset + 4 * segments - 1] / density


@njit(error_model="numpy", cache=True, inline="always")
def _one_line(entering, chamber_pressure, segments, segment, area, diameter, capacity,
              viscosity, gas_energy, y, start, dy):
    """Rates of one line whose states start at ``start``: entering its first segment
    ``entering`` kg/s, ending in a chamber at ``chamber_pressure`` Pa."""
    inflow = entering
    for i in range(segments):
        outflow = y[start + segments + i]
        dy[start + i] = capacity * (inflow - outflow)
        inflow = outflow
    for i in range(segments):
        upstream = y[start + i]
        last = i == segments - 1
        downstream = chamber_pressure if last else y[start + i + 1]
        length = 0.5 * segment if last else segment
        flow = y[start + segments + i]
        density = 0.5 * (upstream + downstream) / gas_energy
        dy[start + segments + i] = (
            area / length * (upstream - downstream)
            - friction_rate(flow, density, diameter, viscosity) * flow
        )


@njit(error_model="numpy", cache=True, inline="always")
def lumped_derivatives(valve_left, valve_right, pressure_left, pressure_right, density,
                       gas_constant, temperature, y, offset, p, at, dy):
    """Both lines' rates into ``dy``: Pa/s for the pressures, kg/s^2 for the flows."""
    length, diameter, segments_value, exponent, viscosity = (
        p[at], p[at + 1], p[at + 2], p[at + 3], p[at + 4]
    )
    segments = int(segments_value)
    area = bore_area(diameter)
    segment = length / segments
    gas_energy = gas_constant * temperature
    capacity = exponent * gas_energy / (area * segment)
    _one_line(valve_left * density, pressure_left, segments, segment, area, diameter, capacity,
              viscosity, gas_energy, y, offset, dy)
    _one_line(valve_right * density, pressure_right, segments, segment, area, diameter,
              capacity, viscosity, gas_energy, y, offset + 2 * segments, dy)


@njit(error_model="numpy", cache=True, inline="always")
def lumped_lowest_pressure(y, offset, p, at):
    """The lowest pressure of any segment of either line, Pa."""
    segments = int(p[at + 2])
    lowest = np.inf
    for i in range(segments):
        lowest = min(lowest, y[offset + i], y[offset + 2 * segments + i])
    return lowest


@dataclass(frozen=True)
class LumpedLine(Line):
    """A tube of length L and bore D from each of the valve's load ports to its chamber, in N
    lumped segments (each a volume and an inertance with wall friction): the transport delay
    L/c and the resonances c (2j - 1) / (4 L) of a line. States, per line (`left`, `right`)
    and segment i = 1..N: `line_left_pressure_i` (Pa), then `line_left_flow_i` (kg/s)."""

    length: float
    diameter: float
    segments: int = 8
    exponent: float = 1.4
    viscosity: float = AIR_VISCOSITY

    KIND = "lumped"
    KEYS = (
        Key("length", LENGTH, "length L of each line, valve port to chamber"),
        Key("diameter", LENGTH, "inner diameter (bore) D of the tube"),
        Key("segments", RATIO, "number N of lumped segments per line (a whole number >= 1); "
            "more resolve higher resonances and a sharper wave front", 8),
        Key("exponent", RATIO, "polytropic exponent n of the gas in the line: 1 isothermal, "
            "k adiabatic (1.4 air); the wave speed is sqrt(n R T*)", 1.4),
        Key("viscosity", VISCOSITY, "dynamic viscosity mu of the gas (air at 15-20 degC: "
            "1.8e-5 Pa s); 0 for a lossless line", AIR_VISCOSITY),
    )
    PACKED = ("length", "diameter", "segments", "exponent", "viscosity")
    valve_pressures = lumped_valve_pressures
    chamber_inflows = lumped_chamber_inflows
    derivatives = lumped_derivatives
    lowest_pressure = lumped_lowest_pressure

    def __post_init__(self) -> None:
        positive("line.length", self.length, 'must be a length > 0, e.g. "2 m"')
        positive("line.diameter", self.diameter, 'must be an inner diameter > 0, e.g. "4 mm"')
        count = self.segments
        if isinstance(count, float) and count.is_integer():
            count = int(count)
        count = whole_number("line.segments", count, 1,
                             "must be a whole number of segments >= 1, e.g. 8")
        within("line.exponent", self.exponent, 1.0, 5.0 / 3.0,
               "must lie between 1 (isothermal) and the gas's k (1.4 for air, 5/3 at most)")
        non_negative("line.viscosity", self.viscosity,
                     'must be a viscosity >= 0 (0: lossless), e.g. "1.8e-5 Pa*s"')
        object.__setattr__(self, "segments", count)
        # Its states' number is a key: set per instance (the class declares none).
        names = tuple(f"line_{side}_{what}_{i}" for side in ("left", "right")
                      for what in ("pressure", "flow") for i in range(1, count + 1))
        units = tuple(unit for _ in range(2) for unit in ("Pa", "kg/s") for _ in range(count))
        object.__setattr__(self, "N_STATES", 4 * count)
        object.__setattr__(self, "STATE_NAMES", names)
        object.__setattr__(self, "STATE_UNITS", units)

    @property
    def segment_length(self) -> float:
        """l = L / N, m."""
        return self.length / self.segments

    @property
    def volume(self) -> float:
        """Each line's volume A L, m^3."""
        return plain_python(bore_area)(self.diameter) * self.length

    def sound_speed(self, gas_constant: float, temperature: float) -> float:
        """c = sqrt(n R T), m/s."""
        return plain_python(sound_speed)(self.exponent, gas_constant, temperature)

    def initial_state_at(self, pressure_left: float, pressure_right: float) -> np.ndarray:
        """Each segment at its chamber's pressure, nothing flowing."""
        n = self.segments
        return np.concatenate([np.full(n, pressure_left), np.zeros(n),
                               np.full(n, pressure_right), np.zeros(n)])

    def fastest_rate(self, gas_constant: float, temperature: float,
                     lowest_pressure: float, largest_flow: float) -> float:
        """The ladder's highest mode, at most 2 c / l (a segment's volume against its
        inertance), or the wall friction's rate at the lowest density and the largest flow
        (1.75 times f|m|/(2 rho A D) where the Blasius law holds, its slope), 1/s."""
        wave = 2.0 * self.sound_speed(gas_constant, temperature) / self.segment_length
        density = lowest_pressure / (gas_constant * temperature)
        friction = plain_python(friction_rate)(largest_flow, density, self.diameter,
                                               self.viscosity)
        return max(wave, 1.75 * friction)


def ladder_frequency(segments: int, length: float, speed: float) -> float:
    """The lumped line's first resonance closed at the valve and open into a large chamber,
    Hz: (2 N c / L) sin(pi / 4N) / (2 pi), which tends to c / (4 L) as N grows."""
    return 2.0 * segments * speed / length * math.sin(math.pi / (4.0 * segments)) / (2.0 * math.pi)
