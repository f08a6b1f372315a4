"""The README runs: every shell command and Python block in it, extracted from README.md itself.

A new user follows the README on a fresh clone (issue 13, item 5), so each fenced block is run
here as written: ``bash`` blocks command by command (continuation lines and here-documents
kept whole) in one working folder, in the README's order, with ``phact`` on the PATH and the
repository's ``examples/`` beside them; each ``python`` block on its own in a fresh
interpreter (pasted alone, it must run); each ``toml`` block loaded as the scenario it shows.
A block of any other language fails the test, and the few commands not run as written are
in ``NOT_AS_WRITTEN``, each with its reason and what runs instead; an entry that matches no
README command fails too, so the list cannot go stale. Inline ``phact ...`` spans may name
only options their command has, and every relative link must point at a file of the
repository.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import typer

from phact.cli import app

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
RUN_LIMIT = 900
"""Seconds any one command may take (the README's 100 x 100 impedance map is the longest)."""


@dataclass(frozen=True)
class Block:
    """A fenced block of README.md: its language, the line its text starts on, its text."""

    language: str
    line: int
    text: str


@dataclass(frozen=True)
class Command:
    """One shell command of a bash block (continuations and here-documents included)."""

    line: int
    text: str

    @property
    def first_line(self) -> str:
        return self.text.splitlines()[0]


def readme_blocks(text: str) -> list[Block]:
    """Every fenced block of a markdown text, in order."""
    blocks, language, start, body = [], None, 0, []
    for number, line in enumerate(text.splitlines(), start=1):
        fence = re.match(r"^\s*```\s*([\w+-]*)\s*$", line)
        if language is None and fence:
            language, start, body = fence.group(1) or "text", number + 1, []
        elif language is not None and re.match(r"^\s*```\s*$", line):
            blocks.append(Block(language, start, "\n".join(body) + "\n"))
            language = None
        elif language is not None:
            body.append(line)
    assert language is None, f"README.md: the block opened at line {start - 1} never closes"
    return blocks


def shell_commands(block: Block) -> list[Command]:
    """A bash block's commands: a line ending in a backslash continues, a here-document
    (``<<'END'`` or ``<<END``) runs to its end marker; blank lines and comments are none."""
    commands, lines, index = [], block.text.splitlines(), 0
    while index < len(lines):
        start, line = index, lines[index]
        index += 1
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        text = [line]
        while text[-1].rstrip().endswith("\\") and index < len(lines):
            text.append(lines[index])
            index += 1
        marker = re.search(r"<<-?\s*['\"]?(\w+)['\"]?", text[0])
        if marker:
            while index < len(lines):
                text.append(lines[index])
                index += 1
                if text[-1].strip() == marker.group(1):
                    break
        commands.append(Command(block.line + start, "\n".join(text)))
    return commands


BLOCKS = readme_blocks(README.read_text(encoding="utf-8"))
COMMANDS = [command for block in BLOCKS if block.language in ("bash", "sh", "shell", "console")
            for command in shell_commands(block)]
PYTHON = [block for block in BLOCKS if block.language == "python"]
TOML = [block for block in BLOCKS if block.language == "toml"]

NOT_AS_WRITTEN: dict[str, tuple[str | None, str]] = {
    "./phact-dev test": (
        None,
        "runs ruff and this very test suite; a test cannot run the suite it belongs to, and "
        ".ci/run runs exactly this command",
    ),
    "./phact-dev reproduce": (
        "phact reproduce --only table3_2 --only table3_4 --out phact-report",
        "makes the environment (the one these tests run in) and then runs the whole "
        "reproduction, about 2 minutes; the same command on a small selection runs instead, "
        "and tests/integration/test_cli.py runs the whole one",
    ),
    "phact app": (
        "phact app --help",
        "serves the page until it is stopped; its help runs instead, and "
        "tests/system/test_app_browser.py starts the server and drives the page in a browser",
    ),
    "./phact-dev reproduce --out phact-report": (
        "phact reproduce --only table3_2 --only table3_4 --out phact-report",
        "as ./phact-dev reproduce",
    ),
}
"""README commands (up to their comment) not run as written: what runs instead (None:
nothing) and why."""


def _bare(command: str) -> str:
    """A one-line command without its trailing comment."""
    return command.split("#", 1)[0].strip()


def _runs_as(command: Command) -> str | None:
    key = _bare(command.text) if "\n" not in command.text else command.text
    if key in NOT_AS_WRITTEN:
        return NOT_AS_WRITTEN[key][0]
    return command.text


def test_every_block_is_of_a_language_this_test_runs():
    known = {"bash", "sh", "shell", "console", "python", "toml"}
    assert BLOCKS, "README.md has no fenced blocks?"
    assert {block.language for block in BLOCKS} <= known, [
        (block.line, block.language) for block in BLOCKS if block.language not in known]


def test_every_exception_is_a_readme_command_with_a_reason():
    bare = {_bare(command.text) for command in COMMANDS}
    for written, (instead, reason) in NOT_AS_WRITTEN.items():
        assert written in bare, f"stale exception: {written!r} is no README command"
        assert len(reason) > 20
        assert instead is None or instead.startswith("phact ")


def test_the_extractor_keeps_continuations_and_here_documents_whole():
    block = Block("bash", 10, "phact a \\\n    --b c\n# note\ncat > f <<'CSV'\nx,y\n# no\nCSV\n"
                              "phact d   # said\n")
    commands = shell_commands(block)
    assert [c.line for c in commands] == [10, 13, 17]
    assert commands[0].text == "phact a \\\n    --b c"
    assert commands[1].text == "cat > f <<'CSV'\nx,y\n# no\nCSV"
    assert _bare(commands[2].text) == "phact d"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """Where the README's commands run: a fresh folder with examples/ beside them."""
    folder = tmp_path_factory.mktemp("readme")
    (folder / "examples").symlink_to(ROOT / "examples")
    return folder


def _environment() -> dict[str, str]:
    environment = dict(os.environ)
    scripts = str(Path(sys.executable).parent)  # phact's console script sits beside python
    environment["PATH"] = scripts + os.pathsep + environment.get("PATH", "")
    environment["COLUMNS"] = "100"
    return environment


def _run(arguments: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(arguments, cwd=cwd, env=_environment(), capture_output=True,
                          text=True, timeout=RUN_LIMIT)


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS,
                         ids=[f"L{c.line} {_bare(c.first_line)[:40]}" for c in COMMANDS])
def test_each_readme_shell_command_runs(command, workdir):
    runs = _runs_as(command)
    if runs is None:
        return  # NOT_AS_WRITTEN says why; test_every_exception_... keeps that list honest
    done = _run(["bash", "-e", "-o", "pipefail", "-c", runs], workdir)
    assert done.returncode == 0, (f"README.md line {command.line}: {runs}\n"
                                  f"{done.stdout[-2000:]}\n{done.stderr[-3000:]}")


@pytest.mark.slow
@pytest.mark.parametrize("block", PYTHON, ids=[f"L{b.line}" for b in PYTHON])
def test_each_readme_python_block_runs_on_its_own(block, tmp_path):
    script = tmp_path / "block.py"
    script.write_text(block.text)
    done = _run([sys.executable, str(script)], tmp_path)
    assert done.returncode == 0, f"README.md line {block.line}:\n{done.stderr[-3000:]}"
    assert done.stdout.strip(), "every README Python block prints what it shows"


@pytest.mark.parametrize("block", TOML, ids=[f"L{b.line}" for b in TOML])
def test_each_readme_scenario_loads_and_runs(block, tmp_path):
    from phact.scenario import load_scenario

    path = tmp_path / "scenario.toml"
    path.write_text(block.text)
    result = load_scenario(path).run()
    assert result.time[-1] > 0.0


# ----- what the prose claims -------------------------------------------------------------------


def _options(path: tuple[str, ...]) -> set[str] | None:
    command = typer.main.get_command(app)
    for name in path:
        subcommands = getattr(command, "commands", None)
        if subcommands is None or name not in subcommands:
            return None
        command = subcommands[name]
    if getattr(command, "commands", None) is not None:
        return None
    return {opt for parameter in command.params
            for opt in (*getattr(parameter, "opts", ()), *getattr(parameter, "secondary_opts",
                                                                  ()))
            if opt.startswith("-")} | {"--help"}


INLINE = re.compile(r"`(?:\./phact-dev|phact) ([^`]+)`")


def test_inline_commands_name_only_options_their_command_has():
    """`phact linearize ... --plot` would claim an option linearize lacks."""
    text = README.read_text(encoding="utf-8")
    checked = 0
    for match in INLINE.finditer(" ".join(text.split())):
        words = match.group(1).split()
        path = tuple(words[:2]) if words[0] == "design" else (words[0],)
        options = _options(path)
        if options is None:
            continue  # `phact ...`, `./phact-dev test`: no command named
        for word in words:
            if word.startswith("--"):
                assert word.split("=")[0] in options, f"`phact {match.group(1)}`: {word}"
        checked += 1
    assert checked >= 10


def test_every_relative_link_and_path_is_in_the_repository():
    """Links go to files of the repository, never outside it."""
    text = README.read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    assert links
    for link in links:
        assert not link.startswith("/") and "://" not in link, link
        assert (ROOT / link).resolve().is_relative_to(ROOT), link
        assert (ROOT / link).exists(), link
    for path in re.findall(r"`((?:examples|docs|benchmarks|stress|src)/[^`\s]+)`", text):
        assert list(ROOT.glob(path)), path  # a pattern such as examples/impedance_*.toml
    assert "/work/" not in text and "shared/" not in text
