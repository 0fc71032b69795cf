import ast
from pathlib import Path

import pytest

PLANNER = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
FORBIDDEN = {"fastapi", "pydantic", "httpx", "matplotlib", "starlette", "uvicorn"}


@pytest.mark.parametrize(
    "module",
    sorted(p for p in PLANNER.rglob("*.py") if TESTS not in p.parents),
    ids=lambda p: str(p.relative_to(PLANNER)),
)
def test_planner_stays_free_of_web_and_plotting_and_never_prints(module):
    tree = ast.parse(module.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""]
        else:
            names = []
        assert not {n.split(".")[0] for n in names} & FORBIDDEN, f"{module.name} imports {names}"
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            assert node.func.id != "print", f"{module.name} prints"
    assert ast.get_docstring(tree), f"{module.name} has no module docstring"
