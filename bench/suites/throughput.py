"""Throughput of the service under wrk: a slice of the demo district, 1 worker and then 2.

A 200 m x 200 m slice of the demo district (1 m grid) is registered, then ``wrk`` drives
``POST /v1/plan`` on a few rotating pairs for a fixed time with a fixed number of connections,
once with 1 worker and once with 2; beside each run, how wrk's connections spread over the
workers. When ``wrk`` is not installed, the measurement is skipped and says why.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from bench.common.connection_spread import connections_per_worker
from bench.common.service_process import (
    Server,
    call,
    parse_server_timing,
    plan_body,
    register_everywhere,
    start_server,
)
from bench.common.timing import median
from bench.scenarios.hamburg_pairs import sample_pairs
from planner import Obstacle, UAVConfig, build_map, demo_city

__all__ = ["LoadRow", "Throughput", "measure_throughput", "parse_wrk", "run_wrk", "small_map"]

SMALL_BOUNDS = (0.0, 0.0, 200.0, 200.0)
Point = tuple[float, float]
Log = Callable[[str], None]


@dataclass(frozen=True)
class LoadRow:
    """One ``wrk`` run against the service with a given number of workers."""

    workers: int
    connections: int
    threads: int
    duration_s: float
    requests: int
    requests_per_s: float
    p50_ms: float
    p99_ms: float
    non_2xx: int
    socket_errors: int
    planner_median_ms: float = math.nan  # the planner's time on these pairs, before the load
    connections_per_worker: tuple[int, ...] = ()  # wrk's connections held by each worker


def small_map() -> tuple[dict[str, Any], list[shapely.Geometry]]:
    """The demo district's buildings that lie inside its south-west 200 m x 200 m, as a map."""
    area = shapely.box(*SMALL_BOUNDS)
    obstacles, shapes = [], []
    for obstacle in demo_city():
        if not obstacle.geometry.within(area):
            continue
        for index, part in enumerate(shapely.get_parts(obstacle.geometry)):
            ring = np.asarray(part.exterior.coords)[:-1].tolist()
            holes = [np.asarray(h.coords)[:-1].tolist() for h in part.interiors]
            name = f"{obstacle.id}-{index}"
            obstacles.append(
                {"id": name, "kind": obstacle.kind.value, "polygon": ring, "holes": holes}
            )
            shapes.append(part)
    body = {"bounds": list(SMALL_BOUNDS), "resolution_m": 1.0, "obstacles": obstacles}
    return body, shapes


def _lua_script(bodies: Sequence[bytes]) -> str:
    """A wrk script: POST the bodies in turn; at the end, one JSON line of the figures."""
    quoted = ",\n  ".join(json.dumps(b.decode()) for b in bodies)
    return f"""\
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local bodies = {{
  {quoted}
}}
local n = 0
request = function()
  n = n % #bodies + 1
  return wrk.format(nil, "/v1/plan", nil, bodies[n])
end
done = function(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    'SKYROUTE {{"requests": %d, "duration_us": %d, "p50_us": %d, "p99_us": %d, ' ..
    '"connect": %d, "read": %d, "write": %d, "timeout": %d, "status": %d}}\\n',
    summary.requests, summary.duration, latency:percentile(50), latency:percentile(99),
    e.connect, e.read, e.write, e.timeout, e.status))
end
"""


def parse_wrk(output: str, workers: int, connections: int, threads: int) -> LoadRow:
    r"""The figures of one wrk run from its output (the script's JSON line, and wrk's own).

    >>> text = (
    ...     "  Non-2xx or 3xx responses: 3\n"
    ...     'SKYROUTE {"requests": 200, "duration_us": 2000000, "p50_us": 1500, '
    ...     '"p99_us": 9000, "connect": 0, "read": 1, "write": 0, "timeout": 0, "status": 3}\n'
    ... )
    >>> row = parse_wrk(text, 2, 8, 2)
    >>> row.requests_per_s, row.p50_ms, row.p99_ms, row.non_2xx, row.socket_errors
    (100.0, 1.5, 9.0, 3, 1)
    """
    line = re.search(r"^SKYROUTE (\{.*\})$", output, re.MULTILINE)
    if line is None:
        raise RuntimeError(f"wrk gave no figures: {output[-1000:]}")
    figures = json.loads(line.group(1))
    non_2xx = re.search(r"Non-2xx or 3xx responses:\s*(\d+)", output)
    duration_s = figures["duration_us"] / 1e6
    return LoadRow(
        workers=workers,
        connections=connections,
        threads=threads,
        duration_s=duration_s,
        requests=figures["requests"],
        requests_per_s=figures["requests"] / duration_s if duration_s > 0 else math.nan,
        p50_ms=figures["p50_us"] / 1e3,
        p99_ms=figures["p99_us"] / 1e3,
        non_2xx=int(non_2xx.group(1)) if non_2xx else 0,
        socket_errors=sum(figures[k] for k in ("connect", "read", "write", "timeout")),
    )


