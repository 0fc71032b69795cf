"""clients/pyproject.toml builds a wheel of the client alone, which needs only httpx.

tests/e2e/test_cli_over_http.py installs that wheel in a clean virtualenv and runs its
``skyroute`` command against uvicorn (the one place that starts uvicorn is tests/e2e).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

CLIENTS = Path(__file__).resolve().parents[2] / "clients"


def test_the_client_wheel_holds_the_client_and_requires_only_httpx(tmp_path):
    source = tmp_path / "clients"
    shutil.copytree(CLIENTS, source, ignore=shutil.ignore_patterns("__pycache__"))
    command = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation"]
    subprocess.run([*command, "-q", "-w", str(tmp_path), str(source)], check=True)
    (wheel,) = tmp_path.glob("skyroute_client-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "clients/__init__.py" in names and "clients/sync.py" in names
    assert {"clients/cli/main.py", "clients/cli/installed.py", "clients/fleet_calls.py"} <= set(
        names
    )
    assert not [n for n in names if n.startswith(("planner/", "service/", "tests/"))]
    metadata = next(n for n in names if n.endswith("METADATA"))
    requires = [
        line
        for line in zipfile.ZipFile(wheel).read(metadata).decode().splitlines()
        if line.startswith("Requires-Dist:") and "extra ==" not in line
    ]
    assert requires == ["Requires-Dist: httpx>=0.27"]
