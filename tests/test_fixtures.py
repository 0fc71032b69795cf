"""Each shared fixture is defined in one conftest.py only (a copy in another drifts apart), and
every collected test has a node id of its own (pytest-xdist runs one test per node id)."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent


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
    conftests = [ROOT / "conftest.py", *TESTS.rglob("conftest.py")]
    conftests += (ROOT / "planner" / "tests").rglob("conftest.py")
    for conftest in sorted(conftests):
        for name in _fixtures(conftest):
            where[name].append(str(conftest.relative_to(ROOT)))
    assert "server" in where and "bench_data" in where  # the check sees the fixtures at all
    duplicated = {name: files for name, files in where.items() if len(files) > 1}
    assert duplicated == {}


def test_every_collected_test_has_a_node_id_of_its_own(request):
    # schemathesis gives its items one node id; the root conftest.py adds each one's operation
    ids = [item.nodeid for item in request.session.items]
    repeated = {nodeid for nodeid in ids if ids.count(nodeid) > 1}
    assert repeated == set()
