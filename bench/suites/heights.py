"""Heights: the footprint sets' height tags, and plans at a level against flat plans on Hamburg.

::

    python -m bench.suites.heights              # both tables (under a minute)
    python -m bench.suites.heights --pairs 40   # fewer candidate pairs

Hand-run, not part of ``python -m bench.run``. The first table counts, per footprint set in the
shared data, the features and buildings and how many carry ``building:levels`` and ``height``.
The second plans seeded pairs on ``hamburg_1km2`` (1 m grid) whose straight line crosses a
building lower than the band (its top plus the vertical clearance at most the band's 20 m
bottom, so a flat plan must pass round it), with heights from ``building:levels`` (3 m a level)
and, for buildings without one, no end (a wall) or 12 m: ``astar_apf`` at a level in the band
20-60 m (preferred cruise 30 m, the default climb, descent and 5 m vertical clearance) against
the flat plan on the same footprints as walls, flown at 30 m with the same take-off and landing
legs. It gives the medians of the level plan's length, flight time and planning time over the
flat plan's, the pairs where the level plan is longer or slower, and checks every stretch of
every level plan exactly with shapely: its distance to the footprints of every obstacle that
reaches its level (horizontal legs) or the heights its vertical legs pass must be at least the
required clearance. A third row adds a no-fly zone from 30 m up over the map's western 40 %
(:data:`ZONE_FLOOR_M`; a level from 26 m meets it), where a plan may change level within the
flight (:mod:`planner.static.level_changes`): "changing" counts the pairs whose plan does, and
"changing/one level" is the median, over those pairs, of its flight time over that of the
same pair's plan at one level (``LevelConfig(change_levels=0)``). Prints Markdown.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from bench.common.datasets import (
    HAMBURG_DATASETS,
    Footprints,
    load_footprints,
    required_data_root,
)
from bench.common.markdown import num, table
from bench.common.timing import median, median_ratio, timed
from bench.scenarios.hamburg_pairs import sample_pairs
from planner import (
    AltitudeConfig,
    HeightRule,
    LevelConfig,
    Obstacle,
    ObstacleKind,
    PlannerConfig,
    PlanningError,
    PlanResult,
    UAVConfig,
    build_map,
    obstacles_from_geojson,
    plan,
)

__all__ = ["main", "raised_obstacles", "zone_over_west"]

BAND = AltitudeConfig(min_m=20.0, max_m=60.0)
UAV = UAVConfig()
LEVEL_UAV = UAVConfig(altitude=BAND)
TOLERANCE_M = 1e-6  # exact distances less float noise
ONE_LEVEL = PlannerConfig(levels=LevelConfig(change_levels=0))
ZONE_FLOOR_M = 30.0
ZONE_SHARE = 0.4  # of the map's width, from its western edge


def _is_building(feature: dict[str, Any]) -> bool:
    return bool((feature.get("properties") or {}).get("building"))


def tag_counts(root: Path) -> list[list[str]]:
    """Rows of the first table: a set, its features and buildings, and their height tags."""
    rows = []
    for name, path in HAMBURG_DATASETS.items():
        features = json.loads((root / path).read_text())["features"]
        buildings = [f for f in features if _is_building(f)]
        counts = [len(features), len(buildings)]
        for tag in ("building:levels", "height"):
            counts.append(sum(tag in (f.get("properties") or {}) for f in features))
            counts.append(sum(tag in (f.get("properties") or {}) for f in buildings))
        rows.append([name, *(str(c) for c in counts)])
    return rows


@dataclass(frozen=True)
class PairRun:
    """One pair: the flat plan and the plan at a level, and the level plan's close stretches."""

    flat: PlanResult
    flat_ms: float
    level: PlanResult
    level_ms: float
    close_stretches: int
    stretches: int
    one_level: PlanResult | None = None  # where the level plan changes level


def _flat_time_s(flat: PlanResult) -> float:
    """The flat plan flown at the preferred cruise: its horizontal time and the same legs."""
    cruise = BAND.preferred_cruise_m
    return flat.metrics.flight_time_s + BAND.vertical_s(0, cruise) + BAND.vertical_s(cruise, 0)


def _reaching(obstacles: list[Obstacle], low_m: float, high_m: float) -> shapely.Geometry:
    """The footprints of the obstacles that reach a height from ``low_m`` to ``high_m``."""
    clearance = BAND.vertical_clearance_m
    kept = [
        o.geometry
        for o in obstacles
        if o.top_m + clearance > low_m and o.base_m < high_m + clearance
    ]
    return shapely.union_all(kept) if kept else shapely.GeometryCollection()


def close_stretches(obstacles: list[Obstacle], result: PlanResult) -> tuple[int, int]:
    """``(closer than required, all)`` stretches of a level plan, exactly against footprints.

    A level stretch keeps the clearance from what reaches its level; a vertical leg from what
    reaches any height it passes.
    """
    assert result.level is not None
    points, heights = result.waypoints, result.level.heights_m
    cache: dict[tuple[float, float], shapely.Geometry] = {}
    close = 0
    for i in range(len(points) - 1):
        low, high = sorted((float(heights[i]), float(heights[i + 1])))
        if (low, high) not in cache:
            cache[(low, high)] = _reaching(obstacles, low, high)
        piece = (
            shapely.LineString(points[i : i + 2])
            if not np.array_equal(points[i], points[i + 1])
            else shapely.Point(points[i])
        )
        if shapely.distance(piece, cache[(low, high)]) < UAV.required_clearance_m - TOLERANCE_M:
            close += 1
    return close, len(points) - 1


