"""The ablation, the completeness suite and the paper case's length rule, on tiny hand-made maps."""

import math

import pytest
import shapely

from bench.common.datasets import Footprints
from bench.references import free_space
from bench.reports.document import RunInfo, SuiteResults, render
from bench.scenarios import hamburg_pairs
from bench.suites import ablation as ablation_suite
from bench.suites import ablation_variants, endpoint_rule, hamburg_gaps
from bench.suites import completeness as completeness_suite
from bench.suites import paper as paper_suite
from planner import (
    Algorithm,
    LengthRule,
    LocalFrame,
    Obstacle,
    PlannerConfig,
    UAVConfig,
    build_map,
    plan,
)

UAV = UAVConfig()
BOUNDS = (0.0, 0.0, 30.0, 20.0)
GAP_Y = (8.0, 11.0)  # a 3 m door in the wall: joined at 1.1 m (needs 2.2), not at 2.1 (4.2)


def _walls() -> list[Obstacle]:
    lower = shapely.box(14.0, 0.0, 16.0, GAP_Y[0])
    upper = shapely.box(14.0, GAP_Y[1], 16.0, 20.0)
    # a courtyard joined to nothing else
    courtyard = shapely.box(1.0, 2.0, 9.0, 18.0).difference(shapely.box(2.5, 4.0, 7.5, 16.0))
    return [Obstacle("lower", lower), Obstacle("upper", upper), Obstacle("yard", courtyard)]


@pytest.fixture(scope="module")
def walled():
    obstacles = _walls()
    footprints = Footprints("walled", obstacles, BOUNDS, LocalFrame(0.0, 0.0))
    city = build_map(obstacles, bounds=BOUNDS, resolution=1.0)
    required = UAV.required_clearance_m
    spaces = (
        free_space.free_space(footprints, required),
        free_space.free_space(footprints, required + 1.0),
    )
    return city, spaces


def test_free_space_decides_the_door_and_the_courtyard(walled):
    _, (at_required, at_cell) = walled
    west, east, yard = (11.5, 10.0), (25.0, 10.0), (5.0, 10.0)
    assert at_required.joined(west, east) and not at_cell.joined(west, east)
    assert at_required.joined(west, (11.5, 2.5)) and at_cell.joined(west, (11.5, 2.5))
    assert not at_required.joined(yard, west) and not at_required.joined(yard, east)
    assert at_required.joined(yard, (5.0, 12.0)) and at_cell.joined(yard, (5.0, 12.0))
    assert at_required.part_of((15.0, 4.0)) is None  # inside the wall


def test_solve_pairs_counts_solved_and_unjoined(walled):
    city, spaces = walled
    pairs = [((11.5, 10.0), (25.0, 10.0)), ((11.5, 2.5), (11.5, 17.5)), ((5.0, 10.0), (25.0, 3.0))]
    cases = completeness_suite.solve_pairs(
        city, pairs, spaces, dataset="walled", uav=UAV, algorithms=(Algorithm.ASTAR_APF,)
    )
    assert [(c.joined_required, c.joined_cell) for c in cases] == [
        (True, False),
        (True, True),
        (False, False),
    ]
    assert cases[1].solved("astar_apf")
    assert not cases[2].solved("astar_apf") and cases[2].outcomes["astar_apf"] == "goal_unreachable"
    rows, misses = completeness_suite.summarise(cases)
    (row,) = rows
    assert (row.joined_required, row.joined_cell, row.solved_not_joined) == (2, 1, 0)
    assert row.solved_cell == 1 and misses == []


def test_sample_points_keep_the_required_clearance(walled):
    city, _ = walled
    points = completeness_suite.sample_points(city, 20, seed=1, required_m=1.1)
    assert len(points) == 20 and len(set(points)) == 20
    assert city.world.distances(points).min() >= 1.1


def test_endpoints_the_cell_rule_refused_are_counted_and_now_joined(walled):
    city, _ = walled
    beside_the_wall = (12.8, 5.0)  # 1.2 m from the lower wall: its cell is not free
    assert not city.free_mask(1.1)[city.grid.cell_of(*beside_the_wall)]
    row = endpoint_rule.endpoint_row("walled", city, [beside_the_wall, (11.5, 2.5)], 1.1)
    assert (row.points, row.refused_before, row.refused_now) == (2, 1, 0)


def test_the_paper_case_reports_the_length_rule_from_the_planner():
    city = build_map(paper_suite.OBSTACLES, bounds=paper_suite.BOUNDS, resolution=0.1)
    start, goal = paper_suite.PAIRS[0]
    actions = {}
    for ratio in (1.02, 2.0):
        config = PlannerConfig(max_length_ratio=ratio)
        actions[ratio] = plan(city, start, goal, uav=paper_suite.UAV, config=config).metrics
    assert actions[2.0].length_rule is LengthRule.NOT_FIRED
    # on the paper's pair the full astar_apf is ~20 % longer than astar_smooth: the rule fires
    assert actions[1.02].length_rule not in (LengthRule.OFF, LengthRule.NOT_FIRED)


