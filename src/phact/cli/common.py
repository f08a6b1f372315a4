"""What every ``phact`` command shares: the app, bad input as exit 2, numbers and JSON in print.

Command modules register on :data:`app` and import only this module (and the library); this
module imports no command module.
"""

from __future__ import annotations

import inspect
import json
import math
import re
import warnings
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.text import Text
from typer.core import TyperGroup

from phact.errors import ParameterError, PhactError
from phact.validation import relabelled

__all__ = [
    "COMPILING_NOTICE",
    "EXIT_INTERRUPTED",
    "EXIT_USER_ERROR",
    "app",
    "check_outputs",
    "command_group",
    "fail",
    "first_sentence",
    "fmt",
    "in_unit",
    "installed_version",
    "interrupt_said",
    "interruptible",
    "json_ready",
    "num",
    "optional_quantity",
    "options_named",
    "print_json",
    "si_and_thesis",
    "stderr_console",
    "stdout_console",
    "tell_when_compiling",
    "unit_text",
    "user_errors",
    "warn",
]

_ABBREVIATION = re.compile(r"\b(?:eqs?|Secs?|Figs?|e\.g|i\.e|cf|vs|approx)\.$", re.IGNORECASE)
SHORT_HELP = 58
"""Characters of a command's first sentence that ``phact --help`` lists beside its name: one
line of an 80-column help beside the longest command name."""


def first_sentence(text: str, limit: int = SHORT_HELP) -> str:
    """The first sentence of a help text (the period of "eq. 5.11" or "Sec. 6.3" ends none),
    cut at a word to ``limit`` characters with "..." (click's own cut stops at "(eq.")."""
    paragraph = " ".join(inspect.cleandoc(text).split("\n\n")[0].split())
    sentence = paragraph
    for end in re.finditer(r"\.(?=\s|$)", paragraph):
        head = paragraph[: end.start() + 1]
        if not _ABBREVIATION.search(head):
            sentence = head[:-1]
            break
    if len(sentence) <= limit:
        return sentence
    head = sentence[: sentence.rfind(" ", 0, limit - 3)]
    head = re.sub(r"\s*\([^)]*$", "", head)  # no parenthesis left open
    return head.rstrip(",;:") + "..."


class _Commands(TyperGroup):
    """The app's and its groups' command lists, each command beside its first sentence."""

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        command = super().get_command(ctx, cmd_name)
        if command is not None and not command.short_help and command.help:
            command.short_help = first_sentence(command.help)
        return command


app = typer.Typer(
    name="phact",
    cls=_Commands,
    help="Model and simulate the pneumatic/hydraulic hybrid actuator of the 1983 MIT thesis.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Help texts are plain text: rich markup would read "[default: 80 % of supply]", the
    # units "[m/s]" and TOML tables "[payload]" as tags and drop them. Every command and group
    # registered on this app inherits this.
    rich_markup_mode=None,
)


def command_group(name: str, help: str) -> typer.Typer:
    """A group of subcommands (``phact NAME ...``) registered on :data:`app`, made with the
    same settings as the app itself (plain help texts), so that every command's help keeps
    its defaults and units."""
    group = typer.Typer(help=help, no_args_is_help=True, add_completion=False,
                        pretty_exceptions_enable=False, rich_markup_mode=None, cls=_Commands)
    app.add_typer(group, name=name)
    return group


def installed_version() -> str:
    """phact's version as installed (the package metadata, i.e. pyproject.toml's)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("phact")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed: pip install -e .)"


def _print_version(asked: bool) -> None:
    if asked:
        typer.echo(f"phact {installed_version()}")
        raise typer.Exit()


COMPILING_NOTICE = (
    "compiling phact's model for this machine: the first run only (about 20 s for one "
    "simulation, 1-2 minutes for phact reproduce's whole system on 2 cores); later runs "
    "load the compiled code from {folder}"
)
"""Said on stderr, once per process, when a kernel is not in the cache and numba compiles
it (``phact.kernel_cache.on_compile``)."""

_NOTICE = {"installed": False, "said": False}


def _say_compiling(_function: str) -> None:
    if _NOTICE["said"]:
        return
    _NOTICE["said"] = True
    from phact.kernel_cache import cache_dir

    stderr_console().print(Text(COMPILING_NOTICE.format(folder=cache_dir()) + " ...",
                                style="cyan"))


def tell_when_compiling() -> None:
    """From now on, say on stderr (once) when numba compiles a kernel that was not cached."""
    if not _NOTICE["installed"]:
        from phact.kernel_cache import on_compile

        on_compile(_say_compiling)
        _NOTICE["installed"] = True


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", help="Print phact's version and exit.",
                           callback=_print_version, is_eager=True)
    ] = False,
) -> None:
    """Model and simulate the pneumatic/hydraulic hybrid actuator of the 1983 MIT thesis."""
    tell_when_compiling()
    warnings.showwarning = _one_line_warning


def _one_line_warning(message: Warning | str, category: type[Warning], *_: Any,
                      **__: Any) -> None:
    """A warning as one yellow line, ``warning: <message>``: phact's own (a PhactWarning) in
    its words, any other with its kind, never a source path and line."""
    from phact.errors import PhactWarning

    kind = "" if issubclass(category, PhactWarning) else f" ({category.__name__})"
    warn(f"{message}{kind}")

EXIT_USER_ERROR = 2
"""Exit status for bad input (any PhactError): the message is printed, never a traceback."""

EXIT_INTERRUPTED = 130
"""Exit status after Ctrl-C (128 + SIGINT, as a shell reports it): what was kept is said."""

# ----- consoles and errors --------------------------------------------------------------------


def stdout_console() -> Console:
    """A console on stdout, without markup: units like [m/s] and TOML tables are text."""
    # Built per call so that test runners that swap sys.stdout see the output.
    return Console(highlight=False, markup=False)


def stderr_console() -> Console:
    """A console on stderr: messages, warnings and progress bars (stdout stays the output)."""
    return Console(stderr=True, highlight=False, markup=False)


def fail(message: str) -> typer.Exit:
    """Print ``message`` in red on stderr and return the Exit(2) to raise."""
    stderr_console().print(Text(f"error: {message}", style="bold red"))
    return typer.Exit(EXIT_USER_ERROR)


def warn(message: str) -> None:
    """Print ``message`` in yellow on stderr; the command goes on."""
    stderr_console().print(Text(f"warning: {message}", style="yellow"))


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn PhactError and unreadable or unwritable files into a red message and exit 2."""
    try:
        yield
    except PhactError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        raise fail(f"{where}{exc.strerror or exc}") from None


