"""The service in a subprocess on 127.0.0.1 for the benchmarks: start, wait, call, stop.

``uvicorn service.main:app`` runs on a free loopback port in its own session (so a stop reaches
its workers too); nothing leaves the loopback.
"""

from __future__ import annotations

import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

__all__ = [
    "HOST",
    "Server",
    "call",
    "full_collections",
    "parse_server_timing",
    "plan_body",
    "register_everywhere",
    "start_server",
    "wait_idle",
]

HOST = "127.0.0.1"
STARTUP_TIMEOUT_S = 120.0  # a cold numba cache compiles every kernel before /readyz
REQUEST_TIMEOUT_S = 60.0
Point = tuple[float, float]


@dataclass(frozen=True)
class Server:
    """A running service: its base address, worker count and (once started) the server's pid."""

    host: str
    port: int
    workers: int
    pid: int = 0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


def call(
    server: Server,
    method: str,
    path: str,
    body: bytes | None = None,
    connection: http.client.HTTPConnection | None = None,
) -> tuple[int, dict[str, str], bytes]:
    """One request; on a fresh connection unless one is given (fresh ones spread over workers)."""
    own = connection is None
    conn = connection or http.client.HTTPConnection(server.host, server.port, REQUEST_TIMEOUT_S)
    try:
        headers = {"Content-Type": "application/json"} if body is not None else {}
        conn.request(method, path, body=body, headers=headers)
        response = conn.getresponse()
        content = response.read()
        return response.status, {k.lower(): v for k, v in response.getheaders()}, content
    finally:
        if own:
            conn.close()


def _wait_ready(
    server: Server, process: subprocess.Popen[bytes], log_path: Path, timeout_s: float
) -> None:
    """Until every worker has answered /readyz 200, then a few fresh connections in a row do.

    Fresh connections go to whichever worker accepts first, so a streak alone can come from
    one worker while another still warms. Each worker reports its own ``warm_up_ms``: as many
    different values as workers means each one has said it is ready.
    """
    deadline = time.monotonic() + timeout_s
    streak, ready_workers = 0, set()
    while streak < 4 * server.workers or len(ready_workers) < server.workers:
        if process.poll() is not None:
            tail = log_path.read_text(errors="replace")[-2000:]
            raise RuntimeError(f"the service exited with {process.returncode}: {tail}")
        if time.monotonic() > deadline:
            raise RuntimeError(
                f"the service was not ready within {timeout_s:.0f} s "
                f"({len(ready_workers)} of {server.workers} workers ready)"
            )
        try:
            status, _, content = call(server, "GET", "/readyz")
        except OSError:
            status, content = 0, b""
        if status == 200:
            ready_workers.add(json.loads(content)["warm_up_ms"])
        streak = streak + 1 if status == 200 else 0
        if status != 200 or len(ready_workers) < server.workers:
            time.sleep(0.05 if status == 200 else 0.1)


def wait_idle(server: Server, timeout_s: float = 60.0) -> float:
    """Until no worker has planning admitted (a refusal's suggestion still planning, say).

    Reads ``skyroute_planning_in_flight`` from /metrics on fresh connections until a few in a
    row (so every worker) say 0; returns the seconds waited, or raises past ``timeout_s``.
    """
    started = time.monotonic()
    streak = 0
    while streak < 4 * server.workers:
        if time.monotonic() - started > timeout_s:
            raise RuntimeError(f"planning still in flight after {timeout_s:.0f} s")
        _, _, content = call(server, "GET", "/metrics")
        busy = any(
            line.startswith("skyroute_planning_in_flight ") and float(line.split()[1]) > 0
            for line in content.decode().splitlines()
        )
        streak = 0 if busy else streak + 1
        if busy:
            time.sleep(0.2)
    return time.monotonic() - started


