"""Time-aware plan times on a map: static, time-aware with no movers and with ten, side by side.

Each pair is planned the three ways one after the other, warm (wall and CPU time in ms); a
row of the moving suite (:mod:`bench.suites.moving`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from bench.scenarios.hamburg_pairs import sample_pairs
from bench.scenarios.moving import make_scenario
from planner import NoSafePlanError, PlanningMap, PlanningProblem, PlanResult, UAVConfig, plan
from planner.timed.pipeline import plan_timed

__all__ = ["UAV", "SpeedRow", "speed_row"]

UAV = UAVConfig()


@dataclass(frozen=True)
class SpeedRow:
    """Time-aware plan times on one map (ms, warm, per pair side by side; wall and CPU)."""

    map_name: str
    pairs: int
    static_ms: list[float]
    timed_0_ms: list[float]
    timed_10_ms: list[float]
    no_safe_plan_10: int
    static_cpu_ms: list[float] = field(default_factory=list)
    timed_0_cpu_ms: list[float] = field(default_factory=list)
    timed_10_cpu_ms: list[float] = field(default_factory=list)


def _timed(call: Callable[[], PlanResult], wall: list[float], cpu: list[float]) -> PlanResult:
    """Run ``call``, appending its wall and CPU (thread) time in ms (also when it raises)."""
    began, began_cpu = time.perf_counter(), time.thread_time()
    try:
        return call()
    finally:
        wall.append((time.perf_counter() - began) * 1e3)
        cpu.append((time.thread_time() - began_cpu) * 1e3)


def speed_row(city: PlanningMap, map_name: str, pairs: int, seed: int) -> SpeedRow:
    rng = np.random.default_rng(seed)
    row = SpeedRow(map_name, pairs, [], [], [], 0)
    for start, goal in sample_pairs(
        city, pairs, seed, required_m=UAV.required_clearance_m, open_space=False
    ):
        static = partial(plan, city, start, goal, uav=UAV)
        base = _timed(static, row.static_ms, row.static_cpu_ms)
        movers = tuple(
            make_scenario(rng, 0, map_name, "crossing", base, UAV.speed_mps).tracks[0]
            for _ in range(10)
        )
        problem = PlanningProblem(city, start, goal, UAV)
        _timed(partial(plan_timed, problem), row.timed_0_ms, row.timed_0_cpu_ms)
        try:
            _timed(partial(static, moving_obstacles=movers), row.timed_10_ms, row.timed_10_cpu_ms)
        except NoSafePlanError:
            row = replace(row, no_safe_plan_10=row.no_safe_plan_10 + 1)
    return row
