"""The public API's docstrings have the numpydoc sections the API reference renders.

Every function and class of ``phact.__all__`` (docs/api.md) says, in numpydoc sections that
mkdocstrings (``docstring_style: numpy``, mkdocs.yml) renders as tables: a function its
``Parameters`` (each of its arguments, by name) and, unless it returns None, ``Returns``; a
dataclass its ``Attributes`` (each of its own fields, but those with a docstring of their
own, which griffe renders the same way); another class with constructor arguments its
``Parameters``; and whatever raises one of phact's errors itself, ``Raises``. Read from the
source (``ast``) and parsed by griffe's numpy parser, the one mkdocstrings uses: nothing of
phact is imported but ``phact`` itself.
"""

from __future__ import annotations

import ast
import logging
from functools import cache
from pathlib import Path

import griffe
import pytest

import phact

SRC = Path(__file__).resolve().parents[2] / "src"
ERRORS = {node.name for node in ast.parse((SRC / "phact" / "errors.py").read_text()).body
          if isinstance(node, ast.ClassDef) and node.name.endswith("Error")}
"""phact's error classes (phact.errors)."""

NOT_YET: set[str] = set()
"""Public names whose docstrings still lack their sections (this list only shrinks)."""


@cache
def _tree(module: str) -> tuple[ast.Module, Path]:
    path = SRC / Path(*module.split("."))
    path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
    return ast.parse(path.read_text()), path


def _absolute(module: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    base = package[: len(package) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def definition(module: str, name: str) -> ast.FunctionDef | ast.ClassDef | None:
    """Where ``name`` of ``module`` is defined, through the imports that re-export it; None
    for a value that is no function or class."""
    tree, path = _tree(module)
    found = None
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef) and node.name == name:
            found = node  # the last definition: an implementation after its overloads
        elif isinstance(node, ast.ImportFrom) and found is None:
            for alias in node.names:
                if (alias.asname or alias.name) == name:
                    return definition(_absolute(module, path, node), alias.name)
    return found


def _decorated_dataclass(node: ast.ClassDef) -> bool:
    for decorator in node.decorator_list:
        target = decorator.func if isinstance(decorator, ast.Call) else decorator
        if (target.id if isinstance(target, ast.Name) else getattr(target, "attr", "")) \
                == "dataclass":
            return True
    return False


def _fields(node: ast.ClassDef, documented: bool = False) -> list[str]:
    """A dataclass's own fields that have no docstring of their own (a string just after the
    field, which griffe reads and mkdocstrings renders as the Attributes section does):
    its annotated names that are no ClassVar (with ``documented``, those too)."""
    body = node.body
    return [statement.target.id for at, statement in enumerate(body)
            if isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name)
            and "ClassVar" not in ast.unparse(statement.annotation)
            and (documented or not (at + 1 < len(body) and isinstance(body[at + 1], ast.Expr)
                     and isinstance(body[at + 1].value, ast.Constant)
                     and isinstance(body[at + 1].value.value, str)))]


def _arguments(node: ast.FunctionDef, method: bool = False) -> list[str]:
    arguments = node.args
    names = [a.arg for a in (*arguments.posonlyargs, *arguments.args, *arguments.kwonlyargs)]
    if arguments.vararg:
        names.append(f"*{arguments.vararg.arg}")
    if arguments.kwarg:
        names.append(f"**{arguments.kwarg.arg}")
    return names[1:] if method else names


def _raises_phact_errors(node: ast.AST) -> bool:
    """Whether the body raises one of phact's errors itself (not through a helper)."""
    for inner in ast.walk(node):
        if isinstance(inner, ast.Raise) and isinstance(inner.exc, ast.Call):
            called = inner.exc.func
            if isinstance(called, ast.Name) and called.id in ERRORS:
                return True
    return False


def _sections(docstring: str) -> dict[str, list[str]]:
    """Section kind to the names it lists (parameters, attributes) or [] (returns, raises)."""
    logging.getLogger("griffe").disabled = True  # it warns of untyped entries: ours say units
    parsed = griffe.Docstring(docstring).parse("numpy")
    sections: dict[str, list[str]] = {}
    for section in parsed:
        names = [getattr(item, "name", "") for item in section.value] \
            if isinstance(section.value, list) else []
        sections.setdefault(section.kind.value, []).extend(names)
    return sections


def missing(name: str) -> list[str]:
    """What the docstring of public ``name`` lacks, in words (empty: nothing)."""
    node = definition(phact._HOME[name], name)
    if node is None:
        return []  # a value (THESIS_SET): no callable to document
    sections = _sections(ast.get_docstring(node) or "")
    problems = []

    def named(kind: str, wanted: list[str], known: list[str] | None = None) -> None:
        """``wanted`` must be listed in the ``kind`` section, which may list only ``known``
        (default: the wanted ones)."""
        known = wanted if known is None else known
        if not wanted:
            return
        if kind not in sections:
            article = "an" if kind[0] in "aeiou" else "a"
            problems.append(f"{article} {kind.capitalize()} section (for {', '.join(wanted)})")
            return
        given = [entry.lstrip("*") for entry in sections[kind]]
        absent = [w for w in wanted if w.lstrip("*") not in given]
        unknown = [g for g in given if g not in {w.lstrip("*") for w in known}]
        if absent:
            problems.append(f"{kind} {', '.join(absent)} in its {kind.capitalize()} section")
        if unknown:
            problems.append(f"no {kind} named {', '.join(unknown)} (in its "
                            f"{kind.capitalize()} section)")

    if isinstance(node, ast.ClassDef):
        if _decorated_dataclass(node):
            named("attributes", _fields(node), _fields(node, documented=True))
        init = next((n for n in node.body if isinstance(n, ast.FunctionDef)
                     and n.name == "__init__"), None)
        if init is not None:
            named("parameters", _arguments(init, method=True))
        checked: ast.AST = init if init is not None else ast.Module(body=[], type_ignores=[])
    else:
        named("parameters", _arguments(node))
        if node.returns is not None and ast.unparse(node.returns) != "None" \
                and "returns" not in sections:
            problems.append("a Returns section")
        checked = node
    if _raises_phact_errors(checked) and "raises" not in sections:
        problems.append("a Raises section (it raises phact's errors)")
    return problems


PUBLIC = sorted(phact.__all__)


@pytest.mark.parametrize("name", PUBLIC)
def test_each_public_name_has_its_numpydoc_sections(name: str) -> None:
    problems = missing(name)
    if name in NOT_YET:
        assert problems, f"phact.{name}'s docstring is complete now: take it off NOT_YET"
        pytest.skip(f"phact.{name}: not yet ({'; '.join(problems)})")
    assert not problems, f"phact.{name}'s docstring lacks {'; '.join(problems)}"


def test_the_checks_read_what_they_check() -> None:
    """The reading above finds definitions through re-exports and sees a section's entries."""
    assert isinstance(definition("phact.system", "kinds"), ast.FunctionDef)  # re-exported
    assert definition("phact.parameters", "THESIS_SET") is None
    sections = _sections("One line.\n\nParameters\n----------\nx : float\n    Metres.\n\n"
                         "Returns\n-------\nfloat\n    Newtons.\n")
    assert sections == {"text": [], "parameters": ["x"], "returns": [""]}
    assert {"ParameterError", "PhactError", "ComponentError"} <= ERRORS
