import math

import numpy as np
import pytest
import shapely

from planner import PlannerConfig, build_map, plan
from planner.core.config import TautConfig
from planner.core.deadline import Deadline
from planner.core.errors import PlanningCancelledError
from planner.core.types import Bounds
from planner.geometry.edges import EdgeIndex
from planner.geometry.metrics import path_length
from planner.static.smoothing import ShortcutRules, shortcut
from planner.static.taut.tautening import tauten

BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]
BOX = shapely.box(4, 0, 6, 4)
NO_DEADLINE = Deadline.never()  # no timing in tests: a loaded machine must not fail them


def _segment_clearances(geometries, points):
    union = shapely.union_all(geometries)
    return [
        shapely.distance(shapely.LineString(points[i : i + 2]), union)
        for i in range(len(points) - 1)
    ]


def _wall_shortfall(geometries, before, floors, after):
    """By how much ``after`` passes a 1 m piece of wall closer than ``before`` had to keep.

    A piece owes the floor of ``before``'s nearest segment (the larger of two that tie), or
    ``before``'s distance if less (as :mod:`bench.ab.floor_keeping` measures, with shapely).
    """
    segments = [shapely.LineString(before[k : k + 2]) for k in range(len(before) - 1)]
    line, worst = shapely.LineString(after), 0.0
    for ring in shapely.get_rings(shapely.get_parts(geometries)):
        coords = shapely.get_coordinates(ring)
        for a, b in zip(coords[:-1], coords[1:], strict=True):
            count = max(1, math.ceil(math.dist(a, b)))
            for k in range(count):
                piece = shapely.LineString([a + (b - a) * k / count, a + (b - a) * (k + 1) / count])
                near = [shapely.distance(piece, s) for s in segments]
                floor = max(f for d, f in zip(near, floors, strict=True) if d <= min(near) + 1e-9)
                owed = min(floor, min(near))
                worst = max(worst, owed - shapely.distance(piece, line))
    return worst


def _shortest_over_box(floor):
    """Shortest path from (0.5, 2) to (9.5, 2) keeping ``floor`` from BOX: tangent, arc, top.

    The case is symmetric about x = 5: twice (tangent to the corner (4, 4)'s circle, arc to
    the circle's top), plus the 2 m along the top.
    """
    distance = math.dist((0.5, 2.0), (4.0, 4.0))
    towards_start = math.pi + math.atan2(2.0, 3.5)  # the angle of the start seen from the corner
    touching = towards_start - math.acos(floor / distance)
    arc = floor * (touching - math.pi / 2)
    return 2 * (math.sqrt(distance**2 - floor**2) + arc) + 2.0


def test_tautens_a_bend_to_its_floor_and_close_to_the_shortest_path():
    index = EdgeIndex.over([BOX], Bounds(0, 0, 10, 10))
    bent = np.array([[0.5, 2.0], [2.0, 6.5], [5.0, 7.0], [8.0, 6.5], [9.5, 2.0]])
    result = tauten(index, bent, np.full(4, 1.0))
    assert result.points[[0, -1]].tolist() == [[0.5, 2.0], [9.5, 2.0]]
    assert min(_segment_clearances([BOX], result.points)) == pytest.approx(1.0, abs=0.01)
    shortest = _shortest_over_box(1.0)
    # local moves, each bend split once round its corner: here it stops 1.3 % above the optimum
    assert shortest <= path_length(result.points) <= 1.015 * shortest
    assert result.saved_m == pytest.approx(path_length(bent) - path_length(result.points))


