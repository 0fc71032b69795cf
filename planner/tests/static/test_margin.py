"""Issue 23: each stretch keeps its exact margin, not the grid field's cautious value of it."""

import numpy as np
import pytest
import shapely

from planner import PlannerConfig, build_map, plan
from planner.static.exact import exact_segment_clearances
from planner.static.smoothing import ShortcutRules, segment_clearances, shortcut, stretch_floors
from planner.static.taut.tautening import tauten

BOX = shapely.box(0, 0, 10, 10)
# round the box's corner 3 m off it, on cell boundaries (y = 13, x = 13), where the grid field's
# bound is furthest below the truth
AROUND = np.array([[2.0, 13.0], [13.0, 13.0], [13.0, 2.0]])


@pytest.fixture(scope="module")
def city():
    return build_map([BOX], bounds=(0, 0, 20, 20), resolution=1.0)


def test_the_grid_field_under_rates_the_stretch(city):
    exact = exact_segment_clearances(city.world.edges, AROUND)
    assert exact.tolist() == [3.0, 3.0]
    assert segment_clearances(city, AROUND).max() < 3.0 - 0.3


def test_exact_clearances_are_capped_and_zero_where_a_segment_crosses(city):
    assert exact_segment_clearances(city.world.edges, AROUND, 2.5).tolist() == [2.5, 2.5]
    through = np.array([[5.0, 15.0], [5.0, 5.0], [15.0, 5.0]])
    assert exact_segment_clearances(city.world.edges, through).tolist() == [0.0, 0.0]


def test_floors_take_the_exact_margin_with_margin_keep_one(city):
    exact = stretch_floors(city, AROUND, ShortcutRules(1.1, 6.0, slack_m=0.5, margin_keep=1.0))
    cautious = stretch_floors(city, AROUND, ShortcutRules(1.1, 6.0, slack_m=0.5))
    half = stretch_floors(city, AROUND, ShortcutRules(1.1, 6.0, slack_m=0.5, margin_keep=0.5))
    assert exact.tolist() == [3.0, 3.0]
    assert (cautious < 3.0 - 0.8).all()
    assert half == pytest.approx(0.5 * (exact + cautious))


@pytest.mark.parametrize(("keep", "kept_m"), [(1.0, 3.0), (0.0, None)])
def test_the_stretch_keeps_its_exact_margin_through_shortcut_and_taut_pass(city, keep, kept_m):
    cut = shortcut(city, AROUND, ShortcutRules(1.1, 6.0, slack_m=0.5, margin_keep=keep))
    taut = tauten(city.world.edges, cut.points, cut.floors_m)
    clearance = city.world.polyline_clearance(taut.points)
    if kept_m is not None:
        assert clearance >= kept_m - 1e-9
    else:  # the cautious floor lets the taut pass pull the stretch below its margin
        assert clearance < 3.0 - 0.8


def test_an_exact_shortcut_is_taken_where_the_field_cannot_prove_it(city):
    wiggle = np.array([[2.0, 13.0], [6.0, 13.5], [11.0, 13.0], [16.0, 13.0]])
    cautious = shortcut(city, wiggle, ShortcutRules(3.0, 6.0))
    exact = shortcut(city, wiggle, ShortcutRules(3.0, 6.0, margin_keep=1.0))
    assert len(cautious.points) == len(wiggle)  # the field says y = 13 keeps less than 3 m
    assert exact.points.tolist() == [[2.0, 13.0], [16.0, 13.0]]
    assert exact.floors_m.tolist() == [3.0]


def test_astar_apf_keeps_more_margin_than_before_on_a_town():
    blocks = [
        shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)
    ]
    town = build_map(blocks, bounds=(0, 0, 100, 100), resolution=1.0)
    now = plan(town, (4.0, 4.0), (90.0, 92.0)).metrics
    before = plan(town, (4.0, 4.0), (90.0, 92.0), config=PlannerConfig(margin_keep=0.0)).metrics
    assert now.min_clearance_m > before.min_clearance_m
    assert now.danger_share < before.danger_share
    assert now.min_clearance_m >= 1.1