def run_wrk(
    server: Server,
    bodies: Sequence[bytes],
    *,
    duration_s: int,
    connections: int,
    threads: int,
    wrk: str = "wrk",
) -> LoadRow:
    """Drive ``POST /v1/plan`` with wrk for ``duration_s`` seconds (a hard timeout beside)."""
    with tempfile.TemporaryDirectory(prefix="skyroute-wrk-") as folder:
        script = Path(folder) / "plan.lua"
        script.write_text(_lua_script(bodies))
        command = [
            wrk,
            "--latency",
            "--timeout",
            "10s",
            "-t",
            str(threads),
            "-c",
            str(connections),
            "-d",
            f"{duration_s}s",
            "-s",
            str(script),
            f"http://{server.host}:{server.port}",
        ]
        with subprocess.Popen(
            command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        ) as load:
            time.sleep(min(2.0, duration_s / 4))  # wrk has opened its connections by then
            spread = connections_per_worker(server.pid, server.port) if server.pid else ()
            try:
                stdout, stderr = load.communicate(timeout=duration_s + 30)
            except subprocess.TimeoutExpired:
                load.kill()
                raise
    if load.returncode != 0:
        raise RuntimeError(f"wrk failed ({load.returncode}): {stderr[-1000:]}")
    row = parse_wrk(stdout, server.workers, connections, threads)
    return replace(row, connections_per_worker=spread)


def _check_plans(server: Server, bodies: Sequence[bytes], tries: int) -> list[float]:
    """Every body plans (200) on fresh connections, so on every worker; the planner times."""
    planner_ms = []
    for attempt in range(tries):
        body = bodies[attempt % len(bodies)]
        status, headers, content = call(server, "POST", "/v1/plan", body)
        if status != 200:
            raise RuntimeError(f"a load-test plan answered {status}: {content[:500]!r}")
        planner_ms.append(parse_server_timing(headers.get("server-timing", "")).get("plan", 0.0))
    return planner_ms


def _throughput(
    bodies_for: Callable[[str], list[bytes]],
    map_body: dict[str, Any],
    *,
    duration_s: int,
    connections: int,
    threads: int,
    wrk: str,
    log: Log,
) -> list[LoadRow]:
    rows = []
    for workers in (1, 2):
        with start_server(workers=workers) as server:
            summary = register_everywhere(server, map_body)
            bodies = bodies_for(summary["map_id"])
            planner_ms = _check_plans(server, bodies, tries=8 * workers)
            row = run_wrk(
                server,
                bodies,
                duration_s=duration_s,
                connections=connections,
                threads=threads,
                wrk=wrk,
            )
        log(f"service: wrk, {workers} worker(s): {row.requests_per_s:.0f} requests/s")
        rows.append(replace(row, planner_median_ms=median(planner_ms)))
    return rows


def _wrk_version(wrk: str) -> str:
    try:
        done = subprocess.run([wrk, "--version"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "wrk"
    first = (done.stdout or done.stderr).strip().splitlines()
    return " ".join(first[0].split()[:2]) if first else "wrk"


def _small_pairs(
    shapes: Sequence[shapely.Geometry], count: int, seed: int
) -> list[tuple[Point, Point]]:
    obstacles = [Obstacle(f"o{i}", shape) for i, shape in enumerate(shapes)]
    city = build_map(obstacles, bounds=SMALL_BOUNDS, resolution=1.0)
    required = UAVConfig().required_clearance_m
    return sample_pairs(city, count, seed, required_m=required, open_space=True)


@dataclass(frozen=True)
class Throughput:
    """The wrk runs (empty if skipped, with the reason), the tool, and the map's size."""

    load: list[LoadRow] = field(default_factory=list)
    skipped: str | None = None
    tool: str = "wrk"
    small_map_obstacles: int = 0
    small_map_pairs: int = 0


def measure_throughput(
    *, seed: int, pairs: int, duration_s: int, connections: int, threads: int, log: Log
) -> Throughput:
    """Wrk against 1 worker and then 2 on the small map's ``pairs`` seeded pairs."""
    map_body, shapes = small_map()
    local_pairs = _small_pairs(shapes, pairs, seed)
    sizes = {"small_map_obstacles": len(shapes), "small_map_pairs": len(local_pairs)}
    wrk = shutil.which("wrk")
    if wrk is None:
        skipped = "wrk is not installed (Debian: apt-get install wrk); throughput not measured"
        log(f"service: {skipped}")
        return Throughput(skipped=skipped, **sizes)

    def bodies_for(map_id: str) -> list[bytes]:
        return [plan_body(map_id, start, goal) for start, goal in local_pairs]

    load = _throughput(
        bodies_for,
        map_body,
        duration_s=duration_s,
        connections=connections,
        threads=threads,
        wrk=wrk,
        log=log,
    )
    return Throughput(load, None, _wrk_version(wrk), **sizes)
