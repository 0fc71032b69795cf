"""Obstacles cut to a map's box: those inside are kept as they are, those across it cut."""

from __future__ import annotations

import shapely

from planner.core.types import Bounds, Obstacle
from planner.geometry.obstacles import as_obstacles
from planner.geometry.world import clip_obstacles


def test_an_obstacle_inside_the_box_is_kept_as_the_same_object():
    inside, across = as_obstacles(
        [
            Obstacle("inside", shapely.box(2, 2, 4, 4)),
            Obstacle("across", shapely.box(8, 2, 14, 4)),
        ]
    )
    kept, cut = clip_obstacles([inside, across], Bounds(0, 0, 10, 10))
    assert cut
    assert kept[0] is inside  # not made again: a window of a city keeps thousands of these
    assert kept[1] is not across
    assert kept[1].geometry.bounds == (8.0, 2.0, 10.0, 4.0)


def test_an_obstacle_that_only_touches_the_box_from_outside_is_dropped():
    touching = Obstacle("outside", shapely.box(10, 2, 12, 4))
    kept, cut = clip_obstacles(
        [touching, Obstacle("in", shapely.box(1, 1, 2, 2))], Bounds(0, 0, 10, 10)
    )
    assert cut
    assert [o.id for o in kept] == ["in"]
