"""Overload: 64 concurrent heavy plans against one uvicorn worker with a bounded planning queue.

Run ``python -m bench.overload_suite`` (about a minute). The service runs with 2 planning
threads, a queue of 8 and a 10 s deadline; 64 clients each send one heavy ``POST /v1/plan``
(the demo district with the astar and apf baselines) at once, while a probe asks ``/livez``
every 20 ms. Reported: how many plans got an answer (none may be lost), by status; the
latency of the 503 ``overloaded`` answers; the plans' latency; and ``/livez`` latency during
the burst (median and p99).
"""

from __future__ import annotations

import asyncio
import json
import time
from dataclasses import dataclass

import httpx

from bench.service_suite import start_server
from bench.timing import median, percentile

__all__ = ["OverloadRow", "measure_overload"]

SETTINGS = {
    "SKYROUTE_PLANNING_THREADS": "2",
    "SKYROUTE_PLANNING_QUEUE": "8",
    "SKYROUTE_PLANNING_DEADLINE_S": "10",
}
HEAVY_PLAN = {"map_id": "demo", "start": [8, 8], "goal": [392, 388], "compare": ["astar", "apf"]}
BODY = json.dumps(HEAVY_PLAN).encode()
JSON = {"Content-Type": "application/json"}


@dataclass(frozen=True)
class OverloadRow:
    """What one burst measured (latencies in milliseconds)."""

    sent: int
    answered: int
    statuses: dict[int, int]
    overloaded_p50_ms: float
    overloaded_p99_ms: float
    plan_p50_ms: float
    livez_p50_ms: float
    livez_p99_ms: float
    livez_probes: int


async def _burst(base: str, clients: int) -> OverloadRow:
    limits = httpx.Limits(max_connections=clients + 8, max_keepalive_connections=clients + 8)
    answers: list[tuple[int, float]] = []
    livez: list[float] = []
    done = asyncio.Event()

    async with httpx.AsyncClient(base_url=base, timeout=60, limits=limits) as client:

        async def one() -> None:
            started = time.perf_counter()
            try:
                response = await client.post("/v1/plan", content=BODY, headers=JSON)
                answers.append((response.status_code, (time.perf_counter() - started) * 1e3))
            except httpx.TransportError:
                answers.append((0, (time.perf_counter() - started) * 1e3))

        async def probe() -> None:
            async with httpx.AsyncClient(base_url=base, timeout=10) as prober:
                while not done.is_set():
                    started = time.perf_counter()
                    await prober.get("/livez")
                    livez.append((time.perf_counter() - started) * 1e3)
                    await asyncio.sleep(0.02)

        prober = asyncio.create_task(probe())
        await asyncio.sleep(0.2)
        await asyncio.gather(*(one() for _ in range(clients)))
        done.set()
        await prober
    statuses: dict[int, int] = {}
    for status, _ in answers:
        statuses[status] = statuses.get(status, 0) + 1
    refused = [ms for status, ms in answers if status == 503]
    planned = [ms for status, ms in answers if status == 200]
    nan = float("nan")
    return OverloadRow(
        sent=clients,
        answered=sum(1 for status, _ in answers if status != 0),
        statuses=dict(sorted(statuses.items())),
        overloaded_p50_ms=median(refused) if refused else nan,
        overloaded_p99_ms=percentile(refused, 99) if refused else nan,
        plan_p50_ms=median(planned) if planned else nan,
        livez_p50_ms=median(livez),
        livez_p99_ms=percentile(livez, 99),
        livez_probes=len(livez),
    )


def measure_overload(clients: int = 64) -> OverloadRow:
    """Start the service with the bounded queue and send the burst."""
    with start_server(workers=1, env=SETTINGS) as server:
        return asyncio.run(_burst(f"http://{server.host}:{server.port}", clients))


def render(row: OverloadRow) -> str:
    """The row as a Markdown table."""
    return "\n".join(
        [
            "| plans sent | answered | by status | 503 p50 / p99 | 200 p50 | /livez p50 / p99 |",
            "|---:|---:|---|---:|---:|---:|",
            f"| {row.sent} | {row.answered} | "
            + ", ".join(f"{status}: {count}" for status, count in row.statuses.items())
            + f" | {row.overloaded_p50_ms:.1f} / {row.overloaded_p99_ms:.1f} ms"
            f" | {row.plan_p50_ms:.0f} ms"
            f" | {row.livez_p50_ms:.1f} / {row.livez_p99_ms:.1f} ms ({row.livez_probes} probes) |",
        ]
    )


if __name__ == "__main__":
    print(render(measure_overload()))
