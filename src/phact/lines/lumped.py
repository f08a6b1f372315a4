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

Without friction and with the valve's flow and the chamber's pressure as inputs the line is
linear: its waves (:mod:`phact.lines.waves`) are its ``linear_part``, which the integrator
propagates exactly wherever RK4 would not keep them at the step the rest of the actuator
needs (``phact.engine.exponential``). So the step need not resolve 2 c / l, only keep the
highest wave under ``WAVE_PHASE_PER_STEP`` rad a step and the friction, taken explicitly,
within RK4's stability (``step_limit``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numba import njit

from phact.components import Key
from phact.elements.line import (
    BLASIUS_COEFFICIENT,
    bore_area,
    face_friction_rate,
    friction_rate,
    sound_speed,
)
from phact.kernel_cache import plain_python
from phact.lines.base import Line
from phact.lines.waves import wave_modes
from phact.units import LENGTH, RATIO, QuantityKind
from phact.validation import non_negative, positive, whole_number, within

__all__ = ["AIR_VISCOSITY", "FRICTION_STEP", "RESOLVED_MODE", "VISCOSITY", "WAVE_PHASE_PER_STEP",
           "LumpedLine", "ladder_frequency", "resolved_modes"]

VISCOSITY = QuantityKind("[pressure]*[time]", 'a dynamic viscosity such as "1.8e-5 Pa*s"')

AIR_VISCOSITY = 1.8e-5
"""Dynamic viscosity of air at 15-20 degC, Pa s (Sutherland's law gives 1.79e-5 at the
thesis's 60 degF supply, 1.81e-5 at 20 degC)."""

WAVE_PHASE_PER_STEP = 2.5
"""The most phase, rad, that the line's highest wave may advance in one step. The waves are
propagated exactly whatever the step; what is taken explicitly (the valve's flow, the
chamber's pressure, the friction) couples to them, and ETDRK4 stays stable and keeps every
wave's frequency within 0.1 % and its damping within a few per second up to about 2.5 rad (at
3, a 6 mm line ending in the chamber near an end stop grows; docs/scale.md)."""

RESOLVED_MODE = 0.05
"""How close (relative) a ladder mode must lie to the tube's resonance (2j - 1) c / (4 L) to
be one of the line's own: the integrator keeps those accurate, the others only stable."""

FRICTION_STEP = 2.5
"""The most h times the wall friction's slope, 1.75 f|m|/(2 rho A D): the friction is taken
explicitly, and RK4's stability on a decaying rate ends at 2.79."""


@njit(error_model="numpy", cache=True, inline="always")
def lumped_valve_pressures(pressure_left, pressure_right, y, offset, p, at):
    """(P_1 of the left line, P_1 of the right), Pa: what the valve's openings see."""
    segments = int(p[at + 2])
    return y[offset], y[offset + 2 * segments]


@njit(error_model="numpy", cache=True, inline="always")
def lumped_chamber_inflows(valve_left, valve_right, density, y, offset, p, at):
    """(m_N / rho_av of the left line, of the right), m^3/s: what the chambers receive."""
    segments = int(p[at + 2])
    per_density = 1.0 / density
    return y[offset + 2 * segments - 1] * per_density, y[offset + 4 * segments - 1] * per_density


@njit(error_model="numpy", cache=True, inline="always")
def _one_line(entering, chamber_pressure, segments, capacity, reach, laminar, reynolds,
              turbulent, y, start, dy):
    """Rates of one line whose states start at ``start``: entering its first segment
    ``entering`` kg/s, ending in a chamber at ``chamber_pressure`` Pa (``capacity`` n R T /
    (A l), ``reach`` A / l, the friction's factors as ``face_friction_rate`` takes them)."""
    inflow = entering
    for i in range(segments):
        outflow = y[start + segments + i]
        dy[start + i] = capacity * (inflow - outflow)
        inflow = outflow
    for i in range(segments):
        upstream = y[start + i]
        last = i == segments - 1
        downstream = chamber_pressure if last else y[start + i + 1]
        # The last face is half a segment from the chamber: twice the reach.
        drive = (2.0 * reach if last else reach) * (upstream - downstream)
        flow = y[start + segments + i]
        dy[start + segments + i] = drive - face_friction_rate(
            flow, upstream + downstream, laminar, reynolds, turbulent) * flow


