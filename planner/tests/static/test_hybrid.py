from dataclasses import replace

import pytest
import shapely

from planner import PlannerConfig, build_map, plan
from planner.core.types import LengthRule

BLOCKS = [shapely.box(x, y, x + 14, y + 14) for x in range(10, 80, 24) for y in range(10, 80, 24)]
START, GOAL = (4.0, 4.0), (90.0, 92.0)
DEFAULT = PlannerConfig()
# the chain of planner.static.hybrid, as configurations of their own (the rule off)
CHAIN = (
    (LengthRule.NOT_FIRED, True, 1.0),
    (LengthRule.DETOURS_DROPPED, False, 1.0),
    (LengthRule.POTENTIAL_QUARTER, False, 0.25),
    (LengthRule.POTENTIAL_SIXTEENTH, False, 0.0625),
)


@pytest.fixture(scope="module")
def town():
    return build_map(BLOCKS, bounds=(0, 0, 100, 100), resolution=1.0)


def _expected_action(town, ratio):
    """The first variant of the chain within ``ratio`` x astar_smooth, replanned one by one."""
    budget = ratio * plan(town, START, GOAL, algorithm="astar_smooth").metrics.length_m + 1e-9
    for action, detours, fraction in CHAIN:
        config = PlannerConfig(
            local_detours=detours,
            potential_weight=DEFAULT.potential_weight * fraction,
            danger_band_weight=DEFAULT.danger_band_weight * fraction,
        )
        if plan(town, START, GOAL, config=config).metrics.length_m <= budget:
            return action
    return LengthRule.BASELINE


@pytest.mark.parametrize("ratio", [1.0, 1.08, 1.2])  # baseline, 1/4, not fired
def test_the_plan_says_which_fallback_of_the_length_rule_made_it(town, ratio):
    ruled = plan(town, START, GOAL, config=PlannerConfig(max_length_ratio=ratio)).metrics
    assert ruled.length_rule is _expected_action(town, ratio)


def test_the_rule_fires_on_the_town_and_not_with_a_generous_budget(town):
    tight = plan(town, START, GOAL, config=PlannerConfig(max_length_ratio=1.02)).metrics
    generous = plan(town, START, GOAL, config=PlannerConfig(max_length_ratio=2.0)).metrics
    assert tight.length_rule not in (LengthRule.OFF, LengthRule.NOT_FIRED)
    assert generous.length_rule is LengthRule.NOT_FIRED


def test_without_the_rule_or_for_other_planners_it_is_off(town):
    assert plan(town, START, GOAL).metrics.length_rule is LengthRule.OFF
    config = replace(PlannerConfig(), max_length_ratio=1.02)
    smooth = plan(town, START, GOAL, algorithm="astar_smooth", config=config)
    assert smooth.metrics.length_rule is LengthRule.OFF


def test_the_danger_band_trades_length_for_the_share_within_the_danger_distance(town):
    # the town's 10 m streets lie wholly within 6 m of a block; the ring round the blocks is
    # open. The potential alone goes through the streets; the band's 0.1 a metre takes the ring
    bandless = plan(town, START, GOAL, config=PlannerConfig(danger_band_weight=0.0)).metrics
    banded = plan(town, START, GOAL).metrics
    assert bandless.danger_share > 0.6 and banded.danger_share < 0.15
    assert bandless.length_m < banded.length_m < 1.1 * bandless.length_m
