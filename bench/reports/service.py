"""BENCHMARKS.md section 4 and the issue-3 target rows: the service over HTTP."""

from __future__ import annotations

from bench.common.markdown import num, table, verdict
from bench.reports.stream import stream_section, stream_target
from bench.suites.service import OverheadRow, ServiceResults
from bench.suites.throughput import SMALL_BOUNDS

__all__ = ["service_section", "service_targets"]


def service_targets(results: ServiceResults) -> list[str]:
    rows: list[list[str]] = []
    if results.overhead is not None:
        overhead = results.overhead
        failed = overhead.failed > 0
        rows.append(
            [
                "Warm POST /v1/plan on Hamburg 1 km2: HTTP overhead, median",
                "<= 5 ms",
                f"{num(overhead.overhead_ms[0])} ms"
                + (f" ({overhead.failed} requests failed)" if failed else ""),
                verdict(overhead.overhead_ms[0] <= 5.0 and not failed),
            ]
        )
    else:
        rows.append(
            [
                "Warm POST /v1/plan on Hamburg 1 km2: HTTP overhead, median",
                "<= 5 ms",
                f"not measured: {results.overhead_skipped}",
                "n/a",
            ]
        )
    rows.append(stream_target(results))
    two = [r for r in results.load if r.workers == 2]
    if two:
        row = two[0]
        errors = row.non_2xx + row.socket_errors
        rows.append(
            [
                "Throughput, 2 workers, 200 m x 200 m map (wrk): requests/s, p50 / p99",
                "reported, no errors",
                f"{num(row.requests_per_s, 0)} requests/s, {num(row.p50_ms, 1)} / "
                f"{num(row.p99_ms, 1)} ms, {errors} errors",
                verdict(errors == 0 and row.requests > 0),
            ]
        )
    else:
        rows.append(
            [
                "Throughput, 2 workers, 200 m x 200 m map",
                "reported, no errors",
                f"not measured: {results.load_skipped}",
                "n/a",
            ]
        )
    return ['## Targets (issue 3, "What it must reach")', ""] + table(
        ["target", "bar", "measured", "verdict"], rows
    )


def _pairs_sent(overhead: OverheadRow) -> str:
    """How many pairs were sent how often, as the sentence says it."""
    pairs = overhead.pairs or overhead.requests
    passes = overhead.requests // pairs if pairs else 1
    sent = (
        f"are sent as lon/lat by `map_id` in {passes} passes (each pair once per pass, "
        f"{overhead.requests} timed requests),"
        if passes > 1
        else "are sent as lon/lat by `map_id`,"
    )
    return (
        f"{pairs} seeded start-goal pairs (`sample_pairs`, anywhere in the largest free region) "
        + sent
    )


def service_section(results: ServiceResults) -> list[str]:
    lines = [
        "## 4. The service over HTTP",
        "",
        "`uvicorn service.main:app` runs in a subprocess on 127.0.0.1 (a free port, `--workers`",
        "as stated); every request goes over the loopback, nothing else is on the wire.",
        "",
        "### Overhead of a warm `POST /v1/plan`",
        "",
    ]
    overhead = results.overhead
    if overhead is None:
        lines += [f"Not measured: {results.overhead_skipped}.", ""]
    else:
        frame = (
            "the same frame and extent as the local build (checked: origin and bounds agree)"
            if overhead.frame_matches
            else "**a frame or extent that differs from the local build** (pairs still sent as "
            "lon/lat)"
        )
        lines += [
            f"One worker. The raw OpenStreetMap file of `{overhead.dataset}` is registered with "
            f'`POST /v1/maps` (`"only_buildings": true`; {overhead.obstacles} buildings, a 1 m '
            f"grid of {overhead.cells[0]} x {overhead.cells[1]} cells, "
            f"{num(overhead.register_ms, 0)} ms for the request); the service built it in "
            f"{frame}. {_pairs_sent(overhead)} "
            "one request at a time on a kept-alive connection (`astar_apf`, defaults), after 3 "
            "untimed warm-up requests. "
            "Latency is the client's wall time from sending the request to the last byte of the "
            "answer; the planner's time is the same request's `Server-Timing` `plan` (the "
            "whole planner call, exact metrics included); overhead = latency - planner time, "
            "per request: HTTP, validation, conversion to and from the map's frame, JSON.",
            "",
        ]
        lines += table(
            ["figure (ms)", "median", "p90"],
            [
                ["client latency", num(overhead.latency_ms[0]), num(overhead.latency_ms[1])],
                [
                    "planner (`Server-Timing: plan`)",
                    num(overhead.planner_ms[0]),
                    num(overhead.planner_ms[1]),
                ],
                ["overhead", num(overhead.overhead_ms[0]), num(overhead.overhead_ms[1])],
            ],
        )
        if overhead.failed:
            lines += [f"{overhead.failed} requests did not answer 200 and are left out.", ""]
    lines += stream_section(results)
    lines += ["### Throughput under load", ""]
    width = SMALL_BOUNDS[2] - SMALL_BOUNDS[0]
    height = SMALL_BOUNDS[3] - SMALL_BOUNDS[1]
    lines += [
        f"The demo district's {results.small_map_obstacles} buildings that lie inside its "
        f"south-west {width:g} m x {height:g} m, on a 1 m grid, registered once with "
        "`POST /v1/maps` (the workers share the state store; a worker that did not build it "
        f"builds it at its first plan). {results.small_map_pairs} seeded pairs in the open "
        "(clearance >= 6 m) are planned in turn by `map_id`; before the load, 8 requests per "
        "worker on fresh connections checked that each answers 200.",
        "",
    ]
    if not results.load:
        lines += [f"Not measured: {results.load_skipped}.", ""]
        return lines
    first = results.load[0]
    lines += [
        f"Load tool: {results.load_tool}, `wrk --latency -t {first.threads} -c "
        f"{first.connections} -d {first.duration_s:.0f}s` with a Lua script that POSTs the "
        "bodies in turn; the same load with 1 worker and with 2, one after the other. wrk runs "
        "on the same 2 cores as the service, so it takes a little of their time.",
        "",
    ]
    lines += table(
        [
            "workers",
            "requests",
            "requests/s",
            "p50 ms",
            "p99 ms",
            "non-2xx",
            "socket errors",
            "planner ms (median, unloaded)",
            "wrk connections per worker",
        ],
        [
            [
                str(r.workers),
                str(r.requests),
                num(r.requests_per_s, 0),
                num(r.p50_ms, 1),
                num(r.p99_ms, 1),
                str(r.non_2xx),
                str(r.socket_errors),
                num(r.planner_median_ms, 2),
                " / ".join(map(str, r.connections_per_worker)) or "n/a",
            ]
            for r in results.load
        ],
    )
    by_workers = {r.workers: r for r in results.load}
    if 1 in by_workers and 2 in by_workers and by_workers[1].requests_per_s > 0:
        scaling = by_workers[2].requests_per_s / by_workers[1].requests_per_s
        lines += [f"2 workers / 1 worker: {num(scaling, 2)} x the requests per second.", ""]
    lines += [
        "The last column counts wrk's connections held by each worker 2 s into the run "
        "(`/proc`; `bench/common/connection_spread.py`). uvicorn's workers share one listening "
        "socket "
        "and a kept-alive connection stays with the worker that accepted it, so a few "
        "connections opened together may all land on one worker, and a second worker then "
        "adds nothing: that is a property of the deployment (put a proxy that balances "
        "requests in front), not of the planner.",
        "",
    ]
    return lines
