import ast
import subprocess
import sys
from pathlib import Path

import pytest

CLIENTS = Path(__file__).resolve().parents[2] / "clients"
# The client proper (not the CLI, which may plan in-process) needs httpx and nothing of ours.
FORBIDDEN = {"service", "planner", "fastapi", "pydantic", "starlette", "uvicorn", "numpy"}


@pytest.mark.parametrize("module", sorted(CLIENTS.glob("*.py")), ids=lambda p: p.name)
def test_the_client_never_imports_the_service_or_the_planner(module):
    tree = ast.parse(module.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""]
        else:
            continue
        assert not {n.split(".")[0] for n in names} & FORBIDDEN, f"{module.name} imports {names}"
    assert ast.get_docstring(tree), f"{module.name} has no module docstring"


def test_importing_the_client_loads_neither_service_nor_planner():
    probe = (
        "import sys, clients, clients.errors, clients.results; "
        f"loaded = {{m.split('.')[0] for m in sys.modules}} & {FORBIDDEN!r}; "
        "print(sorted(loaded))"
    )
    root = str(CLIENTS.parent)
    out = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        check=True,
        cwd=root,
        env={"PYTHONPATH": root, "PATH": ""},
    )
    assert out.stdout.strip() == "[]"


def test_help_imports_neither_the_planner_nor_httpx():
    # `skyroute --help` answers at once: no numpy, numba, planner, service, nor even httpx.
    heavy = FORBIDDEN | {"numba", "httpx", "anyio"}
    probe = (
        "import sys\n"
        "from clients.cli.main import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
        f"print(sorted({{m.split('.')[0] for m in sys.modules}} & {heavy!r}), file=sys.stderr)"
    )
    root = str(CLIENTS.parent)
    out = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        check=True,
        cwd=root,
        env={"PYTHONPATH": root, "PATH": ""},
    )
    assert "usage: skyroute" in out.stdout and out.stderr.strip() == "[]"


def test_every_public_name_of_the_client_loads_on_first_use():
    import clients

    for name in clients.__all__:
        value = getattr(clients, name)
        assert value.__name__ == name and value.__module__.startswith("clients."), name
    assert set(clients.__all__) <= set(dir(clients))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        clients.nothing  # noqa: B018
