"""Our A* against its peers on Moving AI queries, one query at a time: times and answers.

On the same queries, interleaved query by query (ours, then the peer), our A* against
pyastar2d (a C++ extension) and scikit-image's ``MCP_Geometric``; the figure that matters is
the median of the per-query time ratios ours / peer. Ours searches a
:class:`planner.search.astar.SearchGrid` prepared once per map, outside the timing, as the planner
does (its map keeps one); pyastar2d takes the weight array per call and has nothing to
prepare, and the MCP object is built once per map, also outside the timing. The whole
``astar_grid`` call on the bare grid (padding, move table and fresh working arrays per call)
is timed too, after the peer, and reported beside it. The peers are imported inside the
functions that use them, so that the rest of the suite runs without them.

The peers do not solve quite the same problem, and the suite measures by how much:
pyastar2d charges a diagonal step the same as a straight one (so its paths are not octile
optima), and both peers may cut corners (a diagonal step past a blocked cell), which our A*
and the Moving AI optima forbid.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from bench.common.datasets import MovingAIMap
from bench.common.timing import fraction, median, median_ratio, timed
from planner import Scenario, astar_grid
from planner.search.astar import SearchGrid, astar_search

__all__ = [
    "TOLERANCE",
    "PeerRow",
    "QueryTiming",
    "compare_mcp",
    "compare_pyastar2d",
    "path_geometry",
    "summarise_peer",
]

TOLERANCE = 1e-6


@dataclass(frozen=True)
class QueryTiming:
    """One query timed for us and for a peer, with both answers' lengths (cell units).

    ``ours_ms`` is a search on the prepared grid, ``ours_call_ms`` the whole
    :func:`planner.planning.astar_grid` call on the bare boolean grid (padding and all).
    """

    map_name: str
    optimal_length: float
    ours_ms: float
    ours_length: float
    ours_call_ms: float
    peer_ms: float
    peer_length: float
    peer_cuts_corners: bool


@dataclass(frozen=True)
class PeerRow:
    """Medians of one peer comparison over a set of queries (one map, or all of them)."""

    peer: str
    maps: str
    queries: int
    ours_ms: float
    peer_ms: float
    ratio: float
    call_ratio: float
    ours_exact: float
    peer_optimal: float
    peer_corner_cutting: float
    peer_length_excess: float


def path_geometry(cells: np.ndarray, free: np.ndarray) -> tuple[float, bool]:
    """Octile length of a path of ``(row, col)`` cells, and whether it cuts a corner.

    >>> free = np.array([[True, False], [True, True]])
    >>> length, cuts = path_geometry(np.array([[0, 0], [1, 1]]), free)
    >>> round(length, 6), cuts
    (1.414214, True)
    >>> path_geometry(np.array([[0, 0], [1, 0], [1, 1]]), free)
    (2.0, False)
    """
    cells = np.asarray(cells, dtype=np.int64)
    if len(cells) < 2:
        return 0.0, False
    steps = np.diff(cells, axis=0)
    diagonal = (steps[:, 0] != 0) & (steps[:, 1] != 0)
    length = float(diagonal.sum() * math.sqrt(2.0) + (~diagonal).sum())
    rows, cols = cells[:-1, 0], cells[:-1, 1]
    beside_row = free[rows + steps[:, 0], cols]
    beside_col = free[rows, cols + steps[:, 1]]
    cuts = bool((diagonal & ~(beside_row & beside_col)).any())
    return length, cuts


def _ours(grid: SearchGrid, scenario: Scenario) -> float:
    """Our A* length (cell units) for one scenario on a prepared grid."""
    return astar_search(grid, scenario.start, scenario.goal).length_cells


def compare_pyastar2d(street: MovingAIMap, scenarios: Sequence[Scenario]) -> list[QueryTiming]:
    """Time our A* and pyastar2d query by query (ours first) on the same grid."""
    import pyastar2d

    weights = np.where(street.free, 1.0, np.inf).astype(np.float32)
    query = partial(pyastar2d.astar_path, weights, allow_diagonal=True)

    def measure(path: np.ndarray | None) -> tuple[float, bool]:
        return (math.inf, False) if path is None else path_geometry(path, street.free)

    return _interleaved(street, scenarios, query, measure)


def compare_mcp(street: MovingAIMap, scenarios: Sequence[Scenario]) -> list[QueryTiming]:
    """Time our A* and ``MCP_Geometric`` (8-connected, unit costs) query by query.

    The MCP object is built once per map, outside the timing (in the peer's favour); each
    timed query is ``find_costs`` (stopping once the goal is reached) plus ``traceback``.
    ``peer_length`` is MCP's own cost to the goal, the geometric length of its path.
    """
    from skimage.graph import MCP_Geometric

    costs = np.where(street.free, 1.0, np.inf)
    mcp = MCP_Geometric(costs, fully_connected=True)

    def route(start: tuple[int, int], goal: tuple[int, int]) -> tuple[float, np.ndarray]:
        cumulative, _ = mcp.find_costs(starts=[start], ends=[goal], find_all_ends=True)
        return float(cumulative[goal]), np.asarray(mcp.traceback(goal))

    def measure(answer: tuple[float, np.ndarray]) -> tuple[float, bool]:
        return answer[0], path_geometry(answer[1], street.free)[1]

    return _interleaved(street, scenarios, route, measure)


def _interleaved(
    street: MovingAIMap,
    scenarios: Sequence[Scenario],
    peer: Callable[[tuple[int, int], tuple[int, int]], Any],
    measure: Callable[[Any], tuple[float, bool]],
) -> list[QueryTiming]:
    """Per query: our search, the peer's ``peer(start, goal)``, our whole call; all warmed first.

    ``measure`` reads the peer's answer (its length, whether it cuts corners), outside the timing.
    """
    grid, blocked = SearchGrid.of(street.free), ~street.free
    first = scenarios[0]
    _ours(grid, first)  # warm: compiled kernels, touched pages
    astar_grid(blocked, first.start, first.goal)
    peer(first.start, first.goal)
    rows = []
    for scenario in scenarios:
        ours_length, ours_ms = timed(_ours, grid, scenario)
        answer, peer_ms = timed(peer, scenario.start, scenario.goal)
        _, call_ms = timed(astar_grid, blocked, scenario.start, scenario.goal)
        peer_length, cuts = measure(answer)
        rows.append(
            QueryTiming(
                street.name,
                scenario.optimal_length,
                ours_ms,
                ours_length,
                call_ms,
                peer_ms,
                peer_length,
                cuts,
            )
        )
    return rows


def summarise_peer(peer: str, maps: str, timings: Sequence[QueryTiming]) -> PeerRow:
    """Medians of times, the median per-query ratio, and how the peer's answers compare."""
    optimal = [t.optimal_length for t in timings]
    return PeerRow(
        peer=peer,
        maps=maps,
        queries=len(timings),
        ours_ms=median([t.ours_ms for t in timings]),
        peer_ms=median([t.peer_ms for t in timings]),
        ratio=median_ratio([t.ours_ms for t in timings], [t.peer_ms for t in timings]),
        call_ratio=median_ratio([t.ours_call_ms for t in timings], [t.peer_ms for t in timings]),
        ours_exact=fraction([abs(t.ours_length - t.optimal_length) <= TOLERANCE for t in timings]),
        peer_optimal=fraction(
            [abs(t.peer_length - t.optimal_length) <= TOLERANCE for t in timings]
        ),
        peer_corner_cutting=fraction([t.peer_cuts_corners for t in timings]),
        peer_length_excess=median_ratio([t.peer_length for t in timings], optimal) - 1.0,
    )
