"""The public API: ``import phact`` gives every documented name, and the README's code runs."""

from __future__ import annotations

import inspect
import re
import subprocess
import sys
from pathlib import Path

import pytest

import phact

ROOT = Path(__file__).resolve().parents[2]


def test_import_phact_is_light() -> None:
    """``import phact`` loads no numerical library: each name loads on first use."""
    code = "import sys, phact; print(sorted(m for m in ('numba', 'scipy', 'control', " \
           "'matplotlib') if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


@pytest.mark.parametrize("name", phact.__all__)
def test_every_public_name_resolves_and_is_documented(name: str) -> None:
    value = getattr(phact, name)
    if inspect.isclass(value) or inspect.isfunction(value):
        assert inspect.getdoc(value), f"phact.{name} has no docstring"
    assert name in dir(phact)


def test_the_api_page_lists_every_public_name() -> None:
    page = (ROOT / "docs" / "api.md").read_text()
    listed = set(re.findall(r"^\| `phact\.(\w+)` \|", page, flags=re.MULTILINE))
    assert listed == set(phact.__all__), sorted(listed ^ set(phact.__all__))


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'Simulaton'"):
        phact.Simulaton  # noqa: B018


def test_the_registry_is_complete_through_the_api() -> None:
    assert {"immobilized", "mass", "tethered", "free_mass", "shaken"} <= set(phact.kinds("load"))
    assert {"open_loop", "position", "feedback", "impedance"} <= set(phact.kinds("control"))


def test_all_lists_exactly_the_names_with_a_home() -> None:
    assert sorted(phact.__all__) == sorted(phact._HOME)  # the literal list and the map agree
    assert len(set(phact.__all__)) == len(phact.__all__)


def _readme_python() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.DOTALL)


@pytest.mark.parametrize("index", range(len(_readme_python())))
def test_the_readme_python_examples_run(index: int, tmp_path, monkeypatch) -> None:
    """Each Python block of the README runs as written, with the public API only."""
    block = _readme_python()[index]
    assert "import phact" in block
    assert re.search(r"^from phact[. ]", block, flags=re.MULTILINE) is None, (
        "README examples use `import phact`, not internal modules"
    )
    monkeypatch.chdir(tmp_path)
    exec(compile(block, f"README.md python block {index}", "exec"), {})
