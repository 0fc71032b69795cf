"""Moving AI street maps: A* exactness against the scenario optima, and A* speed against peers.

Exactness: ``planner.planning.astar_grid`` must return the scenario's optimal octile length
(within 1e-6) on every scenario run. Speed: on the same queries, interleaved query by query, our A*
against pyastar2d and scikit-image's ``MCP_Geometric`` (:mod:`bench.suites.movingai_peers`, which
says how they are timed and how their answers differ); the figure that matters is the median of
the per-query time ratios ours / peer.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bench.common.datasets import MovingAIMap, load_movingai, movingai_maps
from bench.suites.movingai_peers import (
    TOLERANCE,
    PeerRow,
    QueryTiming,
    compare_mcp,
    compare_pyastar2d,
    summarise_peer,
)
from planner import Scenario, astar_grid, warm_up

__all__ = [
    "ExactnessRow",
    "MovingAIResults",
    "check_exactness",
    "run",
]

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
class MovingAIResults:
    """Everything the Moving AI suite measured."""

    exactness: list[ExactnessRow]
    pyastar2d: list[PeerRow]
    mcp: list[PeerRow]
    queries_per_1024_map: int
    mcp_queries_per_1024_map: int


def check_exactness(street: MovingAIMap, scenarios: Sequence[Scenario]) -> list[float]:
    """The absolute error of our A* length against each scenario's optimum."""
    blocked = ~street.free
    errors = []
    for scenario in scenarios:
        _, length = astar_grid(blocked, scenario.start, scenario.goal)
        errors.append(abs(length - scenario.optimal_length))
    return errors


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
