"""A control law seen through the rig's measurement chain: its variants, composed from its kernel.

A law of eq. B.1 or 5.11 is written once, as the ``current`` kernel of its ideal controller, a
function of the true velocity and sensor force. On the rig it saw them through the signal path
(``phact.control.signal_path``: the velocity differentiator and its filter, the load cell's
filter and noise, the servo amplifier) and, where chapter 6 adds them, through two chamber
pressure sensors with transient-pressure feedback (``phact.control.pressure``). Each is a
*variant* of the law (``VARIANT`` in :mod:`phact.components`), declared once for every law::

    FeedbackWithSignalPath, FeedbackWithPressureSensors = measured_variants(
        PositionVelocityForceFeedback, "FeedbackWithSignalPath", "FeedbackWithPressureSensors",
        "Eq. B.1",
    )

(or by a class of its own: ``class X(SignalPathVariant, Law): KIND = "law+signal_path"``).
Declaring one packs the signal path's fields after the law's (the pressure sensors' after
those), gives it its states, composes its kernels from the law's and makes it the variant the
law's constructor returns (``WITH_SIGNAL_PATH``, ``WITH_PRESSURE_SENSORS`` of
:class:`~phact.control.signal_path.SignalPathController`).

The kernels are the templates below with the law's kernel and the length of its packed block
bound in as globals. Not closures: numba keys a cached closure on its captured values, and a
compiled function pickles differently in every process, so a closure would be compiled afresh
in each; a function with the template's code under a name of its own is cached like any written
kernel. Each is bound in this module under that name (``<kind>_current``, ...), where the
compiled system imports it (``phact.kernel_cache.import_line``). As for every kernel that calls
another file's, numba checks only this file for staleness when one is called from Python; the
compiled system, which every run uses, fingerprints every file its kernels reach.
"""

from __future__ import annotations

import types
from typing import Any, ClassVar

import numpy as np
from numba import njit

from phact.control.pressure import (
    PRESSURE_STATES,
    PRESSURE_UNITS,
    pressure_feedback,
    pressure_initial_state,
    pressure_rates,
)
from phact.control.signal_path import (
    PRESSURE_FEEDBACK_PACKED,
    SIGNAL_PATH_PACKED,
    SIGNAL_PATH_STATES,
    SIGNAL_PATH_UNITS,
    SignalPathController,
    amplifier_output,
    measured_signals,
    signal_path_rates,
)
from phact.errors import ComponentError

__all__ = ["PressureSensorsVariant", "SignalPathVariant", "measured_variants"]

# The names the templates call the law and the demand by, and where the signal path's block
# starts and ends in ``parameters``: each composed kernel binds its own (``_composed``).
LAW_SIZE = 0
PATH_END = 0
law_current: Any = None
demand: Any = None


def _measured_demand(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
                     parameters):
    """The law on the measured velocity and force (v_m or v, F_m or the load cell's reading:
    Sections 2.5, 6.3.1), A: the amplifier's input I_d."""
    law, path = parameters[:LAW_SIZE], parameters[LAW_SIZE:PATH_END]
    velocity, force = measured_signals(t, v, sensor_force, states, path)
    return law_current(t, command, x, velocity, force, pressure_left, pressure_right, (), law)


def _pressure_demand(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
                     parameters):
    """The law on the measured signals less the transient-pressure feedback,
    I_law - K_aK_p (dP_m - w) (Sections 6.3.1, 6.4.2-2), A (before the amplifier)."""
    path, sensors = parameters[LAW_SIZE:PATH_END], parameters[PATH_END:]
    law_demand = demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    return law_demand - pressure_feedback(
        t, pressure_left, pressure_right, states, sensors, path[4]
    )


def _current(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
             parameters):
    """The servo current, A: the demand through the servo amplifier."""
    return amplifier_output(
        demand(t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters),
        states, parameters[LAW_SIZE:PATH_END],
    )


def _signal_path_rates(t, command, x, v, sensor_force, pressure_left, pressure_right, states,
                       parameters):
    """Rates of the signal path's states (v_m, F_m, I), the amplifier driven by the law."""
    law_demand = demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    return signal_path_rates(
        t, v, sensor_force, law_demand, states, parameters[LAW_SIZE:PATH_END]
    )


def _pressure_sensor_rates(t, command, x, v, sensor_force, pressure_left, pressure_right,
                           states, parameters):
    """Rates of (v_m, F_m, I, P_Lm, P_Rm, w): the signal path's and the pressure sensors'."""
    path, sensors = parameters[LAW_SIZE:PATH_END], parameters[PATH_END:]
    law_demand = demand(
        t, command, x, v, sensor_force, pressure_left, pressure_right, states, parameters
    )
    a, b, c = signal_path_rates(t, v, sensor_force, law_demand, states, path)
    d, e, f = pressure_rates(t, pressure_left, pressure_right, states, sensors, path[4])
    return a, b, c, d, e, f


_COMPOSED_FOR: dict[str, str] = {}
"""The kind each composed kernel's name was made for."""


