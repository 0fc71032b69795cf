"""BENCHMARKS.md section 7 and the issue-9 target rows: overload and refusals without a key."""

from __future__ import annotations

from bench.common.markdown import num, verdict
from bench.suites.overload import OverloadResults, render

__all__ = ["overload_section", "overload_targets"]

Row = list[str]
TARGET_MS = 50.0  # /livez p99 and the 503 answers, "64 concurrent heavy plans"
REFUSAL_MS = 10.0  # "answered 401 in <= 10 ms whatever its body"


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
    ]


def overload_section(results: OverloadResults) -> list[str]:
    """Section 7: how the burst and the refusals were measured, and their tables."""
    return [
        "## 7. Bounded work under overload (issue 9)",
        "",
        "`python -m bench.run --only overload`, against one uvicorn worker in a subprocess on",
        "127.0.0.1 with 2 planning threads, a queue of 8 and a 10 s deadline. A burst opens",
        f"{results.burst.clients} connections first, then each sends the demo plan with the astar",
        "and apf baselines at once, while a probe in another process asks `/livez` every 20 ms;",
        f"{results.burst.bursts} bursts are sent one after the other and the latencies pooled. The",
        "clients are raw asyncio streams (an HTTP client library would measure itself too); the",
        "load generator shares the 2 cores with the server, so the latencies are an upper bound.",
        "The guard takes each planning request's place in the queue at its headers and holds it",
        "until the answer is sent: a refused request's body is never read. The second table sends",
        "`POST /v1/plan` without a key (the service runs with one), bodies of 0 B up to the 8 MiB",
        "limit, beside `GET /livez` carrying the same bytes: time from the first byte sent to the",
        "last byte of the answer.",
        "",
        render(results.burst, results.refusals),
        "",
        "Hostile requests (memory and CPU bombs, the 20,000-sliver map, a 2 km maze, a batch of",
        "100 pairs, a disconnecting client) are an end-to-end test that prints its figures:",
        "`pytest tests/e2e/test_hostile_requests.py -s` (uvicorn under `RLIMIT_AS`).",
        "",
    ]
