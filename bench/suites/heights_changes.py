"""Level changes on Hamburg: from under a zone's floor to deliveries on tall roofs beyond it.

::

    python -m bench.suites.heights_changes              # the table (about a minute)
    python -m bench.suites.heights_changes --pairs 10   # fewer deliveries

Hand-run, not part of ``python -m bench.run``. On ``hamburg_1km2`` with heights from
``building:levels`` (3 m a level, else 12 m) and the no-fly zone from 30 m up over the map's
western 40 % (:func:`bench.suites.heights.zone_over_west`), each delivery starts on the ground
at a seeded cell in the west (under the zone: its vertical leg may climb to 25 m at most) and
ends in the air over a roof (seeded; a roof may serve several starts) in the east of a
building at least 21 m tall, at the roof plus the 5 m vertical clearance (so above 25 m, the
highest level under the zone, and at most the band's 60 m top): no one level serves both
ends, so a plan must change level. Band 20-60 m, ``astar_apf``, 1 m grid.
It counts the deliveries planned, those whose plan changes level, those a plan at one level
(``LevelConfig(change_levels=0)``) reaches, and checks every stretch of every plan exactly
(:func:`bench.suites.heights.close_stretches`, vertical legs included); it gives the median
flight time, the median number of changes, and the median planning time; then how many
deliveries fly each sequence of levels. Prints Markdown.
"""

from __future__ import annotations

import argparse
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.common.datasets import required_data_root
from bench.common.markdown import num, table
from bench.common.timing import median, timed
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.heights import BAND, LEVEL_UAV, ONE_LEVEL, UAV, close_stretches, raised_obstacles
from planner import Obstacle, ObstacleKind, PlanningError, PlanResult, build_map, plan

__all__ = ["Delivery", "main", "rooftop_deliveries"]

TALL_M = 21.0  # a roof from here up plus the 5 m vertical clearance: above the zone's 25 m


@dataclass(frozen=True)
class Delivery:
    """A start on the ground in the west and a goal over a tall roof in the east (x, y, z)."""

    start: tuple[float, float]
    goal: tuple[float, float, float]


def rooftop_deliveries(
    obstacles: list[Obstacle], walls_city, count: int, seed: int = 19
) -> list[Delivery]:
    """Seeded deliveries (module docstring); ``obstacles`` end with the zone over the west."""
    edge_x = obstacles[-1].geometry.bounds[2]
    v = BAND.vertical_clearance_m
    roofs = [
        o
        for o in obstacles
        if o.kind is not ObstacleKind.NO_FLY
        and TALL_M <= o.top_m <= BAND.max_m - v
        and o.geometry.representative_point().x > edge_x
    ]
    pairs = sample_pairs(
        walls_city, 8 * count, seed, required_m=UAV.required_clearance_m, open_space=False
    )
    starts = [start for start, _ in pairs if start[0] < edge_x][:count]
    rng = np.random.default_rng(seed)
    picked = rng.choice(len(roofs), size=len(starts), replace=len(starts) > len(roofs))
    deliveries = []
    for start, index in zip(starts, picked, strict=True):
        point = roofs[int(index)].geometry.representative_point()
        deliveries.append(Delivery(start, (point.x, point.y, roofs[int(index)].top_m + v)))
    return deliveries


@dataclass(frozen=True)
class _Run:
    """One delivery planned: the plan, its planning time, its close stretches, one level's."""

    result: PlanResult
    ms: float
    close: int
    stretches: int
    one_level_reached: bool


def _one_level_reaches(city, delivery: Delivery) -> bool:
    try:
        return plan(city, delivery.start, delivery.goal, uav=LEVEL_UAV, config=ONE_LEVEL).reached
    except PlanningError:
        return False


def run_deliveries(root: Path, count: int) -> tuple[int, list[_Run]]:
    """The deliveries tried and those planned."""
    obstacles, footprints = raised_obstacles(root, 12.0, zone=True)
    walls = build_map(footprints.obstacles, bounds=footprints.bounds)
    city = build_map(obstacles, bounds=footprints.bounds)
    deliveries = rooftop_deliveries(obstacles, walls, count)
    runs = []
    for delivery in deliveries:
        try:
            result, ms = timed(plan, city, delivery.start, delivery.goal, uav=LEVEL_UAV)
        except PlanningError:
            continue
        close, stretches = close_stretches(obstacles, result)
        runs.append(_Run(result, ms, close, stretches, _one_level_reaches(city, delivery)))
    return len(deliveries), runs


def main(argv: list[str] | None = None) -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=30, help="deliveries sampled")
    args = parser.parse_args(argv)
    tried, runs = run_deliveries(required_data_root(), args.pairs)
    changes = [r.result.level.changes for r in runs if r.result.level is not None]
    row = [
        "west under a zone from 30 m, east on roofs of 21 m up",
        str(tried),
        str(len(runs)),
        str(sum(c > 0 for c in changes)),
        str(sum(r.one_level_reached for r in runs)),
        num(median([float(c) for c in changes]), 0) if changes else "n/a",
        num(median([r.result.metrics.flight_time_s for r in runs]), 1) if runs else "n/a",
        num(median([r.ms for r in runs]), 0) if runs else "n/a",
        f"{sum(r.close for r in runs)} of {sum(r.stretches for r in runs)}",
    ]
    headers = [
        "hamburg_1km2, band 20-60 m",
        "deliveries",
        "planned",
        "changing",
        "one level reaches",
        "changes",
        "flight time s",
        "planning ms",
        "stretches too close",
    ]
    print("\n".join(table(headers, [row])))
    flown = Counter(_levels_flown(r.result) for r in runs)
    rows = [[", ".join(f"{h:g}" for h in levels), str(n)] for levels, n in flown.most_common()]
    print()
    print("\n".join(table(["levels flown (m, in order)", "deliveries"], rows)))


def _levels_flown(result: PlanResult) -> tuple[float, ...]:
    """The heights a plan climbs or descends to, in order (its vertical legs' tops and ends)."""
    assert result.level is not None
    heights = result.level.heights_m.tolist()
    held = [b for a, b in zip(heights, heights[1:], strict=False) if b != a]
    return tuple(held)


if __name__ == "__main__":
    main()
