"""The moving-obstacle suite's core on a tiny generated map: rows, rates and the report."""

import pytest

from bench.reports.moving import moving_section, moving_targets
from bench.scenarios.moving import KINDS, make_scenario
from bench.suites import moving as moving_suite
from planner import SimulationConfig, plan


@pytest.fixture(scope="module")
def city():
    return moving_suite.generated_map(3, size_m=120.0, blocks=8)


def test_every_kind_runs_every_method(city):
    import numpy as np

    rng = np.random.default_rng(5)
    base = plan(city, (8.5, 8.5), (110.5, 110.5), uav=moving_suite.UAV)
    results = moving_suite.MovingResults(sim=SimulationConfig(max_steps=400))
    for i, kind in enumerate(KINDS):
        scenario = make_scenario(rng, i, "tiny", kind, base, moving_suite.UAV.speed_mps)
        assert scenario.tracks and all(t.start_s == -5.0 for t in scenario.tracks)
        avoidable = moving_suite._avoidable(city, scenario)
        outcomes = moving_suite.run_scenario(city, scenario, results.sim, avoidable)
        assert [o.method for o in outcomes] == [
            "static",
            "apf",
            "snapshot",
            "ours_full",
            "ours_history",
        ]
        ours = {o.method: o for o in outcomes}
        assert ours["static"].reached and ours["static"].length_m == base.metrics.length_m
        if avoidable:
            assert not ours["ours_full"].separation_loss
        assert not ours["ours_history"].collision
        assert ours["ours_history"].step_ms
        results.outcomes += outcomes
        results.scenarios += 1
    text = "\n".join(moving_section(results))
    assert "ours, closed loop, observe history" in text
    targets = moving_targets(results)
    assert targets[0][0].startswith("observe full")


def test_a_junction_on_a_straight_plan_moves_down_the_street_ahead():
    """A plan with no turn has its junction mid-way; the mover is never parked on the goal."""
    import numpy as np

    open_map = moving_suite.generated_map(3, size_m=120.0, blocks=0)
    straight = plan(open_map, (10.5, 60.5), (110.5, 60.5), uav=moving_suite.UAV)
    assert len(straight.waypoints) == 2
    rng = np.random.default_rng(2)
    scenario = make_scenario(rng, 0, "open", "junction", straight, moving_suite.UAV.speed_mps)
    mover = scenario.tracks[0]
    velocity = np.diff(mover.position_at(np.array([0.0, 1.0])), axis=0)[0]
    assert velocity[0] < 0 and velocity[1] == 0  # down the street ahead, towards the UAV
    arrival = float(straight.times_s[-1])
    assert np.hypot(*(mover.position_at(arrival / 2) - (60.5, 60.5))) < 1e-6  # meets it mid-way
    assert moving_suite._avoidable(open_map, scenario)
