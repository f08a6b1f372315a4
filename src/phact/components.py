"""The registry of components: each load, controller and signal declares itself and registers.

A component is one module holding a frozen dataclass (SI values) that subclasses its slot's
base class (:class:`phact.loads.Load`, :class:`phact.control.Controller`,
:class:`phact.signals.Signal`) and declares, as class constants:

- ``KIND``: its name in scenario files (``kind = "tethered"``); defining it registers the class;
- ``KEYS``: its scenario keys, each a :class:`Key` with its unit (see below);
- ``PACKED``: the fields its compiled kernels read, in order, from the parameter array
  (default: its fields annotated ``float``, ``int`` or ``bool``);
- ``N_STATES``, ``STATE_NAMES``, ``STATE_UNITS``: states of its own, after the actuator's;
- one compiled kernel per *role* of its slot (the slot's base class gives defaults): a pure
  function of numbers, with the arguments the role states, its own states and its ``PACKED``
  parameters passed as tuples (``mass, damping = parameters``); a component whose block has
  no fixed length (``ARRAY_PARAMETERS``, a tabulated signal) reads it from the array instead;
- ``VARIANT = True`` for a *variant* of a kind: a subclass with the same scenario table but
  other kernels, parameters or states (a controller with the rig's signal path, which adds
  filter states), that its parent's constructor picks for some values of its fields. It has a
  kind code of its own but is no kind of its own: scenario files, listings and the docs name
  only its parent (:func:`public_kinds`).

Each class is checked as it registers (``phact.component_checks``: its kernels' arguments
against its slot's, ``PACKED`` against its fields, a rate bound where it has states) and
refused with a :class:`~phact.errors.ComponentError` naming the kernel and the signature
expected. Components from outside phact come as plugins (``phact.plugins``): a scenario's
``plugins`` files and modules, and installed packages' ``phact.components`` entry points,
which the first look at the registry imports; :func:`origin` says where each kind came from.

The compiled system (``phact.system``, which imports the built-in components) dispatches on the
kind codes this registry assigns, so every composition runs in one compiled program; scenario
files (``phact.scenario``) and the docs' table of kinds (:func:`kinds_table`) read the same
declarations.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from phact import plugins
from phact.component_checks import check_declarations, number_fields
from phact.errors import ComponentError, ParameterError, PhactError
from phact.units import QuantityKind

__all__ = [
    "REQUIRED",
    "Component",
    "Dimensionless",
    "Key",
    "Role",
    "Slot",
    "check_registry",
    "component_class",
    "key_cells",
    "kind_code",
    "kinds",
    "kinds_table",
    "origin",
    "public_kinds",
    "registry_signature",
    "registry_version",
    "slots",
]


@dataclass(frozen=True)
class Role:
    """One compiled kernel the components of a slot provide, and how the system calls it.

    Kernels are pure functions of numbers: ``arguments`` is the kernel's argument list, in
    which ``states`` is the tuple of the component's own states and ``parameters`` the tuple
    of its ``PACKED`` values. ``fallback`` is what the system's dispatcher returns for a kind
    that keeps its slot's default kernel. A ``rates`` kernel returns the tuple of its states'
    rates (only components with states give one). An ``arrays`` kernel takes the arrays
    instead of the tuples (``y, offset`` for ``states``, ``p, at`` for ``parameters``, and
    ``dy`` to write its rates into): for a component whose number of states is one of its keys
    (a line's segments), so that no tuple of fixed size can hold them.
    """

    name: str
    arguments: str
    fallback: str
    rates: bool = False
    arrays: bool = False

    def kernel_arguments(self, array_parameters: bool = False) -> tuple[str, ...]:
        """The arguments the system passes a component's kernel for this role, in order:
        ``arguments``, with the arrays and offsets in place of the tuples for an ``arrays``
        role (and ``dy`` for its rates), or ``p, at`` in place of ``parameters`` for a
        component whose block has no fixed length (``ARRAY_PARAMETERS``)."""
        arguments = self.arguments
        if self.arrays:
            arguments = arguments.replace("states", "y, offset").replace("parameters", "p, at")
            arguments += ", dy" if self.rates else ""
        elif array_parameters:
            arguments = arguments.replace("parameters", "p, at")
        return tuple(name.strip() for name in arguments.split(","))


@dataclass(frozen=True)
class Slot:
    """A place in the composition a component fills: ``load``, ``controller`` or ``signal``.

    ``order`` places it in listings (the docs' table of kinds).
    """

    name: str
    description: str
    roles: tuple[Role, ...]
    order: int


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Default of a :class:`Key` that a scenario must give."""


@dataclass(frozen=True)
class Dimensionless:
    """A dimensionless alternative to a dimensional key, such as the thesis's ``kx``.

    ``per_unit(reference)`` is the SI value of 1.0 of it, from the actuator's
    :class:`~phact.parameters.ReferenceVariables` (for k_x = K_a K_x x*/I*: I*/x*).
    """

    name: str
    meaning: str
    per_unit: Callable[[Any], float]


@dataclass(frozen=True)
class Key:
    """One scenario key of a component: its name, how it is written, its default and meaning.

    ``quantity`` says how the value is written (a pint dimension and an example); None for a
    plain TOML value among ``choices``. ``field`` is the dataclass field it fills (default: the
    key's own name). ``signal`` marks a key whose value is itself a signal (a unit string for a
    step at t = 0, or a table with a ``kind``) in the unit of ``quantity``. ``payload`` lets the
    value be ``"thesis"``: the parameter set's ``[payload]`` entry of that name. ``numbers``
    marks a list of that many numbers in SI (a gain vector, a set of poles; ``quantity`` then
    None and ``doc`` says the units), each a TOML number or, with ``complex_numbers``, a
    string such as ``"-25+25j"``.
    """

    name: str
    quantity: QuantityKind | None
    doc: str
    default: Any = REQUIRED
    field: str | None = None
    dimensionless: Dimensionless | None = None
    signal: bool = False
    payload: bool = False
    choices: tuple[Any, ...] = ()
    numbers: int = 0
    complex_numbers: bool = False

    @property
    def target(self) -> str:
        """The dataclass field this key fills."""
        return self.field or self.name

    @property
    def required(self) -> bool:
        """Whether a scenario must give this key (or its dimensionless alternative)."""
        return self.default is REQUIRED


_REGISTRY: dict[str, dict[str, type[Component]]] = {}
_SLOTS: dict[str, Slot] = {}
_VERSION = [0]


class Component:
    """Base of every registered component (through its slot's base class).

    Subclasses that define ``KIND`` register themselves in their ``SLOT``. ``parameters()``
    packs ``PACKED`` in order; ``initial_state()`` is zero for each of ``N_STATES``.
    """

    SLOT: ClassVar[Slot]
    KIND: ClassVar[str]
    KEYS: ClassVar[tuple[Key, ...]] = ()
    PACKED: ClassVar[tuple[str, ...]] = ()
    """The fields its kernels read, in order (default: its fields annotated float, int or
    bool, in their order)."""
    N_STATES: ClassVar[int] = 0
    STATE_NAMES: ClassVar[tuple[str, ...]] = ()
    STATE_UNITS: ClassVar[tuple[str, ...]] = ()
    VARIANT: ClassVar[bool] = False
    ARRAY_PARAMETERS: ClassVar[bool] = False
    """True for a component whose parameter block has no fixed length (a tabulated signal):
    its kernels then take ``p, at`` (the parameter array and where its block starts) in place
    of the ``parameters`` tuple, and it gives its own ``parameters()``."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "SLOT" in cls.__dict__:
            _SLOTS.setdefault(cls.SLOT.name, cls.SLOT)
            _REGISTRY.setdefault(cls.SLOT.name, {})
        if "KIND" in cls.__dict__:
            _register(cls)

    def parameters(self) -> np.ndarray:
        """The packed float array (SI) the compiled kernels read, ``PACKED`` in order."""
        return np.array([float(getattr(self, name)) for name in self.PACKED], dtype=float)

    def kernel_parameters(self) -> tuple[float, ...]:
        """``parameters()`` as the tuple a kernel takes, to call one from Python."""
        return tuple(float(value) for value in self.parameters())

    def initial_state(self) -> np.ndarray:
        """Its own states at t = 0 (zero unless the component says otherwise)."""
        return np.zeros(self.N_STATES)

    @classmethod
    def kernel(cls, role: Role) -> Callable[..., Any]:
        """The compiled kernel this component gives for ``role``."""
        return getattr(cls, role.name)

    @classmethod
    def from_scenario(cls, values: dict[str, Any], context: Any) -> Component:
        """The component from its keys' SI values (by field) read from a scenario table.

        ``context`` is what the scenario has built before it (``.actuator``, the
        ``ActuatorParameters``; ``.load``, the load where one is built). Most kinds are their
        fields as given; a kind whose fields are designed from its keys (a state-feedback
        gain placed on the actuator's linear model) overrides this, and may return a
        component of another registered kind."""
        return cls(**values)

    @classmethod
    def scenario_keys(cls) -> tuple[Key, ...]:
        """Every key its scenario table takes besides ``kind`` (its slot may add some)."""
        return cls.KEYS


def _register(cls: type[Component]) -> None:
    slot = cls.SLOT.name
    if not isinstance(cls.KIND, str) or not cls.KIND:
        raise ComponentError(f"{cls.__qualname__}.KIND", cls.KIND,
                             'must be the kind\'s name in scenario files, e.g. "constant_push"')
    existing = _REGISTRY[slot].get(cls.KIND)
    if existing is not None and existing.__qualname__ != cls.__qualname__:
        raise ParameterError(
            f"{slot}.kind", cls.KIND,
            f"is already registered by {existing.__module__}.{existing.__qualname__}; "
            "give the new component another KIND",
        )
    if not any("PACKED" in klass.__dict__ for klass in cls.__mro__
               if klass is not Component and klass not in _DEFAULT_PACKED):
        # Not given: the fields a kernel can read, its numbers (a controller's signal is not).
        cls.PACKED = number_fields(cls)
        _DEFAULT_PACKED.add(cls)
    # A classmethod read from its class is bound: its own function is __func__.
    designed = (cls.from_scenario.__func__  # type: ignore[attr-defined]
                is not Component.from_scenario.__func__)  # type: ignore[attr-defined]
    check_declarations(cls, designed, read_bytecode=origin(cls) != "phact")
    _REGISTRY[slot][cls.KIND] = cls
    _ORIGINS[cls] = plugins.current_origin()
    _VERSION[0] += 1


_DEFAULT_PACKED: set[type] = set()
"""Classes whose ``PACKED`` is the default (their number fields), not declared."""
_ORIGINS: dict[type, str | None] = {}
"""Where each registered class came from, if a plugin (``phact.plugins``) brought it."""


def origin(cls: type[Component]) -> str:
    """Where a registered class comes from: ``"phact"`` for a built-in one, else the plugin
    that registered it (``"file /path/push.py"``, ``"entry point 'push' of pushes 1.0"``) or
    the module a Python program imported it from (``"module mypackage.loads"``)."""
    brought = _ORIGINS.get(cls)
    if brought is not None:
        return brought
    return "phact" if cls.__module__.split(".")[0] == "phact" else f"module {cls.__module__}"


def slots() -> tuple[Slot, ...]:
    """Every slot a component can fill, in the order the compiled system composes them."""
    plugins.load_installed()
    return tuple(sorted(_SLOTS.values(), key=lambda s: (s.order, s.name)))


def kinds(slot: str) -> tuple[str, ...]:
    """Every registered kind of ``slot``, variants included (their order gives the kind codes).

    The public kinds sorted, then the variants sorted, so that a variant leaves the codes of
    the kinds before it as they were.

    Parameters
    ----------
    slot : str
        The slot: ``"load"``, ``"control"``, ``"signal"``, or a part of the actuator
        (``"valve"``, ``"line"``, ...).

    Returns
    -------
    tuple of str
        The kinds' names (empty for a slot with none).
    """
    registered = _REGISTRY.get(slot, {})
    variants = sorted(kind for kind, cls in registered.items() if cls.VARIANT)
    return public_kinds(slot) + tuple(variants)


def public_kinds(slot: str) -> tuple[str, ...]:
    """The kinds of ``slot`` a scenario file may name, sorted (variants left out).

    The first look at the registry imports the installed plugins (``phact.components``
    entry points), so that every kind code is given with them registered."""
    plugins.load_installed()
    return tuple(sorted(kind for kind, cls in _REGISTRY.get(slot, {}).items() if not cls.VARIANT))


def component_class(slot: str, kind: str) -> type[Component]:
    """The class registered as ``kind`` in ``slot`` (KeyError if none)."""
    plugins.load_installed()
    return _REGISTRY[slot][kind]


_CODES: dict[tuple[str, int], dict[str, int]] = {}
"""Kind codes of each slot at a registry version: every run packs one per part, and sorting
the slot's kinds each time cost an impedance map several percent of its time."""


def kind_code(cls: type[Component]) -> int:
    """The compiled system's code for a registered class: 1 + its place among its slot's
    sorted kinds (0 is no component)."""
    slot = cls.SLOT.name
    codes = _CODES.get((slot, _VERSION[0]))
    if codes is None:
        codes = {kind: 1 + place for place, kind in enumerate(kinds(slot))}
        _CODES[(slot, _VERSION[0])] = codes
    if cls.KIND not in codes:
        raise ValueError(f"{cls.__qualname__} ({cls.KIND!r}) is not registered in {slot!r}")
    return codes[cls.KIND]


def registry_version() -> int:
    """Grows whenever a component registers: the compiled system is rebuilt on change."""
    plugins.load_installed()
    return _VERSION[0]


_SIGNATURES: dict[int, tuple[tuple[str, tuple[str, ...]], ...]] = {}


def registry_signature() -> tuple[tuple[str, tuple[str, ...]], ...]:
    """Every slot with its kinds in kind-code order: what packed parameter arrays mean. A
    process that computes runs packed in another (a cluster's worker) checks that its own is
    the same (:func:`check_registry`)."""
    version = registry_version()
    if version not in _SIGNATURES:
        _SIGNATURES[version] = tuple((slot.name, kinds(slot.name)) for slot in slots())
    return _SIGNATURES[version]


def check_registry(signature: tuple[tuple[str, tuple[str, ...]], ...]) -> None:
    """Refuse to compute runs packed under another registry (PhactError): their kind codes
    would name other components here, a silently wrong answer."""
    here = registry_signature()
    if signature == here:
        return
    theirs = {(slot, kind) for slot, names in signature for kind in names}
    ours = {(slot, kind) for slot, names in here for kind in names}
    missing = ", ".join(f"{slot}.kind = {kind!r}" for slot, kind in sorted(theirs - ours))
    extra = ", ".join(f"{slot}.kind = {kind!r}" for slot, kind in sorted(ours - theirs))
    raise PhactError(
        "the runs were packed where other components are registered than in this process "
        f"(missing here: {missing or 'none'}; only here: {extra or 'none'}): a plugin named "
        "by a scenario's plugins is imported only where the scenario is read; for a cluster's "
        "workers install it as a package with a phact.components entry point"
    )


def registered() -> Iterator[tuple[Slot, type[Component]]]:
    """Every (slot, class) in kind-code order."""
    for slot in slots():
        for kind in kinds(slot.name):
            yield slot, _REGISTRY[slot.name][kind]




def key_cells(key: Key) -> tuple[str, str, str, str]:
    """A key as a table row: its name, how its value is written (unit, example and any
    alternative, names in markdown backticks), its default ("required" if none), its meaning."""
    if key.numbers:
        written = f"a list of {key.numbers} numbers" + (
            ', complex ones as strings ("-25+25j")' if key.complex_numbers else "")
    elif key.quantity is None:
        written = " or ".join(repr(c) for c in key.choices)
    elif key.signal:
        written = f"a signal: {key.quantity.description} (a step at t = 0), or a [signal] table"
    else:
        written = key.quantity.description
    if key.payload:
        written += ', or "thesis" (the set\'s [payload])'
    if key.dimensionless is not None:
        written += f"; or `{key.dimensionless.name}`: {key.dimensionless.meaning}"
    default = "required" if key.required else _default_text(key.default)
    return key.name, written, default, key.doc


def _key_row(key: Key) -> str:
    name, written, default, meaning = key_cells(key)
    return f"| `{name}` | {written} | {default} | {meaning} |"


def _default_text(value: Any) -> str:
    if value is None:  # an optional key with no value of its own (its meaning says what then)
        return "unset"
    if isinstance(value, float):
        return f"{value:g}"
    return repr(value) if isinstance(value, str) else str(value)


def _summary(cls: type) -> str:
    """The first paragraph of a class's docstring, on one line."""
    paragraph = (cls.__doc__ or "").strip().split("\n\n")[0]
    return " ".join(line.strip() for line in paragraph.splitlines())


def kinds_table() -> str:
    """Markdown of every registered kind with its keys, units and defaults (docs/components.md)."""
    lines = [
        "# Components",
        "",
        "Generated by `phact kinds --markdown` from the component registry (`phact.components`);",
        "a test fails when this file and the registry disagree. Each kind is one module.",
        "",
    ]
    for slot in slots():
        lines += [f"## [{slot.name}]", "", slot.description, ""]
        for kind in public_kinds(slot.name):
            cls = _REGISTRY[slot.name][kind]
            lines += [
                f"### `kind = \"{kind}\"`: {cls.__name__}",
                "",
                f"{_summary(cls)} (`{cls.__module__}`"
                + ("" if origin(cls) == "phact" else f", from {origin(cls)}") + ")",
                "",
            ]
            keys = cls.scenario_keys()
            if keys:
                lines += ["| key | written as | default | meaning |", "|---|---|---|---|"]
                lines += [_key_row(key) for key in keys]
            else:
                lines.append("No keys besides `kind`.")
            if cls.N_STATES:
                states = ", ".join(
                    f"`{n}` ({u})" for n, u in zip(cls.STATE_NAMES, cls.STATE_UNITS, strict=True)
                )
                lines += ["", f"States of its own: {states}."]
            lines.append("")
    return "\n".join(lines)
