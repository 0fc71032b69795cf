"""The time-aware grid search: SIPP between a problem's endpoints, its timed polyline, its failure.

Builds what the kernel of :mod:`planner.timed.sipp` needs (the padded free mask and potential cost
the static A* uses, the movers' safe intervals, the legs that join the exact start and goal
to the grid) and runs it in chunks of about 50 ms each (their size follows the measured cost of
an expansion), checking the deadline between them. Where no mover can
come near any cell before the UAV could (no block of the intervals' coarse mask is marked)
and both endpoints sit in free cells of their own, every cell has the one interval
``[t0, inf)`` and SIPP is A* on the same cost, heuristic and tie-break: the static A* kernel
(:func:`planner.search.astar.astar_search`, on the same cached grid) runs it, and the path is flown
at cruise speed. Where no plan keeps the separation,
:class:`~planner.core.errors.NoSafePlanError` names the mover that blocks the static route and when
(:mod:`planner.timed.no_safe_plan`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from planner.core.config import CorridorConfig, GridSearch
from planner.core.errors import GoalUnreachableError, NoSafePlanError, PlanningError
from planner.core.timed_path import TimedPath
from planner.moving.movers import MoverPack
from planner.problem.problem import PlanningProblem
from planner.search.astar import Band, astar_search
from planner.search.corridor import BlockGrid, corridor_search
from planner.search.timed_scratch import TimedScratch
from planner.timed.chunks import FIRST_CHUNK, next_chunk
from planner.timed.found import FoundPath, traced
from planner.timed.inputs import SearchInputs, end_cells
from planner.timed.intervals import SafeIntervals, safe_intervals
from planner.timed.no_safe_plan import no_safe_plan_error
from planner.timed.sipp import BUDGET, EXHAUSTED, GROW, START, expand
from planner.timed.sipp_steps import pack_params
from planner.timed.zone_cells import zone_table

__all__ = ["FoundPath", "timed_search"]

_T0_S = 0.0  # a search departs at t = 0 on its movers' clock
_WHOLE_GRID = Band(np.zeros(1, np.uint8), np.zeros(1, np.int64), np.zeros(1, np.int64))

Window = tuple[int, int, int, int]


@dataclass(frozen=True)
class _Search:
    """One timed search: the problem, its movers packed, the window and corridor it keeps to."""

    problem: PlanningProblem
    movers: MoverPack
    window: Window | None
    corridor: CorridorConfig | None


def timed_search(
    problem: PlanningProblem, movers: MoverPack, window: Window | None = None
) -> FoundPath:
    """The cheapest timed path from ``problem.start`` at t = 0 to its goal that keeps separation.

    ``movers`` are the tracks to keep the separation from (packed, on the clock of the
    departure); the map, the vehicle, the cost (the potential of
    :func:`planner.timed.inputs.potential_cost`), ``config.time_aware`` and the deadline are
    the problem's. ``window`` (first row, end row, first column, end column) keeps the search
    inside those cells (a local replan); the error then names no obstacle. With
    ``config.grid_search`` ``corridor`` (and no window) SIPP runs first in the band of blocks
    around the static block route, as the static corridor search does
    (:mod:`planner.search.corridor`), and over the whole grid where the band holds no plan: the
    plan may then cost a little more than the optimum (not with zones with periods: their
    plans search the whole grid).

    The search runs on the map's search grid first; where that grid cannot join an endpoint
    or holds no block route between them (and there is no ``window``), it runs again on the
    finer move grid, as the static route does (:func:`planner.problem.route.grid_route`).

    The problem's zones with periods (``problem.timed_zones``) close their cells in their
    windows (:mod:`planner.timed.zone_cells`): the search may pass before a zone opens, wait
    at its edge until it closes, or go round. With no movers and no such zones nothing bounds
    the plan in time (as the static planner), so ``config.time_aware.horizon_s`` does not
    apply.

    Raises :class:`NoSafePlanError` where none exists within ``config.time_aware.horizon_s``.
    """
    if not movers.count and not problem.timed_zones:
        problem = _without_horizon(problem)
    config = problem.config
    # the band follows the block route without the zones with periods: a wait in it may cost
    # far more than the way round a zone outside it, so such zones search the whole grid
    banded = config.grid_search is GridSearch.CORRIDOR and not problem.timed_zones
    corridor = config.corridor if banded else None
    search = _Search(problem, movers, window, corridor)
    coarse = SearchInputs.of(problem)
    try:
        return _attempt(search, coarse)
    except (NoSafePlanError, GoalUnreachableError):
        blocks = (corridor or CorridorConfig()).block_cells
        if window is not None or _routed(coarse, problem, blocks):
            raise
    return _attempt(search, SearchInputs.of(problem, fine=True))


def _without_horizon(problem: PlanningProblem) -> PlanningProblem:
    """The problem with no time-aware horizon (a plan may arrive however late)."""
    timing = replace(problem.config.time_aware, horizon_s=math.inf)
    return problem.with_config(replace(problem.config, time_aware=timing))


def _attempt(search: _Search, inputs: SearchInputs) -> FoundPath:
    """The search on one grid: the static A* where no mover nor zone matters, else SIPP."""
    problem = search.problem
    zones = zone_table(problem, inputs.search, inputs.fine)
    if search.window is not None:
        inputs = inputs.within(search.window)
    start, speed = problem.start, problem.uav.speed_mps
    danger_m = problem.config.time_aware.danger_distance_m
    origin = (start[0], start[1], speed)
    grid = problem.city.grid
    intervals = safe_intervals(search.movers, grid, _T0_S, danger_m, origin, zones=zones)
    problem.deadline.check("time-aware search")
    if search.window is None and not intervals.blocks.any():
        found = _unhindered(search, inputs, intervals)
        if found is not None:
            return found
    with problem.city.timed_scratch.lend() as scratch:
        lent = replace(intervals, status=scratch.status)
        band = None
        if search.corridor is not None and search.window is None:
            band = _band(inputs, problem, search.corridor)
        return _sipp(search, inputs, lent, scratch, band)


def _unhindered(
    search: _Search, inputs: SearchInputs, intervals: SafeIntervals
) -> FoundPath | None:
    """The static search where both endpoints sit in free cells of their own, if in time."""
    problem = search.problem
    start_cells = end_cells(inputs, problem, problem.start, intervals)
    goal_cells = end_cells(inputs, problem, problem.goal, intervals)
    if not len(start_cells) == len(goal_cells) == 1:
        return None
    blocks = None
    if search.corridor is not None:
        corridor = search.corridor
        blocks = (inputs.blocks(problem, corridor.block_cells), corridor.band_blocks)
    found = _static_search(inputs, problem, (start_cells[0], goal_cells[0]), blocks)
    if found.path.end_s <= _T0_S + problem.config.time_aware.horizon_s:
        return found
    return None


def _routed(inputs: SearchInputs, problem: PlanningProblem, block_cells: int) -> bool:
    """Whether both endpoints join the inputs' grid and a route of its blocks joins them.

    Where they do not, the grid (not the movers) is what failed: a finer grid may succeed.
    """
    ends = (problem.start, problem.goal)
    if not all(inputs.joins(problem, point) for point in ends):
        return False
    blocks = inputs.blocks(problem, block_cells)
    cells = [blocks.block_of(problem.city.grid.cell_of(*point)) for point in ends]
    try:
        astar_search(blocks.coarse, cells[0], cells[1])
    except PlanningError:
        return False
    return True


def _sipp(
    search: _Search,
    inputs: SearchInputs,
    intervals: SafeIntervals,
    scratch: TimedScratch,
    band: Band | None,
) -> FoundPath:
    """SIPP on the pool's arrays, in ``band`` first (see :func:`timed_search`)."""
    problem = search.problem
    start_cells = end_cells(inputs, problem, problem.start, intervals)
    goal_cells = end_cells(inputs, problem, problem.goal, intervals)
    room = inputs.free.size + len(intervals.lower)
    state = np.array([1, 0, BUDGET], dtype=np.int64)
    params = pack_params(problem, _T0_S)
    grid = problem.city.grid
    ends = (start_cells, goal_cells, inputs.cell_id(problem.goal))
    search_arrays = scratch.started(START, _T0_S, room)
    for inside in (band, None) if band is not None else (None,):
        if state[1]:  # the band held no plan: again, over the whole grid
            scratch.search.slot.fill(0)  # (grown arrays, if any, are replaced by clean ones)
            room = inputs.free.size + len(intervals.lower)
            search_arrays = scratch.started(START, _T0_S, room)
            state[:] = (1, 0, BUDGET)
        use = inside or _WHOLE_GRID
        chunk = FIRST_CHUNK
        while state[2] in (BUDGET, GROW):
            problem.deadline.check("time-aware search")
            if state[2] == GROW:
                intervals = intervals.grown()
                search_arrays = search_arrays.grown(inputs.free.size + len(intervals.lower))
            state[2] = BUDGET
            began, expanded = time.perf_counter(), int(state[1])
            expand(
                *inputs.steps,
                band=use.arrays,
                use_band=inside is not None,
                pc=grid.cols + 2,
                geometry=grid.frame,
                lazy=intervals.arrays(),
                ends=ends,
                params=params,
                search=search_arrays.arrays(),
                state=state,
                budget=chunk,
            )
            chunk = next_chunk(int(state[1]) - expanded, time.perf_counter() - began)
        if state[2] != EXHAUSTED:
            break
    if state[2] == EXHAUSTED and search.window is not None:
        raise NoSafePlanError(
            "no plan in the window keeps the separation", obstacle_id=None, time_s=None
        )
    if state[2] == EXHAUSTED:
        raise no_safe_plan_error(problem, search.movers)
    return traced(problem, search_arrays, intervals.cells, inputs.free.size, int(state[1]))