@njit(error_model="numpy", cache=True, inline="always")
def lumped_derivatives(valve_left, valve_right, pressure_left, pressure_right, density,
                       gas_constant, temperature, y, offset, p, at, dy):
    """Both lines' rates into ``dy``: Pa/s for the pressures, kg/s^2 for the flows."""
    segments = int(p[at + 2])
    gas_energy = gas_constant * temperature
    # The tube's constants, packed after its keys (``LumpedLine.parameters``).
    capacity = p[at + 5] * gas_energy
    reach = p[at + 6]
    laminar = p[at + 7] * gas_energy
    reynolds = p[at + 8]
    turbulent = p[at + 9] * gas_energy
    _one_line(valve_left * density, pressure_left, segments, capacity, reach, laminar,
              reynolds, turbulent, y, offset, dy)
    _one_line(valve_right * density, pressure_right, segments, capacity, reach, laminar,
              reynolds, turbulent, y, offset + 2 * segments, dy)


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

    def parameters(self) -> np.ndarray:
        """Its keys (``PACKED``), then the tube's constants its kernel reads rather than
        divides out at every face: n / (A l), A / l, 64 mu / D^2, D / (A mu), 0.316 / (A D)
        (the last three 0 for a lossless tube; see ``face_friction_rate``)."""
        return np.array(_packed(self))

    @property
    def segment_length(self) -> float:
        """l = L / N, m."""
        return self.length / self.segments

    @property
    def volume(self) -> float:
        """Each line's volume A L, m^3."""
        return plain_python(bore_area)(self.diameter) * self.length

    def valve_end(self) -> tuple[float, float]:
        """(A l, n): the first segment's volume, m^3, and its gas's exponent."""
        return plain_python(bore_area)(self.diameter) * self.segment_length, self.exponent

    def sound_speed(self, gas_constant: float, temperature: float) -> float:
        """c = sqrt(n R T), m/s."""
        return plain_python(sound_speed)(self.exponent, gas_constant, temperature)

    def initial_state_at(self, pressure_left: float, pressure_right: float) -> np.ndarray:
        """Each segment at its chamber's pressure, nothing flowing."""
        n = self.segments
        return np.concatenate([np.full(n, pressure_left), np.zeros(n),
                               np.full(n, pressure_right), np.zeros(n)])

    def linear_part(self, gas_constant: float, temperature: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """Its lossless waves (:mod:`phact.lines.waves`): the line's rates without friction,
        the valve's flow into the first segment and the chamber's pressure beyond the last,
        as modes b_j = (c / l) 2 sin((2j - 1) pi / 4N) rad/s on [P_1..P_N, m_1..m_N]; the
        line's own resonances are those within ``RESOLVED_MODE`` of the tube's
        (2j - 1) c / (4 L), the first at least (``resolved_modes``)."""
        speed = self.sound_speed(gas_constant, temperature)
        frequencies, modes, inverse = wave_modes(self.segments)
        n = self.segments
        # m = (A / c) q: the modes of the flows in kg/s, of the pressures in Pa.
        flow_scale = plain_python(bore_area)(self.diameter) / speed
        scales = np.concatenate([np.ones(n), np.full(n, flow_scale)])
        return (speed / self.segment_length * frequencies, scales[:, None] * modes,
                inverse / scales[None, :], resolved_modes(self.segments))

    def step_limit(self, gas_constant: float, temperature: float,
                   lowest_pressure: float, largest_flow: float) -> float:
        """The longest step, s, at which its exactly propagated waves advance at most
        ``WAVE_PHASE_PER_STEP`` rad a step (their highest, b_N), and its wall friction, which
        the step takes explicitly, keeps ``FRICTION_STEP`` of RK4's stability: the friction's
        slope (1.75 f|m|/(2 rho A D) where Blasius's law holds) at the lowest density and the
        largest flow, the flow at most what the bore carries at the speed of sound (a line
        chokes there)."""
        return _step_limit(self, gas_constant, temperature, lowest_pressure, largest_flow)


@lru_cache(maxsize=1024)
def _packed(line: LumpedLine) -> tuple[float, ...]:
    area = plain_python(bore_area)(line.diameter)
    lossy = line.viscosity > 0.0
    keys = tuple(float(getattr(line, name)) for name in line.PACKED)
    return (
        *keys,
        line.exponent / (area * line.segment_length),
        area / line.segment_length,
        64.0 * line.viscosity / line.diameter**2,
        line.diameter / (area * line.viscosity) if lossy else 0.0,
        BLASIUS_COEFFICIENT / (area * line.diameter) if lossy else 0.0,
    )


@lru_cache(maxsize=1024)
def _step_limit(line: LumpedLine, gas_constant: float, temperature: float,
                lowest_pressure: float, largest_flow: float) -> float:
    speed = line.sound_speed(gas_constant, temperature)
    highest = speed / line.segment_length * float(np.max(np.abs(wave_modes(line.segments)[0])))
    density = lowest_pressure / (gas_constant * temperature)
    area = plain_python(bore_area)(line.diameter)
    flow = min(largest_flow, density * speed * area)
    friction = 1.75 * plain_python(friction_rate)(flow, density, line.diameter, line.viscosity)
    return min(WAVE_PHASE_PER_STEP / highest, FRICTION_STEP / friction)


def resolved_modes(segments: int) -> int:
    """How many of the N-segment ladder's modes are the tube's own resonances: the j-th,
    (2 N c / L) sin((2j - 1) pi / 4N) / (2 pi) Hz, within ``RESOLVED_MODE`` of the tube's
    (2j - 1) c / (4 L) (their ratio (4N / ((2j - 1) pi)) sin((2j - 1) pi / 4N)); the first
    always (10 % low at N = 1, 2.6 % at N = 2). Two segments resolve the first, eight the
    first three."""
    count = 0
    for j in range(1, segments + 1):
        odd = 2 * j - 1
        ratio = 4.0 * segments / (odd * math.pi) * math.sin(odd * math.pi / (4.0 * segments))
        if 1.0 - ratio > RESOLVED_MODE:
            break
        count = j
    return max(count, 1)


def ladder_frequency(segments: int, length: float, speed: float) -> float:
    """The lumped line's first resonance closed at the valve and open into a large chamber,
    Hz: (2 N c / L) sin(pi / 4N) / (2 pi), which tends to c / (4 L) as N grows."""
    return 2.0 * segments * speed / length * math.sin(math.pi / (4.0 * segments)) / (2.0 * math.pi)
