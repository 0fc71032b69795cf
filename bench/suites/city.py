"""City maps: registration, flights across a city, the equality with a district's own map.

::

    python -m bench.suites.city                 # every table (a few minutes)
    python -m bench.suites.city --quick         # small sizes, a smoke run
    python -m bench.suites.city --only flights --band 6-10   # the 6-10 km flights alone
    python -m bench.suites.city --only equality # the district inside a city, alone

The test city is copies of a Hamburg district side by side, every other one mirrored
(:mod:`bench.scenarios.mirrored_city`): there is no city of real footprints in the shared data.
Registration is measured in a fresh process per city (its time and its peak RSS over the
process before the city), flights in this process: *cold* plans start with an empty window
cache, *warm* ones plan the same flight again. The equality table plans pairs of a district
(copy (0, 0), sampled in its largest region, exactly joined) on the city and on the district's
own map. Prints Markdown.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import resource
import time
from dataclasses import replace
from pathlib import Path

from bench.common.datasets import HAMBURG_DATASETS, load_footprints, needed_data_root
from bench.common.markdown import num, pct, table
from bench.common.timing import median
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.scenarios.mirrored_city import city_pairs, mirrored_city
from planner import CityMap, SubmapCache, build_city, build_map, plan, plan_city

__all__ = ["main", "run"]

REQUIRED_M = 1.1
DISTRICT = "hamburg_2km2"


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _register(root: Path, side_km: float) -> tuple[float, int, float, float]:
    """In a fresh process: (area km2, buildings, build s, peak RSS MiB over the process before)."""
    city = mirrored_city(load_footprints(root, DISTRICT), side_km)
    before = _peak_rss_mib()
    started = time.perf_counter()
    build_city(city.obstacles, bounds=city.bounds)
    return (
        city.area_km2,
        len(city.obstacles),
        time.perf_counter() - started,
        _peak_rss_mib() - before,
    )


def registration_table(root: Path, sides_km: list[float]) -> list[str]:
    rows = []
    context = multiprocessing.get_context("spawn")
    for side in sides_km:
        with context.Pool(1) as pool:
            area, buildings, seconds, rss = pool.apply(_register, (root, side))
        rows.append([f"{area:.0f}", f"{buildings:,}", num(seconds), f"{rss:.0f}"])
    return table(["area km2", "buildings", "register s", "peak RSS MiB over the process"], rows)


FLIGHT_BANDS_M = ((1000, 2000), (2000, 4000), (4000, 6000), (6000, 10000))


def flights_table(
    root: Path,
    side_km: float,
    count: int,
    bands_m: tuple[tuple[int, int], ...] = FLIGHT_BANDS_M,
) -> list[str]:
    """Flights of 1-2, 2-4, 4-6 and 6-10 km (``bands_m``) across one city: cold, warm, memory."""
    district = load_footprints(root, DISTRICT)
    city = mirrored_city(district, side_km)
    built = build_city(city.obstacles, bounds=city.bounds)
    points = _district_points(district, 60)
    plan(build_map([], bounds=(0, 0, 10, 10)), (1, 1), (9, 9))  # the kernels, before timing
    rows = []
    for low, high in bands_m:
        pairs = city_pairs(city, points, count, seed=int(low), length_m=(low, high))
        cold, warm, mib_per_km, lengths, failed = [], [], [], [], 0
        for start, goal in pairs:
            fresh: CityMap = replace(built, windows=SubmapCache(built.config.cache_bytes))
            try:
                started = time.perf_counter()
                result = plan_city(fresh, start, goal)
                cold.append(time.perf_counter() - started)
                started = time.perf_counter()
                plan_city(fresh, start, goal)
                warm.append(time.perf_counter() - started)
            except Exception:  # noqa: BLE001 - counted and shown, the rest goes on
                failed += 1
                continue
            lengths.append(result.metrics.length_m)
            mib_per_km.append(fresh.windows.nbytes / 2**20 / (result.metrics.length_m / 1000))
        rows.append(
            [
                f"{low / 1000:g}-{high / 1000:g}",
                str(len(pairs)),
                str(failed),
                f"{median(lengths) / 1000:.1f}" if lengths else "-",
                num(median(cold)) if cold else "-",
                f"{median(warm) * 1e3:.0f}" if warm else "-",
                f"{median(mib_per_km):.0f}" if mib_per_km else "-",
            ]
        )
    headers = [
        "straight km",
        "flights",
        "failed",
        "median km flown",
        "cold s (median)",
        "warm ms (median)",
        "windows MiB per km",
    ]
    return [f"City of {city.area_km2:.0f} km2, {len(city.obstacles):,} buildings:", ""] + table(
        headers, rows
    )


def _district_points(district, count: int) -> list[tuple[float, float]]:  # type: ignore[no-untyped-def]
    whole = build_map(district.obstacles, bounds=district.bounds)
    pairs = sample_pairs(whole, count, 5, required_m=REQUIRED_M, open_space=False)
    return [point for pair in pairs for point in pair]


def equality_table(root: Path, pairs_per_set: int) -> list[str]:
    """Pairs of each Hamburg set planned on a 3 x 3 city of it and on the set's own map."""
    rows = []
    for name in HAMBURG_DATASETS:
        district = load_footprints(root, name)
        whole = build_map(district.obstacles, bounds=district.bounds)
        side_km = (
            3
            * max(district.bounds[2] - district.bounds[0], district.bounds[3] - district.bounds[1])
            / 1000
        )
        city = mirrored_city(district, side_km)
        built = build_city(city.obstacles, bounds=city.bounds)
        ratios, same, below, solved, pairs = (
            [],
            0,
            0,
            0,
            sample_pairs(whole, pairs_per_set, 3, required_m=REQUIRED_M, open_space=False),
        )
        for start, goal in pairs:
            alone = plan(whole, start, goal)
            try:
                inside = plan_city(built, start, goal)
            except Exception:  # noqa: BLE001 - an unsolved pair is counted
                continue
            solved += 1
            ratios.append(inside.metrics.length_m / alone.metrics.length_m)
            same += abs(inside.metrics.min_clearance_m - alone.metrics.min_clearance_m) <= 0.01
            below += inside.metrics.min_clearance_m < REQUIRED_M - 1e-9
        worst = max(abs(r - 1) for r in ratios) if ratios else math.nan
        rows.append(
            [
                name,
                str(len(pairs)),
                pct(solved / len(pairs)),
                num(median(ratios), 4),
                pct(worst, 2),
                f"{same} of {solved}",
                str(below),
            ]
        )
    headers = [
        "set",
        "pairs",
        "solved",
        "length city / district (median)",
        "largest length gap",
        "same min clearance (1 cm)",
        "below required",
    ]
    return table(headers, rows)


