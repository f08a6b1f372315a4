"""The checks a component's declarations pass as it registers, so that a mistake is told at once.

A component's kernels are compiled only with the whole system (tens of seconds), and numba
reports a kernel called with the wrong arguments as a long typing error pointing into a
generated file. So ``phact.components`` checks each class as it registers (in well under a
millisecond; nothing is compiled): every kernel is a numba function whose arguments are those
its slot passes it (:meth:`~phact.components.Role.kernel_arguments`; an unused one may be
named with a leading ``_``), the constant indices it reads from its ``parameters`` and
``states`` tuples exist, ``PACKED`` names fields (it defaults to the fields annotated
``float``, ``int`` or ``bool``), each key fills a field, and a component with states of its
own gives the rate bound the default step is made from (``fastest_rate``). Each refusal is a
:class:`~phact.errors.ComponentError` naming the class, the kernel and the signature expected.
"""

from __future__ import annotations

import dis
import inspect
import typing
from functools import cache
from typing import TYPE_CHECKING, Any

from phact import slot_table
from phact.errors import ComponentError

if TYPE_CHECKING:
    from phact.components import Component, Role

__all__ = ["check_declarations", "declared_fields", "number_fields"]

_NUMBERS = (float, int, bool, "float", "int", "bool")
_POSITIONAL = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
_NJIT = '@njit(error_model="numpy", cache=True) (from numba import njit)'


def _is_class_variable(annotation: Any) -> bool:
    if isinstance(annotation, str):
        return annotation.replace("typing.", "").startswith("ClassVar")
    return typing.get_origin(annotation) is typing.ClassVar or annotation is typing.ClassVar


def declared_fields(cls: type) -> dict[str, Any]:
    """The dataclass fields ``cls`` will have, name to annotation, in order: read from the
    annotations of its classes, since a class registers before ``@dataclass`` has run."""
    fields: dict[str, Any] = {}
    for klass in reversed(cls.__mro__):
        try:
            annotations = inspect.get_annotations(klass)
        except Exception:  # an annotation that cannot be evaluated: no field to check
            continue
        for name, annotation in annotations.items():
            if not _is_class_variable(annotation):
                fields[name] = annotation
    return fields


def number_fields(cls: type) -> tuple[str, ...]:
    """The fields annotated ``float``, ``int`` or ``bool``, in order: the default ``PACKED``."""
    return tuple(name for name, annotation in declared_fields(cls).items()
                 if annotation in _NUMBERS)


def _slot_base(cls: type) -> type:
    return next(klass for klass in cls.__mro__ if "SLOT" in klass.__dict__)


def check_declarations(
    cls: type[Component], designed: bool = False, read_bytecode: bool = True
) -> None:
    """Refuse ``cls`` (ComponentError) unless its declarations agree with its slot.

    ``designed``: its ``from_scenario`` designs its fields from its keys (keys need not be
    fields). ``read_bytecode``: also check the constant indices its kernels read (a few
    milliseconds a class; the registry leaves it out for phact's own kinds, which its tests
    check, so that importing phact does not pay it)."""
    name = cls.__qualname__
    if len(cls.STATE_NAMES) != cls.N_STATES:
        raise ComponentError(f"{name}.STATE_NAMES", cls.STATE_NAMES,
                             f"must name each of its N_STATES = {cls.N_STATES} states")
    if cls.STATE_UNITS and len(cls.STATE_UNITS) != cls.N_STATES:
        raise ComponentError(f"{name}.STATE_UNITS", cls.STATE_UNITS,
                             f"must give a unit for each of its N_STATES = {cls.N_STATES} states")
    row = next((row for row in slot_table.SLOT_TABLE if row.name == cls.SLOT.name), None)
    if cls.N_STATES and row is not None and not row.states:
        # The layout keeps no offset for such a slot's states: the system would read and
        # write the actuator's own (its rates into dx/dt) where the kind's should be.
        raise ComponentError(f"{name}.N_STATES", cls.N_STATES,
                             f"must be 0: the slot {row.name!r} keeps no states (its row "
                             "has states=False; SlotRow(..., states=True) gives them a place)")
    fields = declared_fields(cls)
    _check_packed(cls, fields)
    _check_keys(cls, fields, designed)
    for role in cls.SLOT.roles:
        kernel = getattr(cls, role.name, None)
        if kernel is None:
            if role.rates and not cls.N_STATES:
                continue
            call = f"{role.name}({', '.join(role.kernel_arguments(cls.ARRAY_PARAMETERS))})"
            raise ComponentError(
                f"{name}.{role.name}", None,
                f"is missing: the {cls.SLOT.name} slot calls {call}"
                + (" for the rates of a component's own states, returned as a tuple"
                   if role.rates else ""),
            )
        _check_kernel(cls, role, kernel, read_bytecode)
    _check_rate_bound(cls)


def _check_packed(cls: type[Component], fields: dict[str, Any]) -> None:
    if cls.ARRAY_PARAMETERS:
        return  # it packs its own block (parameters())
    for packed in cls.PACKED:
        if packed not in fields and not hasattr(cls, packed):
            known = ", ".join(fields) or "none"
            raise ComponentError(
                f"{cls.__qualname__}.PACKED", cls.PACKED,
                f"names {packed!r}, which is no field of {cls.__qualname__} (its fields: "
                f"{known}); PACKED lists the fields its kernels read, in order",
            )


