"""``skyroute ... --url`` against uvicorn on 127.0.0.1: from this checkout, and installed alone.

The client-only distribution (``clients/pyproject.toml``) is built as a wheel and installed in
a clean virtualenv with its dependencies (httpx) and nothing else: no planner, service, numpy.
Its ``skyroute`` command plans and replays over HTTP, and the commands that need the planner
say how to install it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from clients.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
COMMAND_TIMEOUT_S = 300.0  # each subprocess; a loaded 2-core machine is slow, never endless


def test_plan_against_a_server_with_url(server, capsys):
    code = main(["plan", "demo", "--start", "8,8", "--goal", "392,388", "--url", server])
    out = capsys.readouterr().out
    assert code == 0 and out.splitlines()[1].split()[:2] == ["astar_apf", "reached"]


def _clean_env() -> dict[str, str]:
    """This environment without anything that would let the venv find this checkout."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}


def _run(*command: str | Path, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(part) for part in command],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=_clean_env(),
        timeout=COMMAND_TIMEOUT_S,
    )


@pytest.fixture(scope="module")
def client_alone(tmp_path_factory) -> Callable[..., subprocess.CompletedProcess[str]]:
    """Run the ``skyroute`` of a new virtualenv that holds the client wheel and httpx only."""
    home = tmp_path_factory.mktemp("client-alone")
    source = home / "clients"
    shutil.copytree(ROOT / "clients", source, ignore=shutil.ignore_patterns("__pycache__"))
    wheel_command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation"]
    built = _run(*wheel_command, "-q", "-w", home, source, cwd=home)
    assert built.returncode == 0, built.stderr
    (wheel,) = home.glob("skyroute_client-*.whl")
    made = _run(sys.executable, "-m", "venv", home / "venv", cwd=home)
    assert made.returncode == 0, made.stderr
    python = home / "venv" / "bin" / "python"
    installed = _run(python, "-m", "pip", "install", "-q", wheel, cwd=home)
    assert installed.returncode == 0, installed.stderr
    probe = "import importlib.util as u; print([m for m in ('planner', 'numpy') if u.find_spec(m)])"
    assert _run(python, "-c", probe, cwd=home).stdout.strip() == "[]"

    def skyroute(*argv: str | Path) -> subprocess.CompletedProcess[str]:
        return _run(home / "venv" / "bin" / "skyroute", *argv, cwd=home)

    return skyroute


def test_the_client_alone_answers_help(client_alone):
    done = client_alone("--help")
    assert done.returncode == 0, done.stderr
    assert "usage: skyroute" in done.stdout and "replay" in done.stdout
    assert "6  a part the command needs is not installed" in done.stdout


def test_the_client_alone_plans_with_url(client_alone, server, tmp_path):
    plan_file, svg = tmp_path / "plan.json", tmp_path / "plan.svg"
    done = client_alone(
        "plan", "demo", "--start", "8,8", "--goal", "392,388", "--compare", "astar",
        "--url", server, "-o", plan_file, "--svg", svg,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = {line.split()[0]: line.split()[1] for line in done.stdout.splitlines()[1:3]}
    assert rows == {"astar_apf": "reached", "astar": "reached"}
    answer = json.loads(plan_file.read_text())
    assert answer["reached"] and len(answer["waypoints"]) >= 2
    assert answer["waypoints"][0] == {"x": 8.0, "y": 8.0, "t": 0.0}
    assert answer["waypoints"][-1]["x"] == 392 and answer["waypoints"][-1]["y"] == 388
    assert svg.read_text().startswith("<svg") and f"drew {svg}" in done.stdout


def test_the_client_alone_replays_with_url(client_alone, server):
    done = client_alone("replay", ROOT / "docs" / "crossing.json", "--url", server)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[2] == "plan" and "waypoints, arrival at" in lines[0]
    replans = [line for line in lines if line.split()[2:3] == ["replan"]]
    assert replans and "courier: predicted" in replans[0]
    assert lines[-1].startswith("  done    reached: flew ") and "0 collisions" in lines[-1]


@pytest.mark.parametrize(
    ("argv", "what"),
    [
        (["demo"], "skyroute demo needs the full skyroute package"),
        (["serve", "--port", "0"], "skyroute serve needs the full skyroute package"),
        (
            ["plan", "demo", "--start", "8,8", "--goal", "392,388"],
            "planning in this process (without --url) needs the full skyroute package",
        ),
    ],
)
def test_the_client_alone_says_how_to_install_the_planner(client_alone, argv, what):
    done = client_alone(*argv)
    assert done.returncode == 6 and done.stdout == ""
    assert done.stderr.startswith(f"skyroute: {what}") and done.stderr.count("\n") == 1
    assert "pip install skyroute" in done.stderr and "pip install -e ." in done.stderr
    assert "Traceback" not in done.stderr