def test_ablation_variants_side_by_side(walled):
    city, _ = walled
    pairs = [((11.5, 2.5), (11.5, 17.5))]
    # once to compile every variant's kernels (on a cold numba cache a variant's first plan can
    # spend its whole deadline compiling: planning_timeout), then the run that is checked
    cities = {v.name: city for v in ablation_variants.VARIANTS}  # one map will do here
    ablation_suite.plan_variants(cities, pairs, dataset="walled", sampling="any", uav=UAV)
    outcomes = ablation_suite.plan_variants(
        cities, pairs, dataset="walled", sampling="any", uav=UAV
    )
    assert [o.variant for o in outcomes] == [v.name for v in ablation_variants.VARIANTS]
    assert all(o.reached for o in outcomes), [(o.variant, o.status) for o in outcomes]
    assert all(o.call_ms >= o.planning_ms for o in outcomes)
    (ruled,) = [o for o in outcomes if o.variant == ablation_variants.RULE_NAME]
    assert ruled.rule_action in {rule.value for rule in LengthRule} - {"off"}
    assert all(not o.rule_action for o in outcomes if o.variant != ablation_variants.RULE_NAME)
    rows = ablation_suite.summarise(outcomes, UAV.required_clearance_m)
    base = rows[0]
    assert base.variant == "astar_smooth" and base.length_ratio == 1.0
    assert base.min_clearance_ratio == 1.0 and base.detours_kept_mean == 0.0
    assert all(r.violations == 0 and 0 <= r.danger_share_pooled <= 1 for r in rows)
    (rule_row,) = [r for r in rows if r.variant == ablation_variants.RULE_NAME]
    assert rule_row.length_ratio <= ablation_variants.LENGTH_RULE_RATIO + 1e-9
    assert sum(rule_row.rule_actions.values()) == 1
    results = ablation_suite.AblationResults(rows, 1, ["walled"], UAV.required_clearance_m)
    cases = completeness_suite.solve_pairs(
        city, pairs, walled[1], dataset="walled", uav=UAV, algorithms=(Algorithm.ASTAR_APF,)
    )
    c_rows, misses = completeness_suite.summarise(cases)
    endpoints = [endpoint_rule.endpoint_row("walled", city, [(12.8, 5.0), (11.5, 2.5)], 1.1)]
    completeness = completeness_suite.CompletenessResults(
        c_rows, misses, 1, 1.1, 1.0, ["walled"], endpoints
    )
    info = RunInfo("python -m bench.run --only ablation", "today", [], [], {}, True)
    text = render(info, SuiteResults(ablation=results, completeness=completeness))
    assert "## 5. Ablation" in text and "`walled`, any" in text
    assert "## 6. Completeness" in text and "pairs joined at 2.1 m solved by astar_apf" in text
    assert "| `walled` | 2 | 1 (50.0 %) | 0 (0.0 %) |" in text
    assert not math.isnan(base.call_ms)


def test_gaps_in_two_processes_equal_one(walled):
    city, _ = walled
    footprints = Footprints("walled", _walls(), BOUNDS, LocalFrame(0.0, 0.0))
    pairs = [((11.5, 2.5), (11.5, 17.5)), ((20.0, 2.0), (28.0, 18.0)), ((12.0, 3.0), (12.0, 16.0))]
    outcomes = hamburg_pairs.plan_pairs(city, pairs, "any", uav=UAV)
    one = hamburg_gaps.measure_gaps(footprints, outcomes, pairs=2)
    two = hamburg_gaps.measure_gaps(footprints, outcomes, pairs=2, workers=2)
    measured = [o for o in one if not math.isnan(o.shortest_m)]
    assert {(o.pair, o.algorithm) for o in measured} == {
        (p, a) for p in (0, 1) for a in hamburg_gaps.GAP_ALGORITHMS
    }
    assert [o.shortest_m for o in one] == pytest.approx([o.shortest_m for o in two], nan_ok=True)
    assert all(o.gap >= -1e-9 for o in measured)


def test_exact_bottleneck_is_half_the_door():
    footprints = Footprints("walled", _walls(), BOUNDS, LocalFrame(0.0, 0.0))
    finder = free_space.Bottlenecks(footprints, 1.1, 2.1)
    door = (GAP_Y[1] - GAP_Y[0]) / 2  # 1.5 m: the grown walls close the door just at 1.5 m
    assert finder.of((11.5, 10.0), (25.0, 10.0)) == pytest.approx(door - 0.05)
    assert math.isnan(finder.of((5.0, 10.0), (25.0, 10.0)))  # the courtyard joins nothing


def test_the_pairs_are_planned_with_the_given_tuning():
    """astar_apf with no potential (nor band), no detours and the cautious floors plans what
    astar_smooth does (a sweep's knob; ``margin_keep`` is astar_apf's own, astar_smooth keeps
    the field's).
    """
    from planner import demo_city

    city = build_map(demo_city(), bounds=(0, 0, 400, 400), resolution=1.0)
    pairs = hamburg_pairs.sample_pairs(city, 4, 3, required_m=1.1, open_space=False)
    plain = PlannerConfig(
        potential_weight=0.0, danger_band_weight=0.0, local_detours=False, margin_keep=0.0
    )
    tuned = hamburg_pairs.plan_pairs(
        city, pairs, "x", algorithms=[Algorithm.ASTAR_APF], config=plain
    )
    default = hamburg_pairs.plan_pairs(city, pairs, "x", algorithms=[Algorithm.ASTAR_APF])
    smooth = hamburg_pairs.plan_pairs(city, pairs, "x", algorithms=[Algorithm.ASTAR_SMOOTH])
    assert [o.length_m for o in tuned] == [o.length_m for o in smooth]
    assert [o.length_m for o in tuned] != [o.length_m for o in default]
