"""A throwaway ``redis-server`` on a free loopback port in a temporary folder.

Tests and benchmarks start their own server (Debian's ``redis-server``; ``.ci/run`` installs it
where it is missing): no persistence, bound to 127.0.0.1, stopped when the block ends.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import redis

__all__ = ["redis_available", "redis_cpu_s", "start_redis"]

HOST = "127.0.0.1"
STARTUP_TIMEOUT_S = 20.0


def redis_available() -> str | None:
    """None when ``redis-server`` can run here, else why not."""
    if shutil.which("redis-server") is None:
        return "redis-server is not installed (Debian package redis-server; .ci/run installs it)"
    return None


def redis_cpu_s(url: str) -> float:
    """The CPU seconds (user and system) the redis-server at ``url`` has used so far.

    Its work per command is fixed, so its CPU per check says how fast the machine ran: a
    shared virtual machine runs every process slower at times, redis-server's too.
    """
    with redis.Redis.from_url(url) as client:
        cpu = client.info("cpu")
    return float(cpu["used_cpu_user"]) + float(cpu["used_cpu_sys"])


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


@contextmanager
def start_redis(port: int | None = None) -> Iterator[str]:
    """Run a redis-server until the block ends; yields its ``redis://`` URL.

    On a free port unless ``port`` is given (a server started again where the last one was).
    """
    port = port or _free_port()
    with tempfile.TemporaryDirectory(prefix="skyroute-redis-") as folder:
        command = [
            "redis-server",
            "--bind",
            HOST,
            "--port",
            str(port),
            "--dir",
            folder,
            "--save",
            "",
            "--appendonly",
            "no",
            "--protected-mode",
            "yes",
        ]
        log = (Path(folder) / "redis.log").open("wb")
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        url = f"redis://{HOST}:{port}/0"
        try:
            _wait_ready(url, process, Path(folder) / "redis.log")
            yield url
        finally:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=10)
            log.close()


def _wait_ready(url: str, process: subprocess.Popen[bytes], log_path: Path) -> None:
    client = redis.Redis.from_url(url, socket_connect_timeout=1, socket_timeout=1)
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    try:
        while True:
            if process.poll() is not None:
                raise RuntimeError(f"redis-server exited: {log_path.read_text(errors='replace')}")
            try:
                client.ping()
                return
            except redis.ConnectionError:
                if time.monotonic() > deadline:
                    raise RuntimeError("redis-server did not answer in time") from None
                time.sleep(0.05)
    finally:
        client.close()
