"""The README's "Run a fleet" curl example runs as written against a real server."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from docs.figure_checks import differences
from docs.figure_text import fleet_answer, json_block
from docs.readme_figures import regions

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()
REGIONS = {region.name: region for region in regions(README)}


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
    # over HTTP, from curl, the answer is the one the README shows (timings and clock aside)
    shown = REGIONS["fleet"].shown
    assert differences(shown, json_block(fleet_answer(json.loads(done.stdout)))) == []
