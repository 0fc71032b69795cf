"""The replanning stream over real HTTP: the time from a request to its first ``plan`` event.

Each request is a ``POST /v1/replan/stream`` by ``map_id`` with lon/lat endpoints and movers
that cross the start-goal line (:func:`crossing_movers`); the figure is the time from sending it
to the end of the first ``plan`` event's data, beside that plan's own ``planning_ms``. The
client then closes the connection, which stops that simulation.
"""

from __future__ import annotations

import http.client
import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.common.service_process import REQUEST_TIMEOUT_S, Server
from bench.common.timing import median, percentile

__all__ = [
    "StreamRow",
    "crossing_movers",
    "measure_first_plan_event",
    "stream_bodies",
    "stream_row",
]

Point = tuple[float, float]


@dataclass(frozen=True)
class StreamRow:
    """``POST /v1/replan/stream`` on a registered map: time to the first ``plan`` event."""

    requests: int
    failed: int
    movers: int
    first_plan_ms: tuple[float, float, float]  # median, p90, max
    within_100ms: int
    planner_ms: tuple[float, float] = (math.nan, math.nan)  # the first plan's planning_ms


def crossing_movers(start: Point, goal: Point, count: int = 3) -> list[dict[str, Any]]:
    """Movers (local metres) that cross the start-goal line at 4 m/s, one after another.

    >>> [m["id"] for m in crossing_movers((0.0, 0.0), (100.0, 0.0), 2)]
    ['m0', 'm1']
    """
    direction = np.subtract(goal, start) / max(math.dist(start, goal), 1e-9)
    normal = np.array([-direction[1], direction[0]])
    movers = []
    for index in range(count):
        meet = np.asarray(start) + (index + 1) / (count + 1) * np.subtract(goal, start)
        begin = meet - 40.0 * normal
        movers.append(
            {
                "id": f"m{index}",
                "radius_m": 1.0,
                "t": 0.0,
                "position": begin.tolist(),
                "velocity": (4.0 * normal).tolist(),
            }
        )
    return movers


def _first_plan_ms(server: Server, body: bytes) -> tuple[float, float] | None:
    """One stream request: ms until the first ``plan`` event ends, and its ``planning_ms``."""
    conn = http.client.HTTPConnection(server.host, server.port, REQUEST_TIMEOUT_S)
    try:
        started = time.perf_counter()
        conn.request(
            "POST", "/v1/replan/stream", body=body, headers={"Content-Type": "application/json"}
        )
        response = conn.getresponse()
        if response.status != 200:
            return None
        event = None
        for _ in range(10_000):  # lines; the first event comes long before
            line = response.readline()
            if not line:
                return None
            text = line.decode().rstrip("\r\n")
            if text.startswith("event:"):
                event = text[6:].strip()
            elif text.startswith("data:") and event is not None and event != "plan":
                return None
            elif text.startswith("data:") and event == "plan":
                elapsed = (time.perf_counter() - started) * 1e3
                return elapsed, float(json.loads(text[5:])["plan"]["metrics"]["planning_ms"])
        return None
    finally:
        conn.close()  # the service stops the simulation when the client goes away


def measure_first_plan_event(
    server: Server, bodies: Sequence[bytes], warm: int = 2
) -> tuple[int, list[tuple[float, float]]]:
    """Each stream request's time to its first ``plan`` event and that plan's planner time.

    Returns (failed, [(latency ms, planning_ms)]).
    """
    for body in bodies[:warm]:
        _first_plan_ms(server, body)
    failed, samples = 0, []
    for body in bodies:
        elapsed = _first_plan_ms(server, body)
        if elapsed is None:
            failed += 1
        else:
            samples.append(elapsed)
    return failed, samples


def stream_bodies(
    map_id: str, frame: Any, local: Sequence[tuple[Point, Point]], movers: int
) -> list[bytes]:
    """Stream requests by map_id with lon/lat endpoints and movers (velocities in m/s)."""
    bodies = []
    for start, goal in local:
        tracks = crossing_movers(start, goal, movers)
        for track in tracks:
            lon, lat = frame.to_lonlat(
                np.array(track["position"][0]), np.array(track["position"][1])
            )
            track["position"] = [float(lon), float(lat)]
        ends = [frame.to_lonlat(np.array(p[0]), np.array(p[1])) for p in (start, goal)]
        body = {
            "map_id": map_id,
            "start": [float(v) for v in ends[0]],
            "goal": [float(v) for v in ends[1]],
            "moving_obstacles": tracks,
            "simulation": {"max_steps": 2_000},
        }
        bodies.append(json.dumps(body).encode())
    return bodies


def stream_row(
    requests: int, failed: int, movers: int, first_plan: Sequence[tuple[float, float]]
) -> StreamRow:
    """The row of the timed stream requests: (latency ms, planning_ms) of each that answered."""
    latencies = [ms for ms, _ in first_plan]
    planner = [ms for _, ms in first_plan]
    return StreamRow(
        requests=requests,
        failed=failed,
        movers=movers,
        first_plan_ms=(median(latencies), percentile(latencies, 90), max(latencies, default=0)),
        within_100ms=sum(ms <= 100.0 for ms in latencies),
        planner_ms=(median(planner), percentile(planner, 90)),
    )
