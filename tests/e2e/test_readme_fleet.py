"""The README's "Run a fleet" curl example runs as written against a real server."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def _section(title: str) -> str:
    start = README.index(f"## {title}\n")
    return README[start : README.find("\n## ", start + 1)]


def test_the_fleet_curl_example_runs(server):
    if shutil.which("curl") is None:
        pytest.skip("curl is not installed")
    blocks = re.findall(r"```bash\n(.*?)```", _section("Run a fleet"), flags=re.S)
    assert blocks[0].strip() == "docker compose -f deploy/compose.yaml up --build"
    command = blocks[1].strip()
    assert command.startswith("curl -s localhost:8001/v1/fleet/plan ")
    host = server.removeprefix("http://")
    done = subprocess.run(
        ["bash", "-c", command.replace("localhost:8001", host)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    answer = json.loads(done.stdout)
    assert (answer["planned"], answer["solo_conflicts"], answer["conflicts"]) == (3, 1, 0)
    methods = {plan["id"]: plan["method"] for plan in answer["plans"]}
    assert methods["west"] == "solo" and methods["east"] != "solo"
