"""The time-aware grid search: SIPP between two world points, its timed polyline, its failure.

Builds what the kernel of :mod:`planner.timed.sipp` needs (the padded free mask and potential cost
the static A* uses, the movers' safe intervals, the legs that join the exact start and goal
to the grid) and runs it in chunks, checking the deadline between them. Where no mover can
come near any cell before the UAV could (no block of the intervals' coarse mask is marked)
and both endpoints sit in free cells of their own, every cell has the one interval
``[t0, inf)`` and SIPP is A* on the same cost, heuristic and tie-break: the static A* kernel
(:func:`planner.search.astar.astar_search`, on the same cached grid) runs it, and the path is flown
at cruise speed. Where no plan keeps the separation,
:class:`~planner.core.errors.NoSafePlanError` names the mover that blocks the static route and when
(:mod:`planner.timed.no_safe_plan`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from planner.core.config import CorridorConfig, TimeAwareConfig
from planner.core.deadline import Deadline
from planner.core.errors import GoalUnreachableError, NoSafePlanError, PlanningError
from planner.moving.movers import MoverPack
from planner.moving.tracks import Track
from planner.problem.maps import PlanningMap
from planner.search.astar import Band, astar_search
from planner.search.corridor import BlockGrid, corridor_search
from planner.search.timed_scratch import TimedScratch
from planner.timed.inputs import SearchInputs, end_cells
from planner.timed.intervals import SafeIntervals, safe_intervals
from planner.timed.no_safe_plan import no_safe_plan_error
from planner.timed.sipp import BUDGET, EXHAUSTED, GOAL, GROW, START, expand, trace
from planner.timed.sipp_steps import pack_params

__all__ = ["TimedPath", "timed_search"]

_CHUNK_EXPANSIONS = 100_000
_WAIT_EPS_S = 1e-9
_WHOLE_GRID = Band(np.zeros(1, np.uint8), np.zeros(1, np.int64), np.zeros(1, np.int64))

Point = tuple[float, float]


@dataclass(frozen=True)
class TimedPath:
    """A timed polyline (waits are repeated points), its grid cells and the search's work."""

    points: np.ndarray
    times_s: np.ndarray
    cells: np.ndarray
    cost: float
    expanded_nodes: int


def timed_search(
    city: PlanningMap,
    start: Point,
    goal: Point,
    tracks: Sequence[Track],
    *,
    required_m: float,
    speed_mps: float,
    can_hover: bool,
    cost: tuple[float, float, float] | None,
    config: TimeAwareConfig,
    deadline: Deadline,
    t0_s: float = 0.0,
    window: tuple[int, int, int, int] | None = None,
    join_radius_cells: float = 3.0,
    corridor: CorridorConfig | None = None,
) -> TimedPath:
    """The cheapest timed path from ``start`` at ``t0_s`` to ``goal`` that keeps separation.

    ``cost`` is the potential ``(danger, floor, weight)`` of the A* cost, or ``None``.
    ``window`` (first row, end row, first column, end column) keeps the search inside those
    cells (a local replan); the error then names no obstacle. With ``corridor`` (and no
    window) SIPP runs first in the band of blocks around the static block route, as the
    static corridor search does (:mod:`planner.search.corridor`), and over the whole grid where the
    band holds no plan: the plan may then cost a little more than the optimum.

    The search runs on the map's search grid first; where that grid cannot join an endpoint
    or holds no block route between them (and there is no ``window``), it runs again on the
    finer move grid, as the static route does (:func:`planner.problem.route.grid_route`).

    Raises :class:`NoSafePlanError` where none exists within ``config.horizon_s``.
    """
    movers = MoverPack.of(tracks, required_m)

    def attempt(inputs: SearchInputs) -> TimedPath:
        if window is not None:
            inputs = inputs.within(window)
        intervals = safe_intervals(
            movers, city.grid, t0_s, config.danger_distance_m, (start[0], start[1], speed_mps)
        )
        deadline.check("time-aware search")
        if window is None and not intervals.blocks.any():
            start_cells = end_cells(inputs, city, start, required_m, join_radius_cells, intervals)
            goal_cells = end_cells(inputs, city, goal, required_m, join_radius_cells, intervals)
            if len(start_cells) == len(goal_cells) == 1:
                blocks = None
                if corridor is not None:
                    blocks = (inputs.blocks(city, required_m, cost, corridor.block_cells),
                              corridor.band_blocks)  # fmt: skip
                found = _static_search(inputs, start, goal, start_cells[0], goal_cells[0],
                                       speed_mps, t0_s, deadline, blocks)  # fmt: skip
                if found.times_s[-1] <= t0_s + config.horizon_s:
                    return found
        with city.timed_scratch.lend() as scratch:
            lent = replace(intervals, status=scratch.status)
            return _sipp(city, inputs, lent, scratch, start, goal, tracks, required_m=required_m,
                         speed_mps=speed_mps, can_hover=can_hover, config=config,
                         deadline=deadline, t0_s=t0_s, window=window,
                         join_radius_cells=join_radius_cells,
                         band=None if corridor is None or window is not None else
                         _band(inputs, city, required_m, cost, corridor, start, goal))  # fmt: skip

    coarse = SearchInputs.of(city, required_m, cost)
    try:
        return attempt(coarse)
    except (NoSafePlanError, GoalUnreachableError):
        ends = (start, goal)
        blocks = (corridor or CorridorConfig()).block_cells
        if window is not None or _routed(coarse, city, ends, required_m, cost, join_radius_cells,
                                         blocks):  # fmt: skip
            raise
    return attempt(SearchInputs.of(city, required_m, cost, fine=True))