def check_outputs(*outputs: tuple[str, Path | None], folders: bool = False) -> None:
    """Check each output, ``(option, path)`` (None: not asked for), before any work: a folder
    given for a file, a missing folder, a place that cannot be written is an error naming the
    option and the path (``phact.files``). ``folders``: each path is a folder to write into."""
    from phact.files import check_output, check_output_folder

    for option, path in outputs:
        if path is not None:
            (check_output_folder if folders else check_output)(path, option)


@contextmanager
def options_named(options: Mapping[str, str | tuple[str, object]]) -> Iterator[None]:
    """Re-raise a ParameterError about one of ``options``' fields under the user's option.

    ``options`` maps a library field (``"chamber_pressure"``) to its option (``"--pressure"``),
    which then shows the value the library checked, or to the option and the text the user gave
    (``("--pressure", "100 psi")``). Errors about other fields pass unchanged.
    """
    try:
        yield
    except ParameterError as exc:
        named = options.get(exc.field)
        if named is None:
            raise
        option, given = (named, exc.value) if isinstance(named, str) else named
        with relabelled(option, given):
            raise


_SAID = {"interrupted": False}


def interrupt_said() -> bool:
    """Whether a command said what Ctrl-C kept (:func:`interruptible`): the console script
    (``phact.__main__``) says one line itself when none did."""
    return _SAID["interrupted"]


@contextmanager
def interruptible(kept: Callable[[], str]) -> Iterator[None]:
    """Turn Ctrl-C into one line on stderr, ``interrupted: <kept()>`` (what was kept, what
    was not written), and exit status 130; never a traceback. Files are written whole or not
    at all (``phact.files``), so nothing half-written is left."""
    try:
        yield
    except KeyboardInterrupt:
        _SAID["interrupted"] = True
        stderr_console().print(Text(f"interrupted: {kept()}", style="yellow"))
        raise typer.Exit(EXIT_INTERRUPTED) from None


# ----- numbers and units ----------------------------------------------------------------------


def fmt(value: float | None, digits: int = 4) -> str:
    """``value`` to ``digits`` figures; a number that does not exist (None, NaN) is a dash."""
    if value is None or math.isnan(value):
        return "—"
    return f"{value:.{digits}g}"


def num(value: float, digits: int = 4) -> str:
    """``value`` to ``digits`` significant figures, -0 written as 0."""
    return fmt(float(value) + 0.0, digits)


def unit_text(unit: str) -> str:
    """A pint unit string as printed: superscripts and middle dots (``ft⁵/(s·mA)``)."""
    from phact.units import pretty_unit

    return pretty_unit(unit)


def in_unit(value: float, si_unit: str, unit: str) -> float:
    """``value`` [si_unit] converted to ``unit``; NaN and infinities pass unchanged."""
    from phact.units import convert

    return convert(value, si_unit, unit) if math.isfinite(value) else value


def optional_quantity(text: str | None, dimension: str, option: str) -> float | None:
    """An option's quantity (``phact.units.parse_quantity``, ParameterError naming ``option``)
    in SI, or None where the option was not given (the library then takes its default)."""
    from phact.units import parse_quantity

    return None if text is None else parse_quantity(text, dimension, option)


def si_and_thesis(value: float, si_unit: str, thesis_unit: str, digits: int = 4) -> tuple[str, str]:
    """``value`` [si_unit] written in SI and in thesis units, each with its unit."""
    thesis = in_unit(value, si_unit, thesis_unit)
    return (f"{fmt(value, digits)} {unit_text(si_unit)}",
            f"{fmt(thesis, digits)} {unit_text(thesis_unit)}")


# ----- JSON -----------------------------------------------------------------------------------


def json_ready(value: Any) -> Any:
    """``value`` with NaN and infinities replaced by None and numpy scalars by Python numbers,
    through dicts, lists and tuples: what ``json.dumps(..., allow_nan=False)`` accepts."""
    if isinstance(value, dict):
        return {key: json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(document: dict[str, Any]) -> None:
    """Print ``document`` as the only thing on stdout (plain, never wrapped by rich)."""
    typer.echo(json.dumps(json_ready(document), indent=2, allow_nan=False))
