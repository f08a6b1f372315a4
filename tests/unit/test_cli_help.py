"""Every command's --help keeps its defaults and units; ``phact --version``.

Help texts are plain text (``rich_markup_mode=None`` on the one app, ``phact.cli.common``):
with rich markup, "[default: 80 % of supply]", "[m/s]" and "[payload]" were read as tags and
dropped from the help. The walk covers every command registered on the app, subcommands
included, so a command added later is checked too.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from importlib.metadata import version
from typing import Any

import pytest
import typer
from typer.testing import CliRunner

from phact.cli import app

runner = CliRunner()
WIDE = 1000
"""Columns to render help in, so that no default is broken across lines."""


def _commands(command: Any = None, path: tuple[str, ...] = ()) -> Iterator[tuple[str, ...]]:
    command = typer.main.get_command(app) if command is None else command
    subcommands = getattr(command, "commands", None)
    if subcommands is None:
        yield path
        return
    for name, sub in sorted(subcommands.items()):
        if not getattr(sub, "hidden", False):
            yield from _commands(sub, (*path, name))


COMMANDS = list(_commands())


def _command(path: tuple[str, ...]) -> Any:
    command = typer.main.get_command(app)
    for name in path:
        command = command.commands[name]
    return command


def _help(path: tuple[str, ...]) -> str:
    result = runner.invoke(app, [*path, "--help"], terminal_width=WIDE,
                           env={"COLUMNS": str(WIDE)})
    assert result.exit_code == 0, result.output
    return " ".join(result.output.split())


def _shown_default(parameter: Any) -> str | None:
    """The default as --help must show it, or None where it shows none (no default, a
    plain flag off by default, or show_default=False with the default in the help text)."""
    default = parameter.default
    if default is None or callable(default) or parameter.show_default is False:
        return None
    if getattr(parameter, "is_flag", False):
        secondary = getattr(parameter, "secondary_opts", [])
        if not secondary:
            return None  # --measure: off unless given
        chosen = parameter.opts[0] if default else secondary[0]
        return chosen.lstrip("-")
    if isinstance(default, list | tuple):
        return ", ".join(str(item) for item in default) if default else None
    return str(default)


def test_the_walk_finds_every_command_and_the_subcommands():
    """At least the commands the README names, and the design group's two."""
    names = {" ".join(path) for path in COMMANDS}
    for expected in ("reproduce", "simulate", "sweep", "parameters", "kinds", "linearize",
                     "bode", "rlocus", "fit-frf", "identify", "impedance-map", "stiffness",
                     "zwidth", "design place", "design lqr"):
        assert expected in names


@pytest.mark.parametrize("path", COMMANDS, ids=[" ".join(p) for p in COMMANDS])
def test_help_shows_every_option_whole_with_its_default(path):
    """Each option's and argument's help text appears whole (no bracket eaten as markup),
    and each default is shown as "[default: ...]"."""
    text = _help(path)
    assert "\\[" not in text, "a rich-markup escape shows as a backslash"
    for parameter in _command(path).params:
        if getattr(parameter, "hidden", False):
            continue
        written = " ".join((getattr(parameter, "help", None) or "").split())
        assert written in text, f"phact {' '.join(path)} --help lost: {written!r}"
        shown = _shown_default(parameter)
        if shown is not None:
            # "[default: 12; x>=2]": a range follows the default
            assert re.search(rf"\[default: {re.escape(shown)}[];]", text), (path, shown)


def test_the_bug_that_was_there_stays_fixed():
    """The two defaults the first-hour report found dropped (issue 13, item 5)."""
    assert "absolute [default: 80 % of supply]" in _help(("stiffness",))
    assert ("CSV to write [default: SCENARIO's name with .csv, in the working directory]"
            in _help(("simulate",)))


def test_version_is_the_package_metadata():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert result.output.strip() == f"phact {version('phact')}"
    assert re.fullmatch(r"phact \d+\.\d+\.\d+\S*", result.output.strip())


def test_the_command_list_gives_each_command_its_first_sentence():
    """Click's own cut stops at the first period: "The linear model (eqs." was all of
    linearize's line in ``phact --help``."""
    from phact.cli.common import SHORT_HELP, first_sentence

    assert first_sentence("The linear model (eqs. 4.3-4.5) of SOURCE. More.") == (
        "The linear model (eqs. 4.3-4.5) of SOURCE")
    assert first_sentence("Designs on the model (Sec. 6.3.2.2) of a long, long, long, "
                          "long source.", 30) == "Designs on the model..."
    result = runner.invoke(app, ["--help"], env={"COLUMNS": "80"})
    lines = result.output.splitlines()
    listed = lines[lines.index("Commands:") + 1:]
    assert len(listed) == len([p for p in COMMANDS if len(p) == 1 or p[1] == "lqr"])
    for line in listed:
        assert len(line) <= 80 and "(eq." not in line.split()[-1], line
        assert len(line.split(None, 1)[1]) <= SHORT_HELP
    assert any("The linear model (eqs. 4.3-4.5) of SOURCE" in line for line in listed)
