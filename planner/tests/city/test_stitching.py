"""Where one window's plan hands over to the next: the region node near a target, the cut."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely

from planner import build_map
from planner.city.stitching import Leg, Request, Unmeasured, cut_index, cut_near, region_node_near
from planner.core.config import PlannerConfig
from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError
from planner.core.types import Bounds
from planner.core.vehicle import UAVConfig
from planner.geometry.metrics import SearchFacts, measure
from planner.planning import plan_problem, static_polyline
from planner.problem.problem import PlanningProblem

REQUEST = Request(UAVConfig(), PlannerConfig(), Deadline.never())
# a wall from x = 9 to 11 across the whole 100 x 10 m map: two regions of nodes
WALLED = build_map([shapely.box(9, 0, 11, 10)], bounds=(0, 0, 100, 10))
MAP_BOUNDS = Bounds(0, 0, 100, 10)


def _leg(target: tuple[float, float]) -> Leg:
    return Leg(np.array([[3.0, 5.0], target]), MAP_BOUNDS, (3.0, 5.0), np.array(target), False)


def test_the_node_nearest_the_target_in_the_starts_region():
    assert region_node_near(WALLED, _leg((6.3, 5.2)), MAP_BOUNDS, REQUEST) == (6.5, 5.5)
    # inside the wall: the nearest node of the start's side keeps 1.1 m from it (x = 7.5)
    assert region_node_near(WALLED, _leg((9.6, 5.2)), MAP_BOUNDS, REQUEST) == (7.5, 5.5)


def test_a_target_in_another_region_is_none_or_a_proof_where_the_region_is_closed():
    # (80, 5.2) is past the wall and farther than 40 m from every node on the start's side
    wider_city = Bounds(-100, -100, 200, 100)  # the start's region meets the window's edges
    assert region_node_near(WALLED, _leg((80.0, 5.2)), wider_city, REQUEST) is None
    with pytest.raises(GoalUnreachableError, match="closed"):
        region_node_near(WALLED, _leg((80.0, 5.2)), MAP_BOUNDS, REQUEST)


# a field of sheds the plan from (2, 2) to (38, 18) weaves through
SHEDS = build_map(
    [shapely.box(x, y, x + 3, y + 3) for x in (8, 18, 28) for y in (3, 12)],
    bounds=(0, 0, 40, 20),
)


def _problem() -> PlanningProblem:
    return PlanningProblem.checked(
        SHEDS, (2.0, 2.0), (38.0, 18.0), REQUEST.uav, REQUEST.config, Deadline.never()
    )


def _without_time(result):  # type: ignore[no-untyped-def]
    return dataclasses.replace(result.metrics, planning_ms=0.0)


def test_only_the_kept_part_is_measured_and_as_the_whole_plan_cut_would_be():
    problem = _problem()
    whole = plan_problem(problem)
    next_window = Bounds(20, 0, 40, 20)
    index = cut_index(whole.path.points, np.array([24.0, 10.0]), SHEDS, next_window)
    assert index is not None and 0 < index < len(whole.path.points) - 1
    kept = whole.path.points[: index + 1]
    facts = SearchFacts(0.0, whole.metrics.expanded_nodes)
    expected = measure(SHEDS.world, kept, REQUEST.uav.speed_mps, facts)  # the cut part alone
    pending = Unmeasured(static_polyline(problem), problem, 0.0)
    cut = cut_near(pending, np.array([24.0, 10.0]), SHEDS, next_window)
    assert np.array_equal(cut.path.points, kept)
    assert _without_time(cut) == dataclasses.replace(expected, planning_ms=0.0)
    assert cut.metrics.length_m < whole.metrics.length_m


def test_without_a_vertex_in_the_next_window_the_whole_plan_is_kept_and_measured():
    problem = _problem()
    whole = plan_problem(problem)
    pending = Unmeasured(static_polyline(problem), problem, 0.0)
    beyond = Bounds(100, 100, 120, 120)
    cut = cut_near(pending, np.array([24.0, 10.0]), SHEDS, beyond)
    assert np.array_equal(cut.path.points, whole.path.points)
    assert _without_time(cut) == _without_time(whole)
