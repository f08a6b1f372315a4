"""The tutorial notebooks as stored: without outputs, each checking its numbers and drawing.

Running them is ``docs/tutorials/conftest.py``'s (nbmake, marked slow); this checks what a
reader and a reviewer see in the repository, in milliseconds.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"
NOTEBOOKS = sorted(TUTORIALS.glob("*.ipynb"))


def test_the_three_tutorials_are_there_and_indexed():
    # (a) your own actuator, (b) fitting a frequency response, (c) an impedance design.
    assert [p.name for p in NOTEBOOKS] == [
        "01_your_actuator.ipynb", "02_fit_frequency_response.ipynb", "03_impedance_design.ipynb"]
    index = (TUTORIALS.parent / "tutorials.md").read_text()
    assert all(f"tutorials/{p.name}" in index for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_each_is_stored_without_outputs_and_checks_and_draws(path: Path):
    notebook = json.loads(path.read_text())
    code = [cell for cell in notebook["cells"] if cell["cell_type"] == "code"]
    assert all(not cell["outputs"] and cell["execution_count"] is None for cell in code)
    source = "\n".join("".join(cell["source"]) for cell in code)
    # A broken tutorial must fail: it asserts on its key numbers, and it shows its figures.
    assert source.count("assert ") >= 2
    assert "plt.show()" in source