def run(root: Path, *, quick: bool = False, log=print) -> list[str]:  # type: ignore[no-untyped-def]
    """Every table, as Markdown lines (``python -m bench.run --only city``)."""
    sides = [2.0, 4.0] if quick else [2.0, 4.0, 6.0, 8.0]
    log("city: registration")
    lines = ["Registration (build_city in a fresh process per city):", ""]
    lines += registration_table(root, sides)
    log("city: flights")
    lines += ["", "Flights:", ""]
    lines += flights_table(root, 4.0 if quick else 8.0, 2 if quick else 8)
    log("city: the district inside a city")
    lines += ["", "A district planned on a 3 x 3 city of it and on its own map:", ""]
    lines += equality_table(root, 4 if quick else 20)
    return lines


def _band(text: str) -> tuple[int, int]:
    """A band of straight-line km, ``6-10``, in metres."""
    low, high = text.split("-")
    return (round(float(low) * 1000), round(float(high) * 1000))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small cities, few flights")
    parser.add_argument(
        "--only", choices=["flights", "equality"], help="one table alone (as in the full run)"
    )
    parser.add_argument(
        "--band",
        type=_band,
        action="append",
        help="with --only flights: a band of straight km, such as 6-10 (repeatable; default all)",
    )
    args = parser.parse_args(argv)
    root = needed_data_root()
    if args.only == "flights":
        bands = tuple(args.band) if args.band else FLIGHT_BANDS_M
        lines = flights_table(root, 4.0 if args.quick else 8.0, 2 if args.quick else 8, bands)
    elif args.only == "equality":
        lines = equality_table(root, 4 if args.quick else 20)
    else:
        lines = run(root, quick=args.quick)
    print("\n".join(["## City maps", "", *lines]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
