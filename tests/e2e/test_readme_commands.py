"""Every command of the README's client sections runs as written (the Python one over HTTP)."""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def _section(title: str) -> str:
    start = README.index(f"## {title}\n")
    end = README.find("\n## ", start + 1)
    return README[start : end if end != -1 else None]


def _blocks(section: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", section, flags=re.S)


def _skyroute(command: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    argv = shlex.split(command)
    assert argv[0] == "skyroute", command
    program = [sys.executable, "-m", "clients.cli.main", *argv[1:]]  # the console script's main
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    return subprocess.run(program, cwd=cwd, capture_output=True, text=True, timeout=600, env=env)


def _texts(svg: str) -> list[str]:
    """The picture's words without figures and obstacle names (which a planner change moves)."""
    texts = re.findall(r"<text[^>]*>([^<]*)</text>", svg)
    return [re.sub(r"[\d.]+", "#", re.sub(r"\(.*?\)$", "(...)", text)) for text in texts]


def test_the_command_line_section_runs_as_written(tmp_path):
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    commands = [c for c in _blocks(_section("Plan from the command line"), "bash") if " plan " in c]
    assert len(commands) == 2
    runs = [_skyroute(command.strip(), tmp_path) for command in commands]
    for done in runs:
        assert done.returncode == 0, done.stderr
    shown = _blocks(_section("Plan from the command line"), "text")[0].splitlines()
    printed = runs[0].stdout.splitlines()
    assert [row.split()[:2] for row in printed] == [row.split()[:2] for row in shown]
    assert (tmp_path / "route.plan").read_text().startswith('{"fileType": "Plan"')
    assert (tmp_path / "route.svg").read_text().startswith("<svg")
    made = (tmp_path / "docs" / "plan.svg").read_text()
    committed = (ROOT / "docs" / "plan.svg").read_text()
    assert _texts(made) == _texts(committed), "regenerate docs/plan.svg with the README command"


def test_the_python_section_runs_against_a_server(server, tmp_path):
    (code,) = _blocks(_section("Use the client from Python"), "python")
    assert "http://127.0.0.1:8000" in code
    script = tmp_path / "example.py"
    script.write_text(code.replace("http://127.0.0.1:8000", server))
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    done = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    first, clearance, problem = done.stdout.splitlines()
    assert first.startswith("True ") and "Waypoint(x=392.0, y=388.0" in first
    assert float(clearance) > 1.1
    assert problem.startswith("start_in_obstacle start ")
    assert (tmp_path / "tower.plan").read_text().startswith('{"fileType": "Plan"')


def test_the_replay_command_runs_as_written(tmp_path):
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    (command,) = [
        c for c in _blocks(_section("Plan from the command line"), "bash") if "replay" in c
    ]
    done = _skyroute(command.strip(), tmp_path)
    assert done.returncode == 0, done.stderr
    shown = _blocks(_section("Plan from the command line"), "text")[1].splitlines()
    printed = done.stdout.splitlines()
    assert [line.split()[2] if line.split()[0] != "done" else "done" for line in printed] == [
        line.split()[2] if line.split()[0] != "done" else "done" for line in shown
    ]
    assert printed[-1].startswith("  done    reached")
