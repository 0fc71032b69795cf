"""Moving AI street maps: A* exactness against the scenario optima, and A* speed against peers.

Exactness: ``planner.astar_grid`` must return the scenario's optimal octile length (within
1e-6) on every scenario run. Speed: on the same queries, interleaved query by query (ours, then
the peer), our A* against pyastar2d (a C++ extension) and scikit-image's ``MCP_Geometric``;
the figure that matters is the median of the per-query time ratios ours / peer. Ours searches
a :class:`planner.astar.SearchGrid` prepared once per map, outside the timing, as the planner
does (its map keeps one); pyastar2d takes the weight array per call and has nothing to
prepare, and the MCP object is built once per map, also outside the timing. The whole
``astar_grid`` call on the bare grid (padding, move table and fresh working arrays per call)
is timed too, after the peer, and reported beside it. The peers are
imported inside the functions that use them, so that the rest of the suite runs without them.

The peers do not solve quite the same problem, and the suite measures by how much:
pyastar2d charges a diagonal step the same as a straight one (so its paths are not octile
optima), and both peers may cut corners (a diagonal step past a blocked cell), which our A*
and the Moving AI optima forbid.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.datasets import MovingAIMap, load_movingai, movingai_maps
from bench.timing import fraction, median, median_ratio, timed
from planner import astar_grid, warm_up
from planner.astar import SearchGrid, astar_search
from planner.movingai import Scenario

__all__ = [
    "ExactnessRow",
    "MovingAIResults",
    "PeerRow",
    "QueryTiming",
    "check_exactness",
    "compare_mcp",
    "compare_pyastar2d",
    "path_geometry",
    "run",
    "summarise_peer",
]

TOLERANCE = 1e-6
Log = Callable[[str], None]


@dataclass(frozen=True)
class ExactnessRow:
    """How many scenarios of one map size our A* solved with exactly the optimal length."""

    size: int
    maps: int
    scenarios: int
    exact: int
    max_error: float
    which: str

    @property
    def percent_exact(self) -> float:
        """Share of exact answers, in percent."""
        return 100.0 * self.exact / self.scenarios if self.scenarios else math.nan


@dataclass(frozen=True)
class QueryTiming:
    """One query timed for us and for a peer, with both answers' lengths (cell units).

    ``ours_ms`` is a search on the prepared grid, ``ours_call_ms`` the whole
    :func:`planner.astar_grid` call on the bare boolean grid (padding and all).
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


@dataclass(frozen=True)
class MovingAIResults:
    """Everything the Moving AI suite measured."""

    exactness: list[ExactnessRow]
    pyastar2d: list[PeerRow]
    mcp: list[PeerRow]
    queries_per_1024_map: int
    mcp_queries_per_1024_map: int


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


def check_exactness(street: MovingAIMap, scenarios: Sequence[Scenario]) -> list[float]:
    """The absolute error of our A* length against each scenario's optimum."""
    blocked = ~street.free
    errors = []
    for scenario in scenarios:
        _, length = astar_grid(blocked, scenario.start, scenario.goal)
        errors.append(abs(length - scenario.optimal_length))
    return errors


def _ours(grid: SearchGrid, scenario: Scenario) -> float:
    """Our A* length (cell units) for one scenario on a prepared grid."""
    return astar_search(grid, scenario.start, scenario.goal).length_cells


def compare_pyastar2d(street: MovingAIMap, scenarios: Sequence[Scenario]) -> list[QueryTiming]:
    """Time our A* and pyastar2d query by query (ours first) on the same grid."""
    import pyastar2d

    grid, blocked = SearchGrid.of(street.free), ~street.free
    weights = np.where(street.free, 1.0, np.inf).astype(np.float32)
    first = scenarios[0]
    _ours(grid, first)  # warm: compiled kernels, touched pages
    astar_grid(blocked, first.start, first.goal)
    pyastar2d.astar_path(weights, first.start, first.goal, allow_diagonal=True)
    rows = []
    for scenario in scenarios:
        ours_length, ours_ms = timed(_ours, grid, scenario)
        path, peer_ms = timed(
            pyastar2d.astar_path, weights, scenario.start, scenario.goal, allow_diagonal=True
        )
        _, call_ms = timed(astar_grid, blocked, scenario.start, scenario.goal)
        peer_length, cuts = (math.inf, False) if path is None else path_geometry(path, street.free)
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
            )  # fmt: skip
        )
    return rows