def _composed(template: types.FunctionType, kind: str, role: str, **bindings: Any) -> Any:
    """The compiled kernel ``<kind>_<role>``: ``template``'s code with ``bindings`` as its
    globals, bound in this module under that name (see the module's docstring)."""
    # The compiled system imports it by this name (``import_line``): ASCII letters, digits and
    # underscores only, whatever a plugin's KIND holds, and never a leading digit.
    name = "".join(c if c.isascii() and c.isalnum() else "_" for c in kind) + "_" + role
    name = name if name[0].isalpha() else f"kind_{name}"
    if _COMPOSED_FOR.setdefault(name, kind) != kind:  # the system imports kernels by name
        raise ComponentError(f"{kind}.{role}", name, f"is the kernel of the variant "
                             f"{_COMPOSED_FOR[name]!r} already: give this one another KIND")
    function = types.FunctionType(
        template.__code__, {**template.__globals__, **bindings}, name
    )
    function.__qualname__ = name
    kernel = njit(error_model="numpy", cache=True, inline="always")(function)
    globals()[name] = kernel
    return kernel


class SignalPathVariant(SignalPathController):
    """The variant of a law with the rig's signal path: its measured velocity and force and its
    servo amplifier, three states (v_m, F_m, I) after the actuator's.

    :func:`measured_variants` declares a law's; a class that subclasses it together with the
    law and gives its ``KIND`` is one too (module docstring).
    """

    VARIANT = True
    N_STATES = len(SIGNAL_PATH_STATES)
    STATE_NAMES = SIGNAL_PATH_STATES
    STATE_UNITS = SIGNAL_PATH_UNITS
    MEASURED_PACKED: ClassVar[tuple[str, ...]] = SIGNAL_PATH_PACKED
    """The measurement chain's fields, packed after the law's."""
    CORRECTIONS: ClassVar[tuple[types.FunctionType, ...]] = ()
    """Templates of what the variant takes off the law's measured demand, in order."""
    RATES: ClassVar[types.FunctionType] = _signal_path_rates
    """The template of its ``derivatives``."""
    LAW_ATTRIBUTE: ClassVar[str] = "WITH_SIGNAL_PATH"
    """The law's attribute that names this variant for its constructor."""
    SUFFIX: ClassVar[str] = "signal_path"
    """Its kind: the law's, ``+`` this."""
    DESCRIPTION: ClassVar[str] = (
        "{law} on the measured velocity and force, through the servo amplifier: the variant "
        "of ``{kind}`` its constructor returns when an element of the signal path is not ideal."
    )

    def __init_subclass__(cls, **kwargs: Any) -> None:
        if "KIND" in cls.__dict__:  # a variant declared: complete it before it registers
            law = cls.law_class()
            size = len(law.PACKED)
            blocks = {"LAW_SIZE": size, "PATH_END": size + len(SIGNAL_PATH_PACKED)}
            cls.PACKED = law.PACKED + cls.MEASURED_PACKED
            demand = _composed(_measured_demand, cls.KIND, "demand", law_current=law.current,
                               **blocks)
            for template in cls.CORRECTIONS:
                demand = _composed(template, cls.KIND, template.__name__[1:], demand=demand,
                                   **blocks)
            cls.current = _composed(_current, cls.KIND, "current", demand=demand, **blocks)
            cls.derivatives = _composed(cls.RATES, cls.KIND, "derivatives", demand=demand,
                                        **blocks)
            setattr(law, cls.LAW_ATTRIBUTE, cls)
        super().__init_subclass__(**kwargs)


class PressureSensorsVariant(SignalPathVariant):
    """The variant of a law with two chamber pressure sensors and transient-pressure feedback
    besides the signal path: six states (v_m, F_m, I, P_Lm, P_Rm, w), the sensors starting at
    the chambers' initial pressures. Declared as :class:`SignalPathVariant`."""

    N_STATES = len(PRESSURE_STATES)
    STATE_NAMES = PRESSURE_STATES
    STATE_UNITS = PRESSURE_UNITS
    MEASURED_PACKED = SIGNAL_PATH_PACKED + PRESSURE_FEEDBACK_PACKED
    CORRECTIONS = (_pressure_demand,)
    RATES = _pressure_sensor_rates
    LAW_ATTRIBUTE = "WITH_PRESSURE_SENSORS"
    SUFFIX = "pressure_sensors"
    DESCRIPTION = (
        "{law} with two chamber pressure sensors and transient-pressure feedback "
        "(``phact.control.pressure``) besides the signal path: the variant of ``{kind}`` its "
        "constructor returns when ``pressure_feedback_gain`` is not zero."
    )

    def initial_state_in(self, actuator: Any, initial: Any) -> np.ndarray:
        """The sensors at the chambers' initial pressures (``pressure_initial_state``)."""
        return pressure_initial_state(initial.pressure_left, initial.pressure_right)


def measured_variants(
    law: type[SignalPathController], with_signal_path: str, with_pressure_sensors: str,
    equation: str,
) -> tuple[type[SignalPathVariant], type[PressureSensorsVariant]]:
    """The two variants of ``law``, of kinds ``<law's kind>+signal_path`` and
    ``+pressure_sensors``, named ``with_signal_path`` and ``with_pressure_sensors``: bind them
    under those names in the law's module, where pickling finds them. ``equation`` names the
    law in their docstrings (e.g. "Eq. B.1")."""
    made = []
    for variant, name in ((SignalPathVariant, with_signal_path),
                          (PressureSensorsVariant, with_pressure_sensors)):
        kind = f"{law.KIND}+{variant.SUFFIX}"
        made.append(type(name, (variant, law), {
            "__module__": law.__module__, "__qualname__": name, "KIND": kind,
            "__doc__": variant.DESCRIPTION.format(law=equation, kind=law.KIND),
        }))
    return made[0], made[1]
