"""Overload and refusals: 64 concurrent heavy plans, and 401s whatever the body, beside /livez.

Run ``python -m bench.run --only overload`` (about two minutes; ``python -m
bench.suites.overload`` prints the tables alone). Two measurements against one uvicorn
worker started in a subprocess on 127.0.0.1, and a third, hostile clients beside plans
(:mod:`bench.suites.hostile_clients`):

- **Burst.** 2 planning threads, a queue of 8, a 10 s deadline. 64 connections are opened
  first (the time to open them is reported apart), then each sends one heavy ``POST /v1/plan``
  (the demo district with the astar and apf baselines) at once, while a probe in another
  process asks ``/livez`` every 20 ms on its own connection. The burst is sent 8 times, one
  after the other (each once the last is answered), so that the p99s rest on some hundred
  probes and hundreds of 503s, not on the 15 probes one burst lasts. Reported: how many plans got an
  answer (none may be lost), by status; the latency of the 503 ``overloaded`` answers, from
  sending the request to the last byte of the answer; the plans' latency; ``/livez`` latency
  during the burst (median and p99). The clients are raw asyncio streams, so that the figure
  is the server's and not an HTTP client library's.
- **Refusals without a key.** The service runs with an API key; ``POST /v1/plan`` without a
  key is sent with bodies of 0 B up to the body limit (bytes that are not JSON), each beside a
  ``GET /livez`` with the same body (the same bytes on the wire to a route that needs no key
  and reads no body), one after the other on fresh connections. The figure is the time from the
  first byte sent to the last byte of the 401 answer (the client may still be sending the
  body: the service answers before reading it).
"""

from __future__ import annotations

import asyncio
import http.client
import json
import multiprocessing
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.synchronize import Event as EventType
from pathlib import Path
from typing import Any

from bench.common.service_process import start_server
from bench.common.timing import median, percentile
from bench.suites.hostile_clients import HostileRow, measure_hostile_clients, render_hostile

__all__ = [
    "OverloadResults",
    "OverloadRow",
    "RefusalRow",
    "measure_overload",
    "measure_refusals",
    "render",
    "run",
]

SETTINGS = {
    "SKYROUTE_PLANNING_THREADS": "2",
    "SKYROUTE_PLANNING_QUEUE": "8",
    "SKYROUTE_PLANNING_DEADLINE_S": "10",
}
HEAVY_PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "compare": ["astar", "apf"]}
BODY_LIMIT = 8 * 1024 * 1024  # the default max_body_bytes
REFUSAL_SIZES = (0, 1024, 64 * 1024, 1024 * 1024, BODY_LIMIT)
NAN = float("nan")


@dataclass(frozen=True)
class OverloadRow:
    """What the bursts measured (latencies in milliseconds, pooled over the bursts)."""

    clients: int
    bursts: int
    sent: int
    answered: int
    statuses: dict[int, int]
    connect_ms: float
    overloaded_p50_ms: float
    overloaded_p99_ms: float
    plan_p50_ms: float
    livez_p50_ms: float
    livez_p99_ms: float
    livez_probes: int


@dataclass(frozen=True)
class RefusalRow:
    """401 answers to one body size beside ``/livez`` (milliseconds, median and p99)."""

    body_bytes: int
    requests: int
    statuses: dict[int, int]
    refused_p50_ms: float
    refused_p99_ms: float
    livez_p50_ms: float
    livez_p99_ms: float


def _raw(method: str, path: str, body: bytes = b"", content_type: str = "") -> bytes:
    head = f"{method} {path} HTTP/1.1\r\nHost: bench\r\nContent-Length: {len(body)}\r\n"
    if content_type:
        head += f"Content-Type: {content_type}\r\n"
    return head.encode() + b"\r\n" + body


