"""The errors phact raises for bad input or states that leave their physical range."""

from __future__ import annotations


class PhactError(Exception):
    """Base of every error phact raises on purpose; the CLI prints its message, exits 2."""


class ParameterError(PhactError, ValueError):
    """A parameter (of a parameter set, a scenario or a call) is missing, malformed or impossible.

    The message names the field, the value given and what is allowed.
    """

    def __init__(self, field: str, value: object, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r}: {allowed}")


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
