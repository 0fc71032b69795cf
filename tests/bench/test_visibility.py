"""The gap's shortest-path reference: exact answers on hand-made obstacles, and a cross-check."""

import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from bench.common.datasets import Footprints
from bench.references.visibility import (
    convex_corners,
    ellipse_polygon,
    extremitypathfinder_length,
    inflated_obstacles,
    shortest_path,
)
from bench.scenarios.hamburg_pairs import PairOutcome
from bench.suites.hamburg_gaps import measure_gaps
from planner import Obstacle

README = Path(__file__).resolve().parents[2] / "README.md"
# extremitypathfinder pins numpy 1.26, so it is in the bench extra only, in a venv of its own.
BENCH_VENV_COMMAND = (
    "python3 -m venv .venv-bench && . .venv-bench/bin/activate && "
    "pip install -e '.[test,bench]' && pytest tests/bench/test_visibility.py"
)
NEEDS_EXTREMITYPATHFINDER = (
    "needs extremitypathfinder (the bench extra; it pins numpy 1.26, so it is not in the test "
    f"extra): run it in a virtualenv of its own with: {BENCH_VENV_COMMAND}"
)


def test_shortest_path_bends_round_the_convex_corners():
    block = shapely.box(0, 0, 2, 2)
    path = shortest_path(block, (-1, 1.5), (3, 1.5), upper_bound_m=20)
    assert path.length_m == pytest.approx(2 * math.hypot(1, 0.5) + 2)
    assert path.points.tolist() == [[-1, 1.5], [0, 2], [2, 2], [3, 1.5]]


def test_a_clear_line_is_the_path_and_a_low_bound_finds_none():
    block = shapely.box(0, 0, 2, 2)
    assert shortest_path(block, (-1, 3), (3, 3), upper_bound_m=4).length_m == pytest.approx(4)
    assert shortest_path(block, (-1, 1), (3, 1), upper_bound_m=4.1).length_m == math.inf


def test_courtyard_corners_count_and_its_walls_hold():
    # An L-shaped courtyard: its one reflex corner (5, 5) is where a path inside bends.
    hole = shapely.box(2, 2, 8, 8).difference(shapely.box(5, 5, 8, 8))
    courtyard = shapely.box(0, 0, 10, 10).difference(hole)
    corners, _, _ = convex_corners(courtyard)
    assert sorted(map(tuple, corners.tolist())) == [(0, 0), (0, 10), (5, 5), (10, 0), (10, 10)]
    inside = shortest_path(courtyard, (3, 7), (7, 3), upper_bound_m=20)
    assert inside.length_m == pytest.approx(2 * math.hypot(2, 2))
    assert shortest_path(courtyard, (3, 3), (12, 12), upper_bound_m=100).length_m == math.inf


def test_inflated_obstacles_lie_between_the_buffers():
    footprints = [shapely.box(0, 0, 4, 3), shapely.Point(8, 1).buffer(1.5)]
    clearance, tolerance = 1.5, 0.02
    inflated = inflated_obstacles(footprints, clearance, bounds=(-10, -10, 20, 20))
    union = shapely.union_all(footprints)
    inside = shapely.intersection(inflated, shapely.box(-5, -5, 15, 10))  # not the bounds' wall
    assert inside.within(shapely.buffer(union, clearance, quad_segs=64))
    assert shapely.buffer(union, clearance - 2 * tolerance - 0.002).within(inflated)
    assert not inflated.intersects(shapely.Point(-clearance, 1.5))  # an endpoint at clearance c


def test_ellipse_polygon_holds_every_short_enough_path():
    ellipse = ellipse_polygon((0, 0), (10, 5), 14)
    angles = np.linspace(0, 2 * math.pi, 200)
    # points of the true ellipse boundary: |p - a| + |p - b| = 14
    centre, half = np.array([5, 2.5]), 7.0
    focal = math.hypot(10, 5) / 2
    minor = math.sqrt(half**2 - focal**2)
    heading = math.atan2(5, 10)
    u, v = half * np.cos(angles), minor * np.sin(angles)
    points = centre + np.column_stack(
        [
            u * math.cos(heading) - v * math.sin(heading),
            u * math.sin(heading) + v * math.cos(heading),
        ]
    )
    assert all(ellipse.covers(shapely.Point(p)) for p in points)