def _check_keys(cls: type[Component], fields: dict[str, Any], designed: bool) -> None:
    if designed:
        return  # its from_scenario designs its fields from its keys
    for key in cls.KEYS:
        if key.target not in fields:
            known = ", ".join(fields) or "none"
            raise ComponentError(
                f"{cls.__qualname__}.KEYS", key.name,
                f"fills no field of {cls.__qualname__} (its fields: {known}): name the key "
                "after the field, or give Key(..., field=) the field it fills",
            )


def _signature_text(function: Any) -> str:
    try:
        return f"{function.__name__}{inspect.signature(function)}"
    except (TypeError, ValueError):
        return getattr(function, "__name__", repr(function))


def _check_kernel(cls: type[Component], role: Role, kernel: Any, read_bytecode: bool) -> None:
    where = f"{cls.__qualname__}.{role.name}"
    expected = role.kernel_arguments(cls.ARRAY_PARAMETERS)
    call = f"{role.name}({', '.join(expected)})"
    calls = f"the {cls.SLOT.name} slot calls its {role.name!r} kernel as {call}"
    function = getattr(kernel, "py_func", None)
    if function is None or not callable(kernel):
        raise ComponentError(where, _signature_text(kernel),
                             f"is not a compiled kernel: decorate it with {_NJIT}; {calls}")
    parameters = list(inspect.signature(function).parameters.values())
    given = f"{function.__name__}({', '.join(p.name for p in parameters)})"
    if any(p.kind not in _POSITIONAL for p in parameters):
        raise ComponentError(where, given, f"takes */** or keyword-only arguments; {calls}")
    if len(parameters) != len(expected):
        raise ComponentError(where, given, f"takes {len(parameters)} arguments where "
                             f"{len(expected)} are passed; {calls}")
    for place, (parameter, wanted) in enumerate(zip(parameters, expected, strict=True)):
        if parameter.name != wanted and not parameter.name.startswith("_"):
            raise ComponentError(
                where, given,
                f"its argument {place + 1} is {parameter.name!r} where {wanted!r} is passed "
                f"(name an argument it does not use with a leading _); {calls}",
            )
    if read_bytecode and not role.arrays and not cls.ARRAY_PARAMETERS:
        names = [p.name for p in parameters]
        for tuple_name, size, declared in (
            ("parameters", len(cls.PACKED), f"PACKED = {cls.PACKED!r}"),
            ("states", cls.N_STATES, f"N_STATES = {cls.N_STATES}"),
        ):
            if tuple_name in expected:
                argument = names[expected.index(tuple_name)]
                _check_reads(where, given, function, argument, size, declared)


def _check_reads(where: str, given: str, function: Any, argument: str, size: int,
                 declared: str) -> None:
    """Refuse a kernel that reads a constant index past its tuple, or unpacks it into another
    number of names (``a, b = parameters`` of a component packing three)."""
    for index, unpacked in _constant_reads(function.__code__, argument):
        if unpacked is not None and unpacked != size:
            raise ComponentError(where, given, f"unpacks {argument} into {unpacked} names, "
                                 f"but the tuple holds {size} ({declared})")
        if index is not None and not -size <= index < size:
            raise ComponentError(where, given, f"reads {argument}[{index}], but the tuple "
                                 f"holds {size} ({declared})")


@cache
def _instructions(code: Any) -> tuple[dis.Instruction, ...]:
    """A kernel's bytecode, read once (kinds share kernels; reading it is most of the checks'
    time)."""
    return tuple(dis.get_instructions(code))


def _constant_reads(code: Any, argument: str) -> list[tuple[int | None, int | None]]:
    """(constant index, None) for each ``argument[k]`` and (None, n) for each unpacking of
    ``argument`` into n names in the bytecode ``code`` of a kernel (best effort: other uses,
    such as handing the tuple on to another function, are not followed)."""
    instructions = _instructions(code)
    reads: list[tuple[int | None, int | None]] = []
    for at, instruction in enumerate(instructions[:-1]):
        if not instruction.opname.startswith("LOAD_FAST") or instruction.argval != argument:
            continue
        following = instructions[at + 1]
        if following.opname == "UNPACK_SEQUENCE":
            reads.append((None, following.argval))
        elif (following.opname in ("LOAD_CONST", "LOAD_SMALL_INT")
              and isinstance(following.argval, int) and at + 2 < len(instructions)):
            subscript = instructions[at + 2]
            if subscript.opname == "BINARY_SUBSCR" or (
                subscript.opname == "BINARY_OP" and subscript.argrepr == "[]"
            ):
                reads.append((following.argval, None))
    return reads


def _check_rate_bound(cls: type[Component]) -> None:
    """A component with states of its own must say how fast they are: the default step is
    1/5 of the fastest time scale of every part, and one left out gets too long a step."""
    bound = getattr(_slot_base(cls), "fastest_rate", None)
    if not cls.N_STATES or bound is None:
        return
    own = getattr(cls, "fastest_rate", None)
    signature = f"fastest_rate({', '.join(inspect.signature(bound).parameters)})"
    if own is bound:
        raise ComponentError(
            f"{cls.__qualname__}.fastest_rate", None,
            f"is missing: {cls.__qualname__} has {cls.N_STATES} states of its own, and the "
            "default integration step is 1/5 of the fastest time scale of every part, so it "
            f"gives {signature} returning its fastest rate, 1/s (None where its states are "
            "slower than the actuator's)",
        )
    # own is not None: every slot base with states declares fastest_rate, so a subclass has it.
    if len(inspect.signature(own).parameters) != len(  # type: ignore[arg-type]
            inspect.signature(bound).parameters):
        raise ComponentError(f"{cls.__qualname__}.fastest_rate", _signature_text(own),
                             f"must take the arguments its slot passes: {signature}")
