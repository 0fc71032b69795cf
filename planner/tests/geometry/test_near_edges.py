"""The obstacles near a path over the edge index: the same as the tree's dwithin query."""

from __future__ import annotations

import numpy as np
import shapely

from planner.core.types import Obstacle
from planner.geometry.near_edges import obstacles_near
from planner.geometry.world import World


def _random_world(rng: np.random.Generator) -> World:
    """60 footprints (boxes, rotated triangles, one with a hole, one of two parts) on 200 m."""
    shapes = []
    for k in range(60):
        x, y = rng.uniform(0, 190, 2)
        w, h = rng.uniform(1, 25, 2)
        if k % 3 == 0:
            corners = rng.uniform(-12, 12, (3, 2)) + (x, y)
            shape = shapely.Polygon(corners).buffer(0)
        else:
            shape = shapely.box(x, y, min(x + w, 200), min(y + h, 200))
        shapes.append(shape)
    shapes.append(shapely.box(20, 20, 80, 80).difference(shapely.box(30, 30, 70, 70)))
    shapes.append(shapely.MultiPolygon([shapely.box(150, 5, 160, 15), shapely.box(170, 5, 180, 9)]))
    obstacles = [Obstacle(f"o{k}", s) for k, s in enumerate(shapes) if not s.is_empty]
    return World.create(obstacles, (0, 0, 200, 200))


def test_the_obstacles_near_random_paths_are_the_trees_dwithin():
    rng = np.random.default_rng(11)
    world = _random_world(rng)
    for trial in range(200):
        points = rng.uniform(0, 200, (int(rng.integers(1, 6)), 2))
        if trial % 10 == 0:
            points = np.array([[50.0, 50.0], [55.0, 52.0]])  # in the hole of the ring
        near_m = float(rng.choice([0.0, 1.1, 6.0, 15.0]))
        pieces = (
            shapely.points(points)
            if len(points) == 1
            else shapely.linestrings(np.stack([points[:-1], points[1:]], axis=1))
        )
        expected = np.unique(world.tree.query(pieces, predicate="dwithin", distance=near_m)[1])
        assert obstacles_near(world, points, near_m).tolist() == expected.tolist()


def test_a_path_inside_a_footprint_far_from_its_edges_is_near_it():
    big = Obstacle("big", shapely.box(0, 0, 100, 100))
    world = World.create([big], (-10, -10, 110, 110))
    assert obstacles_near(world, np.array([[40.0, 50.0], [60.0, 50.0]]), 6.0).tolist() == [0]
    assert obstacles_near(world, np.array([[-8.0, 50.0], [-8.0, 60.0]]), 6.0).tolist() == []
