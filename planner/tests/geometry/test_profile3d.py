"""A plan at a level's clearance figures in 3D: least distance, mean, danger share, and where.

Each map is hand-made so that the figures can be worked out on paper: the default band (20-60
m, 5 m of vertical clearance) flies the line from (10, 50) to (90, 50) at the band's bottom,
20 m, with a climb of 20 m at the start and a descent of 20 m at the goal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from scipy.integrate import quad

from planner import AltitudeConfig, Obstacle, ObstacleKind, UAVConfig, build_map, plan
from planner.core.config import APFConfig, PlannerConfig
from planner.geometry.profile3d import clearance_figures, prism_distances
from planner.geometry.world import World

BOUNDS = (0, 0, 100, 100)
START, GOAL = (10.0, 50.0), (90.0, 50.0)
UAV = UAVConfig(altitude=AltitudeConfig())


def _plan(*obstacles: Obstacle, config: PlannerConfig | None = None, start=START):
    result = plan(build_map(list(obstacles), bounds=BOUNDS), start, GOAL, uav=UAV, config=config)
    assert result.level is not None and result.level.cruise_m == 20.0
    return result


def test_a_roof_below_is_nearer_than_the_tower_beside():
    shed = Obstacle("shed", shapely.box(40, 40, 60, 60), top_m=12.0)  # 8 m under the level
    tower = Obstacle("tower", shapely.box(45, 60, 55, 70))  # 10 m aside, at every height
    result = _plan(shed, tower)
    assert result.waypoints[:, 1].tolist() == [50.0] * 4  # the straight line over the shed
    assert result.metrics.min_clearance_m == 8.0  # the vertical gap to the roof
    assert result.level.nearest == "below"
    assert result.level.clearance_horizontal_m == pytest.approx(10.0)  # the tower, at the level


def test_a_tower_beside_is_nearer_than_the_roof_below():
    shed = Obstacle("shed", shapely.box(40, 40, 60, 60), top_m=10.0)  # 10 m under the level
    tower = Obstacle("tower", shapely.box(45, 58, 55, 70))  # 8 m aside
    result = _plan(shed, tower)
    assert result.waypoints[:, 1].tolist() == [50.0] * 4
    assert result.metrics.min_clearance_m == pytest.approx(8.0)
    assert result.level.nearest == "beside"
    assert result.level.clearance_horizontal_m == pytest.approx(8.0)


def test_a_vertical_leg_beside_a_shed_is_nearest():
    shed = Obstacle("shed", shapely.box(0, 53, 20, 60), top_m=12.0)  # 3 m north of the start
    wall = Obstacle("wall", shapely.box(45, 80, 55, 90))  # 30 m north of the line
    result = _plan(shed, wall)
    # the climb passes the shed's side at 3 m from 0 to 12 m; at 20 m it is 8 m over its roof
    assert result.metrics.min_clearance_m == pytest.approx(3.0)
    assert result.level.nearest == "beside"
    assert result.level.clearance_horizontal_m == pytest.approx(30.0)  # the wall, at the level


def test_the_danger_share_in_3d_counts_the_roof_and_its_edges():
    # 5 m over a roof from x = 30 to 70; within sqrt(34) m (a danger distance of 5.83 m) of it
    # where hypot(dx, 5) < sqrt(34): dx < 3, so x from 27 to 73: 46 m of the 120 m flown
    # (80 m at the level, 20 m up, 20 m down; the legs are 20 m from the roof)
    shed = Obstacle("shed", shapely.box(30, 40, 70, 60), top_m=15.0)
    config = PlannerConfig(apf=APFConfig(danger_distance_m=math.sqrt(34.0)))
    result = _plan(shed, config=config)
    assert result.metrics.min_clearance_m == 5.0 and result.level.nearest == "below"
    assert result.metrics.danger_share == pytest.approx(46.0 / 120.0, abs=1e-12)


def test_the_mean_in_3d_is_the_exact_mean_over_the_flown_path():
    shed = Obstacle("shed", shapely.box(30, 40, 70, 60), top_m=15.0)
    result = _plan(shed)

    def level(x: float) -> float:  # at 20 m: 5 m over the roof, else beside its edge
        return math.hypot(max(30.0 - x, x - 70.0, 0.0), 5.0)

    def leg(z: float) -> float:  # 20 m beside the shed, up to its top at 15 m
        return math.hypot(20.0, max(z - 15.0, 0.0))

    flown = quad(level, 10, 90, points=[30, 70])[0] + 2 * quad(leg, 0, 20, points=[15])[0]
    assert result.metrics.mean_clearance_m == pytest.approx(flown / 120.0, abs=1e-3)


def test_a_vertical_leg_over_a_roof_is_measured_by_its_heights():
    world = World.create([Obstacle("shed", shapely.box(40, 40, 60, 60), top_m=12.0)], BOUNDS)
    over = np.array([[50.0, 50.0], [50.0, 50.0]])  # down from 20 m to 14 m over the roof
    found = clearance_figures(world, over, np.array([20.0, 14.0]), 6.0)
    assert (found.min_m, found.mean_m, found.nearest) == (2.0, 5.0, "below")  # 8 m to 2 m
    assert found.danger_share == pytest.approx(4.0 / 6.0)  # under 18 m: within 6 m


def test_distances_take_the_roof_the_underside_and_the_side_walls():
    shed = Obstacle("shed", shapely.box(40, 40, 60, 60), top_m=12.0)
    zone = Obstacle("zone", shapely.box(0, 0, 20, 100), kind=ObstacleKind.NO_FLY, base_m=60.0)
    soft = Obstacle("soft", shapely.box(70, 0, 100, 100), kind=ObstacleKind.SOFT, weight=2.0)
    world = World.create([shed, zone, soft], BOUNDS)
    at = np.array(
        [
            [50.0, 50.0, 20.0],  # 8 m over the roof
            [63.0, 50.0, 16.0],  # 3 m beside it, 4 m over its top
            [30.0, 50.0, 6.0],  # 10 m beside it at its height, 10 m from the zone's side
            [10.0, 50.0, 45.0],  # 15 m under the zone's floor
            [85.0, 50.0, 5.0],  # in the soft zone, which does not count: the shed 25 m away
        ]
    )
    assert prism_distances(world, at).tolist() == pytest.approx([8.0, 5.0, 10.0, 15.0, 25.0])
    holding = np.array([True, False, True])  # the zone does not hold for the flight
    assert prism_distances(world, at[3:4], holding)[0] == pytest.approx(math.hypot(30.0, 33.0))


def test_no_obstacle_leaves_the_figures_infinite():
    world = World.create([], BOUNDS)
    found = clearance_figures(world, np.array([[0.0, 0.0], [5.0, 0.0]]), np.full(2, 20.0), 6.0)
    assert (found.min_m, found.mean_m, found.danger_share, found.nearest) == (
        math.inf,
        math.inf,
        0.0,
        None,
    )


def test_distances_along_a_path_are_shapelys_on_a_random_map():
    rng = np.random.default_rng(7)
    corners = rng.uniform(0, 90, size=(40, 2))
    sizes = rng.uniform(2, 10, size=(40, 2))
    bases = np.where(rng.random(40) < 0.2, rng.uniform(10, 40, 40), 0.0)
    tops = np.where(rng.random(40) < 0.7, bases + rng.uniform(3, 30, 40), math.inf)
    obstacles = [
        Obstacle(f"o{i}", shapely.box(*c, *(c + s)), base_m=float(b), top_m=float(t))
        for i, (c, s, b, t) in enumerate(zip(corners, sizes, bases, tops, strict=True))
    ]
    world = World.create(obstacles, BOUNDS)
    points = np.repeat(rng.uniform(0, 100, size=(12, 2)), 2, axis=0)  # a leg at every vertex
    heights = rng.uniform(0, 60, size=len(points))
    middles = np.vstack(
        [
            np.column_stack([a + f * (b - a) for f in np.linspace(0, 1, 9)]).reshape(-1, 3)
            for a, b in zip(
                np.column_stack([points, heights])[:-1],
                np.column_stack([points, heights])[1:],
                strict=True,
            )
        ]
    )
    footprints = np.array([o.geometry for o in obstacles], dtype=object)
    expected = [
        np.hypot(
            shapely.distance(shapely.Point(x, y), footprints),
            np.maximum(np.maximum(bases - z, z - tops), 0.0),
        ).min()
        for x, y, z in middles
    ]
    assert prism_distances(world, middles) == pytest.approx(expected, abs=1e-9)
