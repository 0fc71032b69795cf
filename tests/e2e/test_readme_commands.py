"""The README's Python client example runs as written, over HTTP.

Its ``skyroute`` commands, and what they print and draw, are checked by
tests/test_readme_figures.py (which runs each of them as ``docs/readme_figures.py`` does).
"""

from __future__ import annotations

import re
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
