"""The analyses' layers: what each package of phact.analysis, and each model element, imports."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import phact

SOURCE = Path(phact.__file__).resolve().parent
ANALYSIS = SOURCE / "analysis"

ABOVE_THE_ANALYSES = ("phact.experiments", "phact.report", "phact.reproduce", "phact.cli")


def _imports(path: Path) -> set[str]:
    """Every phact module ``path`` imports, at module level or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {name for name in found if name == "phact" or name.startswith("phact.")}


def _modules(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*.py"))


@pytest.mark.parametrize("path", _modules(ANALYSIS), ids=lambda p: p.relative_to(SOURCE).as_posix())
def test_no_analysis_imports_what_is_built_on_it(path: Path) -> None:
    for name in _imports(path):
        assert not name.startswith(ABOVE_THE_ANALYSES), name


@pytest.mark.parametrize(
    ("package", "below"),
    [
        ("laws", ("phact.analysis.linear", "phact.analysis.testbench")),
        ("linear", ("phact.analysis.testbench",)),
    ],
)
def test_each_analysis_layer_imports_only_those_before_it(package: str, below: tuple) -> None:
    for path in _modules(ANALYSIS / package):
        for name in _imports(path):
            assert not name.startswith(below), f"{path.name} imports {name}"


def test_only_the_simulation_stability_of_the_linear_package_knows_a_simulation() -> None:
    knowing = {
        path.name for path in _modules(ANALYSIS / "linear") if "phact.simulation" in _imports(path)
    }
    assert knowing == {"simulation_stability.py"}


@pytest.mark.parametrize("element", ["air_spring", "chamber", "damper", "orifice", "spool"])
def test_model_elements_import_nothing_from_phact_but_errors_and_validation(element: str) -> None:
    assert _imports(SOURCE / "model" / f"{element}.py") <= {"phact.errors", "phact.validation"}
