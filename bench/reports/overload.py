"""BENCHMARKS.md section 7 and its target rows: overload, refusals, hostile clients (9, 22)."""

from __future__ import annotations

from bench.common.markdown import num, verdict
from bench.suites.hostile_clients import HostileRow, render_hostile
from bench.suites.overload import OverloadResults, render

__all__ = ["overload_section", "overload_targets"]

Row = list[str]
TARGET_MS = 50.0  # /livez p99 and the 503 answers, "64 concurrent heavy plans"
REFUSAL_MS = 10.0  # "answered 401 in <= 10 ms whatever its body"
HOSTILE_P99_MS = 1000.0  # issue 22: plans beside slow bodies and realtime streams, p99


def overload_targets(results: OverloadResults) -> list[Row]:
    """The issue-9 targets this run can tell, each with its verdict."""
    burst = results.burst
    slowest = max(results.refusals, key=lambda r: r.refused_p50_ms)
    return [
        [
            f"{burst.clients} concurrent heavy plans, {burst.bursts} bursts: answered (none lost)",
            f"{burst.sent}",
            f"{burst.answered}",
            verdict(burst.answered == burst.sent),
        ],
        [
            "overload answered 503, p99",
            f"<= {TARGET_MS:g} ms",
            f"{num(burst.overloaded_p99_ms, 1)} ms (p50 {num(burst.overloaded_p50_ms, 1)})",
            verdict(burst.overloaded_p99_ms <= TARGET_MS),
        ],
        [
            "`/livez` during the burst, p99",
            f"<= {TARGET_MS:g} ms",
            f"{num(burst.livez_p99_ms, 1)} ms (p50 {num(burst.livez_p50_ms, 1)})",
            verdict(burst.livez_p99_ms <= TARGET_MS),
        ],
        [
            "401 without a key, any body up to the limit: median of the slowest size",
            f"<= {REFUSAL_MS:g} ms",
            f"{num(slowest.refused_p50_ms, 2)} ms at {slowest.body_bytes:,} B "
            f"(`/livez` with the same bytes: {num(slowest.livez_p50_ms, 2)} ms)",
            verdict(slowest.refused_p50_ms <= REFUSAL_MS),
        ],
        *(_hostile_targets(results.hostile) if results.hostile else []),
    ]


def _hostile_targets(row: HostileRow) -> list[Row]:
    """Issue 22: under slow bodies and realtime streams, plans answered and /readyz ready."""
    clients = f"{row.slow_bodies} slow bodies and {row.streams} realtime streams"
    plans = sum(row.plans.values())
    ready = sum(row.readyz.values())
    return [
        [
            f"`/v1/plan` on the demo map beside {clients}: 200, p99",
            f"all 200, <= {HOSTILE_P99_MS:g} ms",
            f"{row.plans.get(200, 0)} of {plans} 200, p99 {num(row.plan_p99_ms, 0)} ms",
            verdict(row.plans.get(200, 0) == plans > 0 and row.plan_p99_ms <= HOSTILE_P99_MS),
        ],
        [
            f"`/readyz` beside {clients}",
            "always 200",
            f"{row.readyz.get(200, 0)} of {ready} 200",
            verdict(row.readyz.get(200, 0) == ready > 0),
        ],
    ]


def overload_section(results: OverloadResults) -> list[str]:
    """Section 7: how the burst and the refusals were measured, and their tables."""
    return [
        "## 7. Bounded work under overload (issues 9 and 22)",
        "",
        "`python -m bench.run --only overload`, against one uvicorn worker in a subprocess on",
        "127.0.0.1 with 2 planning threads, a queue of 8 and a 10 s deadline. A burst opens",
        f"{results.burst.clients} connections first, then each sends the demo plan with the astar",
        "and apf baselines at once, while a probe in another process asks `/livez` every 20 ms;",
        f"{results.burst.bursts} bursts are sent one after the other and the latencies pooled. The",
        "clients are raw asyncio streams (an HTTP client library would measure itself too); the",
        "load generator shares the 2 cores with the server, so the latencies are an upper bound.",
        "The guard refuses a planning request at its headers when the queue is full (a refused",
        "request's body is never read); else it reads the body and only then takes the request's",
        "place, held until the answer is sent. The second table sends",
        "`POST /v1/plan` without a key (the service runs with one), bodies of 0 B up to the 8 MiB",
        "limit, beside `GET /livez` carrying the same bytes: time from the first byte sent to the",
        "last byte of the answer.",
        "",
        render(results.burst, results.refusals),
        "",
        *_hostile_section(results.hostile),
        "Hostile requests (memory and CPU bombs, the 20,000-sliver map, a 2 km maze, a batch of",
        "100 pairs) are an end-to-end test that prints its figures:",
        "`pytest tests/e2e/test_hostile_requests.py -s` (uvicorn under `RLIMIT_AS`); hostile",
        "clients (a disconnecting client, bodies that trickle in, streams that wait) are",
        "`tests/e2e/test_hostile_clients.py`'s.",
        "",
    ]


def _hostile_section(row: HostileRow | None) -> list[str]:
    """The issue-22 window: how it was measured, and its table (nothing if not measured)."""
    if row is None:
        return []
    return [
        f"Hostile clients (issue 22): for {row.window_s:.0f} s, with a 4 s deadline, 2 threads",
        f"and a queue of 8, {row.slow_bodies} connections (each from its own loopback address)",
        "send the headers of `POST /v1/plan` with `Content-Length: 100000` and then a byte every",
        f"5 s, and {row.streams} realtime streams of the README's flight wait between their",
        "events; a probe plans on the demo district one request after the other and another asks",
        "`/readyz` every 100 ms. A request holds a planning place only once its body has arrived,",
        "and a stream only while it makes its first plan; the CPU is the server's in the window.",
        "",
        render_hostile(row),
        "",
    ]
