import numpy as np
import shapely

from planner import build_map, plan
from planner.metrics import resample
from planner.smoothing import segment_clearances, shortcut


def test_straightens_a_zigzag_in_open_space_and_reports_the_change():
    city = build_map([], bounds=(0, 0, 10, 10))
    zigzag = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 0.5], [3.5, 1.5], [4.5, 0.5]])
    result = shortcut(city, zigzag, 1.1)
    assert result.changed
    assert result.points.tolist() == [[0.5, 0.5], [4.5, 0.5]]


def test_leaves_a_straight_segment_alone():
    city = build_map([], bounds=(0, 0, 10, 10))
    result = shortcut(city, np.array([[1.0, 1.0], [9.0, 9.0]]), 1.1)
    assert not result.changed


def test_never_cuts_closer_than_the_floor():
    block = shapely.box(4, 0, 6, 6)
    city = build_map([block], bounds=(0, 0, 10, 10), resolution=0.5)
    around = np.array([[1.0, 1.0], [2.0, 8.0], [5.0, 9.0], [8.0, 8.0], [9.0, 1.0]])
    for floor in (1.1, 2.0):
        result = shortcut(city, around, floor, floor)
        assert city.world.polyline_clearance(result.points) >= floor
    assert len(shortcut(city, around, 1.1, 1.1).points) < len(around)


BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]


def _town_path():
    city = build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)
    return city, plan(city, (4.0, 4.0), (90.0, 92.0), algorithm="astar").waypoints


def test_a_shortcut_keeps_the_clearance_of_the_stretch_it_replaces():
    city, path = _town_path()
    own = segment_clearances(city, path)
    result = shortcut(city, path, 1.1, 6.0, keep="stretch", slack_m=0.5).points
    kept = [int(np.flatnonzero((path == point).all(axis=1))[0]) for point in result]
    assert len(kept) < len(path)
    for a, b in zip(kept[:-1], kept[1:], strict=True):
        if b == a + 1:  # an A* step kept as it was: the move grid keeps it clear (exact)
            assert city.world.polyline_clearance(path[[a, b]]) >= 1.1
            continue
        needed = max(1.1, min(own[a:b].min(), 6.0) - 0.5)
        assert segment_clearances(city, path[[a, b]])[0] >= needed - 1e-9


def test_keeping_each_stretch_buys_clearance_over_the_bottleneck_rule():
    city, path = _town_path()
    stretch = shortcut(city, path, 1.1, 6.0, keep="stretch").points
    bottleneck = shortcut(city, path, 1.1, 6.0, keep="bottleneck").points
    assert plan_length(bottleneck) < plan_length(stretch)
    assert mean_clearance(city, stretch) > mean_clearance(city, bottleneck)


def plan_length(points):
    return float(np.hypot(*np.diff(points, axis=0).T).sum())


def mean_clearance(city, points):
    return float(city.world.distances(resample(points, 0.5)).mean())
