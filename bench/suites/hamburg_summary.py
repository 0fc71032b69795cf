"""The Hamburg suite's figures: per-planner rows, per-pair ratios, and the pairs' bottlenecks.

The headline ratios are against ``astar_smooth`` (plain A* with the same clearance-keeping
shortcuts, the baseline a user would pick instead), as medians of per-pair ratios.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from bench.common.timing import fraction, median, median_ratio, percentile
from bench.scenarios.hamburg_pairs import BASELINE, PairOutcome, Point
from planner import PlanningMap

__all__ = ["AlgorithmRow", "BottleneckRow", "RatioRow", "bottlenecks", "ratios", "summarise"]


@dataclass(frozen=True)
class AlgorithmRow:
    """One planner over one sampling: success, medians, violations and the gap."""

    sampling: str
    algorithm: str
    pairs: int
    reached: int
    median_length_m: float
    median_min_clearance_m: float
    median_planning_ms: float
    p90_planning_ms: float
    median_call_ms: float
    p90_call_ms: float
    median_mean_clearance_m: float
    median_danger_share: float
    median_expanded: float
    endpoint_capped: float
    checked: int
    violations: int
    clearance_disagreement_m: float
    gap_paths: int
    gap_missing: int
    gap_median: float
    gap_p90: float
    profile_gap_median: float = math.nan
    danger_share_pooled: float = math.nan

    @property
    def success_percent(self) -> float:
        """Share of pairs reached, in percent."""
        return 100.0 * self.reached / self.pairs if self.pairs else math.nan


@dataclass(frozen=True)
class RatioRow:
    """Per-pair ratios of one planner against a baseline, over pairs both reached."""

    sampling: str
    algorithm: str
    baseline: str
    pairs: int
    length_ratio: float
    min_clearance_ratio: float
    mean_clearance_ratio: float
    planning_time_ratio: float
    call_time_ratio: float
    longer_share: float
    less_clear_share: float
    min_clearance_ratio_p10: float
    min_clearance_ratio_p90: float


@dataclass(frozen=True)
class BottleneckRow:
    """How much clearance the pairs allow at most, and how much ``astar_apf`` takes of it.

    The bottleneck clearance of a pair is the largest ``c`` (in 0.1 m steps) at which its two
    cells stay 4-connected through cells whose centre keeps ``c``: a grid estimate of the best
    minimum clearance any path could keep (within about a cell of the exact value).
    """

    sampling: str
    pairs: int
    median_bottleneck_m: float
    median_share_taken: float
    share_allowing_target: float


def summarise(outcomes: Sequence[PairOutcome], required_m: float) -> list[AlgorithmRow]:
    """One row per (sampling, planner); medians over the paths that reached the goal."""
    rows = []
    keys = dict.fromkeys((o.sampling, o.algorithm) for o in outcomes)
    for sampling, algorithm in keys:
        mine = [o for o in outcomes if (o.sampling, o.algorithm) == (sampling, algorithm)]
        ok = [o for o in mine if o.reached]
        with_path = [o for o in mine if len(o.waypoints)]
        gaps = [o.gap for o in ok if math.isfinite(o.gap)]
        tried = [o for o in ok if not math.isnan(o.shortest_m)]
        rows.append(
            AlgorithmRow(
                sampling=sampling,
                algorithm=algorithm,
                pairs=len(mine),
                reached=len(ok),
                median_length_m=median([o.length_m for o in ok]),
                median_min_clearance_m=median([o.min_clearance_m for o in ok]),
                median_planning_ms=median([o.planning_ms for o in ok]),
                p90_planning_ms=percentile([o.planning_ms for o in ok], 90),
                median_call_ms=median([o.call_ms for o in ok]),
                p90_call_ms=percentile([o.call_ms for o in ok], 90),
                median_mean_clearance_m=median([o.mean_clearance_m for o in ok]),
                median_danger_share=median([o.danger_share for o in ok]),
                median_expanded=median([float(o.expanded_nodes) for o in ok]),
                endpoint_capped=fraction(
                    [o.min_clearance_m >= o.endpoint_clearance_m - 1e-6 for o in ok]
                ),
                checked=len(with_path),
                violations=sum(
                    min(o.min_clearance_m, o.shapely_clearance_m) < required_m - 1e-9
                    for o in with_path
                ),
                clearance_disagreement_m=max(
                    (abs(o.min_clearance_m - o.shapely_clearance_m) for o in with_path),
                    default=math.nan,
                ),
                gap_paths=len(gaps),
                gap_missing=len(tried) - len(gaps),
                gap_median=median(gaps),
                gap_p90=percentile(gaps, 90),
                profile_gap_median=median(
                    [o.profile_gap for o in ok if math.isfinite(o.profile_gap)]
                ),
                danger_share_pooled=_pooled_danger(ok),
            )
        )
    return rows


def _pooled_danger(outcomes: Sequence[PairOutcome]) -> float:
    """The share of all the paths' length within the danger distance."""
    length = sum(o.length_m for o in outcomes)
    return sum(o.length_m * o.danger_share for o in outcomes) / length if length else math.nan


