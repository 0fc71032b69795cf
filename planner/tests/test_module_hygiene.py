"""Every planner module says what it is and never prints (its imports: lint-imports' contracts)."""

import ast
from pathlib import Path

import pytest

PLANNER = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent


@pytest.mark.parametrize(
    "module",
    sorted(p for p in PLANNER.rglob("*.py") if TESTS not in p.parents),
    ids=lambda p: str(p.relative_to(PLANNER)),
)
def test_a_planner_module_has_a_docstring_and_never_prints(module):
    tree = ast.parse(module.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            assert node.func.id != "print", f"{module.name} prints"
    assert ast.get_docstring(tree), f"{module.name} has no module docstring"
