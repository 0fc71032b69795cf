"""The server of the hostile tests: uvicorn under a memory limit, and what they read of it.

The server runs with an address-space limit (RLIMIT_AS) as a safety net, a 64 MiB cache and a
3 s deadline (``limited_server`` in the folder's conftest.py starts one per module). The tests
read its RSS from ``/proc`` and its gauges and counters from ``/metrics``, and wait on those
with a bound (:func:`until`), never on the wall clock alone.
"""

from __future__ import annotations

import re
import resource
import time
from collections.abc import Callable
from pathlib import Path

import httpx

__all__ = [
    "CACHE_BYTES",
    "DEADLINE_S",
    "MARGIN_S",
    "limit_memory",
    "maze",
    "metric",
    "status_kib",
    "until",
]

CACHE_BYTES = 64 * 1024 * 1024
DEADLINE_S = 3.0
# The bound is deadline + 1 s (bench/suites/service.py measures it); here a loose bound
# that catches a request the deadline does not stop, on two cores shared with other work.
MARGIN_S = 5.0
ADDRESS_SPACE = 12 * 1024**3  # numba and BLAS reserve a lot of address space; RSS is checked


def limit_memory() -> None:
    """Cap the address space of the process about to run the server."""
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))


def status_kib(pid: int, field: str) -> int:
    """A ``/proc/<pid>/status`` figure in KiB (``VmRSS``, the peak ``VmHWM``)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise AssertionError(f"{field} not in /proc/{pid}/status")


def maze(first_x: int = 20) -> dict:
    """98 walls of 2 km, alternately open at the bottom and the top: a 194 km path."""
    walls = [
        {
            "polygon": [
                [x, 0 if k % 2 else 8],
                [x + 2, 0 if k % 2 else 8],
                [x + 2, 1992 if k % 2 else 2000],
                [x, 1992 if k % 2 else 2000],
            ]
        }
        for k, x in enumerate(range(first_x, first_x + 1960, 20))
    ]
    return {"bounds": [0, 0, 2000, 2000], "obstacles": walls}


def metric(base: str, name: str) -> float:
    """A sample of the server's ``/metrics`` by its full name (0 when absent)."""
    text = httpx.get(f"{base}/metrics", timeout=10).text
    found = re.search(rf"^{re.escape(name)} ([0-9.e+-]+)$", text, re.MULTILINE)
    return float(found.group(1)) if found else 0.0


def until(condition: Callable[[], bool], what: str, bound_s: float = 30.0) -> None:
    """Poll the condition until it holds; fail with ``what`` past ``bound_s`` (a generous bound)."""
    deadline = time.monotonic() + bound_s
    while not condition():
        assert time.monotonic() < deadline, what
        time.sleep(0.02)