def _crosses_low_building(obstacles: list[Obstacle], tree: Any, start, goal) -> bool:
    line = shapely.LineString([start, goal])
    low = BAND.min_m - BAND.vertical_clearance_m
    return any(obstacles[int(i)].top_m <= low for i in tree.query(line, predicate="intersects"))


def zone_over_west(bounds: tuple[float, float, float, float]) -> Obstacle:
    """The no-fly zone of the third row: from ``ZONE_FLOOR_M`` up over the western part."""
    min_x, min_y, max_x, max_y = bounds
    west = shapely.box(min_x, min_y, min_x + ZONE_SHARE * (max_x - min_x), max_y)
    return Obstacle("zone", west, kind=ObstacleKind.NO_FLY, base_m=ZONE_FLOOR_M)


def raised_obstacles(
    root: Path, default_height_m: float, zone: bool = False
) -> tuple[list[Obstacle], Footprints]:
    """hamburg_1km2's buildings with heights (3 m a level, else ``default_height_m``), the zone.

    Also its footprints as walls (and the map's bounds and frame).
    """
    footprints = load_footprints(root, "hamburg_1km2")
    collection = json.loads((root / HAMBURG_DATASETS["hamburg_1km2"]).read_text())
    rule = HeightRule(level_height_m=3.0, default_height_m=default_height_m)
    raised, _ = obstacles_from_geojson(collection, footprints.frame, _is_building, rule)
    return ([*raised, zone_over_west(footprints.bounds)] if zone else raised), footprints


def run_heights(
    root: Path, pairs: int, default_height_m: float, seed: int = 19, zone: bool = False
) -> list[PairRun]:
    """Plans on the pairs that cross a low building, flat and at a level (``zone``: with it)."""
    raised, footprints = raised_obstacles(root, default_height_m, zone)
    walls = build_map(footprints.obstacles, bounds=footprints.bounds)
    heights = build_map(raised, bounds=footprints.bounds)
    tree = shapely.STRtree([o.geometry for o in raised])
    candidates = sample_pairs(
        walls, pairs, seed, required_m=UAV.required_clearance_m, open_space=False
    )
    runs = []
    for start, goal in candidates:
        if not _crosses_low_building(raised, tree, start, goal):
            continue
        try:
            flat, flat_ms = timed(plan, walls, start, goal, uav=UAV)
            level, level_ms = timed(plan, heights, start, goal, uav=LEVEL_UAV)
        except PlanningError:
            continue
        if not (flat.reached and level.reached):
            continue
        close, stretches = close_stretches(raised, level)
        one = None
        if level.level is not None and level.level.changes:
            one = plan(heights, start, goal, uav=LEVEL_UAV, config=ONE_LEVEL)
        runs.append(PairRun(flat, flat_ms, level, level_ms, close, stretches, one))
    return runs


def comparison_row(label: str, runs: list[PairRun]) -> list[str]:
    """A row of the second table."""
    if not runs:
        return [label, "0", *["n/a"] * 11]
    changing = [r for r in runs if r.one_level is not None]
    assert all(r.one_level is not None and r.one_level.reached for r in changing)
    cruise = [r.level.level.cruise_m for r in runs if r.level.level is not None]
    return [
        label,
        str(len(runs)),
        num(
            median_ratio(
                [r.level.metrics.length_m for r in runs], [r.flat.metrics.length_m for r in runs]
            ),
            3,
        ),
        num(
            median_ratio(
                [r.level.metrics.flight_time_s for r in runs], [_flat_time_s(r.flat) for r in runs]
            ),
            3,
        ),
        num(median([r.level.metrics.flight_time_s for r in runs]), 1),
        num(median([_flat_time_s(r.flat) for r in runs]), 1),
        num(median(cruise), 0),
        num(median_ratio([r.level_ms for r in runs], [r.flat_ms for r in runs]), 2),
        str(sum(r.level.metrics.length_m > r.flat.metrics.length_m + 1e-3 for r in runs)),
        str(sum(r.level.metrics.flight_time_s > _flat_time_s(r.flat) + 1e-3 for r in runs)),
        f"{sum(r.close_stretches for r in runs)} of {sum(r.stretches for r in runs)}",
        str(len(changing)),
        num(
            median_ratio(
                [r.level.metrics.flight_time_s for r in changing],
                [r.one_level.metrics.flight_time_s for r in changing if r.one_level],
            ),
            3,
        )
        if changing
        else "n/a",
    ]


def main(argv: list[str] | None = None) -> None:
    """Print both tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=120, help="candidate pairs sampled")
    args = parser.parse_args(argv)
    root = required_data_root()
    headers = [
        "set",
        "features",
        "buildings",
        "levels (all)",
        "levels (buildings)",
        "height (all)",
        "height (buildings)",
    ]
    print("\n".join(table(headers, tag_counts(root))))
    rows = [
        comparison_row("levels x 3 m, else a wall", run_heights(root, args.pairs, math.inf)),
        comparison_row("levels x 3 m, else 12 m", run_heights(root, args.pairs, 12.0)),
        comparison_row(
            "the same, a zone from 30 m over the west",
            run_heights(root, args.pairs, 12.0, zone=True),
        ),
    ]
    headers = [
        "hamburg_1km2, band 20-60 m",
        "pairs",
        "length level/flat",
        "time level/flat",
        "level time s",
        "flat time s",
        "level m",
        "planning level/flat",
        "longer",
        "slower",
        "stretches too close",
        "changing",
        "changing/one level",
    ]
    print("\n".join(table(headers, rows)))


if __name__ == "__main__":
    main()
