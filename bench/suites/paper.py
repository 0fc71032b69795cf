"""The paper's case: a 20 x 20 m map, two obstacles, five start-goal pairs; its Tables 1 and 2.

The paper's figure is not available to us, so the obstacles are our reconstruction, chosen so
that the straight line of every one of the five pairs is blocked: a 7 x 3 m rectangle and a
circle of radius 2.5 m (a regular 24-gon through the circle's points). The map is rasterised at
0.1 m; the UAV is small for the map (radius 0.2 m, safety distance 0.6 m: 0.8 m required
clearance); the APF settings are the paper's defaults (attraction gain 5, danger distance 6 m).
Table 1 is the minimum obstacle distance, Table 2 the path length: ``astar_apf`` against
``astar_smooth`` (plain A* with the same shortcuts, the baseline a user would pick instead) and
plain ``astar``; ``apf`` runs beside them, and so does ``astar_apf`` with the length rule
(``max_length_ratio=1.02`` against ``astar_smooth``), with the fallback it took (the planner
reports it: ``metrics.length_rule``). Each row also gives the shortest possible length at the
required clearance and at ``astar_apf``'s own minimum clearance
(:mod:`bench.references.visibility`), to tell the length that clearance costs from the length a
planner wastes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import shapely

from bench.common.timing import median_ratio
from bench.references.visibility import inflated_obstacles, shortest_path
from planner import Algorithm, APFConfig, LengthRule, PlannerConfig, UAVConfig, build_map, plan

__all__ = [
    "BOUNDS",
    "OBSTACLES",
    "LENGTH_RULE_RATIO",
    "PAIRS",
    "RESOLUTION_M",
    "UAV",
    "PaperResults",
    "PaperRow",
    "run",
    "run_pairs",
]

BOUNDS = (0.0, 0.0, 21.0, 21.0)
RESOLUTION_M = 0.1
UAV = UAVConfig(radius_m=0.2, safety_distance_m=0.6)
LENGTH_RULE_RATIO = 1.02
RECTANGLE = (4.0, 8.0, 11.0, 11.0)  # min x, min y, max x, max y
CIRCLE = ((13.0, 14.0), 2.5, 24)  # centre, radius, vertices
PAIRS: tuple[tuple[tuple[float, float], tuple[float, float]], ...] = (
    ((10.0, 1.0), (10.0, 20.0)),
    ((1.0, 1.0), (10.0, 20.0)),
    ((1.0, 1.0), (15.0, 20.0)),
    ((1.0, 1.0), (20.0, 20.0)),
    ((15.0, 1.0), (10.0, 20.0)),
)


def _circle() -> shapely.Polygon:
    (x, y), radius, sides = CIRCLE
    angles = np.linspace(0.0, 2 * math.pi, sides, endpoint=False)
    return shapely.Polygon(
        np.column_stack([x + radius * np.cos(angles), y + radius * np.sin(angles)])
    )


OBSTACLES = (shapely.box(*RECTANGLE), _circle())


@dataclass(frozen=True)
class PaperRow:
    """One pair: minimum obstacle distance and length for each planner, and apf's status."""

    start: tuple[float, float]
    goal: tuple[float, float]
    astar_clearance_m: float
    smooth_clearance_m: float
    hybrid_clearance_m: float
    astar_length_m: float
    smooth_length_m: float
    hybrid_length_m: float
    ruled_clearance_m: float
    ruled_length_m: float
    rule: LengthRule
    apf_status: str
    apf_clearance_m: float
    apf_length_m: float
    shortest_at_required_m: float
    shortest_at_hybrid_clearance_m: float

    @property
    def clearance_ratio(self) -> float:
        """``astar_apf`` minimum distance over ``astar_smooth``'s."""
        return self.hybrid_clearance_m / self.smooth_clearance_m

    @property
    def length_ratio(self) -> float:
        """``astar_apf`` length over ``astar_smooth``'s."""
        return self.hybrid_length_m / self.smooth_length_m

    @property
    def clearance_ratio_astar(self) -> float:
        """``astar_apf`` minimum distance over plain ``astar``'s."""
        return self.hybrid_clearance_m / self.astar_clearance_m

    @property
    def length_ratio_astar(self) -> float:
        """``astar_apf`` length over plain ``astar``'s."""
        return self.hybrid_length_m / self.astar_length_m

    @property
    def hybrid_gap(self) -> float:
        """``astar_apf`` length over the shortest at its own minimum clearance, less one."""
        return self.hybrid_length_m / self.shortest_at_hybrid_clearance_m - 1.0


