"""The service over real HTTP: per-request overhead on Hamburg, and throughput under load.

Two measurements, made side by side in one run against ``uvicorn service.main:app`` started in
a subprocess on 127.0.0.1 (a free port; nothing leaves the loopback):

- **Overhead.** One worker; the raw OpenStreetMap file of Hamburg 1 km2 is registered through
  ``POST /v1/maps`` (``only_buildings``), then seeded start-goal pairs (drawn on the same map
  built locally, sent as lon/lat) are planned one by one on a kept-alive connection. For each
  request the client's wall time is set against the planner's own time for that same request,
  read from the response's ``Server-Timing`` header (``plan``: the whole planner call, exact
  metrics included); the difference is what HTTP, validation, conversion and JSON cost.
- **First plan event.** On the same registered Hamburg map, each pair is sent as a
  ``POST /v1/replan/stream`` (with three movers crossing its start-goal line, as lon/lat and
  m/s); the time from sending the request to the end of the first ``plan`` event's data is the
  figure. The client then closes the connection, which stops that simulation.
- **Throughput.** A 200 m x 200 m slice of the demo district (1 m grid) is registered on every
  worker, then ``wrk`` drives ``POST /v1/plan`` on a few rotating pairs for a fixed time with a
  fixed number of connections, once with 1 worker and once with 2. When ``wrk`` is not
  installed, that part is skipped and the report says so.
"""

from __future__ import annotations

import http.client
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from bench.connection_spread import connections_per_worker
from bench.datasets import HAMBURG_DATASETS, load_footprints
from bench.hamburg_suite import sample_pairs
from bench.timing import median, percentile
from planner import Obstacle, UAVConfig, build_map
from planner.demo_city import demo_city

__all__ = [
    "LoadRow",
    "OverheadRow",
    "Server",
    "ServiceResults",
    "StreamRow",
    "crossing_movers",
    "measure_first_plan_event",
    "measure_overhead",
    "parse_server_timing",
    "parse_wrk",
    "register_everywhere",
    "run",
    "run_wrk",
    "small_map",
    "start_server",
]

HOST = "127.0.0.1"
STARTUP_TIMEOUT_S = 120.0  # a cold numba cache compiles every kernel before /readyz
REQUEST_TIMEOUT_S = 60.0
SMALL_BOUNDS = (0.0, 0.0, 200.0, 200.0)
Point = tuple[float, float]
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


@dataclass(frozen=True)
class StreamRow:
    """``POST /v1/replan/stream`` on a registered map: time to the first ``plan`` event."""

    requests: int
    failed: int
    movers: int
    first_plan_ms: tuple[float, float, float]  # median, p90, max
    within_100ms: int
    planner_ms: tuple[float, float] = (math.nan, math.nan)  # the first plan's planning_ms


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


@dataclass(frozen=True)
class Server:
    """A running service: its base address, worker count and (once started) the server's pid."""

    host: str
    port: int
    workers: int
    pid: int = 0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind((HOST, 0))
        return int(probe.getsockname()[1])


def _call(
    server: Server,
    method: str,
    path: str,
    body: bytes | None = None,
    connection: http.client.HTTPConnection | None = None,
) -> tuple[int, dict[str, str], bytes]:
    """One request; on a fresh connection unless one is given (fresh ones spread over workers)."""
    own = connection is None
    conn = connection or http.client.HTTPConnection(server.host, server.port, REQUEST_TIMEOUT_S)
    try:
        headers = {"Content-Type": "application/json"} if body is not None else {}
        conn.request(method, path, body=body, headers=headers)
        response = conn.getresponse()
        content = response.read()
        return response.status, {k.lower(): v for k, v in response.getheaders()}, content
    finally:
        if own:
            conn.close()


def _wait_ready(server: Server, process: subprocess.Popen[bytes], log_path: Path) -> None:
    """Until /readyz answers 200 on a few fresh connections in a row (so on every worker)."""
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    streak = 0
    while streak < 4 * server.workers:
        if process.poll() is not None:
            tail = log_path.read_text(errors="replace")[-2000:]
            raise RuntimeError(f"the service exited with {process.returncode}: {tail}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"the service was not ready within {STARTUP_TIMEOUT_S:.0f} s")
        try:
            status, _, _ = _call(server, "GET", "/readyz")
        except OSError:
            status = 0
        streak = streak + 1 if status == 200 else 0
        if status != 200:
            time.sleep(0.1)


def _stop(process: subprocess.Popen[bytes]) -> None:
    if process.poll() is not None:
        return
    process.send_signal(signal.SIGTERM)
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)  # its own session: only the server and workers
        process.wait(timeout=10)


