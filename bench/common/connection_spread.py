"""How a server's kept-alive TCP connections spread over its worker processes (Linux ``/proc``).

uvicorn's workers share one listening socket and each accepted connection stays with the worker
that accepted it, so a load tool's few long-lived connections may all land on one worker; the
throughput benchmark reports the spread beside its figures so that a flat scaling is explained.
"""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

__all__ = ["connections_per_worker", "worker_pids"]

_PROC = Path("/proc")
_ESTABLISHED = "01"  # the state column of /proc/net/tcp


def worker_pids(server_pid: int) -> list[int]:
    """The server's worker processes: its children, or the server itself if it has none."""
    children = []
    for stat in _PROC.glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue  # the process ended while we looked
        if int(fields[1]) == server_pid:  # fields[0] is the state, fields[1] the parent's pid
            children.append(int(stat.parent.name))
    return sorted(children) or [server_pid]


def _socket_owners(pids: list[int]) -> dict[int, int]:
    """Socket inode -> the pid (of ``pids``) holding it."""
    owners = {}
    for pid in pids:
        folder = _PROC / str(pid) / "fd"
        try:
            names = os.listdir(folder)
        except OSError:
            continue
        for name in names:
            try:
                target = os.readlink(folder / name)
            except OSError:
                continue
            if target.startswith("socket:["):
                owners[int(target[8:-1])] = pid
    return owners


def connections_per_worker(server_pid: int, port: int) -> tuple[int, ...]:
    """Established connections to ``port`` held by each worker, most first (empty if unknown).

    A worker is a process of :func:`worker_pids` that holds a socket on ``port`` (the listening
    one at least); helpers such as multiprocessing's resource tracker hold none. Reads
    ``/proc/net/tcp`` and ``tcp6``; on a system without them the answer is ``()``.
    """
    owners = _socket_owners(worker_pids(server_pid))
    counts: Counter[int] = Counter()
    for state, inode in _sockets_on(port):
        if inode in owners:  # a worker holds the listening socket, so it shows with 0 too
            counts[owners[inode]] += state == _ESTABLISHED
    return tuple(sorted(counts.values(), reverse=True))


def _sockets_on(port: int) -> list[tuple[str, int]]:
    """(state, inode) of every TCP socket whose local port is ``port``."""
    found = []
    for table in ("tcp", "tcp6"):
        try:
            lines = (_PROC / "net" / table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if int(fields[1].rsplit(":", 1)[1], 16) == port:
                found.append((fields[3], int(fields[9])))
    return found
