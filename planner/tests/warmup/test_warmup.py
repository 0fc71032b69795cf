"""The warm-up: its steps and progress, the probe of numba's cache, and what it leaves compiled."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import planner
from planner import Deadline
from planner.warmup.groups import GROUPS, group_named


def _reports(**options: object) -> list[planner.WarmUpProgress]:
    seen: list[planner.WarmUpProgress] = []
    planner.warm_up(progress=seen.append, **options)  # type: ignore[arg-type]
    return seen


def test_in_this_process_every_group_is_one_step_in_order():
    seen = _reports()
    assert [(s.done, s.total) for s in seen] == [(i, len(GROUPS)) for i in range(len(GROUPS) + 1)]
    assert [s.step for s in seen[1:]] == [group.name for group in GROUPS]
    assert all(s.step_s >= 0 and s.cpu_s >= 0 for s in seen)


def test_with_processes_a_cache_that_holds_every_kernel_is_loaded_here_in_one_step():
    # the session compiled every kernel first (tests/conftest.py): nothing for a child to do
    seen = _reports(processes=2)
    assert [(s.done, s.total, s.step) for s in seen] == [(0, 5, ""), (5, 5, "load")]
    assert "cache held them all" in seen[-1].detail


def test_a_cancelled_deadline_stops_the_warm_up():
    deadline = Deadline.never()
    deadline.cancel()
    with pytest.raises(planner.PlanningCancelledError):
        planner.warm_up(deadline=deadline)


# In a fresh process: what the warm-up left in memory, then what the plans of every kind on the
# demo map (static and among movers, with the detours and without hovering, at a level, and the
# closed loop) added, compiled or loaded from disk.
_AFTER_THE_WARM_UP = """
import json, sys
import numba
import planner
from planner import Algorithm, Deadline, PlanningProblem, SimulationConfig, Track

def loaded():
    kernels = set()
    for name, module in list(sys.modules.items()):
        if name.startswith("planner"):
            for value in vars(module).values():
                if isinstance(value, numba.core.registry.CPUDispatcher):
                    kernels |= {(value.py_func.__qualname__, str(sig)) for sig in value.overloads}
    return kernels

planner.warm_up()
before = loaded()
city = planner.build_map(planner.demo_city(), bounds=planner.DEMO_BOUNDS)
mover = Track.constant_velocity("m", 3.0, 0.0, (200.0, 10.0), (0.0, 8.0))
for algorithm in Algorithm:
    for movers in ((), (mover,)):
        planner.plan(city, planner.DEMO_START, planner.DEMO_GOAL, algorithm=algorithm,
                     moving_obstacles=movers, deadline=Deadline.never())
detours = planner.PlannerConfig(margin_keep=0.0)  # the request's margin_keep: 0 runs the detours
planner.plan(city, planner.DEMO_START, planner.DEMO_GOAL, config=detours)
grounded = planner.UAVConfig(can_hover=False)
planner.plan(city, planner.DEMO_START, planner.DEMO_GOAL, uav=grounded, moving_obstacles=(mover,))
at_a_level = planner.UAVConfig(altitude=planner.AltitudeConfig())  # levels near, 3D figures
planner.plan(city, planner.DEMO_START, planner.DEMO_GOAL, uav=at_a_level)
problem = PlanningProblem(city, planner.DEMO_START, planner.DEMO_GOAL)
for _ in planner.simulate(problem, [mover], SimulationConfig(max_steps=60)):
    pass
print(json.dumps(sorted(loaded() - before)))
"""


def test_after_the_warm_up_no_plan_needs_another_kernel():
    run = subprocess.run(
        [sys.executable, "-c", _AFTER_THE_WARM_UP],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    assert json.loads(run.stdout.splitlines()[-1]) == []


def test_groups_are_named_once_each():
    assert len({group.name for group in GROUPS}) == len(GROUPS)
    with pytest.raises(KeyError, match="no warm-up group 'nope'"):
        group_named("nope")
