"""The shape of the code: layers without cycles, small modules, no private names borrowed."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "src" / "phact"
MAX_LINES = 600


def _modules() -> dict[str, Path]:
    """Every module of phact by dotted name (a package by its __init__)."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


MODULES = _modules()


def test_the_layer_contracts_hold() -> None:
    """pyproject.toml's import-linter contracts: each layer imports only the layers below it,
    sibling packages import each other without cycles (``lint-imports`` prints the same)."""
    from importlinter.cli import lint_imports

    status = lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True)
    assert status == 0, "a layer contract is broken: run `lint-imports` for the import chains"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_every_module_says_its_one_idea_and_stays_small(name: str) -> None:
    source = MODULES[name].read_text()
    lines = source.count("\n")
    assert lines <= MAX_LINES, f"{name} has {lines} lines; split it along its ideas"
    if MODULES[name].name.startswith("_") and MODULES[name].name != "__init__.py":
        return
    docstring = ast.get_docstring(ast.parse(source))
    assert docstring, f"{name} has no docstring saying what it is"


def _package_of(module: str, path: Path) -> str:
    return module if path.name == "__init__.py" else module.rpartition(".")[0]


def _absolute(module: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = _package_of(module, path).split(".")
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _borrowed(module: str, path: Path) -> list[str]:
    """Private names ``module`` takes from other modules (a private module may be used by
    the package it belongs to, like any of its own names)."""
    problems = []
    tree = ast.parse(path.read_text())
    modules_bound: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            source = _absolute(module, path, node)
            for alias in node.names:
                target = f"{source}.{alias.name}"
                if target in MODULES:
                    modules_bound[alias.asname or alias.name] = target
                if not _private(alias.name) or source == module:
                    continue
                if target in MODULES and (module + ".").startswith(source + "."):
                    continue
                problems.append(f"{module}: from {source} import {alias.name}")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.asname and alias.name in MODULES:
                    modules_bound[alias.asname] = alias.name
                parent, _, last = alias.name.rpartition(".")
                if _private(last) and not (module + ".").startswith(parent + "."):
                    problems.append(f"{module}: import {alias.name}")
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in modules_bound
            and _private(node.attr)
            and modules_bound[node.value.id] != module
            and f"{modules_bound[node.value.id]}.{node.attr}" not in MODULES
        ):
            problems.append(f"{module}: {node.value.id}.{node.attr}")
    return problems


@pytest.mark.slow
def test_no_module_borrows_another_modules_private_names() -> None:
    problems = [p for name, path in MODULES.items() for p in _borrowed(name, path)]
    assert not problems, "private names used outside their module:\n" + "\n".join(problems)
