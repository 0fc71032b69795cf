"""Where a worker's memory goes on a city: the window cache's count against RSS, and the heap.

::

    python -m bench.suites.city_memory              # the 8.6 km city, 10 flights on 2 threads
    python -m bench.suites.city_memory --quick      # a 4 km city, 4 flights of 2-4 km

In this process, as a worker plans: the mirrored Hamburg city (:mod:`bench.scenarios.
mirrored_city`) with a window cache of 1 GiB, then rounds of concurrent 6-10 km ``plan_city``
calls on 2 threads (a worker's planning threads). After each round: the windows the cache keeps
and has built, the bytes it counts, RSS, and RSS once glibc's ``malloc_trim`` has given back the
freed pages (:mod:`service.app.allocator`, which the service calls after each city plan; this
bench calls it only where the table says). Then the city and its windows are dropped: RSS
before and after a trim says how much freed memory the allocator kept. Prints Markdown.
"""

from __future__ import annotations

import argparse
import functools
import gc
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from bench.common.datasets import load_footprints, needed_data_root
from bench.common.markdown import table
from bench.scenarios.mirrored_city import city_pairs, mirrored_city
from bench.suites.city import DISTRICT, _district_points
from planner import CityMap, PlannerConfig, SubmapCache, build_city, plan_city
from service.app.allocator import give_back_freed_memory

__all__ = ["main"]

WINDOW_BYTES = 1 << 30
Point = tuple[float, float]
THREADS = 2


def _rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _plan(city: CityMap, config: PlannerConfig, pair: tuple[Point, Point]) -> None:
    plan_city(city, *pair, config=config)


def _rounds(
    root: Path, side_km: float, flights: int, rounds: int, length_m: tuple[float, float]
) -> tuple[list[list[str]], str]:
    district = load_footprints(root, DISTRICT)
    city = mirrored_city(district, side_km)
    pairs = city_pairs(city, _district_points(district, 60), flights, seed=11, length_m=length_m)
    cache = SubmapCache(WINDOW_BYTES)
    built = build_city(city.obstacles, bounds=city.bounds, windows=cache)
    config = PlannerConfig(deadline_s=300.0)
    gc.collect()
    rows = [["city built", "0", "0", "0", f"{_rss_mib():.0f}", ""]]
    for number in range(1, rounds + 1):
        started = time.perf_counter()
        with ThreadPoolExecutor(THREADS) as pool:
            list(pool.map(functools.partial(_plan, built, config), pairs))
        gc.collect()
        rss = _rss_mib()
        give_back_freed_memory()
        rows.append(
            [
                f"round {number} ({time.perf_counter() - started:.0f} s)",
                str(len(cache)),
                str(cache.builds),
                f"{cache.nbytes / 2**20:.0f}",
                f"{rss:.0f}",
                f"{_rss_mib():.0f}",
            ]
        )
    del built, cache
    gc.collect()
    dropped = _rss_mib()
    give_back_freed_memory()
    note = (
        f"City and windows dropped: RSS {dropped:.0f} MiB, after a trim {_rss_mib():.0f} MiB. "
        f"{len(pairs)} flights of {length_m[0] / 1e3:g}-{length_m[1] / 1e3:g} km per round, "
        f"{THREADS} threads, a window budget of "
        f"{WINDOW_BYTES / 2**20:.0f} MiB."
    )
    return rows, note


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(prog="python -m bench.suites.city_memory")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args(argv)
    root = needed_data_root()
    side_km, flights, length_m = (4.0, 4, (2e3, 4e3)) if args.quick else (8.6, 10, (6e3, 10e3))
    rows, note = _rounds(root, side_km, flights, args.rounds, length_m)
    headers = ["after", "windows kept", "built", "cache counts MiB", "RSS MiB", "RSS after trim"]
    print("\n".join([*table(headers, rows), "", note]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
