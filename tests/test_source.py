"""Checks of the source text itself that the linters do not make."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import mobopt

PACKAGE = Path(mobopt.__file__).resolve().parent
#: characters that a docstring only holds when a LaTeX command lost its backslash to a Python
#: escape (``\rho`` -> CR + "ho", ``\bar`` -> BS + "ar", ``\top`` -> TAB + "op", ``\frac`` -> FF)
CONTROL = "\a\b\t\r\f\v"


def _docstrings(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            if doc is not None:
                yield getattr(node, "name", "<module>"), node.body[0].lineno, doc


@pytest.mark.unit
def test_no_docstring_holds_a_control_character():
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for name, line, doc in _docstrings(tree):
            found = sorted({repr(c) for c in doc if c in CONTROL})
            if found:
                bad.append(f"{path.relative_to(PACKAGE)}:{line} {name}: {', '.join(found)}")
    assert not bad, "docstrings with LaTeX escapes eaten by Python (make them raw):\n" + "\n".join(
        bad
    )


@pytest.mark.unit
def test_the_check_finds_an_eaten_latex_command():
    tree = ast.parse('def f():\n    """\\rho_w and \\bar V"""\n')
    ((name, _, doc),) = list(_docstrings(tree))
    assert name == "f"
    assert {c for c in doc if c in CONTROL} == {"\r", "\b"}
