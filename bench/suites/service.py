"""The service over real HTTP: per-request overhead on Hamburg, and throughput under load.

Three measurements, made in one run against ``uvicorn service.main:app`` started in a
subprocess on 127.0.0.1 (:mod:`bench.common.service_process`; nothing leaves the loopback):

- **Overhead.** One worker; the raw OpenStreetMap file of Hamburg 1 km2 is registered through
  ``POST /v1/maps`` (``only_buildings``), then seeded start-goal pairs (drawn on the same map
  built locally, sent as lon/lat) are planned one by one on a kept-alive connection. For each
  request the client's wall time is set against the planner's own time for that same request,
  read from the response's ``Server-Timing`` header (``plan``: the whole planner call, exact
  metrics included); the difference is what HTTP, validation, conversion and JSON cost.
- **First plan event.** On the same registered Hamburg map, each pair is sent as a
  ``POST /v1/replan/stream`` (with three movers crossing its start-goal line, as lon/lat and
  m/s); the time from sending the request to the end of the first ``plan`` event's data is the
  figure (:mod:`bench.suites.service_stream`). The client then closes the connection, which stops
  that simulation.
- **Throughput.** ``wrk`` against 1 worker and then 2 on a slice of the demo district
  (:mod:`bench.suites.throughput`).
"""

from __future__ import annotations

import http.client
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.common.datasets import HAMBURG_DATASETS, Footprints, load_footprints
from bench.common.service_process import (
    REQUEST_TIMEOUT_S,
    Server,
    call,
    parse_server_timing,
    plan_body,
    register_everywhere,
    start_server,
)
from bench.common.timing import median, percentile
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.service_stream import (
    StreamRow,
    measure_first_plan_event,
    stream_bodies,
    stream_row,
)
from bench.suites.throughput import LoadRow, measure_throughput
from planner import UAVConfig, build_map

__all__ = [
    "OverheadRow",
    "ServiceResults",
    "ServiceRun",
    "measure_overhead",
    "run",
]

Point = tuple[float, float]
OVERHEAD_DATASET = "hamburg_1km2"
Log = Callable[[str], None]


@dataclass(frozen=True)
class OverheadRow:
    """Warm ``POST /v1/plan`` requests one at a time: client latency, planner time, overhead."""

    dataset: str
    cells: tuple[int, int]
    obstacles: int
    frame_matches: bool
    register_ms: float
    requests: int
    failed: int
    latency_ms: tuple[float, float]  # median, p90
    planner_ms: tuple[float, float]
    overhead_ms: tuple[float, float]
    pairs: int = 0  # the timed requests are each pair's, over one or more passes


@dataclass(frozen=True)
class ServiceResults:
    """Everything the service suite measured, and why a part was skipped (None if it ran)."""

    overhead: OverheadRow | None
    overhead_skipped: str | None
    load: list[LoadRow]
    load_skipped: str | None
    load_tool: str
    small_map_obstacles: int
    small_map_pairs: int
    stream: StreamRow | None = None


def timed_plan(
    server: Server, body: bytes, conn: http.client.HTTPConnection | None = None
) -> tuple[float, float, bytes] | None:
    """One ``POST /v1/plan``: (client latency ms, ``Server-Timing`` plan ms, body), or None.

    None when the answer is not 200 or carries no ``plan`` timing.
    """
    started = time.perf_counter()
    status, headers, content = call(server, "POST", "/v1/plan", body, conn)
    latency = (time.perf_counter() - started) * 1e3
    timing = parse_server_timing(headers.get("server-timing", ""))
    if status != 200 or "plan" not in timing:
        return None
    return latency, timing["plan"], content


def measure_overhead(
    server: Server,
    map_id: str,
    pairs: Sequence[tuple[Point, Point]],
    warm: int = 3,
    passes: int = 1,
) -> tuple[int, list[tuple[float, float]]]:
    """Plan each pair on one kept-alive connection; (failed, [(latency ms, planner ms)]).

    The first ``warm`` pairs are planned once untimed first (connection, map fields, kernels);
    then every pair ``passes`` times, one pass over all pairs after the other.
    """
    bodies = [plan_body(map_id, start, goal) for start, goal in pairs]
    conn = http.client.HTTPConnection(server.host, server.port, REQUEST_TIMEOUT_S)
    failed, samples = 0, []
    try:
        for body in bodies[:warm]:
            call(server, "POST", "/v1/plan", body, conn)
        for body in bodies * passes:
            timed = timed_plan(server, body, conn)
            if timed is None:
                failed += 1
                continue
            samples.append((timed[0], timed[1]))
    finally:
        conn.close()
    return failed, samples


@dataclass(frozen=True)
class HamburgRequests:
    """What the overhead measurement sends: the map to register and the pairs, in lon/lat."""

    footprints: Footprints
    map_body: dict[str, Any]
    local_pairs: list[tuple[Point, Point]]
    lonlat_pairs: list[tuple[Point, Point]]