def test_extremitypathfinder_agrees_on_a_small_city():
    pytest.importorskip("extremitypathfinder", reason=NEEDS_EXTREMITYPATHFINDER)
    rng = np.random.default_rng(5)
    blocks = [shapely.box(x, y, x + 3, y + 2) for x in range(0, 30, 6) for y in range(0, 20, 5)]
    jitter = [shapely.affinity.rotate(b, float(rng.uniform(-20, 20))) for b in blocks]
    obstacles = inflated_obstacles(jitter, 0.8, bounds=(-5, -5, 35, 25), quad_segs=4)
    start, goal = (-2.0, 1.0), (32.0, 18.0)
    bound = 2 * math.dist(start, goal)
    ours = shortest_path(obstacles, start, goal, upper_bound_m=bound)
    assert math.isfinite(ours.length_m)
    theirs = extremitypathfinder_length(obstacles, start, goal, upper_bound_m=bound)
    assert ours.length_m == pytest.approx(theirs, abs=1e-6)


def test_measure_gaps_never_finds_a_reference_longer_than_the_path():
    block = shapely.box(0, 0, 10, 10)
    footprints = Footprints("block", [Obstacle("b", block)], (-20, -20, 30, 30), None)  # type: ignore[arg-type]
    # A path round the block at 2 m and more; the true shortest at 2 m wraps two arcs.
    waypoints = np.array([[-5.0, 5.0], [-2.0, 12.0], [12.0, 12.0], [15.0, 5.0]])
    line = shapely.LineString(waypoints)
    clearance = shapely.distance(line, block)
    outcome = PairOutcome(
        "test",
        0,
        "astar_apf",
        (-5.0, 5.0),
        (15.0, 5.0),
        "reached",
        length_m=line.length,
        min_clearance_m=clearance,
        waypoints=waypoints,
    )
    (measured,) = measure_gaps(footprints, [outcome])
    to_corner = math.hypot(5, 5)
    tangent = math.sqrt(to_corner**2 - clearance**2)
    arc = math.radians(180 - 45 - 90) + math.pi / 2 - math.acos(clearance / to_corner)
    true_shortest = 2 * (tangent + clearance * arc) + 10
    assert true_shortest - 0.1 < measured.shortest_m <= true_shortest
    assert measured.gap == pytest.approx(line.length / measured.shortest_m - 1)


def test_readme_gives_the_command_of_the_skip_reason():
    # A newcomer who sees the skip finds the same command in the README, and the other way round.
    assert BENCH_VENV_COMMAND in README.read_text()


def test_the_profile_gap_follows_what_the_path_kept_from_each_wall():
    """A path that keeps 2 m from one block and 4 m from the other.

    The profile reference keeps that from each, so it is longer than the plain one (2 m from
    both) and no longer than the path: the profile gap is smaller than the plain gap.
    """
    near, far = shapely.box(0, 0, 10, 10), shapely.box(20, 0, 30, 10)
    footprints = Footprints(
        "blocks",
        [Obstacle("a", near), Obstacle("b", far)],
        (-20, -20, 50, 30),
        None,  # type: ignore[arg-type]
    )
    waypoints = np.array([[-5.0, 12.0], [12.0, 12.0], [18.0, 14.0], [32.0, 14.0], [35.0, 12.0]])
    line = shapely.LineString(waypoints)
    outcome = PairOutcome(
        "test",
        0,
        "astar_apf",
        (-5.0, 12.0),
        (35.0, 12.0),
        "reached",
        length_m=line.length,
        min_clearance_m=shapely.distance(line, near),
        waypoints=waypoints,
    )
    (measured,) = measure_gaps(footprints, [outcome], profile=True)
    assert measured.shortest_m < measured.profile_shortest_m <= line.length
    assert 0 <= measured.profile_gap < measured.gap