@pytest.mark.parametrize(("splits", "above"), [(0, 0.037), (1, 0.0126), (2, 0.0044)])
def test_each_round_of_bend_splits_brings_the_bend_closer_to_the_arc(splits, above):
    # one vertex per bend stops 3.7 % above the shortest path (tangents and arcs); each round
    # of splits gives the bends round the box's corners more vertices on the arc
    index = EdgeIndex.over([BOX], Bounds(0, 0, 10, 10))
    bent = np.array([[0.5, 2.0], [2.0, 6.5], [5.0, 7.0], [8.0, 6.5], [9.5, 2.0]])
    result = tauten(index, bent, np.full(4, 1.0), TautConfig(bend_splits=splits))
    above_shortest = path_length(result.points) / _shortest_over_box(1.0) - 1
    assert above_shortest == pytest.approx(above, abs=5e-4)
    assert min(_segment_clearances([BOX], result.points)) >= 1.0 - 1e-9
    assert len(result.points) == 4 + splits


def test_never_brings_a_wall_below_its_floor_and_only_shortens():
    city = build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)
    for goal in ((90.0, 92.0), (92.0, 40.0), (40.0, 93.0)):
        path = plan(city, (4.0, 4.0), goal, algorithm="astar", deadline=NO_DEADLINE).waypoints
        cut = shortcut(city, path, ShortcutRules(1.1, 6.0, slack_m=0.5))
        result = tauten(city.world.edges, cut.points, cut.floors_m)
        unsplit = tauten(city.world.edges, cut.points, cut.floors_m, TautConfig(bend_splits=0))
        assert path_length(result.points) <= path_length(unsplit.points) + 1e-9
        assert len(result.floors_m) == len(result.points) - 1
        assert _wall_shortfall(BLOCKS, cut.points, cut.floors_m, result.points) <= 1e-9
        assert result.floors_m.min() >= cut.floors_m.min()
        assert min(_segment_clearances(BLOCKS, result.points)) >= 1.1
        assert path_length(result.points) < path_length(cut.points)


def test_each_wall_keeps_the_floor_of_the_stretch_that_passed_it():
    # a high floor on the right half: the tautened path must keep it from the walls that half
    # passed (the box's right side and the right of its top), the left's only from the others
    index = EdgeIndex.over([BOX], Bounds(0, 0, 10, 10))
    bent = np.array([[0.5, 2.0], [2.0, 7.5], [5.0, 7.5], [8.0, 7.5], [9.5, 2.0]])
    floors = np.array([1.0, 1.0, 2.5, 2.5])
    assert all(c >= f for c, f in zip(_segment_clearances([BOX], bent), floors, strict=True))
    right = shapely.LineString([(5, 4), (6, 4), (6, 0)])
    for splits in (0, 1, 2):
        result = tauten(index, bent, floors, TautConfig(bend_splits=splits))
        assert _wall_shortfall([BOX], bent, floors, result.points) <= 1e-9
        assert shapely.distance(right, shapely.LineString(result.points)) >= 2.5 - 1e-9
        # the 1 m stretch still comes down below 2.5 m on the left of the box
        assert min(_segment_clearances([BOX], result.points)) < 2.0
        assert path_length(result.points) < path_length(bent)


def test_a_low_floor_does_not_spread_to_a_wall_a_higher_stretch_passed():
    # the chord would keep the right stretch's 1 m from the box that the left stretch passed at
    # 3 m (coming down to 1.03 m): merging the floors into the smaller spread the low floor
    # over the left stretch's wall; the vertex must stay far enough to keep that wall's 3 m
    box = shapely.box(1, 0, 3, 5)
    index = EdgeIndex.over([box], Bounds(0, 0, 12, 12))
    bent = np.array([[0.0, 8.0], [6.0, 8.0], [10.0, 2.0]])
    floors = np.array([3.0, 1.0])
    for splits in (0, 1):
        result = tauten(index, bent, floors, TautConfig(bend_splits=splits))
        assert shapely.distance(box, shapely.LineString(result.points)) >= 3.0 - 1e-9
        assert _wall_shortfall([box], bent, floors, result.points) <= 1e-9
        assert path_length(result.points) < path_length(bent) - 0.1


