"""The tutorial notebooks as stored: without outputs, each checking its numbers and drawing.

Running them is ``docs/tutorials/conftest.py``'s (nbmake, marked slow); this checks what a
reader and a reviewer see in the repository, in milliseconds.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

TUTORIALS = Path(__file__).resolve().parents[2] / "docs" / "tutorials"
NOTEBOOKS = sorted(TUTORIALS.glob("*.ipynb"))


def test_the_four_tutorials_are_there_and_indexed():
    # (a) your own actuator, (b) fitting a frequency response, (c) an impedance design,
    # (d) a design optimized to a specification.
    assert [p.name for p in NOTEBOOKS] == [
        "01_your_actuator.ipynb", "02_fit_frequency_response.ipynb", "03_impedance_design.ipynb",
        "04_optimize_to_a_specification.ipynb"]
    index = (TUTORIALS.parent / "tutorials.md").read_text()
    assert all(f"tutorials/{p.name}" in index for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_each_is_stored_without_outputs_and_checks_and_draws(path: Path):
    notebook = json.loads(path.read_text())
    code = [cell for cell in notebook["cells"] if cell["cell_type"] == "code"]
    assert all(not cell["outputs"] and cell["execution_count"] is None for cell in code)
    source = "\n".join("".join(cell["source"]) for cell in code)
    # A broken tutorial must fail: it asserts on its key numbers, and it shows its figures
    # (matplotlib's, or a figure phact drew to a file, displayed).
    assert source.count("assert ") >= 2
    assert "plt.show()" in source or "Image(filename=" in source


def _code(path: Path) -> str:
    notebook = json.loads(path.read_text())
    return "\n".join("".join(cell["source"]) for cell in notebook["cells"]
                     if cell["cell_type"] == "code")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_each_uses_the_public_api_only(path: Path):
    """``import phact`` and its documented names (docs/api.md), nothing of phact's own
    modules, which may change (issue 23, item 6)."""
    import phact

    code = _code(path)
    assert re.search(r"^\s*(from phact[. ]|import phact\.)", code, flags=re.MULTILINE) is None
    assert "import phact" in code
    used = set(re.findall(r"\bphact\.(\w+)", code))
    assert used and used <= set(phact.__all__), sorted(used - set(phact.__all__))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_each_runs_without_the_clone(path: Path):
    """No reaching for the repository's root or its files: a copy of the notebook runs
    anywhere (docs/tutorials/conftest.py runs each from a folder outside the clone)."""
    code = _code(path)
    for clone in ("pyproject.toml", "ROOT", ".parents", "__file__"):
        assert clone not in code, clone


@pytest.mark.parametrize(("notebook", "example"), [
    ("01_your_actuator.ipynb", "parameters/cylinder32_proportional.toml"),
    ("02_fit_frequency_response.ipynb", "frf_table4_1_no_damper.csv"),
    ("03_impedance_design.ipynb", "impedance_hold_mass.toml"),
])
def test_the_files_a_tutorial_writes_are_the_examples(notebook: str, example: str):
    """What a tutorial carries in its text is the repository's example, character for
    character, so the two cannot drift apart."""
    text = (TUTORIALS.parent.parent / "examples" / example).read_text()
    assert text in _code(TUTORIALS / notebook)
