"""A city over HTTP: registered gzip once, then concurrent city plans on 2 workers.

::

    python -m bench.suites.city_service              # the 8.6 km city, 10 plans at once
    python -m bench.suites.city_service --quick      # a 4 km city, 4 plans at once

uvicorn with 2 workers on 127.0.0.1; the mirrored Hamburg city (:mod:`bench.scenarios.
mirrored_city`) is sent as a local map, gzip, to ``POST /v1/maps`` (its registration is timed);
a round of warm-up flights gives each worker the kernels; then N flights of 6-10 km are sent at
once, each on its own connection, twice (the second round meets the windows the first built).
Reported: answers by status, each plan's time against its deadline, and each worker's RSS
(from /proc) against the window budget plus 512 MiB: idle, after the rounds, and its peak
during the rounds (VmHWM, reset once the city is registered: ``n/a`` where /proc does not allow
the reset). Prints Markdown.
"""

from __future__ import annotations

import argparse
import gzip
import http.client
import json
import math
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from bench.common.connection_spread import worker_pids
from bench.common.datasets import load_footprints, needed_data_root
from bench.common.markdown import num, table
from bench.common.service_process import Server, plan_body, start_server
from bench.common.timing import median
from bench.scenarios.mirrored_city import city_pairs, mirrored_city
from bench.suites.city import DISTRICT, _district_points

__all__ = ["main"]

DEADLINE_S = 30.0
WINDOW_BYTES = 1024 * 1024 * 1024


def _post(
    server: Server, path: str, body: bytes, headers: dict[str, str]
) -> tuple[int, bytes, float]:
    started = time.perf_counter()
    conn = http.client.HTTPConnection(server.host, server.port, timeout=600)
    try:
        conn.request("POST", path, body=body, headers=headers)
        response = conn.getresponse()
        return response.status, response.read(), time.perf_counter() - started
    finally:
        conn.close()


def _rss_mib(pid: int, field: str = "VmRSS") -> float:
    """A process's resident memory (``VmRSS``) or its peak since the last reset (``VmHWM``)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(f"{field}:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _reset_peak(pid: int) -> bool:
    """Start the process's peak RSS (VmHWM) afresh (``clear_refs`` 5); False where not allowed."""
    try:
        Path(f"/proc/{pid}/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def _round(server: Server, map_id: str, pairs, workers: int) -> list[tuple[int, float]]:  # type: ignore[no-untyped-def]
    headers = {"Content-Type": "application/json"}
    with ThreadPoolExecutor(len(pairs)) as pool:
        answers = pool.map(
            lambda pair: _post(server, "/v1/plan", plan_body(map_id, *pair), headers), pairs
        )
        return [(status, seconds) for status, _, seconds in answers]


def measure(root: Path, side_km: float, flights: int, length_m: tuple[float, float]) -> list[str]:
    district = load_footprints(root, DISTRICT)
    city = mirrored_city(district, side_km)
    body = {
        "bounds": list(city.bounds),
        "obstacles": [
            {"id": o.id, "polygon": [list(p) for p in o.geometry.exterior.coords[:-1]]}
            for o in city.obstacles
            if o.geometry.geom_type == "Polygon"
        ],
    }
    raw = json.dumps(body).encode()
    packed = gzip.compress(raw, compresslevel=6)
    pairs = city_pairs(city, _district_points(district, 60), flights, seed=11, length_m=length_m)
    env = {
        "SKYROUTE_PLANNING_DEADLINE_S": str(DEADLINE_S),
        "SKYROUTE_WARM_UP_PROCESSES": "0",
        "SKYROUTE_CITY_WINDOW_BYTES": str(WINDOW_BYTES),
        "SKYROUTE_PLANNING_QUEUE": "32",
    }
    lines: list[str] = []
    with (
        tempfile.TemporaryDirectory(prefix="skyroute-city-") as state,
        start_server(
            workers=2, env={**env, "SKYROUTE_STATE_DIR": state}, startup_timeout_s=900
        ) as server,
    ):
        headers = {"Content-Type": "application/json", "Content-Encoding": "gzip"}
        status, content, register_s = _post(server, "/v1/maps", packed, headers)
        if status not in (200, 201):
            raise RuntimeError(f"POST /v1/maps answered {status}: {content[:300]!r}")
        map_id = json.loads(content)["map_id"]
        pids = worker_pids(server.pid)
        idle = {pid: _rss_mib(pid) for pid in pids}
        reset = all([_reset_peak(pid) for pid in pids])
        rounds = [_round(server, map_id, pairs, 2) for _ in range(2)]
        after = {pid: _rss_mib(pid) for pid in pids}
        peak = {pid: _rss_mib(pid, "VmHWM") if reset else math.nan for pid in pids}
    rows = []
    for name, answers in zip(("first (cold windows)", "second"), rounds, strict=True):
        codes = sorted({status for status, _ in answers})
        times = [seconds for _, seconds in answers]
        rows.append(
            [
                name,
                str(len(answers)),
                ", ".join(map(str, codes)),
                num(median(times)),
                num(max(times)),
                str(sum(t > DEADLINE_S for t in times)),
            ]
        )
    lines += [
        f"City of {city.area_km2:.0f} km2, {len(city.obstacles):,} buildings: "
        f"{len(raw) / 2**20:.1f} MiB of JSON, {len(packed) / 2**20:.1f} MiB gzip, "
        f"registered in {register_s:.1f} s "
        f"(one POST, the worker that took it built it). {len(pairs)} flights of "
        f"{length_m[0] / 1e3:g}-{length_m[1] / 1e3:g} km at once, "
        f"on 2 workers, deadline {DEADLINE_S:g} s:",
        "",
        *table(["round", "plans", "statuses", "median s", "slowest s", "past deadline"], rows),
        "",
        *table(
            [
                "server process",
                "RSS idle MiB",
                "RSS after MiB",
                "peak RSS in the rounds MiB",
                "bar: window budget + 512 MiB",
            ],
            [
                [
                    str(i + 1),
                    f"{idle[p]:.0f}",
                    f"{after[p]:.0f}",
                    f"{peak[p]:.0f}" if math.isfinite(peak[p]) else "n/a",
                    f"{WINDOW_BYTES / 2**20 + 512:.0f}",
                ]
                for i, p in enumerate(pids)
            ],
        ),
    ]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 4 km city, 4 flights")
    args = parser.parse_args(argv)
    root = needed_data_root()
    side, flights, lengths = (4.0, 4, (2500.0, 4000.0)) if args.quick else (8.0, 10, (6e3, 1e4))
    print("\n".join(measure(root, side, flights, lengths)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
