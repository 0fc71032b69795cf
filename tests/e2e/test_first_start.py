"""A stop during the warm-up: uvicorn exits although the warm-up never ends, its children too."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[2]
WAIT_S = 120.0  # the most any wait below takes; none is a measure of speed


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _alive(pid: int) -> bool:
    """Whether the process runs (a zombie waiting for its reaper does not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


def _until(condition, what: str) -> None:
    until = time.monotonic() + WAIT_S
    while not condition():
        assert time.monotonic() < until, f"waited {WAIT_S:.0f} s for {what}"
        time.sleep(0.1)


def _warming(base: str) -> bool:
    try:
        answer = httpx.get(f"{base}/readyz", timeout=5)
    except httpx.TransportError:
        return False
    return answer.status_code == 503 and answer.json().get("done") == 1


def test_sigterm_during_a_warm_up_that_never_ends_exits_and_stops_its_children(tmp_path):
    port = _free_port()
    command = [
        sys.executable,
        "-m",
        "uvicorn",
        "--app-dir",
        str(ROOT / "tests" / "e2e"),
        "--factory",
        "stuck_warm_up:create_app",
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
    ]
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    env = {**os.environ, "PYTHONPATH": path, "SKYROUTE_API_KEYS": ""}
    env["STUCK_PIDS_DIR"] = str(tmp_path)
    base = f"http://127.0.0.1:{port}"
    server = subprocess.Popen(
        command, env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT
    )
    try:
        _until(lambda: _warming(base) and len(list(tmp_path.iterdir())) == 2, "the stuck warm-up")
        children = [int(path.name) for path in tmp_path.iterdir()]
        plan = httpx.post(
            f"{base}/v1/plan",
            json={"map_id": "demo", "start": [8, 8], "goal": [392, 388]},
            timeout=30,
        )
        assert plan.status_code == 503 and plan.json()["code"] == "not_ready"
        assert plan.headers["Retry-After"] == "1"
        signalled = time.monotonic()
        server.send_signal(signal.SIGTERM)
        server.wait(timeout=WAIT_S)
        print(f"exited {time.monotonic() - signalled:.2f} s after SIGTERM")
        _until(lambda: not any(_alive(pid) for pid in children), "the children to end")
    finally:
        if server.poll() is None:
            server.kill()
            server.wait()
    log = server.stdout.read().decode() if server.stdout else ""
    assert "warming up the planner's kernels: 3 steps" in log
    assert "warm-up 1/3: compiled the search (stuck next) in 1.0 s (1.0 s of CPU)" in log