@dataclass(frozen=True)
class PaperResults:
    """The rows and the medians of per-pair ratios against ``astar_smooth``, per danger distance."""

    danger_distance_m: float
    rows: list[PaperRow]
    median_clearance_ratio: float
    median_length_ratio: float
    violations: int
    paths: int

    @property
    def rule_fired(self) -> int:
        """On how many pairs the length rule changed ``astar_apf``'s plan."""
        return sum(r.rule is not LengthRule.NOT_FIRED for r in self.rows)


def _shortest(
    start: tuple[float, float], goal: tuple[float, float], clearance_m: float, bound_m: float
) -> float:
    """The shortest length that keeps ``clearance_m`` (``bound_m``: a known path's length)."""
    obstacles = inflated_obstacles(OBSTACLES, clearance_m, bounds=BOUNDS, tolerance_m=0.002)
    return shortest_path(obstacles, start, goal, upper_bound_m=bound_m).length_m


def run_pairs(
    pairs: Sequence[tuple[tuple[float, float], tuple[float, float]]] = PAIRS,
    *,
    danger_distance_m: float = APFConfig().danger_distance_m,
) -> PaperResults:
    """Plan every pair with the three planners on the reconstructed map."""
    city = build_map(OBSTACLES, bounds=BOUNDS, resolution=RESOLUTION_M)
    config = PlannerConfig(apf=APFConfig(danger_distance_m=danger_distance_m))
    ruled_config = replace(config, max_length_ratio=LENGTH_RULE_RATIO)
    rows = []
    violations = paths = 0
    for start, goal in pairs:
        results = {
            algorithm: plan(city, start, goal, algorithm=algorithm, uav=UAV, config=config)
            for algorithm in Algorithm
        }
        ruled = plan(city, start, goal, algorithm=Algorithm.ASTAR_APF, uav=UAV, config=ruled_config)
        paths += len(results) + 1
        violations += sum(
            r.metrics.min_clearance_m < UAV.required_clearance_m - 1e-9
            for r in [*results.values(), ruled]
        )
        astar = results[Algorithm.ASTAR].metrics
        smooth = results[Algorithm.ASTAR_SMOOTH].metrics
        hybrid = results[Algorithm.ASTAR_APF].metrics
        apf = results[Algorithm.APF].metrics
        rows.append(
            PaperRow(
                start,
                goal,
                astar.min_clearance_m,
                smooth.min_clearance_m,
                hybrid.min_clearance_m,
                astar.length_m,
                smooth.length_m,
                hybrid.length_m,
                ruled.metrics.min_clearance_m,
                ruled.metrics.length_m,
                ruled.metrics.length_rule,
                results[Algorithm.APF].status.value,
                apf.min_clearance_m,
                apf.length_m,
                _shortest(start, goal, UAV.required_clearance_m, astar.length_m),
                _shortest(start, goal, hybrid.min_clearance_m, hybrid.length_m),
            )
        )
    return PaperResults(
        danger_distance_m,
        rows,
        median_ratio([r.hybrid_clearance_m for r in rows], [r.smooth_clearance_m for r in rows]),
        median_ratio([r.hybrid_length_m for r in rows], [r.smooth_length_m for r in rows]),
        violations,
        paths,
    )


def run(
    root: Path | None = None, *, quick: bool = False, log: Callable[[str], None] = print
) -> list[PaperResults]:
    """The paper's settings (danger distance 6 m), and 3 m beside them as a sensitivity check.

    ``root`` and ``log`` are not used (the case is built in): the signature every suite shares.
    """
    pairs = PAIRS[:2] if quick else PAIRS
    return [run_pairs(pairs), run_pairs(pairs, danger_distance_m=3.0)]
