"""docs/architecture.md's "Write a component", run as written: the test is the walkthrough.

Every titled code block of that section is written to a folder as the file its title names
(``push.py``, ``push.toml``, ``check_push.py`` ...), every ``phact`` command of its shell
block is run there, and the refusal it shows is the message phact prints. So a new load
written outside phact, in its own file, runs through ``phact simulate`` from a scenario file
that names it, and matches the built-in load of the same physics bit for bit.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "architecture.md"
SECTION = "## Write a component"
PHACT = Path(sys.executable).with_name("phact")
_FENCE = re.compile(r'^```(\w+)(?: title="([^"]+)")?\n(.*?)^```$', re.MULTILINE | re.DOTALL)


def walkthrough() -> str:
    """The text of the section, up to the next section of the same level."""
    text = DOC.read_text()
    start = text.index(SECTION)
    end = text.index("\n## ", start + len(SECTION))
    return text[start:end]


def blocks() -> list[tuple[str, str | None, str]]:
    """(language, title, body) of each fenced block of the walkthrough, in order."""
    return [(m[1], m[2], m[3]) for m in _FENCE.finditer(walkthrough())]


def files() -> dict[str, str]:
    """The titled blocks: the files of the walkthrough by name."""
    return {title: body for _, title, body in blocks() if title is not None}


def commands() -> list[list[str]]:
    """The ``phact`` commands of its shell blocks (comments dropped)."""
    found = []
    for language, _, body in blocks():
        if language == "bash":
            found += [shlex.split(line, comments=True) for line in body.splitlines()
                      if line.strip()]
    return found


def _environment() -> dict[str, str]:
    # The session's kernel cache: the built-in kernels are loaded from it, and only the
    # system with the new kind is compiled (once; later sessions load it too).
    return {**os.environ, "COLUMNS": "200"}


def _run(arguments: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(arguments, cwd=cwd, env=_environment(), capture_output=True,
                          text=True, timeout=1200)


def test_the_walkthrough_has_its_files_and_commands() -> None:
    names = set(files())
    assert {"push.py", "push.toml", "check_push.py", "push_wrong.py", "pyproject.toml"} <= names
    assert [c[:2] for c in commands()] == [["phact", "kinds"], ["phact", "simulate"]]
    assert 'inline="always"' not in files()["push.py"]


@pytest.mark.slow
def test_a_component_in_its_own_file_runs_from_a_scenario_as_the_walkthrough_says(
    tmp_path: Path
) -> None:
    for name, body in files().items():
        (tmp_path / name).write_text(body)
    listing, simulate = commands()
    listed = _run([str(PHACT), *listing[1:]], tmp_path)
    assert listed.returncode == 0, listed.stderr
    assert "constant_push" in listed.stdout
    assert f"from file {(tmp_path / 'push.py').resolve()}" in " ".join(listed.stdout.split())
    ran = _run([str(PHACT), *simulate[1:]], tmp_path)
    assert ran.returncode == 0, ran.stderr
    assert (tmp_path / "push.csv").read_text().startswith("time_s,position_m")
    # The walkthrough's own check: bit for bit the built-in shaken load's steady push, and
    # the ram broke away (20 lbf against the thesis set's 7.02 lbf of stiction).
    checked = _run([sys.executable, "check_push.py"], tmp_path)
    assert checked.returncode == 0, checked.stderr


@pytest.mark.slow
def test_the_refusal_the_walkthrough_shows_is_what_phact_says(tmp_path: Path) -> None:
    for name, body in files().items():
        (tmp_path / name).write_text(body)
    scenario = files()["push.toml"].replace('"push.py"', '"push_wrong.py"')
    (tmp_path / "wrong.toml").write_text(scenario.replace("constant_push", "wrong_push"))
    shown = next(body for language, _, body in blocks() if language == "text").strip()
    refused = _run([str(PHACT), "simulate", "wrong.toml"], tmp_path)
    assert refused.returncode == 2
    said = " ".join(refused.stderr.split())
    assert said.startswith(shown), (said, shown)
    assert "Traceback" not in refused.stderr and "compiling" not in refused.stderr