@contextmanager
def start_server(workers: int = 1, env: Mapping[str, str] | None = None) -> Iterator[Server]:
    """Run ``uvicorn service.main:app`` on 127.0.0.1 (a free port) until the block ends."""
    server = Server(HOST, _free_port(), workers)
    command = [
        sys.executable, "-m", "uvicorn", "service.main:app", "--host", HOST,
        "--port", str(server.port), "--workers", str(workers), "--log-level", "warning",
    ]  # fmt: skip
    environment = {**os.environ, "SKYROUTE_API_KEYS": "", **(env or {})}
    with tempfile.TemporaryDirectory(prefix="skyroute-bench-") as folder:
        log_path = Path(folder) / "server.log"
        with log_path.open("wb") as log_file:
            process = subprocess.Popen(
                command,
                env=environment,
                cwd=Path(__file__).resolve().parent.parent,
                stdout=log_file,
                stderr=subprocess.STDOUT,
                start_new_session=True,
            )
            server = replace(server, pid=process.pid)
            try:
                _wait_ready(server, process, log_path)
                yield server
            finally:
                _stop(process)


def register_everywhere(server: Server, map_body: Any, attempts: int = 200) -> dict[str, Any]:
    """POST the map on fresh connections until every worker has built it (201 once each).

    Each worker keeps its own cache, and a registration reaches one of them; 201 means built
    now, 200 already known, so ``workers`` answers of 201 mean every worker holds the map. Since
    the workers share a state store, a worker may answer 200 for a map another one registered
    (it builds it at its first plan): a 200 after the first 201 ends the loop too, and the
    caller's warm-up plans build it in the other workers.
    """
    document = json.dumps(map_body).encode()
    built = 0
    summary: dict[str, Any] = {}
    for _ in range(attempts):
        status, _, content = _call(server, "POST", "/v1/maps", document)
        if status not in (200, 201):
            raise RuntimeError(f"POST /v1/maps answered {status}: {content[:500]!r}")
        summary = json.loads(content)
        built += status == 201
        if built >= server.workers or (built and status == 200):
            return summary
    raise RuntimeError(f"the map reached {built} of {server.workers} workers in {attempts} tries")


def parse_server_timing(header: str) -> dict[str, float]:
    """Durations (ms) by metric name from a ``Server-Timing`` header.

    >>> parse_server_timing('plan;dur=12.5;desc="planner call", search;dur=3.0')
    {'plan': 12.5, 'search': 3.0}
    """
    found = {}
    for metric in header.split(","):
        name, *params = (part.strip() for part in metric.split(";"))
        for param in params:
            if param.startswith("dur="):
                found[name] = float(param[4:])
    return found


def _plan_body(map_id: str, start: Point, goal: Point) -> bytes:
    return json.dumps({"map_id": map_id, "start": list(start), "goal": list(goal)}).encode()


def measure_overhead(
    server: Server, map_id: str, pairs: Sequence[tuple[Point, Point]], warm: int = 3
) -> tuple[int, list[tuple[float, float]]]:
    """Plan each pair on one kept-alive connection; (failed, [(latency ms, planner ms)]).

    The first ``warm`` pairs are planned once untimed first (connection, map fields, kernels).
    """
    bodies = [_plan_body(map_id, start, goal) for start, goal in pairs]
    conn = http.client.HTTPConnection(server.host, server.port, REQUEST_TIMEOUT_S)
    failed, samples = 0, []
    try:
        for body in bodies[:warm]:
            _call(server, "POST", "/v1/plan", body, conn)
        for body in bodies:
            started = time.perf_counter()
            status, headers, _ = _call(server, "POST", "/v1/plan", body, conn)
            latency = (time.perf_counter() - started) * 1e3
            timing = parse_server_timing(headers.get("server-timing", ""))
            if status != 200 or "plan" not in timing:
                failed += 1
                continue
            samples.append((latency, timing["plan"]))
    finally:
        conn.close()
    return failed, samples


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
            {"id": f"m{index}", "radius_m": 1.0, "t": 0.0, "position": begin.tolist(),
             "velocity": (4.0 * normal).tolist()}
        )  # fmt: skip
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


