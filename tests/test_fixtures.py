"""Each shared fixture is defined in one conftest.py only (a copy in another drifts apart)."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

TESTS = Path(__file__).resolve().parent


def _is_fixture(decorator: ast.expr) -> bool:
    target = decorator.func if isinstance(decorator, ast.Call) else decorator
    return isinstance(target, ast.Attribute | ast.Name) and (
        getattr(target, "attr", None) == "fixture" or getattr(target, "id", None) == "fixture"
    )


def _fixtures(conftest: Path) -> list[str]:
    tree = ast.parse(conftest.read_text())
    return [
        node.name
        for node in tree.body
        if isinstance(node, ast.FunctionDef) and any(map(_is_fixture, node.decorator_list))
    ]


def test_no_fixture_is_defined_in_two_conftest_files():
    where: dict[str, list[str]] = defaultdict(list)
    for conftest in sorted(TESTS.rglob("conftest.py")):
        for name in _fixtures(conftest):
            where[name].append(str(conftest.relative_to(TESTS)))
    assert "server" in where  # the check sees the fixtures at all
    duplicated = {name: files for name, files in where.items() if len(files) > 1}
    assert duplicated == {}
