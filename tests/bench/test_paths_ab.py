"""bench.ab.paths: the comparison sees what differs, and HEAD against the working tree is equal."""

import math

import pytest

from bench.ab import paths
from bench.ab.trees import check_inside
from planner import UAVConfig


def _row(pair, algorithm="astar", length=10.0, clearance=1.5, status="reached"):
    return {
        "case": "paper",
        "sampling": "paper pairs",
        "pair": pair,
        "algorithm": algorithm,
        "status": status,
        "length_m": length,
        "min_clearance_m": clearance,
    }


def test_the_comparison_sees_an_injected_difference():
    old = [_row(0), _row(1), _row(2), _row(0, "apf", status="local_minimum")]
    new = [
        _row(0),
        _row(1, length=10.002),
        _row(2, clearance=1.5004),
        _row(0, "apf", length=None, clearance=None, status="planning_timeout"),
    ]
    astar, apf = paths.compare(old, new)
    assert (astar.pairs, astar.statuses_differ, astar.lengths_differ) == (3, 0, 1)
    assert astar.max_length_diff_m == pytest.approx(0.002)
    assert astar.clearances_differ == 0  # 0.4 mm is within the 1 mm tolerance
    assert astar.max_clearance_diff_m == pytest.approx(0.0004)
    assert astar.differs
    assert apf.statuses_differ == 1 and math.isinf(apf.max_length_diff_m) and apf.differs
    both = paths.paired(old, new)
    listed = [(o["algorithm"], o["pair"]) for o, n in both if paths.plan_differs(o, n)]
    assert listed == [("astar", 1), ("apf", 0)]


def test_equal_plans_do_not_differ():
    old = [_row(0), _row(1, clearance=math.inf)]
    (group,) = paths.compare(old, [dict(row) for row in old])
    assert not group.differs and group.max_length_diff_m == 0 and group.max_clearance_diff_m == 0


def test_a_plan_of_one_side_only_is_an_error():
    with pytest.raises(ValueError, match="new side only"):
        paths.compare([_row(0)], [_row(0), _row(1)])


def test_the_inputs_are_plain_coordinates_with_the_changed_vehicle_settings():
    case = paths.paper_case(2)
    assert UAVConfig(**case["uav"]) == paths.paper.UAV  # only what differs from the defaults
    assert case["uav"] == {"radius_m": 0.2}  # the safety distance is the default 0.6 m
    assert [(p["start"], p["goal"]) for p in case["pairs"]] == list(paths.paper.PAIRS[:2])
    assert {o["type"] for o in case["obstacles"]} == {"Polygon"}


def test_a_run_that_imported_another_trees_planner_is_refused(tmp_path):
    with pytest.raises(SystemExit, match="not in that tree"):
        check_inside(tmp_path, str(paths.__file__))


def test_head_against_the_working_tree_on_the_paper_case(monkeypatch, capsys):
    # Both sides in pure Python: the same code either way, and no cold compile of the exported
    # tree's kernels (minutes); the hand run, python -m bench.ab.paths REV, uses the kernels.
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert paths.main(["HEAD", "--maps", "paper", "--pairs", "2"]) == 0
    out = capsys.readouterr().out
    assert "skyroute-ab-" in out.splitlines()[0]  # the old side imported the exported planner
    rows = [line for line in out.splitlines() if line.startswith("| paper |")]
    assert len(rows) == 4 and all("| 2 | 0 | 0 |" in row for row in rows)
    assert "groups that differ: 0 of 4" in out