def _routed(
    inputs: SearchInputs, city: PlanningMap, ends: tuple[Point, Point], required_m: float,
    cost: tuple[float, float, float] | None, radius_cells: float, block_cells: int,
) -> bool:  # fmt: skip
    """Whether both endpoints join the inputs' grid and a route of its blocks joins them.

    Where they do not, the grid (not the movers) is what failed: a finer grid may succeed.
    """
    if not all(inputs.joins(city, point, required_m, radius_cells) for point in ends):
        return False
    blocks = inputs.blocks(city, required_m, cost, block_cells)
    cells = [blocks.block_of(city.grid.cell_of(*point)) for point in ends]
    try:
        astar_search(blocks.coarse, cells[0], cells[1])
    except PlanningError:
        return False
    return True


def _sipp(
    city: PlanningMap, inputs: SearchInputs, intervals: SafeIntervals, scratch: TimedScratch,
    start: Point, goal: Point, tracks: Sequence[Track], *, required_m: float, speed_mps: float,
    can_hover: bool, config: TimeAwareConfig, deadline: Deadline, t0_s: float,
    window: tuple[int, int, int, int] | None, join_radius_cells: float, band: Band | None,
) -> TimedPath:  # fmt: skip
    """SIPP on the pool's arrays, in ``band`` first (see :func:`timed_search`)."""
    start_cells = end_cells(inputs, city, start, required_m, join_radius_cells, intervals)
    goal_cells = end_cells(inputs, city, goal, required_m, join_radius_cells, intervals)
    search = scratch.search.started(START, t0_s).grown(inputs.free.size + len(intervals.lower))
    state = np.array([1, 0, BUDGET], dtype=np.int64)
    params = pack_params(
        speed_mps=speed_mps, can_hover=can_hover, config=config, start=start, goal=goal,
        t0_s=t0_s,
    )  # fmt: skip
    grid = city.grid
    geometry = (grid.min_x, grid.min_y, grid.resolution_m)
    ends = (start_cells, goal_cells, inputs.cell_id(goal))
    for inside in (band, None) if band is not None else (None,):
        if state[1]:  # the band held no plan: again, over the whole grid
            scratch.search.slot.fill(0)  # (grown arrays, if any, are replaced by clean ones)
            search = scratch.search.started(START, t0_s).grown(
                inputs.free.size + len(intervals.lower)
            )
            state[:] = (1, 0, BUDGET)
        use = inside or _WHOLE_GRID
        while state[2] in (BUDGET, GROW):
            deadline.check("time-aware search")
            if state[2] == GROW:
                intervals = intervals.grown()
                search = search.grown(inputs.free.size + len(intervals.lower))
            state[2] = BUDGET
            expand(
                inputs.moves, inputs.cost, inputs.use_cost,
                (use.marked, use.row_block, use.col_block), inside is not None, grid.cols + 2,
                geometry, intervals.arrays(), ends, params, search.arrays(), state,
                _CHUNK_EXPANSIONS,
            )  # fmt: skip
        if state[2] != EXHAUSTED:
            break
    if state[2] == EXHAUSTED and window is not None:
        raise NoSafePlanError("no plan in the window keeps the separation", obstacle_id=None,
                              time_s=None)  # fmt: skip
    if state[2] == EXHAUSTED:
        raise no_safe_plan_error(city, start, goal, tracks, required_m, speed_mps, t0_s)
    path = trace(search.parent, START, GOAL)
    cells = path[1:-1].copy()
    stored = cells >= inputs.free.size  # interval states: ids above the padded grid
    cells[stored] = intervals.cells[cells[stored] - inputs.free.size]
    points, times, cells_rc = _timed_path(
        path, cells, inputs.grid, start, goal, search.arrive[path], speed_mps
    )
    return TimedPath(points, times, cells_rc, float(search.g[GOAL]), int(state[1]))


