"""Hostile clients beside plans: bodies that trickle in and realtime streams that wait.

Part of ``python -m bench.run --only overload`` (``python -m bench.suites.hostile_clients``
prints its table alone). One uvicorn worker in a subprocess on 127.0.0.1 with the issue-22
setup (a 4 s planning deadline, 2 planning threads, a queue of 8) meets, for the whole window:

- **10 slow bodies**: connections that send the headers of ``POST /v1/plan`` with
  ``Content-Length: 100000``, then one byte every 5 s. Each comes from its own loopback address
  (127.0.0.2 to 127.0.0.11: ten clients, so the bound per client does not shield the service);
  a connection that is answered (408 ``body_timeout``) is opened again at once;
- **10 realtime streams** of the README's flight (about 400 B, 141 s of paced events), read as
  they come; a stream that ends is opened again.

Meanwhile a probe plans on the demo district one request after the other and another asks
``/readyz`` every 100 ms, each request on a fresh connection. Reported: the plans by status
with their latency (p50, p99, from sending to the last byte), ``/readyz`` by status, what the
slow bodies were answered, how many stream events arrived, and the CPU time the server spent
in the window (``/proc``: user + system).
"""

from __future__ import annotations

import asyncio
import json
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

from bench.common.service_process import start_server
from bench.common.timing import median, percentile

__all__ = ["HostileRow", "measure_hostile_clients", "render_hostile"]

SETTINGS = {
    "SKYROUTE_PLANNING_THREADS": "2",
    "SKYROUTE_PLANNING_QUEUE": "8",
    "SKYROUTE_PLANNING_DEADLINE_S": "4",
}
PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388]}
SLOW_BODIES = 10
STREAMS = 10
TRICKLE_S = 5.0
READYZ_EVERY_S = 0.1
README = Path(__file__).resolve().parents[2] / "README.md"
_GET = "GET {path} HTTP/1.1\r\nHost: bench\r\nConnection: close\r\n\r\n"


@dataclass(frozen=True)
class HostileRow:
    """What one window measured (latencies in milliseconds)."""

    window_s: float
    slow_bodies: int
    streams: int
    plans: dict[int, int]
    plan_p50_ms: float
    plan_p99_ms: float
    readyz: dict[int, int]
    slow_answers: dict[int, int]
    stream_answers: dict[int, int]
    stream_events: int
    server_cpu_s: float


@dataclass
class _Tally:
    """Counts the clients keep while the window runs."""

    plans: list[tuple[int, float]] = field(default_factory=list)
    readyz: list[int] = field(default_factory=list)
    slow_answers: list[int] = field(default_factory=list)
    slow_open: int = 0
    stream_answers: list[int] = field(default_factory=list)
    stream_events: int = 0


def _readme_flight() -> bytes:
    block = re.search(r"curl -N [^\n]*/v1/replan/stream.*?-d '(\{.*?\})'", README.read_text(), re.S)
    if block is None:
        raise RuntimeError("the README has no curl -N example of /v1/replan/stream")
    body = json.loads(block.group(1))
    body["simulation"]["realtime"] = True
    return json.dumps(body).encode()


def _head(path: str, length: int, close: bool = True) -> bytes:
    connection = "Connection: close\r\n" if close else ""
    return (
        f"POST {path} HTTP/1.1\r\nHost: bench\r\nContent-Type: application/json\r\n"
        f"{connection}Content-Length: {length}\r\n\r\n"
    ).encode()


async def _status(reader: asyncio.StreamReader) -> int:
    line = await reader.readuntil(b"\r\n")
    return int(line.split(b" ", 2)[1])


async def _request(host: str, port: int, method: str, path: str, body: bytes = b"") -> int:
    """One request on a fresh connection, read to its end; its status (0: no answer)."""
    reader, writer = await asyncio.open_connection(host, port)
    try:
        if method == "GET":
            writer.write(_GET.format(path=path).encode())
        else:
            writer.write(_head(path, len(body)) + body)
        status = await _status(reader)
        await reader.read()  # to the end: the answer is whole
        return status
    except (ConnectionError, asyncio.IncompleteReadError):
        return 0
    finally:
        writer.close()


async def _trickle(host: str, port: int, source: str, stop: asyncio.Event, tally: _Tally) -> None:
    """Headers of a 100 kB plan, then a byte every 5 s; opened again once answered."""
    while not stop.is_set():
        reader, writer = await asyncio.open_connection(host, port, local_addr=(source, 0))
        writer.write(_head("/v1/plan", 100_000, close=False) + b"{")
        tally.slow_open += 1
        try:
            while not stop.is_set():
                try:
                    tally.slow_answers.append(await asyncio.wait_for(_status(reader), TRICKLE_S))
                    break
                except TimeoutError:
                    writer.write(b" ")
        except (ConnectionError, asyncio.IncompleteReadError):
            tally.slow_answers.append(0)
        finally:
            tally.slow_open -= 1
            writer.close()


