import numpy as np
import shapely

from planner import build_map, plan
from planner.geometry.metrics import resample
from planner.geometry.sampling import segment_clearance, segment_keeps
from planner.static.smoothing import ShortcutRules, segment_clearances, shortcut


def test_straightens_a_zigzag_in_open_space_and_reports_the_change():
    city = build_map([], bounds=(0, 0, 10, 10))
    zigzag = np.array([[0.5, 0.5], [1.5, 1.5], [2.5, 0.5], [3.5, 1.5], [4.5, 0.5]])
    result = shortcut(city, zigzag, ShortcutRules(1.1))
    assert result.changed
    assert result.points.tolist() == [[0.5, 0.5], [4.5, 0.5]]


def test_leaves_a_straight_segment_alone():
    city = build_map([], bounds=(0, 0, 10, 10))
    result = shortcut(city, np.array([[1.0, 1.0], [9.0, 9.0]]), ShortcutRules(1.1))
    assert not result.changed


def test_never_cuts_closer_than_the_floor():
    block = shapely.box(4, 0, 6, 6)
    city = build_map([block], bounds=(0, 0, 10, 10), resolution=0.5)
    around = np.array([[1.0, 1.0], [2.0, 8.0], [5.0, 9.0], [8.0, 8.0], [9.0, 1.0]])
    for floor in (1.1, 2.0):
        result = shortcut(city, around, ShortcutRules(floor, floor))
        assert city.world.polyline_clearance(result.points) >= floor
    assert len(shortcut(city, around, ShortcutRules(1.1, 1.1)).points) < len(around)


BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]


def _town_path():
    city = build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)
    return city, plan(city, (4.0, 4.0), (90.0, 92.0), algorithm="astar").waypoints


def test_a_shortcut_keeps_the_clearance_of_the_stretch_it_replaces():
    city, path = _town_path()
    own = segment_clearances(city, path)
    result = shortcut(city, path, ShortcutRules(1.1, 6.0, keep="stretch", slack_m=0.5)).points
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
    stretch = shortcut(city, path, ShortcutRules(1.1, 6.0, keep="stretch")).points
    bottleneck = shortcut(city, path, ShortcutRules(1.1, 6.0, keep="bottleneck")).points
    assert plan_length(bottleneck) < plan_length(stretch)
    assert mean_clearance(city, stretch) > mean_clearance(city, bottleneck)


def plan_length(points):
    return float(np.hypot(*np.diff(points, axis=0).T).sum())


def mean_clearance(city, points):
    return float(city.world.distances(resample(points, 0.5)).mean())


def _random_town(seed):
    rng = np.random.default_rng(seed)
    corners = rng.uniform(0, 90, size=(25, 2))
    sizes = rng.uniform(2, 12, size=(25, 2))
    boxes = [shapely.box(x, y, x + w, y + h) for (x, y), (w, h) in zip(corners, sizes, strict=True)]
    return build_map(boxes, bounds=(0, 0, 100, 100), resolution=1.0), rng


def test_the_block_walk_answers_as_reading_every_sample_does():
    for seed in range(3):
        city, rng = _random_town(seed)
        grid = city.grid
        args = (grid.min_x, grid.min_y, grid.resolution_m)
        for _ in range(400):
            ax, ay, bx, by = rng.uniform(0, 100, size=4)
            value = segment_clearance(city.clearance_m, *args, ax, ay, bx, by, -np.inf)
            for needed in (value, np.nextafter(value, np.inf), value - 0.3, value + 0.3, 2.0):
                full = segment_clearance(city.clearance_m, *args, ax, ay, bx, by, needed)
                keeps = segment_keeps(
                    city.clearance_m, city.clearance_blocks, *args, ax, ay, bx, by, needed
                )
                assert keeps == (full >= needed), (seed, ax, ay, bx, by, needed)


def _greedy_reference(city, points, needed):
    """The shortcut rule checked sample by sample: extend each reach until a check fails."""
    grid = city.grid
    args = (city.clearance_m, grid.min_x, grid.min_y, grid.resolution_m)
    kept, floors, anchor = [0], [], 0
    while anchor < len(points) - 1:
        reach, floor = anchor + 1, needed[anchor]
        while reach + 1 < len(points):
            threshold = min(floor, needed[reach])
            a, b = points[anchor], points[reach + 1]
            if segment_clearance(*args, a[0], a[1], b[0], b[1], threshold) < threshold:
                break
            floor, reach = threshold, reach + 1
        kept.append(reach)
        floors.append(floor)
        anchor = reach
    return kept, floors


def test_each_shortcut_keeps_what_the_stretch_it_replaced_needed_as_a_full_check_finds():
    for seed in range(6):
        city, rng = _random_town(seed)
        free = np.argwhere(city.free_mask(1.1))
        cells = free[rng.choice(len(free), size=40)]
        walk = city.grid.centers_of(cells[np.argsort(cells[:, 0] + 0.3 * cells[:, 1])])
        result = shortcut(city, walk, ShortcutRules(1.1, 6.0, slack_m=0.5))
        own = segment_clearances(city, walk)
        needed = np.maximum(np.minimum(own, 6.0) - 0.5, 1.1)
        kept, floors = _greedy_reference(city, walk, needed)
        assert result.points.tolist() == walk[kept].tolist()
        assert result.floors_m.tolist() == floors
        assert len(kept) < len(walk) - 5  # it did cut
        for i in range(len(kept) - 1):  # each cut keeps the least its stretch needed
            assert result.floors_m[i] == needed[kept[i] : kept[i + 1]].min() >= 1.1
            if kept[i + 1] - kept[i] > 1:
                cut = walk[[kept[i], kept[i + 1]]]
                assert segment_clearances(city, cut)[0] >= result.floors_m[i]