def _band(
    inputs: SearchInputs, city: PlanningMap, required_m: float,
    cost: tuple[float, float, float] | None, corridor: CorridorConfig, start: Point, goal: Point,
) -> Band | None:  # fmt: skip
    """The static corridor's band between the endpoints' cells, or None without a block route."""
    blocks = inputs.blocks(city, required_m, cost, corridor.block_cells)
    ends = [blocks.block_of(city.grid.cell_of(*point)) for point in (start, goal)]
    try:
        route = astar_search(blocks.coarse, ends[0], ends[1])
    except PlanningError:  # no block route (or an end off the blocks): SIPP says why
        return None
    return blocks.band(route.cells, corridor.band_blocks)


def _static_search(
    inputs: SearchInputs, start: Point, goal: Point, start_cell: int, goal_cell: int,
    speed_mps: float, t0_s: float, deadline: Deadline, blocks: tuple[BlockGrid, int] | None,
) -> TimedPath:  # fmt: skip
    """SIPP where no mover can matter: the static A* between the endpoints' cells, no waits.

    With ``blocks`` (the block grid and the band's width) it is the static corridor search,
    which is SIPP's band first, then whole grid, when nothing moves. Raises
    :class:`GoalUnreachableError` where no path joins them (as SIPP's failure would).
    """
    pc = inputs.grid.cols + 2
    cells = [(cell // pc - 1, cell % pc - 1) for cell in (start_cell, goal_cell)]
    if blocks is None:
        path = astar_search(inputs.search, cells[0], cells[1], deadline=deadline)
    else:
        path = corridor_search(inputs.search, blocks[0], cells[0], cells[1], blocks[1],
                               deadline).path  # fmt: skip
    positions = np.vstack([start, inputs.grid.centers_of(path.cells), goal])
    flights = np.hypot(*np.diff(positions, axis=0).T) / speed_mps
    times = t0_s + np.concatenate([[0.0], np.cumsum(flights)])
    return TimedPath(positions, times, path.cells, path.cost, path.expanded_nodes)


def _timed_path(path, cells, grid, start, goal, arrivals, speed_mps):
    """Points and times along the states (a repeated point for each wait), and the cells.

    A state is left ``step / speed`` before the next one is reached; any time before that
    since reaching it is a wait.

    >>> from planner.geometry.grid import Grid
    >>> from planner.core.types import Bounds
    >>> grid = Grid.over(Bounds(0, 0, 3, 1), 1.0)
    >>> cells = np.array([6, 7])  # padded cells of (0, 0) and (0, 1)
    >>> arrivals = np.array([0.0, 0.0, 3.0, 3.0])  # a wait at (0.5, 0.5) until 2.75 s
    >>> points, times, _ = _timed_path(None, cells, grid, (0.5, 0.5), (1.5, 0.5), arrivals, 4.0)
    >>> points[:, 0].tolist(), times.tolist()
    ([0.5, 0.5, 0.5, 1.5, 1.5], [0.0, 0.0, 2.75, 3.0, 3.0])
    """
    pc = grid.cols + 2
    cells_rc = np.column_stack([cells // pc - 1, cells % pc - 1]).astype(np.int64)
    centres = grid.centers_of(cells_rc) if len(cells) else np.zeros((0, 2))
    positions = np.vstack([start, centres, goal])
    arrivals = np.asarray(arrivals, dtype=float)
    departures = arrivals[1:] - np.hypot(*np.diff(positions, axis=0).T) / speed_mps
    waits = np.append(departures > arrivals[:-1] + _WAIT_EPS_S, False)
    copies = 1 + waits.astype(np.int64)  # a state that is waited at appears twice
    points = np.repeat(positions, copies, axis=0)
    times = np.repeat(arrivals, copies)
    first = np.concatenate([[0], np.cumsum(copies)[:-1]])
    times[first[waits] + 1] = departures[waits[:-1]]
    return points, times, cells_rc