async def _stream(host: str, port: int, body: bytes, stop: asyncio.Event, tally: _Tally) -> None:
    """The README's flight, paced, read as it comes; opened again when it ends.

    After a refusal it waits 1 s first, as the answer's ``Retry-After`` says.
    """
    while not stop.is_set():
        reader, writer = await asyncio.open_connection(host, port)
        writer.write(_head("/v1/replan/stream", len(body)) + body)
        try:
            status = await _status(reader)
            tally.stream_answers.append(status)
            while status == 200 and not stop.is_set():
                try:
                    chunk = await asyncio.wait_for(reader.read(65536), 0.5)
                except TimeoutError:
                    continue
                if not chunk:
                    break
                tally.stream_events += chunk.count(b"event: ")
        except (ConnectionError, asyncio.IncompleteReadError):
            tally.stream_answers.append(0)
        finally:
            writer.close()
        if tally.stream_answers[-1] != 200:
            await asyncio.sleep(1.0)


async def _probe_plans(host: str, port: int, until: float, tally: _Tally) -> None:
    body = json.dumps(PLAN).encode()
    while time.monotonic() < until:
        started = time.perf_counter()
        status = await _request(host, port, "POST", "/v1/plan", body)
        tally.plans.append((status, (time.perf_counter() - started) * 1e3))


async def _probe_readyz(host: str, port: int, until: float, tally: _Tally) -> None:
    while time.monotonic() < until:
        tally.readyz.append(await _request(host, port, "GET", "/readyz"))
        await asyncio.sleep(READYZ_EVERY_S)


def _cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _counts(values: list[int]) -> dict[int, int]:
    return {value: values.count(value) for value in sorted(set(values))}


async def _window(host: str, port: int, pid: int, window_s: float) -> HostileRow:
    stop, tally = asyncio.Event(), _Tally()
    flight = _readme_flight()
    hostile = [
        asyncio.create_task(_trickle(host, port, f"127.0.0.{2 + i}", stop, tally))
        for i in range(SLOW_BODIES)
    ] + [asyncio.create_task(_stream(host, port, flight, stop, tally)) for _ in range(STREAMS)]
    while tally.slow_open < SLOW_BODIES or len(tally.stream_answers) < STREAMS:
        await asyncio.sleep(0.05)  # every hostile client is in place before the window opens
    cpu_before, until = _cpu_s(pid), time.monotonic() + window_s
    await asyncio.gather(
        _probe_plans(host, port, until, tally), _probe_readyz(host, port, until, tally)
    )
    cpu_s = _cpu_s(pid) - cpu_before
    stop.set()
    await asyncio.gather(*hostile)
    latencies = [ms for status, ms in tally.plans if status == 200] or [float("nan")]
    return HostileRow(
        window_s=window_s,
        slow_bodies=SLOW_BODIES,
        streams=STREAMS,
        plans=_counts([status for status, _ in tally.plans]),
        plan_p50_ms=median(latencies),
        plan_p99_ms=percentile(latencies, 99),
        readyz=_counts(tally.readyz),
        slow_answers=_counts(tally.slow_answers),
        stream_answers=_counts(tally.stream_answers),
        stream_events=tally.stream_events,
        server_cpu_s=cpu_s,
    )


def measure_hostile_clients(window_s: float = 30.0) -> HostileRow:
    """Start the service and measure the plans and ``/readyz`` beside the hostile clients."""
    with start_server(workers=1, env=SETTINGS) as server:
        return asyncio.run(_window(server.host, server.port, server.pid, window_s))


def _statuses(counts: dict[int, int]) -> str:
    return ", ".join(f"{status}: {count}" for status, count in counts.items()) or "none"


def render_hostile(row: HostileRow) -> str:
    """The window as a Markdown table."""
    return "\n".join(
        [
            "| window | hostile clients | `/v1/plan` by status | 200 p50 / p99 | `/readyz` by "
            "status | slow bodies answered | streams answered | stream events | server CPU |",
            "|---:|---|---|---:|---|---|---|---:|---:|",
            f"| {row.window_s:.0f} s | {row.slow_bodies} slow bodies, {row.streams} realtime "
            f"streams | {_statuses(row.plans)} | {row.plan_p50_ms:.0f} / {row.plan_p99_ms:.0f} ms"
            f" | {_statuses(row.readyz)} | {_statuses(row.slow_answers)}"
            f" | {_statuses(row.stream_answers)} | {row.stream_events}"
            f" | {row.server_cpu_s:.2f} s |",
        ]
    )


if __name__ == "__main__":
    print(render_hostile(measure_hostile_clients()))