def compare_mcp(street: MovingAIMap, scenarios: Sequence[Scenario]) -> list[QueryTiming]:
    """Time our A* and ``MCP_Geometric`` (8-connected, unit costs) query by query.

    The MCP object is built once per map, outside the timing (in the peer's favour); each
    timed query is ``find_costs`` (stopping once the goal is reached) plus ``traceback``.
    ``peer_length`` is MCP's own cost to the goal, the geometric length of its path.
    """
    from skimage.graph import MCP_Geometric

    grid, blocked = SearchGrid.of(street.free), ~street.free
    costs = np.where(street.free, 1.0, np.inf)
    mcp = MCP_Geometric(costs, fully_connected=True)

    def route(start: tuple[int, int], goal: tuple[int, int]) -> tuple[float, np.ndarray]:
        cumulative, _ = mcp.find_costs(starts=[start], ends=[goal], find_all_ends=True)
        return float(cumulative[goal]), np.asarray(mcp.traceback(goal))

    first = scenarios[0]
    _ours(grid, first)
    astar_grid(blocked, first.start, first.goal)
    route(first.start, first.goal)
    rows = []
    for scenario in scenarios:
        ours_length, ours_ms = timed(_ours, grid, scenario)
        (peer_cost, path), peer_ms = timed(route, scenario.start, scenario.goal)
        _, call_ms = timed(astar_grid, blocked, scenario.start, scenario.goal)
        _, cuts = path_geometry(path, street.free)
        rows.append(
            QueryTiming(
                street.name,
                scenario.optimal_length,
                ours_ms,
                ours_length,
                call_ms,
                peer_ms,
                peer_cost,
                cuts,
            )  # fmt: skip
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


def _sample(scenarios: Sequence[Scenario], count: int, seed: int) -> list[Scenario]:
    """A seeded random sample (in random order), or all of them if there are fewer."""
    order = np.random.default_rng(seed).permutation(len(scenarios))
    return [scenarios[int(i)] for i in order[:count]]


def _exactness_row(size: int, maps: int, errors: list[float], which: str) -> ExactnessRow:
    exact = sum(error <= TOLERANCE for error in errors)
    return ExactnessRow(size, maps, len(errors), exact, max(errors, default=math.nan), which)


def run(
    root: Path,
    *,
    quick: bool = False,
    seed: int = 2024,
    queries_per_1024_map: int = 300,
    mcp_queries_per_1024_map: int = 25,
    log: Log = lambda message: None,
) -> MovingAIResults:
    """Exactness over every 256 and 512 scenario and a 1024 sample; speed on that sample.

    ``quick`` samples 30 scenarios per 256/512 map, 10 queries per 1024 map (2 for MCP).
    """
    if quick:
        queries_per_1024_map, mcp_queries_per_1024_map = 10, 2
    warm_up()
    exactness = []
    for size in (256, 512):
        errors: list[float] = []
        paths = movingai_maps(root, size)
        for path in paths:
            street = load_movingai(path)
            picked = _sample(street.scenarios, 30, seed) if quick else street.scenarios
            errors += check_exactness(street, picked)
            log(f"movingai exactness {street.name}: {len(picked)} scenarios")
        which = "seeded sample of 30 per map (quick)" if quick else "all"
        exactness.append(_exactness_row(size, len(paths), errors, which))
    pyastar_timings: list[QueryTiming] = []
    mcp_timings: list[QueryTiming] = []
    pyastar_rows, mcp_rows = [], []
    paths = movingai_maps(root, 1024)
    for path in paths:
        street = load_movingai(path)
        picked = _sample(street.scenarios, queries_per_1024_map, seed)
        timings = compare_pyastar2d(street, picked)
        pyastar_rows.append(summarise_peer("pyastar2d", street.name, timings))
        pyastar_timings += timings
        log(f"movingai speed {street.name}: {len(timings)} queries vs pyastar2d")
        timings = compare_mcp(street, picked[:mcp_queries_per_1024_map])
        mcp_rows.append(summarise_peer("MCP_Geometric", street.name, timings))
        mcp_timings += timings
        log(f"movingai speed {street.name}: {len(timings)} queries vs MCP_Geometric")
    every_map = f"all {len(paths)} maps"
    pyastar_rows.append(summarise_peer("pyastar2d", every_map, pyastar_timings))
    mcp_rows.append(summarise_peer("MCP_Geometric", every_map, mcp_timings))
    sampled_errors = [abs(t.ours_length - t.optimal_length) for t in pyastar_timings]
    which = f"seeded sample of {queries_per_1024_map} per map: the speed queries below"
    exactness.append(_exactness_row(1024, len(paths), sampled_errors, which))
    return MovingAIResults(
        exactness, pyastar_rows, mcp_rows, queries_per_1024_map, mcp_queries_per_1024_map
    )