def _stream_bodies(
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


def _hamburg_overhead(root: Path, pairs: int, seed: int, log: Log) -> tuple[OverheadRow, StreamRow]:
    dataset = "hamburg_1km2"
    footprints = load_footprints(root, dataset)
    city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
    required = UAVConfig().required_clearance_m
    local = sample_pairs(city, pairs, seed, required_m=required, open_space=False)
    flat = np.array([point for pair in local for point in pair])
    lon, lat = footprints.frame.to_lonlat(flat[:, 0], flat[:, 1])
    points = [(float(x), float(y)) for x, y in zip(lon, lat, strict=True)]
    lonlat_pairs = list(zip(points[0::2], points[1::2], strict=True))
    raw = json.loads((root / HAMBURG_DATASETS[dataset]).read_text())
    map_body = {**raw, "only_buildings": True}
    with start_server(workers=1) as server:
        started = time.perf_counter()
        summary = register_everywhere(server, map_body)
        register_ms = (time.perf_counter() - started) * 1e3
        origin = summary.get("origin") or {}
        frame_matches = bool(
            math.isclose(origin.get("lon", math.nan), footprints.frame.lon, abs_tol=1e-12)
            and math.isclose(origin.get("lat", math.nan), footprints.frame.lat, abs_tol=1e-12)
            and np.allclose(summary["bounds_m"], footprints.bounds, atol=1e-6)
        )
        log(f"service: Hamburg registered in {register_ms:.0f} ms (frame matches: {frame_matches})")
        failed, samples = measure_overhead(server, summary["map_id"], lonlat_pairs)
        movers = 3
        bodies = _stream_bodies(summary["map_id"], footprints.frame, local, movers)
        stream_failed, first_plan = measure_first_plan_event(server, bodies)
    log(f"service: {len(samples)} Hamburg plans timed over HTTP ({failed} failed)")
    log(f"service: {len(first_plan)} first plan events timed ({stream_failed} failed)")
    latencies = [ms for ms, _ in first_plan]
    planner = [ms for _, ms in first_plan]
    stream = StreamRow(
        requests=len(bodies),
        failed=stream_failed,
        movers=movers,
        first_plan_ms=(median(latencies), percentile(latencies, 90), max(latencies, default=0)),
        within_100ms=sum(ms <= 100.0 for ms in latencies),
        planner_ms=(median(planner), percentile(planner, 90)),
    )
    latency = [s[0] for s in samples]
    planner = [s[1] for s in samples]
    overhead = [a - b for a, b in samples]
    grid = summary["grid"]
    row = OverheadRow(
        dataset=dataset,
        cells=(int(grid["rows"]), int(grid["cols"])),
        obstacles=int(summary["obstacle_count"]),
        frame_matches=frame_matches,
        register_ms=register_ms,
        requests=len(lonlat_pairs),
        failed=failed,
        latency_ms=(median(latency), percentile(latency, 90)),
        planner_ms=(median(planner), percentile(planner, 90)),
        overhead_ms=(median(overhead), percentile(overhead, 90)),
    )
    return row, stream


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
            wrk, "--latency", "--timeout", "10s", "-t", str(threads), "-c", str(connections),
            "-d", f"{duration_s}s", "-s", str(script), f"http://{server.host}:{server.port}",
        ]  # fmt: skip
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
        status, headers, content = _call(server, "POST", "/v1/plan", body)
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
                server, bodies, duration_s=duration_s, connections=connections, threads=threads,
                wrk=wrk,
            )  # fmt: skip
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


def run(
    root: Path | None,
    *,
    quick: bool = False,
    seed: int = 11,
    pairs: int = 60,
    load_pairs: int = 4,
    duration_s: int = 20,
    connections: int = 8,
    threads: int = 2,
    log: Log = lambda message: None,
) -> ServiceResults:
    """The whole service suite; ``quick`` plans 10 Hamburg pairs and loads for 5 s."""
    if quick:
        pairs, duration_s = 10, 5
    overhead, overhead_skipped, stream = None, None, None
    if root is None:
        overhead_skipped = "the benchmark data (Hamburg footprints) was not found"
    else:
        overhead, stream = _hamburg_overhead(root, pairs, seed, log)
    map_body, shapes = small_map()
    local_pairs = _small_pairs(shapes, load_pairs, seed)

    def bodies_for(map_id: str) -> list[bytes]:
        return [_plan_body(map_id, start, goal) for start, goal in local_pairs]

    wrk = shutil.which("wrk")
    load: list[LoadRow] = []
    load_skipped, tool = None, "wrk"
    if wrk is None:
        load_skipped = "wrk is not installed (Debian: apt-get install wrk); throughput not measured"
        log(f"service: {load_skipped}")
    else:
        tool = _wrk_version(wrk)
        load = _throughput(
            bodies_for, map_body, duration_s=duration_s, connections=connections,
            threads=threads, wrk=wrk, log=log,
        )  # fmt: skip
    return ServiceResults(
        overhead=overhead,
        overhead_skipped=overhead_skipped,
        load=load,
        load_skipped=load_skipped,
        load_tool=tool,
        small_map_obstacles=len(shapes),
        small_map_pairs=len(local_pairs),
        stream=stream,
    )
