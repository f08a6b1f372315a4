"""The figures an optimization aims at, read on a design as the datasheet reads them.

Each figure is one of the datasheet's quantities (docs/datasheet.md), computed alone rather
than with the whole sheet, by the same functions: eq. 5.3 and 5.2's closed forms; the linear
model of eqs. 4.3-4.5 with the spool for a set of the thesis's parts, else the compiled
system linearized at rest (``compiled_sheet``), at the design's impedance law (its gains, or
the datasheet's defaults); the compiled model's runs (rest state, a cycle, a supply change,
the coast test); and chapter 6's minimum damping (``merit.min_damping``). A figure that does
not exist for a design (no force-loop limit, nothing passive) is NaN. Any freeable NAME is a
figure too (its value in the design).

:func:`evaluate_chunk` reads the figures of many designs at once: the runs of the cycle and
the coast test go to the engine as one batch each (``run_batch``, on the executor given),
the rest design by design; it is what a cluster's worker runs on a chunk of a population.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from phact.errors import PhactError

from .design import CONTROL_GAINS, Design

__all__ = ["ALIASES", "FIGURES", "Figure", "evaluate_chunk", "figure_dimensions", "resolve"]


@dataclass(frozen=True)
class Figure:
    """A figure: its name, SI unit and dimension, and how costly it is to read (``closed``:
    a closed form; ``linear``: a small-signal model; ``run``: runs of the compiled model)."""

    name: str
    unit: str
    dimension: str
    cost: str
    title: str


_F, _K, _B = "[force]", "[force]/[length]", "[force]*[time]/[length]"
FIGURES: dict[str, Figure] = {f.name: f for f in (
    Figure("natural_stiffness_centred", "N/m", _K, "closed", "natural stiffness, centred "
           "(eq. 5.3)"),
    Figure("natural_stiffness_min", "N/m", _K, "closed", "natural stiffness, least"),
    Figure("natural_stiffness_max", "N/m", _K, "closed", "natural stiffness, greatest"),
    Figure("natural_damping", "N*s/m", _B, "closed", "natural damping, as fitted"),
    Figure("maximum_velocity", "m/s", "[length]/[time]", "closed", "no-load speed"),
    Figure("force_peak", "N", _F, "closed", "peak force (stall)"),
    Figure("passive_deflection_range", "m", "[length]", "closed", "passive deflection range"),
    Figure("stored_energy", "J", "[force]*[length]", "closed", "stored elastic energy"),
    Figure("reflected_mass", "kg", "[mass]", "closed", "reflected mass"),
    Figure("force_continuous", "N", _F, "run", "continuous force"),
    Figure("air_consumption_at_rest", "kg/s", "[mass]/[time]", "run", "air consumption at "
           "rest"),
    Figure("air_power_at_rest", "W", "[force]*[length]/[time]", "run", "air power at rest"),
    Figure("air_consumption_per_cycle", "kg/s", "[mass]/[time]", "run", "air consumption per "
           "cycle (mean)"),
    Figure("air_mass_per_cycle", "kg", "[mass]", "run", "air mass per cycle"),
    Figure("air_power_per_cycle", "W", "[force]*[length]/[time]", "run",
           "air power per cycle (mean)"),
    Figure("stiffness_change_time", "s", "[time]", "run", "stiffness change time"),
    Figure("force_gain", "A/N", "[current]/[force]", "linear", "force gain K_aK_F"),
    Figure("setting_stiffness", "N/m", _K, "linear", "setting: K_x"),
    Figure("setting_damping", "N*s/m", _B, "linear", "setting: K_v"),
    Figure("force_gain_limit", "A/N", "[current]/[force]", "linear", "force loop's limit"),
    Figure("max_stable_stiffness", "N/m", _K, "linear", "largest stable K_x (K_v = 0)"),
    Figure("controlled_stiffness_max", "N/m", _K, "linear", "stiffest stable port F/x"),
    Figure("controlled_damping_max", "N*s/m", _B, "linear", "largest stable K_v"),
    Figure("force_bandwidth", "Hz", "1/[time]", "linear", "force bandwidth, ram blocked"),
    Figure("position_bandwidth", "Hz", "1/[time]", "linear", "position bandwidth"),
    Figure("z_width_stiffness_continuous", "N/m", _K, "linear", "Z-width, continuous"),
    Figure("z_width_stiffness_sampled", "N/m", _K, "linear", "Z-width, sampled"),
    Figure("min_damping", "N*s/m", _B, "linear", "minimum damping (chapter 6)"),
    Figure("backdrive_force_open_loop", "N", _F, "run", "backdrive force, open loop"),
    Figure("backdrive_force_force_feedback", "N", _F, "run", "backdrive force, force "
           "feedback"),
)}
"""Every datasheet figure an optimization can aim at, by name."""

ALIASES = {
    "minimum_damping": "min_damping",
    "z_width": "z_width_stiffness_continuous",
    "backdrive_force": "backdrive_force_force_feedback",
    "bandwidth": "force_bandwidth",
    "air_consumption": "air_consumption_at_rest",
}
"""Other names of figures (the issue's words)."""

SAMPLE_RATE = 1000.0
"""Hz of the sampled Z-width's outer law (the datasheet's default)."""

_UNDEFINED = (PhactError, ArithmeticError, ValueError, np.linalg.LinAlgError)
"""What a figure's computation raises where the figure does not exist for a design."""


def resolve(name: str) -> str:
    """The figure's own name for ``name`` (an alias, or itself)."""
    return ALIASES.get(name, name)


def figure_dimensions(parameters: dict[str, str]) -> dict[str, tuple[str, str]]:
    """FIGURE -> (dimension, SI unit): every figure and alias, and the freeable
    ``parameters`` (NAME -> dimension)."""
    from phact.units import si_unit

    kinds = {name: (figure.dimension, figure.unit) for name, figure in FIGURES.items()}
    kinds.update({alias: kinds[name] for alias, name in ALIASES.items()})
    kinds.update({name: (dimension, si_unit(dimension)) for name, dimension in
                  parameters.items()})
    return kinds


class _Reader:
    """One design's figures, each computed once when first asked for."""

    def __init__(self, design: Design, rate: float = SAMPLE_RATE) -> None:
        self.design = design
        self.rate = rate
        self.found: dict[str, float] = {}

    @property
    def actuator(self):
        return self.design.actuator

    @property
    def mass(self) -> float:
        return 0.0 if self.design.payload is None else self.design.payload.mass

    @cached_property
    def linear(self):
        from phact.analysis.linear.linearize import linearize

        return linearize(self.actuator.with_thesis_parts(), self.design.payload)

    @cached_property
    def compiled(self):
        """The compiled system's model, for a set the linear model does not describe."""
        if self.actuator.thesis_parts:
            return None
        from phact.analysis.testbench.compiled_sheet import CompiledModel

        return CompiledModel(self.actuator, self.mass, self.linear)

    @cached_property
    def setting(self):
        from phact.analysis.datasheet import GAIN_MARGIN, Settings
        from phact.analysis.datasheet.controlled import settings

        d = self.design
        if self.compiled is not None:
            return Settings(*self.compiled.settings(d.force_gain, d.stiffness, d.damping,
                                                    GAIN_MARGIN))
        return settings(self.actuator, self.linear, d.force_gain, d.stiffness, d.damping)

    @cached_property
    def compiled_figures(self):
        from phact.analysis.datasheet.controlled import Z_WIDTH_DECADES
        from phact.analysis.testbench.compiled_sheet import controlled_figures

        s = self.setting
        return controlled_figures(self.compiled, s.force_gain, s.stiffness, s.damping,
                                  self.rate, Z_WIDTH_DECADES)

    @cached_property
    def z_widths(self):
        from phact.analysis.datasheet.controlled import z_width_maps

        if self.compiled is not None:
            return self.compiled_figures.maps
        return z_width_maps(self.linear, self.setting.force_gain, self.rate)[1]

    @cached_property
    def held(self):
        from phact.analysis.testbench.consumption import held_at_rest

        return held_at_rest(self.actuator)

    def value(self, name: str) -> float:
        """The figure (or parameter) ``name`` of the design, SI; NaN where it does not exist."""
        if name not in self.found:
            try:
                found = _READERS[name](self) if name in _READERS else _parameter(
                    self.design, name)
            except _UNDEFINED:
                found = math.nan
            self.found[name] = math.nan if found is None else float(found)
        return self.found[name]


def _parameter(design: Design, name: str) -> float:
    """A freeable NAME's value in the design (a field, a part's key, payload, gain)."""
    if name in CONTROL_GAINS:
        value = getattr(design, CONTROL_GAINS[name][0])
        return math.nan if value is None else value
    if name.startswith("payload."):
        return math.nan if design.payload is None else getattr(design.payload,
                                                               name.split(".", 1)[1])
    bare = name.removeprefix("actuator.")
    if "." in bare:
        part, key = bare.split(".", 1)
        component = getattr(design.actuator, part)
        target = next(k.target for k in type(component).KEYS if k.name == key)
        return float(getattr(component, target))
    return float(getattr(design.actuator, bare))


def _natural(name: str) -> Callable[[_Reader], float]:
    def read(r: _Reader) -> float:
        from phact.analysis.datasheet import natural_stiffness_grid

        grid = natural_stiffness_grid(r.actuator)[2]
        return float(grid.min() if name == "min" else grid.max())
    return read


def _peak(r: _Reader) -> float:
    from phact.analysis.datasheet import maximum_force

    return maximum_force(r.actuator)


def _reach(r: _Reader) -> float:
    from phact.analysis.laws.air_spring import passive_deflection

    return passive_deflection(r.actuator, _peak(r))


def _air_power(r: _Reader, flow: float) -> float:
    from phact.analysis.laws.air_consumption import air_power

    a = r.actuator
    return air_power(flow, a.supply_pressure, a.atmospheric_pressure, a.gas_constant,
                     a.supply_temperature)


def _linear_or_compiled(linear: Callable[[_Reader], float],
                        compiled: Callable[[_Reader], float]) -> Callable[[_Reader], float]:
    return lambda r: compiled(r) if r.compiled is not None else linear(r)


def _largest(vary: str) -> Callable[[_Reader], float]:
    def read(r: _Reader) -> float:
        from phact.analysis.datasheet import largest_stable
        from phact.analysis.linear import port_figures

        lp, gain = r.linear, r.setting.force_gain
        start = 0.01 * lp.air_stiffness if vary == "stiffness" else 0.01 * max(lp.damping, 1.0)
        if r.compiled is not None:
            return port_figures.largest_stable(r.compiled.port(gain), start, vary=vary)
        return largest_stable(lp, gain, start, vary=vary)
    return read


def _stiffest(r: _Reader) -> float:
    from phact.analysis.datasheet import stiffest

    return stiffest(r.linear, r.setting.force_gain)


def _limit(r: _Reader) -> float:
    from phact.analysis.datasheet import force_loop_transfer
    from phact.analysis.linear.stability import critical_gain

    if r.compiled is not None:
        limit = r.compiled.force_loop_limit()
        return limit.gain if limit.found else math.nan
    gain = critical_gain(force_loop_transfer(r.linear)).gain
    return gain if math.isfinite(gain) else math.nan


def _bandwidth(which: str) -> Callable[[_Reader], float]:
    def linear(r: _Reader) -> float:
        import control

        from phact.analysis.datasheet import blocked_force_loop
        from phact.analysis.linear.impedance import impedance_closed_loop

        s = r.setting
        if which == "force":
            system = blocked_force_loop(r.linear, s.force_gain)
        elif s.stiffness > 0.0:
            system = impedance_closed_loop(r.linear, s.stiffness, s.damping, s.force_gain,
                                           True)[["position"], ["position_command"]]
        else:
            return math.nan
        return float(control.bandwidth(system)) / (2.0 * math.pi)

    def compiled(r: _Reader) -> float:
        f = r.compiled_figures
        found = f.force_bandwidth if which == "force" else f.position_bandwidth
        return math.nan if found is None else found
    return _linear_or_compiled(linear, compiled)


def _z_width(index: int) -> Callable[[_Reader], float]:
    def read(r: _Reader) -> float:
        zw = r.z_widths[index][1]
        return zw.largest_stiffness() if zw.passive.any() else math.nan
    return read


def _min_damping(r: _Reader) -> float:
    from phact.experiments.chapter6.merit import ImpedanceLoop, min_damping

    return min_damping(r.actuator, ImpedanceLoop(r.setting.force_gain), payload=r.mass)


def _change(r: _Reader) -> float:
    from phact.analysis.datasheet import presets
    from phact.analysis.testbench.supply_change import stiffness_change

    change = stiffness_change(r.actuator, float(presets(r.actuator)[0]))
    return math.nan if change.time is None else change.time


def _closed(r: _Reader, name: str) -> float:
    from phact.analysis.datasheet import maximum_velocity
    from phact.analysis.laws.air_spring import natural_stiffness, stored_energy
    from phact.analysis.testbench.coast_test import PUSH_VELOCITY
    from phact.elements.damper import linearized_damping

    a = r.actuator
    return {
        "natural_stiffness_centred": lambda: natural_stiffness(a),
        "natural_damping": lambda: a.viscous_damping + linearized_damping(
            a.damper_force_coefficient, PUSH_VELOCITY),
        "maximum_velocity": lambda: maximum_velocity(a, r.design.payload),
        "stored_energy": lambda: float(stored_energy(a, _reach(r))),
        "reflected_mass": lambda: a.actuator_mass,
    }[name]()


_READERS: dict[str, Callable[[_Reader], float]] = {
    **{name: (lambda r, name=name: _closed(r, name)) for name in (
        "natural_stiffness_centred", "natural_damping", "maximum_velocity", "stored_energy",
        "reflected_mass")},
    "natural_stiffness_min": _natural("min"),
    "natural_stiffness_max": _natural("max"),
    "force_peak": _peak,
    "passive_deflection_range": _reach,
    "force_continuous": lambda r: r.held.force,
    "air_consumption_at_rest": lambda r: r.held.supply_mass_flow,
    "air_power_at_rest": lambda r: _air_power(r, r.held.supply_mass_flow),
    "stiffness_change_time": _change,
    "force_gain": lambda r: r.setting.force_gain,
    "setting_stiffness": lambda r: r.setting.stiffness,
    "setting_damping": lambda r: r.setting.damping,
    "force_gain_limit": _limit,
    "max_stable_stiffness": _largest("stiffness"),
    "controlled_stiffness_max": _linear_or_compiled(
        _stiffest, lambda r: r.compiled_figures.stiffness_max),
    "controlled_damping_max": _largest("damping"),
    "force_bandwidth": _bandwidth("force"),
    "position_bandwidth": _bandwidth("position"),
    "z_width_stiffness_continuous": _z_width(0),
    "z_width_stiffness_sampled": _z_width(1),
    "min_damping": _min_damping,
}

_CYCLE = ("air_consumption_per_cycle", "air_mass_per_cycle", "air_power_per_cycle")
_COAST = ("backdrive_force_open_loop", "backdrive_force_force_feedback")


def _cycles(readers: Sequence[_Reader], executor) -> None:
    """The cycle figures of every reader, its runs one batch (:mod:`..datasheet.vsa`'s cycle)."""
    from phact.analysis.datasheet import CYCLE_AMPLITUDE, CYCLE_FREQUENCY
    from phact.analysis.testbench.consumption import cycle_consumptions
    from phact.control import ImpedanceController
    from phact.signals import Sine

    cases, owners = [], []
    for reader in readers:
        try:
            s = reader.setting
        except _UNDEFINED:
            s = None
        if s is None or s.stiffness <= 0.0:
            reader.found.update(dict.fromkeys(_CYCLE, math.nan))
            continue
        signal = Sine(amplitude=CYCLE_AMPLITUDE * reader.actuator.half_stroke,
                      frequency=CYCLE_FREQUENCY)
        cases.append((reader.actuator, ImpedanceController(signal, s.stiffness, s.force_gain,
                                                           s.damping), reader.mass))
        owners.append(reader)
    if not cases:
        return
    found = cycle_consumptions(cases, 1.0 / CYCLE_FREQUENCY, executor=executor)
    for reader, cycle in zip(owners, found, strict=True):
        if isinstance(cycle, Exception):
            reader.found.update(dict.fromkeys(_CYCLE, math.nan))
            continue
        reader.found.update({"air_consumption_per_cycle": cycle.mean_flow,
                             "air_mass_per_cycle": cycle.mass,
                             "air_power_per_cycle": _air_power(reader, cycle.mean_flow)})


def _coasts(readers: Sequence[_Reader], executor) -> None:
    """The backdrive forces of every reader: the coast test's runs, one batch."""
    from phact.analysis.testbench.coast_test import coast_batch

    cases, owners = [], []
    for reader in readers:
        try:
            gain = reader.setting.force_gain
        except _UNDEFINED:
            reader.found.update(dict.fromkeys(_COAST, math.nan))
            continue
        cases += [(reader.actuator, 0.0, reader.mass), (reader.actuator, gain, reader.mass)]
        owners.append(reader)
    if not cases:
        return
    tests = coast_batch(cases, executor=executor)
    for index, reader in enumerate(owners):
        for name, test in zip(_COAST, tests[2 * index:2 * index + 2], strict=True):
            reader.found[name] = test.equivalent_damping * test.push_velocity


def evaluate_chunk(work: tuple[Sequence[Design], Sequence[str], Any]) -> list[dict[str, float]]:
    """The figures ``names`` (their own names, see :func:`resolve`) of each design of a
    chunk ``(designs, names, executor)``, SI, NaN where a figure does not exist; the runs
    of the cycle and the coast test as the engine's batches on ``executor`` (None: here)."""
    designs, names, executor = work
    readers = [_Reader(design) for design in designs]
    if any(name in _CYCLE for name in names):
        _cycles(readers, executor)
    if any(name in _COAST for name in names):
        _coasts(readers, executor)
    return [{name: reader.value(name) for name in names} for reader in readers]
