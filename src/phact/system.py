"""The one compiled system: actuator, load, controller and signal wired into kernels.

This is where the thesis's block diagram is wired: the load and the ram's own forces give
the ram's motion and the sensor force; the signal gives the command; the controller turns
command and measurements into servo current; the model gives every state's rate. The
integrators (``phact.engine``) only ever see the kernels built here.

One compiled program serves every composition: the kernels switch on the kind codes of the
component registry (``phact.components``), read from the *layout* block of the parameter
array. So a new user's first run compiles once, whatever the thesis's experiments compose,
and a batch may mix kinds.

State array: [x, v, P_L, P_R, z | load | controller | valve | chamber | line | supply |
friction states | damper states]. Parameter array: [actuator | layout | load | controller |
signal | valve | orifice | chamber | line | supply | friction | damper]; the actuator block
starts at 0, so the model reads it with its own indices, and each component gets its block's offset.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

# The built-in components register themselves on import: the system composes them all.
import phact.chambers
import phact.control
import phact.dampers
import phact.friction
import phact.lines
import phact.loads
import phact.orifices
import phact.signals
import phact.supplies
import phact.valves
from phact import _system_kernels, slot_hooks, slot_table
from phact.components import (
    Component,
    Role,
    Slot,
    component_class,
    kind_code,
    kinds,
    registered,
    registry_version,
)
from phact.errors import ParameterError, PluginError
from phact.kernel_cache import (
    generate_module,
    import_line,
    kernel_files,
    plain_python,
)
from phact.lines import Line
from phact.model import actuator as model
from phact.parameters import ActuatorParameters
from phact.parameters.parts import DEFAULT_PARTS

# The slots the installed packages add (``phact.slots`` entry points): importing each row's
# package registers its slot and kinds, as the built-in packages' imports above do.
for _row in slot_table.EXTENSION_ROWS:
    try:
        importlib.import_module(_row.package)
    except Exception as _exc:
        raise PluginError(
            f"slot {_row.name!r} (phact.slots)", _row.package,
            f"its package fails to import: {type(_exc).__name__}: {_exc}; fix or uninstall "
            "the distribution that adds the slot",
        ) from _exc

__all__ = [
    "N_BASE_OUTPUTS",
    "OUTPUT_NAMES",
    "OUTPUT_UNITS",
    "THESIS_COMPOSITION",
    "Extensions",
    "SystemKernels",
    "compiled_system",
    "is_thesis_composition",
    "kernel_dependencies",
    "kinds",
    "layout_vector",
    "n_states",
    "parameter_vector",
    "slot_components",
    "specialized_system",
    "specializing",
    "state_parts",
    "system_for",
    "unspecialized",
]

OUTPUT_NAMES = (
    "time",
    "position",
    "velocity",
    "pressure_left",
    "pressure_right",
    "spool_position",
    "current",
    "command",
    "piston_force",
    "sensor_force",
    "friction_force",
)
OUTPUT_UNITS = ("s", "m", "m/s", "Pa", "Pa", "m", "A", None, "N", "N", "N")
N_BASE_OUTPUTS = _system_kernels.N_BASE_OUTPUTS
N_GUARDS = _system_kernels.N_GUARDS
LAYOUT_AT = _system_kernels.LAYOUT_AT
N_LAYOUT = _system_kernels.N_LAYOUT

THESIS_COMPOSITION: dict[str, type[Component]] = {
    **DEFAULT_PARTS,
    "load": phact.loads.RigidPayload,
    "control": phact.control.PositionFeedback,
    "signal": phact.signals.Step,
}
"""The thesis's own composition, each slot's kind: its parts, a rigid payload and position
feedback on a step (Figs. 3-13 to 3-16). Its runs go through a system of their own, compiled
from the same template with only these kinds' branches (:func:`specialized_system`): no
branch on kinds, and the compiler inlines and folds across the parts and the integrator
(about a quarter of a step off, to the same arithmetic, bit for bit). It is small, so it
compiles in a fraction of the one system's time; only this composition has one, since each
adds to a first run that composes several."""


Extensions = Mapping[str, Component]
"""The components a composition puts in the table's extension slots, by slot name; a slot
it does not name is empty (kind code 0: no parameters, no states, no force)."""


@dataclass(frozen=True)
class SystemKernels:
    """The compiled kernels of the one system, and the sizes the engine needs."""

    rhs: object
    post_step: object
    outputs: object
    guards: object
    module_name: str
    n_guards: int = N_GUARDS
    summary_names: tuple[str, ...] = _system_kernels.SUMMARY_NAMES
    """The figures of merit a summary keeps per run (``phact.engine.Summary``), in order."""

    @property
    def n_summary(self) -> int:
        """Figures per run in a summary."""
        return len(self.summary_names)

    @staticmethod
    def summarize_rows(rows: np.ndarray, modes: np.ndarray, band: float) -> np.ndarray:
        """A summary from recorded output rows (``outputs``' layout) and the final modes, for
        solvers that record rows (the SciPy reference): extrema over the rows, the end stop
        as the final modes say."""
        k = _system_kernels
        summary = np.full(len(k.SUMMARY_NAMES), np.nan)
        states = rows[:, 1:1 + model.N_STATES]
        current, force = rows[:, 6], rows[:, 9]
        for index, (y, i, f) in enumerate(zip(states, current, force, strict=True)):
            plain_python(k.track)(y, modes, i, f, summary, index == 0)
        status = modes[model.MODE_STATUS]
        interval = float(rows[1, 0] - rows[0, 0]) if len(rows) > 1 else 0.0
        plain_python(k.close_summary)(
            float(rows[-1, 0]), states[-1], current[-1], force[-1], summary,
            states[:, model.POSITION], len(rows), interval, band, status, len(rows) - 1,
        )
        return summary

    @staticmethod
    def linear_part(p: np.ndarray) -> LinearPart | None:
        """The stiff linear blocks the integrator propagates exactly for the composition
        ``p`` (``phact.engine.exponential``): both lines' waves, if its line has them."""
        return linear_part(p)

    @staticmethod
    def linear_parts(ps: np.ndarray) -> list[LinearPart | None]:
        """``linear_part`` of each row of ``ps``."""
        return linear_parts(ps)

    @staticmethod
    def n_states(p: np.ndarray) -> int:
        """States of the composition whose parameter array is ``p`` (from its layout)."""
        return int(p[_system_kernels.N_STATES])

    @staticmethod
    def n_outputs(p: np.ndarray) -> int:
        """Recorded channels of the composition whose parameter array is ``p``."""
        return N_BASE_OUTPUTS + int(p[_system_kernels.N_STATES]) - model.N_STATES


@cache
def _line_classes(version: int) -> dict[float, type[Line]]:
    """Line kinds by kind code, those with a linear part only (registry ``version``)."""
    # The line slot's classes are Lines (its base class); the registry hands out Components.
    classes: Iterator[type[Line]] = (component_class("line", kind)  # type: ignore[misc]
                                     for kind in kinds("line"))
    return {float(kind_code(cls)): cls for cls in classes
            if cls.linear_part is not Line.linear_part}


LinearPart = tuple[tuple[int, ...], np.ndarray, np.ndarray, np.ndarray, int]
"""(state offsets of the blocks, b_j rad/s, modes, inverse, resolved): blocks sharing the
lossless operator ``modes @ Omega @ inverse``, Omega block-diagonal with [[0, b_j],
[-b_j, 0]], whose first ``resolved`` modes must be integrated accurately, the rest stably."""


@lru_cache(maxsize=4096)
def _line_part(cls: type[Line], block: tuple[float, ...], gas_constant: float,
               temperature: float, states_at: int) -> LinearPart:
    line = cls.from_packed(np.array(block))
    # Only classes with a linear part come here (_line_classes): never None.
    frequencies, modes, inverse, resolved = line.linear_part(  # type: ignore[misc]
        gas_constant, temperature)
    for array in (frequencies, modes, inverse):
        array.setflags(write=False)  # shared by every caller of the cache
    return (states_at, states_at + modes.shape[0]), frequencies, modes, inverse, resolved


def linear_part(p: np.ndarray) -> LinearPart | None:
    """The linear part of the composition whose parameter array is ``p``: its line's waves
    (``Line.linear_part``) on the left line's states and on the right's, or None."""
    k = _system_kernels
    cls = _line_classes(registry_version()).get(float(p[k.LINE_KIND]))
    if cls is None:
        return None
    at = int(p[k.LINE_AT])
    block = tuple(float(value) for value in p[at:at + len(cls.PACKED)])
    # A class hashes by identity; mypy reads Line's instances' __hash__ for the class's.
    return _line_part(cls, block, float(p[model.GAS_CONSTANT]),  # type: ignore[arg-type]
                      float(p[model.SUPPLY_TEMPERATURE]), int(p[k.LINE_STATES_AT]))


def linear_parts(ps: np.ndarray) -> list[LinearPart | None]:
    """``linear_part`` of each row of ``ps`` (a batch without lines costs one look)."""
    codes = _line_classes(registry_version())
    if not any(float(code) in codes for code in np.unique(ps[:, _system_kernels.LINE_KIND])):
        return [None] * ps.shape[0]
    return [linear_part(p) for p in ps]


def slot_components(
    actuator: ActuatorParameters, load: phact.loads.Load, controller: phact.control.Controller,
    extensions: Extensions | None = None,
) -> dict[str, Component | None]:
    """Each slot's component in a composition, in the slot table's order
    (``phact.slot_table``): the scenario's load, controller and signal, the actuator's parts,
    then ``extensions``' (None for an extension slot it leaves empty)."""
    # Every controller kind has a signal field; the base class declares none, since
    # phact.component_checks reads a base's annotations as fields of each kind.
    held = {"load": load, "control": controller,
            "signal": controller.signal}  # type: ignore[attr-defined]
    components: dict[str, Component | None] = {
        row.name: getattr(actuator, row.name) if row.part else held[row.name]
        for row in slot_table.BUILT_IN_SLOTS}
    given = extensions or {}
    unknown = sorted(set(given) - {row.name for row in slot_table.EXTENSION_ROWS})
    if unknown:
        known = ", ".join(row.name for row in slot_table.EXTENSION_ROWS) or "none"
        raise ParameterError("extensions", unknown,
                             f"are no extension slots of phact.slot_table (installed: {known})")
    for row in slot_table.EXTENSION_ROWS:
        components[row.name] = given.get(row.name)
    return components


def state_parts(
    actuator: ActuatorParameters, load: phact.loads.Load, controller: phact.control.Controller,
    extensions: Extensions | None = None,
) -> tuple[Component, ...]:
    """The components with states of their own, in the order their states follow the
    actuator's five (the slot table's): load, controller, valve, chamber, line, supply,
    friction, damper, then the extensions' the composition fills."""
    components = slot_components(actuator, load, controller, extensions)
    return tuple(part for row in slot_table.SLOT_TABLE
                 if row.states and (part := components[row.name]) is not None)


def n_states(
    actuator: ActuatorParameters, load: phact.loads.Load, controller: phact.control.Controller,
    extensions: Extensions | None = None,
) -> int:
    """Number of states of a composition: the actuator's five, then its components' own."""
    return model.N_STATES + sum(part.N_STATES for part in state_parts(
        actuator, load, controller, extensions))


def layout_vector(
    actuator: ActuatorParameters, load: phact.loads.Load, controller: phact.control.Controller,
    extensions: Extensions | None = None,
) -> np.ndarray:
    """The layout block (``phact.slot_table.LAYOUT_FIELDS``): each slot's kind code, where its
    parameters start and, for a slot with states, where they start; the flag its kind
    carries; then the composition's number of states and whether it is the thesis's own.

    The slots' blocks follow the actuator's parameters and this block, and their states the
    actuator's, in the slot table's order (see :func:`parameter_vector`, :func:`state_parts`).
    An empty extension slot has kind code 0 and an empty block and no states where its would
    start.
    """
    values: dict[str, float] = {}
    at, states_at = LAYOUT_AT + N_LAYOUT, model.N_STATES
    components = slot_components(actuator, load, controller, extensions)
    for row in slot_table.SLOT_TABLE:
        component = components[row.name]
        values[f"{row.name}.kind"] = 0.0 if component is None else kind_code(type(component))
        values[f"{row.name}.at"] = at
        at += 0 if component is None else component.parameters().size
        if row.states:
            values[f"{row.name}.states_at"] = states_at
            states_at += 0 if component is None else component.N_STATES
        if row.flag:
            values[f"{row.name}.flag"] = 1.0 if getattr(component, row.flag) else 0.0
    values["n_states"] = states_at
    values["thesis_composition"] = float(is_thesis_composition(
        actuator, load, controller, extensions))
    return np.array([values[field] for field in slot_table.LAYOUT_FIELDS], dtype=float)


def is_thesis_composition(
    actuator: ActuatorParameters, load: phact.loads.Load, controller: phact.control.Controller,
    extensions: Extensions | None = None,
) -> bool:
    """Whether every part is of :data:`THESIS_COMPOSITION`'s kind (its exact class: a variant
    is another kind) and no extension slot is filled, so that the specialized kernels run it."""
    parts = slot_components(actuator, load, controller, extensions)
    return (all(type(parts[slot]) is cls for slot, cls in THESIS_COMPOSITION.items())
            and all(parts[row.name] is None for row in slot_table.EXTENSION_ROWS))


def parameter_vector(
    actuator: ActuatorParameters, load: phact.loads.Load, controller: phact.control.Controller,
    extensions: Extensions | None = None,
) -> np.ndarray:
    """[actuator | layout | load | controller | signal | valve | orifice | chamber | line |
    supply | friction | damper | extensions] as one SI array (the actuator block packed by
    ``phact.model.actuator.pack_actuator``, the slots' blocks in the slot table's order)."""
    components = slot_components(actuator, load, controller, extensions)
    return np.concatenate(
        [
            model.pack_actuator(actuator),
            layout_vector(actuator, load, controller, extensions),
            *(component.parameters() for component in components.values()
              if component is not None),
        ]
    )


def _default_kernel(cls: type[Component], role: Role) -> object:
    base = next(c for c in cls.__mro__ if "SLOT" in c.__dict__)
    return getattr(base, role.name, None)


def _tuple(array: str, start: str, size: int) -> str:
    """Source of the tuple (array[start + 0], ..., array[start + size - 1])."""
    items = [f"{array}[{start} + {i}]" for i in range(size)]
    return "()" if size == 0 else f"({items[0]},)" if size == 1 else f"({', '.join(items)})"


def dispatcher_arguments(role: Role) -> str:
    """The argument list of the system's dispatcher for ``role``, after the kind: the kernel's
    own, with its ``states`` and ``parameters`` tuples given as the arrays and offsets they
    are read from (``y, offset`` and ``p, at``), and ``dy`` for a role that returns rates."""
    arguments = role.arguments.replace("states", "y, offset").replace("parameters", "p, at")
    return f"{arguments}, dy" if role.rates else arguments


def _called(kernel: object, alias: str) -> str:
    """The line that makes ``alias`` the copy of ``kernel`` the dispatchers call: its own
    options, but compiled as a function of its own rather than inlined (``inline="always"``),
    and cached apart (``phact.kernel_cache.kernel_copy``).

    Inlined at numba's level, every kernel was typed and lowered again at each of its call
    sites, inside one ``rhs`` holding every registered kind: about two thirds of a first run's
    compilation. Called, each is compiled once, and LLVM still inlines it into ``rhs`` (the
    kernels take numbers and tuples, so no reference counting comes with the call): the same
    machine arithmetic, bit for bit, for a third of the compile time. Cached apart (numba
    keeps a cached function's bitcode for LLVM to inline), an unchanged kernel is loaded when
    the system is compiled anew for a new kind, so that a plugin compiles its own kernels and
    the system, not every component's kernels again.
    """
    options = {name: value for name, value in getattr(kernel, "targetoptions", {}).items()
               if name not in ("inline", "nopython") and value is not None}
    keywords = "".join(f", {name}={value!r}" for name, value in options.items())
    return f"{alias} = kernel_copy({alias}{keywords})"


def _dispatcher(
    slot: Slot, role: Role, only: dict[str, type[Component]] | None = None
) -> tuple[list[str], list[str], list[object]]:
    """Source of ``<slot>_<role>(kind, ...)``, its imports, and the kernels it calls.

    Each kind's branch reads that component's own states and parameters into tuples and calls
    its kernel, so components' kernels see numbers only; a rates kernel's tuple is written into
    ``dy``. Kinds that keep the slot's default kernel get the fallback. With ``only``, the
    one kind it names for the slot is the only branch (a specialized system).
    """
    name = f"{slot.name}_{role.name}"
    branches: dict[tuple[Callable[..., Any], int, int], list[int]] = {}
    for kind in kinds(slot.name):
        cls = component_class(slot.name, kind)
        if only is not None and cls is not only.get(slot.name):
            continue
        kernel = cls.kernel(role)
        if kernel is None or kernel is _default_kernel(cls, role):
            continue
        if role.rates and not role.arrays and not cls.N_STATES:
            continue
        # A block of no fixed length (-1) is read from the array itself, not as a tuple.
        size = -1 if cls.ARRAY_PARAMETERS else len(cls.PACKED)
        branches.setdefault((kernel, size, cls.N_STATES), []).append(kind_code(cls))
    imports, body = [], []
    for number, ((kernel, n_parameters, n_states_of_kind), codes) in enumerate(
        branches.items()
    ):
        alias = f"_{name}_{number}"
        imports.append(import_line(kernel, alias))
        if not role.arrays and n_parameters >= 0:
            imports.append(_called(kernel, alias))
        block = "p, at" if n_parameters < 0 else _tuple("p", "at", n_parameters)
        call = role.arguments.replace("parameters", block)
        call = call.replace("states", _tuple("y", "offset", n_states_of_kind))
        body.append(f"    if {' or '.join(f'kind == {float(code)!r}' for code in codes)}:")
        if role.arrays:
            # The kernel reads (and writes) the arrays itself: its states' number is a key.
            arguments = dispatcher_arguments(role)
            body.append(f"        {'' if role.rates else 'return '}{alias}({arguments})")
            if role.rates:
                body.append("        return")
        elif role.rates:
            body.append(f"        rates = {alias}({call})")
            body += [f"        dy[offset + {i}] = rates[{i}]" for i in range(n_states_of_kind)]
            body.append("        return")
        else:
            body.append(f"        return {alias}({call})")
    body.append("    return" if role.rates else f"    return {role.fallback}")
    source = [
        "",
        "",
        '@njit(error_model="numpy", cache=True, inline="always")',
        f"def {name}(kind, {dispatcher_arguments(role)}):",
        *body,
    ]
    return source, imports, [kernel for kernel, _, _ in branches]


def _dispatchers_source(
    only: dict[str, type[Component]] | None = None,
) -> tuple[str, list[object]]:
    """The template followed by every slot's dispatchers (of ``only``'s kinds, if given), and
    the kernels they call."""
    imports: list[str] = []
    functions: list[str] = []
    kernels: list[object] = []
    # (order, name): a tie in order must not leave the source to set iteration, which
    # differs between processes and would make every process compile afresh
    dispatched = sorted({s for s, _ in registered()}, key=lambda s: (s.order, s.name))
    for slot in dispatched:
        slot_hooks.check_hooked_slot(slot)
        for role in slot.roles:
            source, wanted, called = _dispatcher(slot, role, only)
            functions += source
            imports += wanted
            kernels += called
    template = Path(_system_kernels.__file__).read_text()
    generated = ["", "# ---- dispatchers of the component registry (generated) ----",
                 "from phact.kernel_cache import kernel_copy", *imports, *functions,
                 *slot_hooks.hooks_source({slot.name for slot in dispatched})]
    return template + "\n".join(generated) + "\n", kernels


def _specialized_source() -> tuple[str, list[Path]]:
    """The system specialized to :data:`THESIS_COMPOSITION`, and the files it depends on."""
    source, kernels = _dispatchers_source(THESIS_COMPOSITION)
    return source, _dependencies(kernels)


def _system_source() -> tuple[str, list[object]]:
    """The one system's source, every registered kind's dispatchers, and their kernels."""
    return _dispatchers_source()


def _dependencies(kernels: list[object]) -> list[Path]:
    """The files the compiled system is built from: those of the kernels it reaches, and the
    slot table its layout constants are read from (no compiled function names it)."""
    files = {*kernel_files([*kernels, *vars(_system_kernels).values()]),
             Path(slot_table.__file__).resolve()}
    return sorted(files)


def kernel_dependencies() -> list[Path]:
    """Source files the compiled system is built from: an edit to any of them recompiles it,
    an edit anywhere else (the report, the CLI, an analysis) does not."""
    _, kernels = _system_source()
    return _dependencies(kernels)


def _kernels_of(module: ModuleType) -> SystemKernels:
    return SystemKernels(
        module.rhs, module.post_step, module.outputs, module.guards, module.__name__
    )


@cache
def _compiled(version: int) -> SystemKernels:
    source, kernels = _system_source()
    dependencies = _dependencies(kernels)
    return _kernels_of(generate_module("system", source, dependencies))


@cache
def _specialized(version: int) -> SystemKernels:
    return _kernels_of(generate_module("system_thesis", *_specialized_source()))


def compiled_system() -> SystemKernels:
    """The compiled kernels of every registered component (built once per registry)."""
    return _compiled(registry_version())


def specialized_system() -> SystemKernels:
    """The compiled kernels specialized to :data:`THESIS_COMPOSITION`: only its kinds'
    branches, for its runs alone (built once per registry)."""
    return _specialized(registry_version())


_SPECIALIZING = [True]


@contextmanager
def unspecialized() -> Iterator[None]:
    """Inside, every run goes to the one system, the thesis's composition too: for work that
    composes many compositions and few of the thesis's own (``phact reproduce``), so that its
    first run compiles one system rather than two. The same trajectories either way."""
    before = _SPECIALIZING[0]
    _SPECIALIZING[0] = False
    try:
        yield
    finally:
        _SPECIALIZING[0] = before


def specializing() -> bool:
    """Whether runs of the thesis's composition go to its specialized system now."""
    return _SPECIALIZING[0]


def system_for(p: np.ndarray) -> SystemKernels:
    """The kernels to run the parameter arrays ``p`` (one run's, or a batch's rows) with: the
    specialized ones if every run is the thesis's own composition (its layout says so) and
    not :func:`unspecialized`, else the one system."""
    flags = np.asarray(p)[..., _system_kernels.THESIS_COMPOSITION]
    if specializing() and flags.size and bool(np.all(flags != 0.0)):
        return specialized_system()
    return compiled_system()
