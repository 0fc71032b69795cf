"""Floor keeping: does a path pass each piece of wall at least as far as the path before it did.

The issue's item 2 says a stretch may come down only to the clearance it had, so that a low
floor (a narrow passage's) does not spread into the open street. The measure compares a path
before a stage, ``P`` with floors ``f`` (segment ``k`` keeps ``f[k]``), and after it, ``Q``:
every obstacle boundary is cut into pieces no longer than ``piece_m``; a piece ``e`` belongs to
the segment of ``P`` nearest to it (on a tie, at a vertex where two segments meet, the larger
floor: the bend keeps it), and ``Q`` must keep ``min(f[j(e)], dist(P, e))`` from ``e``. A piece
it passes closer, by more than ``tolerance_m``, is a violation; the shortfall is by how much.
Pieces, not whole buildings: a block that walls a narrow passage on one side may face the open
street on another, and only the passage's wall may be passed at the passage's floor.

Run on the Hamburg pairs (the suite's samplings and seeds) with
``python -m bench.ab.floor_keeping [dataset ...] [--pairs N] [--stage taut|shortcut]``: ``taut``
checks the taut pass against the shortcuts' output, ``shortcut`` the shortcuts against the grid
path (each grid segment's floor is what the shortcut rule lets it keep).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from bench.common.datasets import HAMBURG_DATASETS, data_root, load_footprints
from bench.references.profile import wall_pieces
from bench.scenarios.hamburg_pairs import sample_pairs
from planner import PlanningError, PlanningMap, PlanningProblem, UAVConfig, build_map
from planner.geometry.world import World
from planner.problem.route import grid_route, without_collinear
from planner.static.baselines import shortcuts
from planner.static.detours import local_detours
from planner.static.smoothing import ShortcutRules, stretch_floors
from planner.static.taut.tautening import tauten

__all__ = ["FloorCheck", "check_floors", "stage_paths"]

Point = tuple[float, float]

_TIE_M = 1e-9  # segments this close to a piece's distance tie (they meet at a vertex)


@dataclass(frozen=True)
class FloorCheck:
    """One path's check: pieces of wall near it, how many it passes too close, the worst (m)."""

    pieces: int
    violations: int
    buildings: int
    shortfall_m: float


def _owner_floor(distances: np.ndarray, floors: np.ndarray) -> np.ndarray:
    """Per piece (rows), the floor of its nearest segment (columns); ties take the larger."""
    nearest = distances.min(axis=1, keepdims=True)
    tied = distances <= nearest + _TIE_M
    return np.where(tied, floors[None, :], -np.inf).max(axis=1)


def check_floors(
    world: World,
    before: np.ndarray,
    floors_m: np.ndarray,
    after: np.ndarray,
    *,
    reach_m: float,
    piece_m: float = 1.0,
    tolerance_m: float = 1e-6,
) -> FloorCheck:
    """Check that ``after`` keeps from every piece of wall what ``before`` had to keep there.

    ``reach_m`` bounds the floors (the shortcut cap, by default the danger distance): only
    walls nearer ``after`` matter.

    >>> box = shapely.box(4, 0, 6, 4)
    >>> world = World.create([box], (0, 0, 10, 10))
    >>> before = np.array([[0.5, 7.0], [5.0, 7.0], [9.5, 7.0]])
    >>> floors = np.array([3.0, 1.0])
    >>> check_floors(world, before, floors, before, reach_m=6.0).violations
    0
    >>> lower = np.array([[0.5, 7.0], [5.0, 5.5], [9.5, 7.0]])  # 1.5 m above the box
    >>> check = check_floors(world, before, floors, lower, reach_m=6.0)
    >>> check.violations > 0, round(check.shortfall_m, 2)
    (True, 1.5)
    """
    line = shapely.LineString(after)
    near = world.tree.query(line, predicate="dwithin", distance=reach_m)
    if not len(near):
        return FloorCheck(0, 0, 0, 0.0)
    geometries = [world.obstacles[i].geometry for i in near]
    pieces, _ = wall_pieces(geometries, piece_m)
    walls = shapely.linestrings(pieces.reshape(-1, 2, 2))
    to_after = shapely.distance(walls, line)
    close = to_after < reach_m
    walls, to_after = walls[close], to_after[close]
    segments = shapely.linestrings(np.stack([before[:-1], before[1:]], axis=1))
    to_before = shapely.distance(walls[:, None], segments[None, :])
    owed = np.minimum(_owner_floor(to_before, floors_m), to_before.min(axis=1))
    short = owed - to_after
    bad = short > tolerance_m
    hit = shapely.STRtree(geometries).query(walls[bad], predicate="intersects")[1]
    return FloorCheck(
        len(walls), int(bad.sum()), len(set(hit.tolist())), float(max(short.max(), 0.0))
    )


def stage_paths(problem: PlanningProblem, stage: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The path before ``stage`` ("taut" or "shortcut"), its floors, and the path after it.

    The pass is ``astar_apf``'s first (its full potential weight, with the APF detours).
    """
    config, city = problem.config, problem.city
    points, _ = grid_route(problem, 1.0)
    if config.local_detours:
        points = local_detours(problem, points).points
    cut = shortcuts(problem, points)
    if stage == "taut":
        taut = tauten(city.world.edges, cut.points, cut.floors_m, config.taut)
        return cut.points, cut.floors_m, taut.points
    grid = without_collinear(points)
    rules = ShortcutRules(
        problem.required_clearance_m,
        config.shortcut_keeps_at_most_m,
        keep=config.shortcut_keeps,
        slack_m=config.shortcut_slack_cells * city.grid.resolution_m,
    )
    needed = stretch_floors(city, grid, rules)
    return grid, needed, cut.points


def _pairs(city: PlanningMap, count: int) -> dict[str, list[tuple[Point, Point]]]:
    """The Hamburg suite's two samplings (its seeds)."""
    required = UAVConfig().required_clearance_m
    return {
        "anywhere": sample_pairs(city, count, 7, required_m=required, open_space=False),
        "open space": sample_pairs(city, count, 8, required_m=required, open_space=True),
    }


def main(argv: Sequence[str] | None = None) -> None:
    """Print, per map and sampling, how many paths and walls the stage passes too close."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("datasets", nargs="*", default=list(HAMBURG_DATASETS))
    parser.add_argument("--pairs", type=int, default=50)
    parser.add_argument("--stage", choices=("taut", "shortcut"), default="taut")
    args = parser.parse_args(argv)
    root = data_root()
    assert root is not None, "no benchmark data"
    print("| map | sampling | paths | violating paths | violating pieces | buildings | worst m |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for name in args.datasets:
        footprints = load_footprints(root, name)
        city = build_map(footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
        for sampling, pairs in _pairs(city, args.pairs).items():
            checks = []
            for start, goal in pairs:
                problem = PlanningProblem(city, start, goal)
                try:
                    before, floors, after = stage_paths(problem, args.stage)
                except PlanningError:
                    continue
                reach = problem.config.shortcut_keeps_at_most_m
                checks.append(check_floors(city.world, before, floors, after, reach_m=reach))
            bad = [c for c in checks if c.violations]
            worst = max((c.shortfall_m for c in checks), default=math.nan)
            print(
                f"| {name} | {sampling} | {len(checks)} | {len(bad)} | "
                f"{sum(c.violations for c in checks)} | {sum(c.buildings for c in checks)} | "
                f"{worst:.3f} |"
            )


if __name__ == "__main__":
    main()
