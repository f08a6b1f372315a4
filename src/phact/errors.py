"""The errors phact raises for bad input or states that leave their physical range."""

from __future__ import annotations

import reprlib

ECHOED = 60
"""Characters of a value (or a key) a message echoes: enough to recognise it, never the
whole of a hostile file's megabytes."""



class _Short(reprlib.Repr):
    """reprlib's cut repr, with a table's keys in their own order (reprlib sorts them)."""

    def repr_dict(self, x: dict, level: int) -> str:
        if not x:
            return "{}"
        if level <= 0:
            return "{...}"
        pieces = [f"{self.repr1(key, level - 1)}: {self.repr1(x[key], level - 1)}"
                  for key in list(x)[: self.maxdict]]
        more = ", ..." if len(x) > self.maxdict else ""
        return "{" + ", ".join(pieces) + more + "}"


_SHORT = _Short()
_SHORT.maxstring = _SHORT.maxother = _SHORT.maxlong = ECHOED
_SHORT.maxlevel, _SHORT.maxlist, _SHORT.maxtuple, _SHORT.maxdict = 3, 6, 6, 6
_SHORT.maxset = _SHORT.maxfrozenset = _SHORT.maxdeque = _SHORT.maxarray = 6


class FileName(str):
    """A file's path as a message names it: shown whole (up to 1000 characters), not cut as
    values are; the user wrote it to say which file."""


def echoed(value: object) -> str:
    """``repr(value)`` as a message shows it: cut to about :data:`ECHOED` characters (with
    "..."), nested containers to 3 levels, so that neither a 6 MB list nor a 50,000-deep
    table is printed whole (or recursed into); a :class:`FileName` whole."""
    if isinstance(value, FileName) and len(value) <= 1000:
        return repr(str(value))
    text = _SHORT.repr(value)
    return text if len(text) <= ECHOED + 10 else text[:ECHOED] + "..."


def _key(field: str) -> str:
    """A field as a message names it: a key from a user's file may be of any length."""
    return field if len(field) <= ECHOED + 10 else field[:ECHOED] + "..."


class PhactWarning(UserWarning):
    """Base of the warnings phact gives (the command goes on); the CLI prints each as one
    line, ``warning: <message>``."""


class PhactError(Exception):
    """Base of every error phact raises on purpose; the CLI prints its message, exits 2."""


class ParameterError(PhactError, ValueError):
    """A parameter (of a parameter set, a scenario or a call) is missing, malformed or impossible.

    The message names the field, the value given and what is allowed; the value (and a
    field named from a user's key) is cut to a few dozen characters (:func:`echoed`), while
    ``value`` keeps it whole.

    Parameters
    ----------
    field : str
        The field, as the user wrote it (a dotted scenario key, a parameter's name, an
        option such as ``--noise``); kept as ``field``.
    value : object
        The value given (None where it is missing); kept as ``value``.
    allowed : str
        What is allowed, or what is wrong, in words; kept as ``allowed``.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{_key(str(field))} = {echoed(value)}: {allowed}")


class ScenarioError(ParameterError):
    """A scenario file is not what it claims: unknown key, wrong unit, missing section."""


class PhysicalRangeError(PhactError, ArithmeticError):
    """A simulated state left its physical range (a chamber pressure fell to zero, a NaN)."""


class MissingDependencyError(PhactError, ImportError):
    """An optional package that a feature needs is not installed (see ``phact.extras``)."""


class WorkLimitError(PhactError):
    """A run would take more steps or keep more data than the work limits allow.

    Raised before the run starts (``phact.engine.limits``); the message gives the size and the
    ways out: a coarser ``record_interval``, a shorter ``duration``, or a higher limit
    (``--max-steps``, ``--max-memory``, ``PHACT_MAX_STEPS``, ``PHACT_MAX_MEMORY``).
    """


class ComponentError(ParameterError, TypeError):
    """A component's declarations disagree with its slot: a kernel's arguments, ``PACKED``
    against its fields, a rate bound it must give. Raised as it registers; the message names
    the class, the kernel and the signature its slot calls it with."""


class PluginError(ParameterError):
    """A plugin (a module, a ``.py`` file, an installed package's entry point) could not be
    loaded: it does not exist, is a folder, fails to import, or a component in it is refused."""
