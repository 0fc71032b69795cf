"""The warm-up's groups: tiny plans that each compile one family of numba kernels.

Numba compiles a kernel, and every kernel it calls, the first time it runs with new argument
types; with ``cache=True`` the result is written to numba's on-disk cache, where any process
loads it again in milliseconds. A group runs the smallest plans that reach its kernels with the
argument types real plans give them. The groups come in the order a first static plan needs
them (the search, fields and shortcuts, the taut pass, the APF detours), the time-aware ones
last; they share some kernels (the map's and the search's), which the first to run compiles.

One after the other on one core the four take about 20, 18, 11 and 18 s of CPU (``python -m
bench.suites.cold_start --steps``); two processes share them as static and apf beside taut and
timed (which begins once static has compiled the map's kernels and the search's).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely

from planner import planning
from planner.core.config import Algorithm, PlannerConfig
from planner.core.deadline import Deadline
from planner.core.timed_path import TimedPath
from planner.core.types import Bounds, Obstacle
from planner.geometry.edges import EdgeIndex
from planner.geometry.fields import PotentialCost
from planner.geometry.near_edges import obstacles_near
from planner.geometry.profile3d import clearance_figures
from planner.geometry.world import World
from planner.moving.movers import MoverPack
from planner.moving.tracks import Track
from planner.moving.vertical import FlightHeights, margin_in_height
from planner.planning import plan
from planner.problem.map_build import build_map
from planner.problem.maps import PlanningMap
from planner.problem.problem import PlanningProblem
from planner.replan.events import SimulationConfig
from planner.replan.loop import simulate
from planner.search.layered import LayerEnds, layered_search
from planner.static.taut.tautening import tauten

__all__ = ["GROUPS", "Group", "compile_group", "group_named"]

_START, _GOAL = (1.5, 1.5), (10.5, 10.5)


@dataclass(frozen=True)
class Group:
    """One family of kernels: its name, what it holds (for the log), the plans that compile it.

    ``cost_s`` is about how long compiling it takes on one core after the groups before it
    (what :func:`planner.warmup.workers.lanes` shares out; only the ratios matter).
    """

    name: str
    holds: str
    cost_s: float
    run: Callable[[Deadline], None]


def _tiny_map() -> PlanningMap:
    """A 12 m square with one 2 m block in the middle, at 0.5 m cells."""
    return build_map([[(4, 4), (6, 4), (6, 6), (4, 6)]], bounds=(0, 0, 12, 12), resolution=0.5)


def _crossing() -> Track:
    """A mover crossing the tiny map's diagonal."""
    return Track.constant_velocity("warm-up", 0.5, 0.0, (6.0, 0.0), (0.0, 2.0))


def _static(deadline: Deadline) -> None:
    """The grid algorithms without the APF and the taut pass, each left to its own group."""
    city, config = _tiny_map(), PlannerConfig(local_detours=False, tautening=False)
    for algorithm in (Algorithm.ASTAR_APF, Algorithm.ASTAR_SMOOTH, Algorithm.ASTAR):
        plan(city, _START, _GOAL, algorithm=algorithm, config=config, deadline=deadline)
    free = city.free_mask(1.1)
    grids = [city.search_grid(1.1, PotentialCost(6.0, 1.1, 1.0, 0.1)), city.search_grid(1.1, None)]
    ends = LayerEnds([(3, 3), None], [(20, 20), (20, 20)], [0.0, math.inf], [1.0, 0.0])
    changes = (np.ones(1), np.ones(1))  # the layered search of plans that change level
    layered_search(grids, free[None], changes, ends, deadline)
    shed = Obstacle("shed", shapely.box(4, 4, 6, 6), top_m=2.0)  # a plan at a level's 3D figures
    world, heights = World.create([shed], (0.0, 0.0, 12.0, 12.0)), np.array([0.0, 5.0, 5.0])
    clearance_figures(world, np.array([_START, _START, _GOAL]), heights, 6.0)
    obstacles_near(world, np.array([_START, _GOAL]), 6.0)  # the levels near a path


def _apf(deadline: Deadline) -> None:
    """The APF descent: alone, as the hybrid's local detours, among movers (velocity-aware).

    The detours run only with ``margin_keep`` 0 (a request may ask for it).
    """
    city, config = _tiny_map(), PlannerConfig(tautening=False, margin_keep=0.0)
    for algorithm in (Algorithm.ASTAR_APF, Algorithm.APF):
        plan(city, _START, _GOAL, algorithm=algorithm, config=config, deadline=deadline)
    plan(
        city,
        _START,
        _GOAL,
        algorithm=Algorithm.APF,
        deadline=deadline,
        moving_obstacles=(_crossing(),),
    )


def _taut(deadline: Deadline) -> None:
    """The taut pass, on a bend over a box (the taut pass's own example)."""
    bounds = Bounds(0.0, 0.0, 10.0, 10.0)  # floats, as a map's: int bounds compile another kernel
    index = EdgeIndex.over([shapely.box(4, 0, 6, 4)], bounds)
    bent = np.array([[0.5, 2.0], [5.0, 6.5], [9.5, 2.0]])
    tauten(index, bent, np.array([1.0, 1.0]), deadline=deadline)


def _timed(deadline: Deadline) -> None:
    """The grid algorithms around one mover, then the closed loop (its moving APF detour too)."""
    city, crossing = _tiny_map(), _crossing()
    for algorithm in (Algorithm.ASTAR_APF, Algorithm.ASTAR_SMOOTH, Algorithm.ASTAR):
        plan(
            city,
            _START,
            _GOAL,
            algorithm=algorithm,
            deadline=deadline,
            moving_obstacles=(crossing,),
        )
    turning = Track.from_samples(
        "warm-up", 0.5, [(-1.0, (6.0, 0.0)), (1.0, (6.0, 2.0)), (2.0, (1.5, 6.0))]
    )
    problem = PlanningProblem(city, _START, _GOAL, deadline=deadline)
    for _ in simulate(problem, [crossing, turning], SimulationConfig(max_steps=40)):
        deadline.check("warm-up")
    heights = np.array([0.0, 20.0, 20.0])
    path = TimedPath(np.array([_START, _START, _GOAL]), np.array([0.0, 5.0, 9.0]))
    climb = FlightHeights(path, heights)
    margin_in_height(climb, MoverPack.of([crossing], 1.1), 5.0)  # plans at a level among movers


GROUPS = (
    Group("static", "the search, the fields and the shortcuts", 20.0, _static),
    Group("taut", "the taut pass", 18.0, _taut),
    Group("apf", "the APF descent, its local detours and among movers", 11.0, _apf),
    Group("timed", "the time-aware plans and the closed loop", 18.0, _timed),
)


def group_named(name: str) -> Group:
    """The group called ``name``.

    >>> group_named("taut").holds
    'the taut pass'
    """
    for group in GROUPS:
        if group.name == name:
            return group
    raise KeyError(f"no warm-up group {name!r}; the groups are {[g.name for g in GROUPS]}")


def compile_group(group: Group, deadline: Deadline) -> tuple[float, float]:
    """Run the group's plans, compiling their kernels or loading them from the cache.

    Returns the seconds it took and the CPU seconds this process spent meanwhile.
    """
    planning._KERNELS_READY.set()  # else plan() would warm up first: these plans are the warm-up
    started, cpu = time.perf_counter(), time.process_time()
    group.run(deadline)
    return time.perf_counter() - started, time.process_time() - cpu