def _band(inputs: SearchInputs, problem: PlanningProblem, corridor: CorridorConfig) -> Band | None:
    """The static corridor's band between the endpoints' cells, or None without a block route."""
    blocks = inputs.blocks(problem, corridor.block_cells)
    grid = problem.city.grid
    ends = [blocks.block_of(grid.cell_of(*point)) for point in (problem.start, problem.goal)]
    try:
        route = astar_search(blocks.coarse, ends[0], ends[1])
    except PlanningError:  # no block route (or an end off the blocks): SIPP says why
        return None
    return blocks.band(route.cells, corridor.band_blocks)


def _static_search(
    inputs: SearchInputs,
    problem: PlanningProblem,
    end_cells: tuple[int, int],
    blocks: tuple[BlockGrid, int] | None,
) -> FoundPath:
    """SIPP where no mover can matter: the static A* between the endpoints' cells, no waits.

    ``end_cells`` are the padded cells of start and goal. With ``blocks`` (the block grid and
    the band's width) it is the static corridor search, which is SIPP's band first, then whole
    grid, when nothing moves. Raises :class:`GoalUnreachableError` where no path joins them (as
    SIPP's failure would).
    """
    pc = inputs.grid.cols + 2
    cells = [(cell // pc - 1, cell % pc - 1) for cell in end_cells]
    deadline = problem.deadline
    if blocks is None:
        path = astar_search(inputs.search, cells[0], cells[1], deadline=deadline)
    else:
        path = corridor_search(
            inputs.search, blocks[0], cells[0], cells[1], blocks[1], deadline
        ).path
    positions = np.vstack([problem.start, inputs.grid.centers_of(path.cells), problem.goal])
    flights = np.hypot(*np.diff(positions, axis=0).T) / problem.uav.speed_mps
    times = _T0_S + np.concatenate([[0.0], np.cumsum(flights)])
    return FoundPath(TimedPath(positions, times), path.cells, path.cost, path.expanded_nodes)