def hamburg_requests(root: Path, pairs: int, seed: int) -> HamburgRequests:
    """The raw Hamburg 1 km2 file as a map body, and ``pairs`` seeded pairs on its local build."""
    footprints = load_footprints(root, OVERHEAD_DATASET)
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    required = UAVConfig().required_clearance_m
    local = sample_pairs(city, pairs, seed, required_m=required, open_space=False)
    flat = np.array([point for pair in local for point in pair])
    lon, lat = footprints.frame.to_lonlat(flat[:, 0], flat[:, 1])
    points = [(float(x), float(y)) for x, y in zip(lon, lat, strict=True)]
    lonlat_pairs = list(zip(points[0::2], points[1::2], strict=True))
    raw = json.loads((root / HAMBURG_DATASETS[OVERHEAD_DATASET]).read_text())
    return HamburgRequests(footprints, {**raw, "only_buildings": True}, local, lonlat_pairs)


def _hamburg_overhead(
    root: Path, pairs: int, passes: int, seed: int, log: Log
) -> tuple[OverheadRow, StreamRow]:
    requests = hamburg_requests(root, pairs, seed)
    footprints, local = requests.footprints, requests.local_pairs
    with start_server(workers=1) as server:
        started = time.perf_counter()
        summary = register_everywhere(server, requests.map_body)
        register_ms = (time.perf_counter() - started) * 1e3
        origin = summary.get("origin") or {}
        frame_matches = bool(
            math.isclose(origin.get("lon", math.nan), footprints.frame.lon, abs_tol=1e-12)
            and math.isclose(origin.get("lat", math.nan), footprints.frame.lat, abs_tol=1e-12)
            and np.allclose(summary["bounds_m"], footprints.bounds, atol=1e-6)
        )
        log(f"service: Hamburg registered in {register_ms:.0f} ms (frame matches: {frame_matches})")
        lonlat = requests.lonlat_pairs
        failed, samples = measure_overhead(server, summary["map_id"], lonlat, passes=passes)
        movers = 3
        bodies = stream_bodies(summary["map_id"], footprints.frame, local, movers)
        stream_failed, first_plan = measure_first_plan_event(server, bodies)
    log(f"service: {len(samples)} Hamburg plans timed over HTTP ({failed} failed)")
    log(f"service: {len(first_plan)} first plan events timed ({stream_failed} failed)")
    stream = stream_row(len(bodies), stream_failed, movers, first_plan)
    latency = [s[0] for s in samples]
    planner = [s[1] for s in samples]
    overhead = [a - b for a, b in samples]
    grid = summary["grid"]
    row = OverheadRow(
        dataset=OVERHEAD_DATASET,
        cells=(int(grid["rows"]), int(grid["cols"])),
        obstacles=int(summary["obstacle_count"]),
        frame_matches=frame_matches,
        register_ms=register_ms,
        requests=len(lonlat) * passes,
        failed=failed,
        latency_ms=(median(latency), percentile(latency, 90)),
        planner_ms=(median(planner), percentile(planner, 90)),
        overhead_ms=(median(overhead), percentile(overhead, 90)),
        pairs=len(lonlat),
    )
    return row, stream


@dataclass(frozen=True)
class ServiceRun:
    """How the service suite runs.

    The overhead is timed on ``passes`` passes over the ``pairs`` Hamburg pairs (each pair once
    per pass), so that its median spans a few seconds of the machine rather than one; the load
    plans ``load_pairs`` pairs for ``duration_s`` with ``connections`` on ``threads``.
    """

    seed: int = 11
    pairs: int = 60
    passes: int = 3
    load_pairs: int = 4
    duration_s: int = 20
    connections: int = 8
    threads: int = 2


QUICK_SERVICE = ServiceRun(pairs=10, passes=1, duration_s=5)


def run(
    root: Path | None,
    *,
    quick: bool = False,
    options: ServiceRun | None = None,
    log: Log = lambda message: None,
) -> ServiceResults:
    """The whole service suite; ``quick`` plans 10 Hamburg pairs once and loads for 5 s."""
    options = options or (QUICK_SERVICE if quick else ServiceRun())
    overhead, overhead_skipped, stream = None, None, None
    if root is None:
        overhead_skipped = "the benchmark data (Hamburg footprints) was not found"
    else:
        overhead, stream = _hamburg_overhead(root, options.pairs, options.passes, options.seed, log)
    throughput = measure_throughput(
        seed=options.seed,
        pairs=options.load_pairs,
        duration_s=options.duration_s,
        connections=options.connections,
        threads=options.threads,
        log=log,
    )
    return ServiceResults(
        overhead=overhead,
        overhead_skipped=overhead_skipped,
        load=throughput.load,
        load_skipped=throughput.skipped,
        load_tool=throughput.tool,
        small_map_obstacles=throughput.small_map_obstacles,
        small_map_pairs=throughput.small_map_pairs,
        stream=stream,
    )