def test_is_deterministic():
    city = build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)
    path = plan(city, (4.0, 4.0), (90.0, 92.0), algorithm="astar", deadline=NO_DEADLINE).waypoints
    cut = shortcut(city, path, ShortcutRules(1.1, 6.0, slack_m=0.5))
    first = tauten(city.world.edges, cut.points, cut.floors_m)
    second = tauten(city.world.edges, cut.points.copy(), cut.floors_m.copy())
    assert np.array_equal(first.points, second.points)
    assert np.array_equal(first.floors_m, second.floors_m)


def test_in_open_space_the_path_becomes_its_chord():
    index = EdgeIndex.over([], Bounds(0, 0, 10, 10))
    zigzag = np.array([[0.5, 0.5], [3.0, 4.0], [6.0, 1.0], [9.5, 9.5]])
    result = tauten(index, zigzag, np.array([2.0, 1.5, 3.0]))
    assert result.points.tolist() == [[0.5, 0.5], [9.5, 9.5]]
    assert result.floors_m.tolist() == [1.5]


def test_a_vertex_that_leaves_merges_its_floors_into_the_smaller():
    index = EdgeIndex.over([BOX], Bounds(0, 0, 10, 10))
    wiggle = np.array([[0.5, 8.0], [3.0, 8.5], [9.5, 8.0]])  # far above the box: goes straight
    result = tauten(index, wiggle, np.array([2.5, 1.5]))
    assert result.points.tolist() == [[0.5, 8.0], [9.5, 8.0]]
    assert result.floors_m.tolist() == [1.5]


def test_a_cancelled_deadline_stops_it():
    city = build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)
    path = plan(city, (4.0, 4.0), (90.0, 92.0), algorithm="astar", deadline=NO_DEADLINE).waypoints
    cut = shortcut(city, path, ShortcutRules(1.1, 6.0, slack_m=0.5))
    deadline = Deadline.never()
    deadline.cancel()
    with pytest.raises(PlanningCancelledError):
        tauten(city.world.edges, cut.points, cut.floors_m, deadline=deadline)


class _CountingDeadline(Deadline):
    """A deadline that never ends and counts how often the taut pass checks it."""

    def __init__(self) -> None:
        super().__init__()
        self.checks = 0

    def check(self, stage: str) -> None:
        self.checks += stage == "tautening"
        super().check(stage)


def test_a_long_sweep_checks_the_deadline_every_few_hundred_visits():
    index = EdgeIndex.over([BOX], Bounds(0, 0, 1000, 10))
    xs = np.linspace(0.5, 999.5, 1001)
    wiggle = np.column_stack([xs, 8.0 + 0.2 * (np.arange(len(xs)) % 2)])  # 999 interior vertices
    counter = _CountingDeadline()
    one_sweep = TautConfig(sweeps=1, bend_splits=0)
    result = tauten(index, wiggle, np.full(len(xs) - 1, 1.0), one_sweep, deadline=counter)
    assert len(result.points) < len(xs)  # it did the sweep
    assert counter.checks >= 999 // 256  # not once per sweep: one kernel call is bounded


@pytest.mark.parametrize("algorithm", ["astar_smooth", "astar_apf"])
def test_the_planners_come_out_shorter_with_it_and_keep_the_required_clearance(algorithm):
    city = build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)
    taut = plan(city, (4.0, 4.0), (90.0, 92.0), algorithm=algorithm, deadline=NO_DEADLINE)
    loose = plan(
        city,
        (4.0, 4.0),
        (90.0, 92.0),
        algorithm=algorithm,
        deadline=NO_DEADLINE,
        config=PlannerConfig(tautening=False),
    )
    assert taut.metrics.length_m < loose.metrics.length_m
    assert taut.metrics.min_clearance_m >= 1.1
    line = shapely.LineString(taut.waypoints)
    assert shapely.distance(line, shapely.union_all(BLOCKS)) >= 1.1
