"""Options several ``phact`` commands share, declared once: single ones, and groups of them.

A group (:class:`OptionGroup`) is options that travel together, such as the work limits of
every command that simulates: a command takes the group as one parameter, and
:func:`with_option_groups` lays the group's options out in the command's signature where that
parameter stands (so that ``--help`` lists them in the same place), then hands the command the
group built from what was given.
"""

from __future__ import annotations

import functools
import inspect
import typing
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Annotated, Any, Self, TypeVar

import typer

from phact.cli.common import options_named

__all__ = [
    "JsonOption",
    "OptionGroup",
    "ScenarioArgument",
    "WorkLimits",
    "cluster_option",
    "plot_option",
    "with_option_groups",
]

Result = TypeVar("Result")

JsonOption = Annotated[
    bool, typer.Option("--json", help="Print only one JSON document (SI units) to stdout.")
]

ScenarioArgument = Annotated[Path, typer.Argument(help="Scenario TOML file.")]
"""The scenario file of a command that runs one (simulate, sweep, fmu)."""


def cluster_option(what: str, scheduler: str = "", more: str = "") -> Any:
    """The ``--cluster`` option of a command that can hand its runs to Dask
    (``phact.simulation.cluster_executor``): an address, none by default (this process), the
    forms it takes said once, with ``scheduler`` after the scheduler's address."""
    return Annotated[
        str | None,
        typer.Option("--cluster", help=f'{what} on Dask: "local:N" (N worker processes here), '
                     f'"tcp://host:port"{scheduler} or a scheduler file .json{more}.'),
    ]


def plot_option(what: str, more: str = "") -> Any:
    """The ``--plot`` option of a command that can also draw what it prints: a PNG path,
    none by default, whose help reads "Also draw ``what`` to this PNG``more``."."""
    return Annotated[
        Path | None, typer.Option("--plot", help=f"Also draw {what} to this PNG{more}.")
    ]


class OptionGroup:
    """Options that travel together. A subclass is a dataclass whose fields are the options
    (each an ``Annotated`` typer option, with its default), or says its options itself
    (:meth:`parameters`) and takes their values as keywords."""

    @classmethod
    def parameters(cls) -> list[inspect.Parameter]:
        """The group's options as parameters of a command's signature, in the order of
        ``--help``."""
        hints = typing.get_type_hints(cls, include_extras=True)
        return [inspect.Parameter(field.name, inspect.Parameter.KEYWORD_ONLY,
                                  default=field.default, annotation=hints[field.name])
                for field in fields(typing.cast(Any, cls))]

    @classmethod
    def option(cls, name: str) -> Any:
        """The option ``name`` of the group alone, for a command that lists it apart."""
        return next(parameter.annotation for parameter in cls.parameters()
                    if parameter.name == name)

    @classmethod
    def taken_from(cls, given: dict[str, Any]) -> Self:
        """The group of its options' values, taken out of a command's keywords ``given``."""
        return cls(**{parameter.name: given.pop(parameter.name)
                      for parameter in cls.parameters()})


def _is_group(annotation: Any) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, OptionGroup)


def with_option_groups(command: Callable[..., Result]) -> Callable[..., Result]:
    """``command`` with each parameter annotated with an :class:`OptionGroup` replaced by the
    group's options, in place (typer reads the signature this returns).

    A group parameter takes no default (the group is always built from its options): after
    a parameter with a default, write it after ``*``. Apply below ``@app.command()``.
    """
    hints = typing.get_type_hints(command, include_extras=True)
    groups: dict[str, type[OptionGroup]] = {}
    laid_out: list[inspect.Parameter] = []
    for parameter in inspect.signature(command).parameters.values():
        annotation = hints.get(parameter.name, parameter.annotation)
        if _is_group(annotation):
            groups[parameter.name] = annotation
            laid_out.extend(annotation.parameters())
        else:
            # Keyword-only throughout: typer passes every value by name, and a group's options
            # (with defaults) may stand before a parameter without one.
            laid_out.append(parameter.replace(annotation=annotation,
                                              kind=inspect.Parameter.KEYWORD_ONLY))
    names = [parameter.name for parameter in laid_out]
    clashes = sorted({name for name in names if names.count(name) > 1})
    if clashes:
        raise TypeError(f"{command.__name__}: option groups repeat {', '.join(clashes)}")

    @functools.wraps(command)
    def with_groups(**given: Any) -> Result:
        for name, group in groups.items():
            given[name] = group.taken_from(given)
        return command(**given)

    typing.cast(Any, with_groups).__signature__ = inspect.Signature(laid_out)
    with_groups.__annotations__ = {parameter.name: parameter.annotation
                                   for parameter in laid_out}
    return with_groups


@dataclass(frozen=True)
class WorkLimits(OptionGroup):
    """``--max-steps`` and ``--max-memory``: the work limits every run of a command is held to
    (:mod:`phact.engine.limits`)."""

    max_steps: Annotated[
        str | None,
        typer.Option("--max-steps", help="Refuse a run of more steps than this (default 1e8, "
                     "or PHACT_MAX_STEPS).", show_default=False),
    ] = None
    max_memory: Annotated[
        str | None,
        typer.Option("--max-memory", help='Refuse to keep more samples than this, e.g. "4 GB" '
                     "(default 1 GB, or PHACT_MAX_MEMORY).", show_default=False),
    ] = None

    @contextmanager
    def applied(self) -> Iterator[None]:
        """Run the block under these limits; a malformed value is an error naming its option."""
        from phact.engine.limits import work_limits

        with options_named({"max_steps": ("--max-steps", self.max_steps),
                            "max_memory": ("--max-memory", self.max_memory)}):
            limits = work_limits(self.max_steps, self.max_memory)
            limits.__enter__()
        try:
            yield
        finally:
            limits.__exit__(None, None, None)
