"""The rig's signal path (Sections 2.4-2.5, 6.3): the sensors and the servo amplifier around a law.

A feedback law of eq. B.1 or 5.11 sees the measurements and sets the current. On the rig the
velocity came from an analog differentiator of the potentiometer with a low-pass filter
(Sections 2.5, 6.3.1), the force from the load cell and its conditioning, noise included, and
the current from a servo amplifier (the thesis's K_a, an ideal current source in assumption 4
of the servovalve's model, Section 3.2.2.2). :class:`SignalPathController` gives every
controller with a velocity or force loop these options, each ideal by default:

- ``velocity_filter`` f_d (Hz): v_m' = 2 pi f_d (v - v_m), the differentiator s/(tau s + 1)
  applied to x with tau = 1/(2 pi f_d); the law sees v_m instead of v;
- ``force_noise`` (N RMS) of equivalent noise bandwidth ``force_noise_bandwidth`` (Hz), added
  to the load cell's reading (``noise_seed`` picks the sequence), and ``force_filter`` f_f
  (Hz), the conditioning low-pass F_m' = 2 pi f_f (F_td + n - F_m);
- ``amplifier_bandwidth`` f_a (Hz): I' = 2 pi f_a (I_d - I), the law's current I_d followed
  with a first-order lag, and ``current_limit`` I_max (A): |I| <= I_max.

The gains stay the thesis's products K_a K_* (the amplifier's DC gain is in them, eq. B.1), so
the amplifier here is a unit-gain lag. With every option ideal a controller is exactly its
law, the same kernels and arithmetic as without this module; with any option set its
constructor returns its *variant* (``VARIANT`` in :mod:`phact.components`), the same law with
three states of its own after the actuator's: ``measured_velocity`` v_m, ``measured_force`` F_m
and ``amplifier_current`` I (each stays 0 where its element is ideal). They start at zero: the
rig at rest, its electronics settled before the test.

The noise is a deterministic function of time and the seed, so a run is the same whether run
alone or in a batch: independent standard normal values g_k at t_k = k/f_s, f_s = 3 B, joined
by straight lines and scaled by sqrt(3/2) n_rms. Linear interpolation of independent samples
has the mean power (2/3) sigma^2 and the spectrum (sigma^2/f_s) sinc^4(f/f_s), whose one-sided
equivalent noise bandwidth (power over twice the density at 0) is f_s/3 = B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numba import njit

from phact.components import Key
from phact.control.base import Controller
from phact.elements.lag import bandwidth_lag_rate
from phact.errors import ParameterError
from phact.units import CURRENT, FORCE, FREQUENCY, QuantityKind
from phact.validation import non_negative, positive

__all__ = [
    "NOISE_SAMPLES_PER_BANDWIDTH",
    "PRESSURE_FEEDBACK_PACKED",
    "SIGNAL_PATH_KEYS",
    "SIGNAL_PATH_PACKED",
    "SIGNAL_PATH_STATES",
    "SIGNAL_PATH_UNITS",
    "SignalPathController",
    "amplifier_output",
    "force_noise",
    "measured_signals",
    "signal_path_rates",
]

NOISE_SAMPLES_PER_BANDWIDTH = 3.0
"""Samples of the force noise per hertz of its bandwidth: f_s = 3 B gives linear interpolation
an equivalent noise bandwidth of exactly B (see the module's docstring)."""

_TWO_PI = 2.0 * math.pi
_SCALE = math.sqrt(1.5)  # mean power of linear interpolation is 2/3 of the samples'
_MAX_SEED = 2**53  # a seed travels as a float in the parameter array

SIGNAL_PATH_PACKED = (
    "velocity_filter",
    "force_filter",
    "force_noise",
    "force_noise_bandwidth",
    "noise_seed",
    "amplifier_bandwidth",
    "current_limit",
)
"""The signal path's fields its kernels read, packed after the law's own (SI: Hz, N, A; inf
for an ideal filter or amplifier and for no current limit)."""

PRESSURE_FEEDBACK_PACKED = (
    "pressure_feedback_gain",
    "pressure_feedback_corner",
    "pressure_sensor_bandwidth",
    "pressure_noise",
    "pressure_noise_bandwidth",
)
"""The pressure sensors' and transient-pressure feedback's fields (``phact.control.pressure``),
packed after the signal path's (SI: A/Pa, Hz, Hz, Pa, Hz)."""

SIGNAL_PATH_STATES = ("measured_velocity", "measured_force", "amplifier_current")
SIGNAL_PATH_UNITS = ("m/s", "N", "A")

SEED = QuantityKind("", "a whole number such as 7")
PRESSURE_GAIN = QuantityKind("[current]/[pressure]", 'a pressure gain such as "0.05 mA/psi"')
PRESSURE_NOISE = QuantityKind("[pressure]", 'an RMS pressure such as "0.05 psi"')
_SEED_ALLOWED = (
    "must be a whole number from 0 to 2**53 (e.g. 7); runs with one seed see the same noise"
)


# ---- the noise: a pseudo-random function of time (splitmix64 of the seed and sample index) ----

@njit(error_model="numpy", cache=True, inline="always")
def _uniform(seed: float, index: int) -> float:
    """A uniform number in [0, 1) from (seed, index): splitmix64's mix of both, top 53 bits."""
    z = np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15) + np.uint64(index) * np.uint64(
        0xD1B54A32D192ED03
    )
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(error_model="numpy", cache=True, inline="always")
def _gaussian(seed: float, sample: int) -> float:
    """The standard normal value of sample ``sample`` (Box-Muller on two uniforms)."""
    u1 = 1.0 - _uniform(seed, 2 * sample)  # in (0, 1]: its log is finite
    u2 = _uniform(seed, 2 * sample + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(_TWO_PI * u2)


@njit(error_model="numpy", cache=True, inline="always")
def force_noise(t: float, rms: float, bandwidth: float, seed: float) -> float:
    """The force-sensor noise at ``t`` (s), N, of RMS ``rms`` (N) and equivalent bandwidth
    ``bandwidth`` B (Hz): samples sqrt(3/2) rms g_k at f_s = 3 B joined by straight lines;
    0 for ``rms`` 0."""
    if rms == 0.0:
        return 0.0
    position = t * NOISE_SAMPLES_PER_BANDWIDTH * bandwidth
    below = math.floor(position)
    fraction = position - below
    sample = int(below)
    low = _gaussian(seed, sample)
    high = _gaussian(seed, sample + 1)
    return _SCALE * rms * (low + fraction * (high - low))


# ---- the signal path's kernels, for the variants' ``current`` and ``derivatives`` ----
# ``path`` is the tuple of SIGNAL_PATH_PACKED; an infinite bandwidth is an ideal element.

@njit(error_model="numpy", cache=True, inline="always")
def _load_cell_reading(t: float, sensor_force: float, path: tuple) -> float:
    """F_td plus the sensor's noise, N: what enters the conditioning filter."""
    return sensor_force + force_noise(t, path[2], path[3], path[4])


@njit(error_model="numpy", cache=True, inline="always")
def measured_signals(
    t: float, v: float, sensor_force: float, states: tuple, path: tuple
) -> tuple[float, float]:
    """(velocity m/s, force N) the law sees: v or the differentiator's v_m, and the load
    cell's reading or its filtered F_m. ``states`` and ``path`` are the signal path's own."""
    velocity = v if math.isinf(path[0]) else states[0]
    force = _load_cell_reading(t, sensor_force, path) if math.isinf(path[1]) else states[1]
    return velocity, force


@njit(error_model="numpy", cache=True, inline="always")
def _limited(current: float, bound: float) -> float:
    """``current`` held within +-``bound`` A (no limit for an infinite ``bound``)."""
    return min(max(current, -bound), bound)


@njit(error_model="numpy", cache=True, inline="always")
def amplifier_output(demand: float, states: tuple, path: tuple) -> float:
    """The servo current, A: the law's ``demand`` I_d, or the amplifier's lagged I, within the
    current limit."""
    current = demand if math.isinf(path[5]) else states[2]
    return _limited(current, path[6])


@njit(error_model="numpy", cache=True, inline="always")
def _lag(bandwidth: float, into: float, state: float) -> float:
    """2 pi f (into - state), the rate of a first-order lag of ``bandwidth`` f Hz; 0 for an
    ideal (infinite) one, whose state is not used."""
    if math.isinf(bandwidth):
        return 0.0
    return bandwidth_lag_rate(state, into, bandwidth)


@njit(error_model="numpy", cache=True, inline="always")
def signal_path_rates(
    t: float, v: float, sensor_force: float, demand: float, states: tuple, path: tuple
) -> tuple[float, float, float]:
    """(dv_m/dt, dF_m/dt, dI/dt): the differentiator's low-pass, the load cell's conditioning
    and the amplifier's lag, each 2 pi f (input - state), zero where the element is ideal.
    The amplifier follows the demand within the current limit, so its state never winds up
    past it."""
    velocity_rate = _lag(path[0], v, states[0])
    force_rate = _lag(path[1], _load_cell_reading(t, sensor_force, path), states[1])
    current_rate = _lag(path[5], _limited(demand, path[6]), states[2])
    return velocity_rate, force_rate, current_rate


# ---- the options, as keys and fields of the controllers ----

def _hz(example: str) -> str:
    return f'in Hz (e.g. "{example}"); leave it out for the ideal element'


SIGNAL_PATH_KEYS = (
    Key("velocity_filter", FREQUENCY, "cut-off f_d of the velocity differentiator's low-pass "
        "(Section 6.3.1); inf: ideal velocity. Any element of the signal path not ideal adds "
        "the states `measured_velocity`, `measured_force`, `amplifier_current` "
        "(docs/model.md, The signal path)", math.inf),
    Key("force_filter", FREQUENCY, "cut-off f_f of the load cell's conditioning low-pass; "
        "inf: none", math.inf),
    Key("force_noise", FORCE, "RMS of the force sensor's noise", 0.0),
    Key("force_noise_bandwidth", FREQUENCY, "equivalent noise bandwidth B of that noise "
        "(needed with force_noise)", 0.0),
    Key("noise_seed", SEED, "which noise sequence (a whole number >= 0)", 0.0),
    Key("amplifier_bandwidth", FREQUENCY, "bandwidth f_a of the servo amplifier's first-order "
        "lag; inf: ideal current source", math.inf),
    Key("current_limit", CURRENT, "the servo amplifier's saturation I_max: the current stays "
        "within +-I_max; inf: none", math.inf),
    Key("pressure_feedback_gain", PRESSURE_GAIN, "gain K_aK_p of the transient-pressure "
        "feedback I -= K_aK_p HP(P_L - P_R) from two chamber pressure sensors (Sections 6.3.1, "
        "6.4.2-2); 0: none. Adds the states `measured_pressure_left`, "
        "`measured_pressure_right`, `pressure_baseline`", 0.0),
    Key("pressure_feedback_corner", FREQUENCY, "corner f_c of the high-pass HP(s) = s/(s + "
        "2 pi f_c) on the measured load pressure; 0: plain pressure feedback about the "
        "starting load pressure", 0.0),
    Key("pressure_sensor_bandwidth", FREQUENCY, "bandwidth f_p of each chamber pressure "
        "sensor's first-order lag; inf: ideal", math.inf),
    Key("pressure_noise", PRESSURE_NOISE, "RMS of each pressure sensor's noise", 0.0),
    Key("pressure_noise_bandwidth", FREQUENCY, "equivalent noise bandwidth of that noise "
        "(needed with pressure_noise)", 0.0),
)
"""The signal path's scenario keys: each controller appends them to its own ``KEYS``."""

_IDEAL = {"velocity_filter": math.inf, "force_filter": math.inf, "force_noise": 0.0,
          "amplifier_bandwidth": math.inf, "current_limit": math.inf}


def _is_ideal(options: dict[str, Any]) -> bool:
    """Whether the keyword arguments leave every element of the signal path ideal."""
    for name, ideal in _IDEAL.items():
        value = options.get(name, ideal)
        try:
            if float(value) != ideal:
                return False
        except (TypeError, ValueError):
            return False  # the variant's checks will name the field
    return True


def _uses_pressures(options: dict[str, Any]) -> bool:
    """Whether the keyword arguments close a pressure-feedback loop (the sensors matter)."""
    try:
        return float(options.get("pressure_feedback_gain", 0.0)) != 0.0
    except (TypeError, ValueError):
        return True  # the variant's checks will name the field


def _check_frequency(field_name: str, value: float, example: str) -> None:
    if value != math.inf:
        positive(field_name, value, f"must be a positive frequency {_hz(example)}")


@dataclass(frozen=True)
class SignalPathController(Controller):
    """Base of the controllers whose law can see the rig's signal path (module docstring).

    Its fields are keyword-only, in SI (Hz, N, A), each ideal by default. A subclass with a
    variant names it ``WITH_SIGNAL_PATH`` (declaring the variant does, ``phact.control.variants``);
    its constructor then returns the variant when any element is not ideal, and the law itself
    when all are (also from ``dataclasses.replace``).
    """

    velocity_filter: float = field(default=math.inf, kw_only=True)
    force_filter: float = field(default=math.inf, kw_only=True)
    force_noise: float = field(default=0.0, kw_only=True)
    force_noise_bandwidth: float = field(default=0.0, kw_only=True)
    noise_seed: float = field(default=0.0, kw_only=True)
    amplifier_bandwidth: float = field(default=math.inf, kw_only=True)
    current_limit: float = field(default=math.inf, kw_only=True)
    pressure_feedback_gain: float = field(default=0.0, kw_only=True)
    pressure_feedback_corner: float = field(default=0.0, kw_only=True)
    pressure_sensor_bandwidth: float = field(default=math.inf, kw_only=True)
    pressure_noise: float = field(default=0.0, kw_only=True)
    pressure_noise_bandwidth: float = field(default=0.0, kw_only=True)

    WITH_SIGNAL_PATH: ClassVar[type[SignalPathController] | None] = None
    WITH_PRESSURE_SENSORS: ClassVar[type[SignalPathController] | None] = None

    def __new__(cls, *args: Any, **kwargs: Any) -> SignalPathController:
        if args or kwargs:  # not an unpickling or a copy, which rebuild the class they had
            family = cls.law_class()
            variant = family.__dict__.get("WITH_SIGNAL_PATH")
            sensed = family.__dict__.get("WITH_PRESSURE_SENSORS")
            if variant is not None and cls in (family, variant, sensed):
                target = family if _is_ideal(kwargs) else variant
                if sensed is not None and _uses_pressures(kwargs):
                    target = sensed
                if target is not cls:
                    instance = object.__new__(target)
                    if not isinstance(instance, cls):  # Python calls __init__ only if it is
                        instance.__init__(*args, **kwargs)
                    return instance
        return object.__new__(cls)

    @classmethod
    def law_class(cls) -> type[SignalPathController]:
        """The law a variant is of (``phact.control.variants``); a law's own class for a law."""
        return next(klass for klass in cls.__mro__
                    if issubclass(klass, SignalPathController) and not klass.VARIANT)

    @property
    def signal_path_ideal(self) -> bool:
        """Whether every element of the signal path is ideal (the law sees the true state)."""
        return _is_ideal({name: getattr(self, name) for name in _IDEAL})

    def check_signal_path(self) -> None:
        """Raise ParameterError (field ``control.<key>``) for an impossible option."""
        _check_frequency("control.velocity_filter", self.velocity_filter, "20 Hz")
        _check_frequency("control.force_filter", self.force_filter, "100 Hz")
        _check_frequency("control.amplifier_bandwidth", self.amplifier_bandwidth, "200 Hz")
        non_negative(
            "control.force_noise", self.force_noise,
            'must be a finite RMS force >= 0 (e.g. "0.2 lbf"); 0 for no noise',
        )
        non_negative(
            "control.force_noise_bandwidth", self.force_noise_bandwidth,
            f"must be a finite frequency >= 0 {_hz('500 Hz')}",
        )
        if self.force_noise > 0.0:
            positive(
                "control.force_noise_bandwidth", self.force_noise_bandwidth,
                'must be a positive frequency when force_noise is given (e.g. "500 Hz"): '
                "the noise's equivalent bandwidth",
            )
        seed = non_negative("control.noise_seed", self.noise_seed, _SEED_ALLOWED)
        if not seed.is_integer() or seed >= _MAX_SEED:
            raise ParameterError("control.noise_seed", self.noise_seed, _SEED_ALLOWED)
        if self.current_limit != math.inf:
            positive(
                "control.current_limit", self.current_limit,
                'must be a positive current (e.g. "20 mA"), the amplifier\'s saturation; '
                "leave it out for none",
            )
        self._check_pressure_feedback()
        if not self.signal_path_ideal and type(self).WITH_SIGNAL_PATH is None and not self.VARIANT:
            raise ParameterError(
                "control.kind", getattr(self, "KIND", type(self).__name__),
                "has no variant with the signal path (WITH_SIGNAL_PATH); leave its options out",
            )

    def _check_pressure_feedback(self) -> None:
        non_negative(
            "control.pressure_feedback_gain", self.pressure_feedback_gain,
            'must be a finite gain >= 0 in A/Pa (e.g. "0.05 mA/psi"); a negative gain is '
            "positive feedback of the load pressure",
        )
        non_negative("control.pressure_feedback_corner", self.pressure_feedback_corner,
                     'must be a finite frequency >= 0 in Hz (e.g. "2 Hz"); 0 for plain '
                     "pressure feedback")
        _check_frequency("control.pressure_sensor_bandwidth", self.pressure_sensor_bandwidth,
                         "500 Hz")
        non_negative("control.pressure_noise", self.pressure_noise,
                     'must be a finite RMS pressure >= 0 (e.g. "0.05 psi"); 0 for no noise')
        non_negative("control.pressure_noise_bandwidth", self.pressure_noise_bandwidth,
                     f"must be a finite frequency >= 0 {_hz('500 Hz')}")
        if self.pressure_noise > 0.0:
            positive("control.pressure_noise_bandwidth", self.pressure_noise_bandwidth,
                     'must be a positive frequency when pressure_noise is given (e.g. '
                     '"500 Hz"): the noise\'s equivalent bandwidth')
        if (self.pressure_feedback_gain != 0.0 and not self.VARIANT
                and type(self).WITH_PRESSURE_SENSORS is None):
            raise ParameterError(
                "control.pressure_feedback_gain", self.pressure_feedback_gain,
                f"{getattr(self, 'KIND', type(self).__name__)} has no pressure sensors; "
                "leave it out",
            )

    def fastest_rate(self) -> float | None:
        """The signal path's fastest rate, 1/s: 2 pi f of each filter and of the amplifier, and
        2 pi B of the noise (so a default step samples each noise segment about ten times);
        with pressure feedback, the pressure sensors' and the high-pass corner's too; None
        when all are ideal."""
        rates = [_TWO_PI * f for f in (self.velocity_filter, self.force_filter,
                                       self.amplifier_bandwidth) if not math.isinf(f)]
        if self.force_noise:
            rates.append(_TWO_PI * self.force_noise_bandwidth)
        if self.pressure_feedback_gain:
            rates += [_TWO_PI * f for f in (self.pressure_sensor_bandwidth,
                                            self.pressure_feedback_corner)
                      if 0.0 < f < math.inf]
            if self.pressure_noise:
                rates.append(_TWO_PI * self.pressure_noise_bandwidth)
        return max(rates) if rates else None

    @property
    def linear_signal_path(self) -> dict[str, float]:
        """The signal path's linear elements for ``phact.model.linear.closed_loop``: the
        ``velocity_filter``, ``force_filter`` and ``amplifier_bandwidth`` in Hz (inf: ideal).
        The noise and the current limit are not linear (a small signal sees neither)."""
        return {"velocity_filter": self.velocity_filter, "force_filter": self.force_filter,
                "amplifier_bandwidth": self.amplifier_bandwidth}
