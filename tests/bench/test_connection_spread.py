"""The connection spread of a real listening process, read from /proc."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from bench.common.connection_spread import connections_per_worker, worker_pids

pytestmark = pytest.mark.skipif(
    not Path("/proc/net/tcp").exists(), reason="needs Linux /proc/net/tcp"
)

_LISTENER = """
import socket, sys, time
server = socket.socket()
server.bind(("127.0.0.1", 0))
server.listen()
print(server.getsockname()[1], flush=True)
held = [server.accept()[0] for _ in range(int(sys.argv[1]))]
print("accepted", flush=True)
time.sleep(30)
"""


def test_counts_the_connections_the_listening_process_holds() -> None:
    listener = subprocess.Popen(
        [sys.executable, "-c", _LISTENER, "3"], stdout=subprocess.PIPE, text=True
    )
    clients: list[socket.socket] = []
    try:
        assert listener.stdout is not None
        port = int(listener.stdout.readline())
        clients = [socket.create_connection(("127.0.0.1", port), timeout=5) for _ in range(3)]
        assert listener.stdout.readline().strip() == "accepted"
        assert worker_pids(listener.pid) == [listener.pid]  # no children: it is the worker
        assert connections_per_worker(listener.pid, port) == (3,)
        assert connections_per_worker(listener.pid, port + 1 if port < 65535 else 1) == ()
    finally:
        for client in clients:
            client.close()
        listener.kill()
        listener.wait(timeout=10)


def test_a_process_with_children_counts_its_children() -> None:
    parent = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import subprocess, sys, time\n"
            "child = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'])\n"
            "print(child.pid, flush=True); time.sleep(30)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    child = 0
    try:
        assert parent.stdout is not None
        child = int(parent.stdout.readline())
        assert worker_pids(parent.pid) == [child]
    finally:
        if child:
            os.kill(child, signal.SIGKILL)
        parent.kill()
        parent.wait(timeout=10)
