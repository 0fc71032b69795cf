import numpy as np
import shapely

from bench.ab.floor_keeping import check_floors
from planner.geometry.world import World

# a 3 m stretch over a box, then a 1 m stretch that passes the box no nearer than 4.2 m
WORLD = World.create([shapely.box(1, 0, 3, 5)], (0, 0, 12, 12))
BEFORE = np.array([[0.0, 8.0], [6.0, 8.0], [10.0, 2.0]])
FLOORS = np.array([3.0, 1.0])


def test_the_path_itself_keeps_every_floor():
    check = check_floors(WORLD, BEFORE, FLOORS, BEFORE, reach_m=6.0)
    assert check.pieces > 0
    assert (check.violations, check.buildings, check.shortfall_m) == (0, 0, 0.0)


def test_the_chord_that_spreads_the_low_floor_over_the_box_is_caught():
    chord = BEFORE[[0, -1]]  # 1.03 m from the box that the 3 m stretch passed
    check = check_floors(WORLD, BEFORE, FLOORS, chord, reach_m=6.0)
    distance = shapely.distance(shapely.box(1, 0, 3, 5), shapely.LineString(chord))
    assert check.violations > 0 and check.buildings == 1
    assert abs(check.shortfall_m - (3.0 - distance)) < 1e-9
