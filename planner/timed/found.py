"""What a time-aware search found: its states traced back into a timed path, waits as points.

A finished SIPP search (:mod:`planner.timed.sipp`) holds each state's parent and arrival;
:func:`traced` follows the parents from the goal back to the start, turns interval states into
their cells, and flies the cells' centres as a :class:`~planner.core.timed_path.TimedPath` in which
each wait is a repeated point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.core.timed_path import TimedPath
from planner.problem.problem import PlanningProblem
from planner.search.timed_scratch import SearchArrays
from planner.timed.sipp import GOAL, START, trace

__all__ = ["FoundPath", "traced"]

_WAIT_EPS_S = 1e-9


@dataclass(frozen=True)
class FoundPath:
    """What a search found: its timed path (waits are repeated points), grid cells, cost, work."""

    path: TimedPath
    cells: np.ndarray
    cost: float
    expanded_nodes: int


def traced(
    problem: PlanningProblem,
    search: SearchArrays,
    interval_cells: np.ndarray,
    padded_size: int,
    expanded: int,
) -> FoundPath:
    """The path a finished search found, from its arrays (``search``: parents, arrivals, g).

    States above ``padded_size`` (the padded grid's cells) are intervals, whose cells
    ``interval_cells`` names.
    """
    states = trace(search.parent, START, GOAL)
    cells = states[1:-1].copy()
    stored = cells >= padded_size  # interval states: ids above the padded grid
    cells[stored] = interval_cells[cells[stored] - padded_size]
    path, cells_rc = _timed_path(problem, cells, search.arrive[states])
    return FoundPath(path, cells_rc, float(search.g[GOAL]), expanded)


def _timed_path(
    problem: PlanningProblem, cells: np.ndarray, arrivals: np.ndarray
) -> tuple[TimedPath, np.ndarray]:
    """The timed path along the states (a repeated point for each wait), and their cells.

    ``cells`` are the padded cells of the states between start and goal, ``arrivals`` when each
    state (start and goal included) is reached. A state is left ``step / speed`` before the
    next one is reached; any time before that since reaching it is a wait.

    >>> from planner.problem.map_build import build_map
    >>> problem = PlanningProblem(build_map([], bounds=(0, 0, 3, 1)), (0.5, 0.5), (1.5, 0.5))
    >>> cells = np.array([6, 7])  # padded cells of (0, 0) and (0, 1)
    >>> arrivals = np.array([0.0, 0.0, 3.0, 3.0])  # a wait at (0.5, 0.5) until 2.75 s
    >>> path, _ = _timed_path(problem, cells, arrivals)
    >>> path.points[:, 0].tolist(), path.times_s.tolist()
    ([0.5, 0.5, 0.5, 1.5, 1.5], [0.0, 0.0, 2.75, 3.0, 3.0])
    """
    grid = problem.city.grid
    pc = grid.cols + 2
    cells_rc = np.column_stack([cells // pc - 1, cells % pc - 1]).astype(np.int64)
    centres = grid.centers_of(cells_rc) if len(cells) else np.zeros((0, 2))
    positions = np.vstack([problem.start, centres, problem.goal])
    arrivals = np.asarray(arrivals, dtype=float)
    flights = np.hypot(*np.diff(positions, axis=0).T) / problem.uav.speed_mps
    departures = arrivals[1:] - flights
    waits = np.append(departures > arrivals[:-1] + _WAIT_EPS_S, False)
    copies = 1 + waits.astype(np.int64)  # a state that is waited at appears twice
    points = np.repeat(positions, copies, axis=0)
    times = np.repeat(arrivals, copies)
    first = np.concatenate([[0], np.cumsum(copies)[:-1]])
    times[first[waits] + 1] = departures[waits[:-1]]
    return TimedPath(points, times), cells_rc