async def _read_answer(reader: asyncio.StreamReader) -> int:
    """Read one HTTP/1.1 answer (headers, then its Content-Length body); its status."""
    head = await reader.readuntil(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    length = 0
    for line in lines[1:]:
        name, _, value = line.partition(":")
        if name.strip().lower() == "content-length":
            length = int(value)
    await reader.readexactly(length)
    return int(lines[0].split()[1])


async def _exchange(
    reader: asyncio.StreamReader, writer: asyncio.StreamWriter, request: bytes
) -> tuple[int, float]:
    """Send a request (in the background, so a refusal may come first); (status, ms)."""
    started = time.perf_counter()

    async def send() -> None:
        try:
            writer.write(request)
            await writer.drain()
        except (ConnectionError, OSError):  # the server answered and closed: fine
            pass

    sending = asyncio.create_task(send())
    try:
        status = await _read_answer(reader)
    except (ConnectionError, OSError, asyncio.IncompleteReadError):
        status = 0
    elapsed = (time.perf_counter() - started) * 1e3
    sending.cancel()
    return status, elapsed


def _probe(host: str, port: int, running: EventType, stop: EventType, out: Any) -> None:
    """Ask /livez every 20 ms on one kept-alive connection until told to stop (own process)."""
    connection = http.client.HTTPConnection(host, port, timeout=30)
    latencies = []
    while not stop.is_set():
        started = time.perf_counter()
        connection.request("GET", "/livez")
        connection.getresponse().read()
        if running.is_set():
            latencies.append((time.perf_counter() - started) * 1e3)
        running.set()  # the first probe (connecting) is not counted
        time.sleep(0.02)
    connection.close()
    out.put(latencies)


async def _burst(host: str, port: int, clients: int) -> tuple[list[tuple[int, float]], float]:
    started = time.perf_counter()
    streams = await asyncio.gather(*(asyncio.open_connection(host, port) for _ in range(clients)))
    connect_ms = (time.perf_counter() - started) * 1e3
    request = _raw("POST", "/v1/plan", json.dumps(HEAVY_PLAN).encode(), "application/json")
    answers = await asyncio.gather(*(_exchange(r, w, request) for r, w in streams))
    for _, writer in streams:
        writer.close()
    return list(answers), connect_ms


def _statuses(answers: list[tuple[int, float]]) -> dict[int, int]:
    counts: dict[int, int] = {}
    for status, _ in answers:
        counts[status] = counts.get(status, 0) + 1
    return dict(sorted(counts.items()))


def _summary(values: list[float]) -> tuple[float, float]:
    return (median(values), percentile(values, 99)) if values else (NAN, NAN)


def measure_overload(clients: int = 64, bursts: int = 8) -> OverloadRow:
    """Start the service with the bounded queue and send the bursts beside the /livez probe."""
    context = multiprocessing.get_context("spawn")
    with start_server(workers=1, env=SETTINGS) as server:
        running, stop, out = context.Event(), context.Event(), context.Queue()
        probe_args = (server.host, server.port, running, stop, out)
        prober = context.Process(target=_probe, args=probe_args)
        prober.start()
        if not running.wait(timeout=120):
            raise RuntimeError("the /livez probe did not start")
        time.sleep(0.1)
        answers, connect_ms = [], 0.0
        for _ in range(bursts):
            answered, opened_ms = asyncio.run(_burst(server.host, server.port, clients))
            answers, connect_ms = answers + answered, max(connect_ms, opened_ms)
        stop.set()
        livez: list[float] = out.get(timeout=60)
        prober.join(timeout=30)
    refused = _summary([ms for status, ms in answers if status == 503])
    livez_p50, livez_p99 = _summary(livez)
    return OverloadRow(
        clients=clients,
        bursts=bursts,
        sent=clients * bursts,
        answered=sum(1 for status, _ in answers if status != 0),
        statuses=_statuses(answers),
        connect_ms=connect_ms,
        overloaded_p50_ms=refused[0],
        overloaded_p99_ms=refused[1],
        plan_p50_ms=_summary([ms for status, ms in answers if status == 200])[0],
        livez_p50_ms=livez_p50,
        livez_p99_ms=livez_p99,
        livez_probes=len(livez),
    )


async def _one(host: str, port: int, request: bytes) -> tuple[int, float]:
    reader, writer = await asyncio.open_connection(host, port)
    try:
        return await _exchange(reader, writer, request)
    finally:
        writer.close()


async def _refusals(host: str, port: int, size: int, repeats: int) -> RefusalRow:
    body = (os.urandom(size // 2).hex() + "x" * (size % 2)).encode()  # not JSON
    plan = _raw("POST", "/v1/plan", body, "application/json")
    livez = _raw("GET", "/livez", body)  # the same bytes on the wire
    refused, probes = [], []
    for _ in range(repeats):
        refused.append(await _one(host, port, plan))
        probes.append((await _one(host, port, livez))[1])
    refused_p50, refused_p99 = _summary([ms for _, ms in refused])
    livez_p50, livez_p99 = _summary(probes)
    return RefusalRow(
        size, repeats, _statuses(refused), refused_p50, refused_p99, livez_p50, livez_p99
    )


def measure_refusals(repeats: int = 30) -> list[RefusalRow]:
    """Without a key, ``POST /v1/plan`` with each body size beside ``GET /livez``."""
    with start_server(workers=1, env={"SKYROUTE_API_KEYS": "bench-key"}) as server:
        return [
            asyncio.run(_refusals(server.host, server.port, size, repeats))
            for size in REFUSAL_SIZES
        ]


@dataclass(frozen=True)
class OverloadResults:
    """The burst, the refusals and the hostile clients of one run."""

    burst: OverloadRow
    refusals: list[RefusalRow]
    hostile: HostileRow | None = None


def run(
    root: Path | None = None, *, quick: bool = False, log: Callable[[str], None] = print
) -> OverloadResults:
    """The three measurements (``root`` is not used: the demo district is built in)."""
    log("overload: the burst of concurrent plans")
    burst = measure_overload(16, 2) if quick else measure_overload()
    log("overload: refusals without a key")
    refusals = measure_refusals(5 if quick else 30)
    log("overload: plans beside slow bodies and realtime streams")
    return OverloadResults(burst, refusals, measure_hostile_clients(10.0 if quick else 30.0))


def render(row: OverloadRow, refusals: list[RefusalRow]) -> str:
    """Both measurements as Markdown tables."""
    lines = [
        "| bursts x plans | answered | by status | 503 p50 / p99 | 200 p50 | /livez p50 / p99 |",
        "|---:|---:|---|---:|---:|---:|",
        f"| {row.bursts} x {row.clients} | {row.answered} | "
        + ", ".join(f"{status}: {count}" for status, count in row.statuses.items())
        + f" | {row.overloaded_p50_ms:.1f} / {row.overloaded_p99_ms:.1f} ms"
        f" | {row.plan_p50_ms:.0f} ms"
        f" | {row.livez_p50_ms:.1f} / {row.livez_p99_ms:.1f} ms ({row.livez_probes} probes) |",
        "",
        f"Opening the {row.clients} connections before a burst: {row.connect_ms:.1f} ms at most.",
        "",
        "| body | requests | by status | 401 p50 / p99 | beside it: /livez p50 / p99 |",
        "|---:|---:|---|---:|---:|",
    ]
    for refusal in refusals:
        statuses = ", ".join(f"{status}: {count}" for status, count in refusal.statuses.items())
        lines.append(
            f"| {refusal.body_bytes:,} B | {refusal.requests} | {statuses}"
            f" | {refusal.refused_p50_ms:.2f} / {refusal.refused_p99_ms:.2f} ms"
            f" | {refusal.livez_p50_ms:.2f} / {refusal.livez_p99_ms:.2f} ms |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    print(render(measure_overload(), measure_refusals()))
    print()
    print(render_hostile(measure_hostile_clients()))