def full_collections(server: Server) -> tuple[int, float] | None:
    """The server's full (generation 2) collections so far and their seconds, from /metrics.

    None for a server of more than one worker (/metrics is one worker's) or one that does not
    count them (a checkout from before ``skyroute_gc_collections``).
    """
    if server.workers != 1:
        return None
    _, _, content = call(server, "GET", "/metrics")
    found: dict[str, float] = {}
    for line in content.decode().splitlines():
        name, _, value = line.partition('{generation="2"} ')
        if name in ("skyroute_gc_collections_total", "skyroute_gc_pause_seconds_total"):
            found[name] = float(value)
    if len(found) != 2:
        return None
    return int(found["skyroute_gc_collections_total"]), found["skyroute_gc_pause_seconds_total"]


def _stop(process: subprocess.Popen[bytes]) -> None:
    if process.poll() is not None:
        return
    process.send_signal(signal.SIGTERM)
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)  # its own session: only the server and workers
        process.wait(timeout=10)


@contextmanager
def start_server(
    workers: int = 1,
    env: Mapping[str, str] | None = None,
    *,
    tree: Path | None = None,
    startup_timeout_s: float = STARTUP_TIMEOUT_S,
) -> Iterator[Server]:
    """Run ``uvicorn service.main:app`` on 127.0.0.1 (a free port) until the block ends.

    ``tree`` is the project folder whose service runs (default: this one); another is put
    first on the server's ``PYTHONPATH``, so that it imports its own ``service`` and
    ``planner``.
    """
    server = Server(HOST, _free_port(), workers)
    folder_served = tree or Path(__file__).resolve().parents[2]
    command = [
        sys.executable,
        "-m",
        "uvicorn",
        "service.main:app",
        "--host",
        HOST,
        "--port",
        str(server.port),
        "--workers",
        str(workers),
        "--log-level",
        "warning",
    ]
    environment = {**os.environ, "SKYROUTE_API_KEYS": "", **(env or {})}
    if tree is not None:
        environment["PYTHONPATH"] = os.pathsep.join(
            [str(tree), *filter(None, [environment.get("PYTHONPATH")])]
        )
    with tempfile.TemporaryDirectory(prefix="skyroute-bench-") as folder:
        log_path = Path(folder) / "server.log"
        with log_path.open("wb") as log_file:
            process = subprocess.Popen(
                command,
                env=environment,
                cwd=folder_served,
                stdout=log_file,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
            server = replace(server, pid=process.pid)
            try:
                _wait_ready(server, process, log_path, startup_timeout_s)
                yield server
            finally:
                _stop(process)


def register_everywhere(server: Server, map_body: Any, attempts: int = 200) -> dict[str, Any]:
    """POST the map on fresh connections until every worker has built it (201 once each).

    Each worker keeps its own cache, and a registration reaches one of them; 201 means built
    now, 200 already known, so ``workers`` answers of 201 mean every worker holds the map. Since
    the workers share a state store, a worker may answer 200 for a map another one registered
    (it builds it at its first plan): a 200 after the first 201 ends the loop too, and the
    caller's warm-up plans build it in the other workers.
    """
    document = json.dumps(map_body).encode()
    built = 0
    summary: dict[str, Any] = {}
    for _ in range(attempts):
        status, _, content = call(server, "POST", "/v1/maps", document)
        if status not in (200, 201):
            raise RuntimeError(f"POST /v1/maps answered {status}: {content[:500]!r}")
        summary = json.loads(content)
        built += status == 201
        if built >= server.workers or (built and status == 200):
            return summary
    raise RuntimeError(f"the map reached {built} of {server.workers} workers in {attempts} tries")


def parse_server_timing(header: str) -> dict[str, float]:
    """Durations (ms) by metric name from a ``Server-Timing`` header.

    >>> parse_server_timing('plan;dur=12.5;desc="planner call", search;dur=3.0')
    {'plan': 12.5, 'search': 3.0}
    """
    found = {}
    for metric in header.split(","):
        name, *params = (part.strip() for part in metric.split(";"))
        for param in params:
            if param.startswith("dur="):
                found[name] = float(param[4:])
    return found


def plan_body(map_id: str, start: Point, goal: Point) -> bytes:
    """A ``POST /v1/plan`` body for a registered map."""
    return json.dumps({"map_id": map_id, "start": list(start), "goal": list(goal)}).encode()
