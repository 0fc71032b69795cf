"""The walls' floors of the taut pass, found by ``prepare`` and read by ``keeps``."""

import numpy as np
import pytest
import shapely

from planner.core.types import Bounds
from planner.geometry.edges import EdgeIndex
from planner.static.taut.keeps import keeps
from planner.static.taut.walls import HIGH, LOW, RECORD, prepare, walls_of

# a 40 m wall along y = 0 (the bottom of a thin block); the path above it keeps 1 m from its
# left half and 3 m from its right half
INDEX = EdgeIndex.over([shapely.box(0, -1, 40, 0)], Bounds(-10, -10, 50, 20))
PATH = np.array([[0.0, 4.0], [20.0, 4.0], [40.0, 4.0]])
FLOORS = np.array([1.0, 3.0])
EVERY_EDGE = np.arange(len(INDEX.edges), dtype=np.int64)
AROUND = np.array([[-5.0, 1.0], [45.0, 1.0], [20.0, 10.0]])  # a triangle over the whole wall


def _prepared(walls):
    prepare(walls, INDEX.edges, EVERY_EDGE, len(EVERY_EDGE), AROUND)
    return walls


def _keeps(walls, a, b):
    return keeps(*a, *b, INDEX.edges, EVERY_EDGE, len(EVERY_EDGE), walls.edge_floors, walls.pool)


def test_each_half_of_a_wall_keeps_the_floor_of_the_stretch_nearest_to_it():
    walls = _prepared(walls_of(PATH, FLOORS, len(INDEX.edges)))
    wall = int(np.flatnonzero(INDEX.edges[:, 1] == INDEX.edges[:, 3])[0])  # a horizontal edge
    assert walls.edge_floors[wall, LOW] == 1.0 and walls.edge_floors[wall, HIGH] == 3.0
    assert _keeps(walls, (2.0, 2.0), (15.0, 2.0))  # 2 m from the left half: it owes 1 m
    assert not _keeps(walls, (25.0, 2.0), (38.0, 2.0))  # 2 m from the right half: it owes 3 m
    assert _keeps(walls, (25.0, 3.5), (38.0, 3.5))


def test_a_segment_across_both_halves_owes_each_its_own():
    walls = _prepared(walls_of(PATH, FLOORS, len(INDEX.edges)))
    assert not _keeps(walls, (2.0, 2.0), (38.0, 2.0))
    assert not _keeps(walls, (2.0, 0.5), (15.0, 0.5))  # below the left half's floor


@pytest.mark.parametrize("room", [0, RECORD])
def test_an_edge_that_finds_the_pool_full_keeps_its_largest_floor_whole(room):
    walls = _prepared(walls_of(PATH, FLOORS, len(INDEX.edges))._replace(pool=np.empty(room)))
    assert not _keeps(walls, (2.0, 2.0), (15.0, 2.0))  # more than it must, never less
    assert _keeps(walls, (2.0, 3.5), (15.0, 3.5))
