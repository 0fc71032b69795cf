"""City flights among moving obstacles: the time-aware plan window by window, against the static.

::

    python -m bench.suites.city_movers              # the 8.6 km city, 8 flights of 6-10 km
    python -m bench.suites.city_movers --quick      # a 4 km city, 3 flights of 2-4 km

The city is the mirrored Hamburg one (:mod:`bench.scenarios.mirrored_city`). For each flight
the static plan is made first with an empty window cache (*cold*), then again (*warm*); then
the time-aware plan with one mover far outside the city (*far mover*: the time-aware pipeline
unhindered), and ``--movers`` movers are put across that plan, each passing its position at
its time (at evenly spaced shares of its flight, 30 % to 80 %), across its heading at 5 m/s,
radius 2 m; the time-aware plan among them is timed on the windows the plans before it left
(its time is set against the warm static plan's). *windows* says whether it ran in the one
window round the route or chained. Losses of separation are counted by the bench: for every
mover, the closest approach of a plan's timed path in closed form
(:func:`planner.closest_approach`, over the whole flight) against the UAV's clearance plus the
mover's radius; on the far-mover plan they show the movers are in its way. The arrivals split
what the time-aware plan costs: the far-mover plan against the static one (the pipeline), the
plan among the movers against the far-mover one (the avoidance). Prints Markdown.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from bench.common.datasets import load_footprints, needed_data_root
from bench.common.markdown import num, table
from bench.common.timing import median
from bench.scenarios.mirrored_city import city_pairs, mirrored_city
from bench.suites.city import DISTRICT, _district_points
from planner import (
    CityMap,
    Deadline,
    PlannerConfig,
    PlanResult,
    SubmapCache,
    Track,
    UAVConfig,
    build_city,
    build_map,
    closest_approach,
    plan,
    plan_city,
    window_for,
)

__all__ = ["main", "run"]

MOVER_RADIUS_M = 2.0
MOVER_SPEED_MPS = 5.0
CONFIG = PlannerConfig(deadline_s=120.0)  # figures of the work itself, not of a deadline
UAV = UAVConfig()


def crossing_movers(planned: PlanResult, count: int) -> list[Track]:
    """``count`` movers, each where the plan is at a share of its flight, then."""
    path = planned.path
    movers = []
    for k, share in enumerate(np.linspace(0.3, 0.8, count)):
        when = float(share * path.end_s)
        here = path.position_at(when)
        ahead = path.position_at(min(when + 1.0, path.end_s)) - here
        heading = ahead / max(float(np.hypot(*ahead)), 1e-9)
        velocity = MOVER_SPEED_MPS * np.array([-heading[1], heading[0]])
        start = here - velocity * when
        movers.append(Track.constant_velocity(f"m{k}", MOVER_RADIUS_M, 0.0, start, velocity))
    return movers


def losses(result: PlanResult, movers: list[Track]) -> int:
    """How many movers the plan comes closer to than the separation it must keep (exact)."""
    required = UAV.required_clearance_m
    return sum(
        closest_approach(result.path, mover)[0] < required + mover.radius_m - 1e-6
        for mover in movers
    )


def flights_table(root: Path, side_km: float, count: int, movers: int, length_m) -> list[str]:  # type: ignore[no-untyped-def]
    """The flights' rows: reached, losses, waits and times, static and time-aware."""
    district = load_footprints(root, DISTRICT)
    city = mirrored_city(district, side_km)
    built = build_city(city.obstacles, bounds=city.bounds)
    plan(build_map([], bounds=(0, 0, 10, 10)), (1, 1), (9, 9))  # the kernels, before timing
    pairs = city_pairs(city, _district_points(district, 60), count, seed=6000, length_m=length_m)
    rows, cold, warm, timed, ratios = [], [], [], [], []
    for index, (start, goal) in enumerate(pairs):
        fresh: CityMap = replace(built, windows=SubmapCache(built.config.cache_bytes))
        started = time.perf_counter()
        static = plan_city(fresh, start, goal, uav=UAV, config=CONFIG)
        cold.append(time.perf_counter() - started)
        started = time.perf_counter()
        static = plan_city(fresh, start, goal, uav=UAV, config=CONFIG)
        warm.append(time.perf_counter() - started)
        far = Track.from_samples("far", MOVER_RADIUS_M, [(0.0, (-1e5, -1e5))])
        unhindered = plan_city(fresh, start, goal, uav=UAV, config=CONFIG, moving_obstacles=[far])
        tracks = crossing_movers(unhindered, movers)
        one_window = window_for(fresh, [(start, goal)], Deadline.never()) is not None
        started = time.perf_counter()
        try:
            among = plan_city(fresh, start, goal, uav=UAV, config=CONFIG, moving_obstacles=tracks)
        except Exception as error:  # noqa: BLE001 - shown in its row, the rest goes on
            rows.append(
                [str(index), f"{static.metrics.length_m / 1000:.1f}", "no", type(error).__name__]
            )
            continue
        timed.append(time.perf_counter() - started)
        ratios.append(timed[-1] / warm[-1])
        rows.append(
            [
                str(index),
                f"{static.metrics.length_m / 1000:.1f}",
                "one" if one_window else "chained",
                "yes" if among.reached else "no",
                f"{losses(unhindered, tracks)} / {losses(among, tracks)}",
                f"{among.metrics.min_separation_m:.1f}",
                f"{among.metrics.wait_s:.1f}",
                f"{unhindered.metrics.arrival_s - static.metrics.arrival_s:+.1f}",
                f"{among.metrics.arrival_s - unhindered.metrics.arrival_s:+.1f}",
                num(cold[-1]),
                f"{warm[-1] * 1e3:.0f}",
                f"{timed[-1] * 1e3:.0f}",
                num(ratios[-1], 1),
            ]
        )
    headers = [
        "flight",
        "km (static)",
        "windows",
        "reached",
        "losses far mover / movers",
        "min separation m",
        "wait s",
        "arrival s: far mover vs static",
        "arrival s: movers vs far mover",
        "static cold s",
        "static warm ms",
        "time-aware ms",
        "time-aware / warm",
    ]
    summary = (
        f"Medians: static cold {num(median(cold))} s, warm {median(warm) * 1e3:.0f} ms, "
        f"time-aware {median(timed) * 1e3:.0f} ms ({num(median(ratios), 1)} x warm)."
        if timed
        else "No time-aware plan was made."
    )
    intro = (
        f"City of {city.area_km2:.0f} km2, {len(city.obstacles):,} buildings; "
        f"{movers} movers a flight:"
    )
    return [intro, "", *table(headers, rows), "", summary]


def run(root: Path, *, quick: bool = False, movers: int = 3) -> list[str]:
    """The table, as Markdown lines."""
    if quick:
        return flights_table(root, 4.0, 3, movers, (2000, 4000))
    return flights_table(root, 8.0, 8, movers, (6000, 10000))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small city, short flights")
    parser.add_argument("--movers", type=int, default=3, help="movers across each flight")
    args = parser.parse_args(argv)
    root = needed_data_root()
    lines = run(root, quick=args.quick, movers=args.movers)
    print("\n".join(["## City flights among movers", "", *lines]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
