"""uvicorn serving the app on 127.0.0.1 (a free port) in a subprocess, for end-to-end tests."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.e2e.limited_server import CACHE_BYTES, DEADLINE_S, limit_memory
from tests.e2e.viewer_page import ARGS, CHROMIUM, TIMEOUT_MS

STARTUP_TIMEOUT_S = 120.0  # a cold numba cache compiles every kernel before /readyz
ROOT = Path(__file__).resolve().parents[2]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@contextmanager
def uvicorn_process(
    env: dict[str, str],
    preexec_fn: Callable[[], None] | None = None,
    log: tuple[str, Path] | None = None,
    up_path: str = "/readyz",
) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """The base URL and process of a ready uvicorn serving ``service.main:app``.

    ``env`` adds SKYROUTE_ variables; ``preexec_fn`` runs in the child before uvicorn starts
    (a memory limit, say); ``log`` is ``(level, file)``: uvicorn logs at that level, access
    log included, into that file (by default it logs warnings into a pipe); the server counts
    as started once ``up_path`` answers 200 (``/livez`` for one that is never ready). The
    server is stopped with SIGTERM at the end, killed if it hangs.
    """
    port = _free_port()
    level, log_path = log if log is not None else ("warning", None)
    command = [
        sys.executable,
        "-m",
        "uvicorn",
        "service.main:app",
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--log-level",
        level,
    ]
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    environment = {**os.environ, "PYTHONPATH": path, "SKYROUTE_API_KEYS": "", **env}
    log_file = log_path.open("wb") if log_path is not None else None
    process = subprocess.Popen(
        command,
        env=environment,
        stdout=log_file or subprocess.PIPE,
        stderr=subprocess.STDOUT,
        cwd=ROOT,
        preexec_fn=preexec_fn,
    )
    if log_file is not None:
        log_file.close()  # the child holds its own descriptor
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + STARTUP_TIMEOUT_S
        while True:
            assert process.poll() is None, process.stdout.read().decode() if process.stdout else ""
            assert time.monotonic() < deadline, "uvicorn did not become ready"
            try:
                if httpx.get(f"{base}{up_path}", timeout=2).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            time.sleep(0.1)
        yield base, process
    finally:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)


@contextmanager
def uvicorn_server(**env: str) -> Iterator[str]:
    """The base URL of a ready uvicorn serving ``service.main:app`` with these SKYROUTE_ vars."""
    with uvicorn_process(env) as (base, _):
        yield base


@pytest.fixture(scope="session")
def start_uvicorn() -> Callable[..., AbstractContextManager[str]]:
    """:func:`uvicorn_server`, for modules that need a server with their own settings."""
    return uvicorn_server


@pytest.fixture(scope="session")
def start_uvicorn_process() -> Callable[..., AbstractContextManager[tuple[str, Any]]]:
    """:func:`uvicorn_process`, for tests that need the process too (its pid, a memory limit)."""
    return uvicorn_process


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    with uvicorn_server() as base:
        yield base


@pytest.fixture(scope="module")
def limited_server(start_uvicorn_process) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """The hostile tests' server (:mod:`tests.e2e.limited_server`): its URL and its process."""
    env = {
        "SKYROUTE_CACHE_BYTES": str(CACHE_BYTES),
        "SKYROUTE_PLANNING_DEADLINE_S": str(DEADLINE_S),
        "SKYROUTE_PLANNING_THREADS": "2",
    }
    with start_uvicorn_process(env, preexec_fn=limit_memory) as (base, process):
        yield base, process


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Debian's chromium, headless, launched by playwright (skipped where it is missing)."""
    if shutil.which(CHROMIUM) is None:
        pytest.skip(f"{CHROMIUM} is missing: apt-get install -y chromium (.ci/run does)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield launched
        launched.close()


@pytest.fixture
def page(browser, server) -> Iterator[Any]:
    """The viewer opened on the module's server; no page error or console error may be left."""
    context = browser.new_context(viewport={"width": 1500, "height": 900})
    opened = context.new_page()
    opened.set_default_timeout(TIMEOUT_MS)
    errors: list[str] = []
    opened.on("pageerror", lambda error: errors.append(str(error)))
    opened.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    opened.goto(server + "/")
    opened.errors = errors  # a test that expects a failed request removes its message
    yield opened
    context.close()
    assert not errors, errors