def _reached_by_pair(
    outcomes: Sequence[PairOutcome], sampling: str
) -> dict[int, dict[str, PairOutcome]]:
    """The outcomes of one sampling that reached the goal, by pair index then algorithm."""
    by_pair: dict[int, dict[str, PairOutcome]] = {}
    for o in outcomes:
        if o.sampling == sampling and o.reached:
            by_pair.setdefault(o.pair, {})[o.algorithm] = o
    return by_pair


def _per_pair(ours: Sequence[PairOutcome], theirs: Sequence[PairOutcome], field: str) -> float:
    """The median over pairs of ``ours.field / theirs.field``."""
    return median_ratio([getattr(o, field) for o in ours], [getattr(o, field) for o in theirs])


def ratios(
    outcomes: Sequence[PairOutcome], algorithm: str, baseline: str = BASELINE
) -> list[RatioRow]:
    """Per-pair ratios ``algorithm / baseline`` (length, clearances, search and call time)."""
    rows = []
    for sampling in dict.fromkeys(o.sampling for o in outcomes):
        by_pair = _reached_by_pair(outcomes, sampling)
        both = [p for p in by_pair.values() if algorithm in p and baseline in p]
        ours, theirs = [p[algorithm] for p in both], [p[baseline] for p in both]
        length = [a.length_m / b.length_m for a, b in zip(ours, theirs, strict=True)]
        clear = [a.min_clearance_m / b.min_clearance_m for a, b in zip(ours, theirs, strict=True)]
        rows.append(
            RatioRow(
                sampling=sampling,
                algorithm=algorithm,
                baseline=baseline,
                pairs=len(both),
                length_ratio=median(length),
                min_clearance_ratio=median(clear),
                mean_clearance_ratio=_per_pair(ours, theirs, "mean_clearance_m"),
                planning_time_ratio=_per_pair(ours, theirs, "planning_ms"),
                call_time_ratio=_per_pair(ours, theirs, "call_ms"),
                longer_share=fraction([r > 1.0 for r in length]),
                less_clear_share=fraction([r < 1.0 for r in clear]),
                min_clearance_ratio_p10=percentile(clear, 10),
                min_clearance_ratio_p90=percentile(clear, 90),
            )
        )
    return rows


class _Bottlenecks:
    """Connected regions of the cells that keep each clearance level, labelled on demand."""

    def __init__(self, city: PlanningMap, required_m: float, step_m: float = 0.1) -> None:
        self.city = city
        top = float(np.max(city.clearance_m[np.isfinite(city.clearance_m)]))
        self.levels = np.arange(required_m, top, step_m)
        self.labels: dict[int, np.ndarray] = {}

    def _label(self, level: int) -> np.ndarray:
        if level not in self.labels:
            self.labels[level] = ndimage.label(self.city.clearance_m >= self.levels[level])[0]
        return self.labels[level]

    def of(self, start: Point, goal: Point) -> float:
        """The bottleneck clearance of a pair (bisection over the levels; NaN if none)."""
        a, b = self.city.grid.cell_of(*start), self.city.grid.cell_of(*goal)

        def joined(level: int) -> bool:
            labels = self._label(level)
            return bool(labels[a]) and labels[a] == labels[b]

        low, high = 0, len(self.levels) - 1
        if not joined(low):
            return math.nan
        while low < high:
            middle = (low + high + 1) // 2
            low, high = (middle, high) if joined(middle) else (low, middle - 1)
        return float(self.levels[low])


def bottlenecks(
    city: PlanningMap, outcomes: Sequence[PairOutcome], required_m: float, target: float = 1.5
) -> list[BottleneckRow]:
    """Per sampling: median bottleneck, astar_apf's share of it, where 1.5 x is possible.

    The 1.5 x is taken against the baseline's (``astar_smooth``) minimum clearance.
    """
    finder = _Bottlenecks(city, required_m)
    rows = []
    for sampling in dict.fromkeys(o.sampling for o in outcomes):
        by_pair = _reached_by_pair(outcomes, sampling)
        both = [p for p in by_pair.values() if BASELINE in p and "astar_apf" in p]
        widest = [finder.of(p[BASELINE].start, p[BASELINE].goal) for p in both]
        rows.append(
            BottleneckRow(
                sampling=sampling,
                pairs=len(both),
                median_bottleneck_m=median(widest),
                median_share_taken=median_ratio(
                    [p["astar_apf"].min_clearance_m for p in both], widest
                ),
                share_allowing_target=fraction(
                    [
                        w >= target * p[BASELINE].min_clearance_m
                        for w, p in zip(widest, both, strict=True)
                    ]
                ),
            )
        )
    return rows
