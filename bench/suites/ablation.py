"""Ablation on the Hamburg maps: which part of ``astar_apf`` buys what, side by side in one run.

On the same seeded pairs as the Hamburg suite (anywhere, and in the open), each pair is planned
by nine variants one after the other: smoothed A* (``astar_smooth``, the baseline); + the
potential cost (``astar_apf`` without local detours, grid floors: ``margin_keep=0``); + the APF
detours (grid floors: ``astar_apf`` before issue 23); + the exact floors (``astar_apf``'s
defaults: each stretch keeps its exact clearance up to the danger distance, and the detours
do not run); + the length rule (``max_length_ratio=1.02``); the second and third again with
the old "bottleneck" shortcut rule; and the baseline and ``astar_apf`` with exact A* over the
whole grid (``grid_search="full"``) instead of the default corridor search. Each path is measured
exactly (length, minimum clearance, checked again with shapely), with its length-weighted
mean clearance and share of length inside the 6 m danger distance (the planner's metrics), its
search time (``metrics.planning_ms``), the whole call (time around ``planner.plan``) and the
detours kept; for the length rule, which fallback it took (``metrics.length_rule``, as the
planner reports it).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from bench.common.datasets import HAMBURG_DATASETS, load_footprints
from bench.common.timing import fraction, median, median_ratio, percentile
from bench.scenarios.hamburg_pairs import sample_pairs
from bench.suites.ablation_variants import (
    BASELINE_NAME,
    RULE_NAME,
    VARIANTS,
    Variant,
    map_each,
)
from planner import (
    LengthRule,
    PlannerConfig,
    PlanningError,
    PlanningMap,
    PlanResult,
    UAVConfig,
    plan,
    potential_cost,
    warm_up,
)

__all__ = [
    "AblationOutcome",
    "AblationResults",
    "AblationRow",
    "plan_variants",
    "run",
    "summarise",
]

Point = tuple[float, float]
Pair = tuple[Point, Point]
Log = Callable[[str], None]


@dataclass(frozen=True)
class AblationOutcome:
    """One variant on one pair."""

    dataset: str
    sampling: str
    pair: int
    variant: str
    status: str
    length_m: float = math.nan
    min_clearance_m: float = math.nan
    mean_clearance_m: float = math.nan
    danger_share: float = math.nan
    planning_ms: float = math.nan
    call_ms: float = math.nan
    detours_kept: int = 0
    rule_action: str = ""

    @property
    def reached(self) -> bool:
        """Whether the variant reached the goal."""
        return self.status == "reached"


@dataclass(frozen=True)
class AblationRow:
    """One variant over one sampling of one map; ratios are per pair against astar_smooth."""

    dataset: str
    sampling: str
    variant: str
    pairs: int
    reached: int
    length_ratio: float
    min_clearance_ratio: float
    mean_clearance_ratio: float
    mean_clearance_m: float
    danger_share_median: float
    danger_share_pooled: float
    planning_ms: float
    planning_ms_p90: float
    call_ms: float
    call_ms_p90: float
    call_time_ratio: float
    detours_kept_mean: float
    violations: int
    rule_actions: dict[str, int]


@dataclass(frozen=True)
class AblationResults:
    """The rows, with how the run was made."""

    rows: list[AblationRow]
    pairs_per_sampling: int
    datasets: list[str]
    required_clearance_m: float


def _outcome(
    city: PlanningMap, result: PlanResult, call_ms: float, key: tuple[str, str, int, str]
) -> AblationOutcome:
    metrics = result.metrics
    return AblationOutcome(
        *key,
        status=result.status.value,
        length_m=metrics.length_m,
        min_clearance_m=min(
            metrics.min_clearance_m, city.world.polyline_clearance(result.waypoints)
        ),
        mean_clearance_m=metrics.mean_clearance_m,
        danger_share=metrics.danger_share,
        planning_ms=metrics.planning_ms,
        call_ms=call_ms,
        detours_kept=metrics.detours_kept,
        rule_action="" if metrics.length_rule is LengthRule.OFF else metrics.length_rule.value,
    )


def plan_variants(
    cities: Mapping[str, PlanningMap],
    pairs: Sequence[tuple[Point, Point]],
    *,
    dataset: str,
    sampling: str,
    uav: UAVConfig,
    variants: Sequence[Variant] = VARIANTS,
) -> list[AblationOutcome]:
    """Every variant on every pair, one after the other on each pair, on its map ``cities[name]``.

    A map keeps the derived grids of a few potentials only: variants of different potentials
    planned in turn on one map would rebuild them on every pair, and time that (a service
    running one tuning keeps its grids), so each variant has its own copy (:func:`map_each`).
    """
    outcomes = []
    for index, (start, goal) in enumerate(pairs):
        for variant in variants:
            key, city = (dataset, sampling, index, variant.name), cities[variant.name]
            started = time.perf_counter()
            try:
                result = plan(
                    city, start, goal, algorithm=variant.algorithm, uav=uav, config=variant.config
                )
            except PlanningError as error:
                outcomes.append(AblationOutcome(*key, status=error.code))
                continue
            call_ms = (time.perf_counter() - started) * 1e3
            outcomes.append(_outcome(city, result, call_ms, key))
    return outcomes


def _row(
    key: tuple[str, str, str],
    mine: list[AblationOutcome],
    base: dict[int, AblationOutcome],
    required_m: float,
) -> AblationRow:
    ok = [o for o in mine if o.reached]
    paired = [(o, base[o.pair]) for o in ok if o.pair in base]

    def ratio(field: str) -> float:
        return median_ratio(
            [getattr(o, field) for o, _ in paired], [getattr(b, field) for _, b in paired]
        )

    lengths = sum(o.length_m for o in ok)
    inside = sum(o.length_m * o.danger_share for o in ok)
    return AblationRow(
        *key,
        pairs=len(mine),
        reached=len(ok),
        length_ratio=ratio("length_m"),
        min_clearance_ratio=ratio("min_clearance_m"),
        mean_clearance_ratio=ratio("mean_clearance_m"),
        mean_clearance_m=median([o.mean_clearance_m for o in ok]),
        danger_share_median=median([o.danger_share for o in ok]),
        danger_share_pooled=inside / lengths if lengths > 0 else math.nan,
        planning_ms=median([o.planning_ms for o in ok]),
        planning_ms_p90=percentile([o.planning_ms for o in ok], 90),
        call_ms=median([o.call_ms for o in ok]),
        call_ms_p90=percentile([o.call_ms for o in ok], 90),
        call_time_ratio=ratio("call_ms"),
        detours_kept_mean=float(sum(o.detours_kept for o in ok) / len(ok)) if ok else math.nan,
        violations=sum(o.min_clearance_m < required_m - 1e-9 for o in ok),
        rule_actions=dict(Counter(o.rule_action for o in ok if o.rule_action)),
    )


def summarise(outcomes: Sequence[AblationOutcome], required_m: float) -> list[AblationRow]:
    """One row per (map, sampling, variant), in the order they were planned."""
    rows = []
    for dataset, sampling in dict.fromkeys((o.dataset, o.sampling) for o in outcomes):
        here = [o for o in outcomes if (o.dataset, o.sampling) == (dataset, sampling)]
        base = {o.pair: o for o in here if o.variant == BASELINE_NAME and o.reached}
        for variant in dict.fromkeys(o.variant for o in here):
            mine = [o for o in here if o.variant == variant]
            rows.append(_row((dataset, sampling, variant), mine, base, required_m))
    return rows


def share_fired(row: AblationRow) -> float:
    """The share of the reached pairs on which the length rule changed the plan."""
    fired = sum(n for action, n in row.rule_actions.items() if action != LengthRule.NOT_FIRED)
    return fraction([True] * fired + [False] * (row.reached - fired))


def _warm(cities: Mapping[str, PlanningMap], pairs: Sequence[Pair], uav: UAVConfig) -> None:
    """Fill the maps' derived fields, the length rule's weaker potentials included."""
    for scale in (1.0, 0.25, 0.0625):
        cost = potential_cost(PlannerConfig(), uav.required_clearance_m, scale)
        if cost is not None:
            cities[RULE_NAME].cost_multiplier(cost)
    plan_variants(cities, pairs[:1], dataset="warm-up", sampling="warm-up", uav=uav)


def run(
    root: Path,
    *,
    quick: bool = False,
    seed: int = 7,
    pairs: int = 25,
    datasets: Sequence[str] = tuple(HAMBURG_DATASETS),
    log: Log = lambda message: None,
) -> AblationResults:
    """The ablation on every map; ``quick`` plans 3 pairs per sampling on the 1 km2 map only."""
    if quick:
        pairs, datasets = 3, ("hamburg_1km2",)
    uav = UAVConfig()
    required = uav.required_clearance_m
    warm_up()
    outcomes: list[AblationOutcome] = []
    for dataset in datasets:
        cities = map_each(load_footprints(root, dataset))
        city = cities[BASELINE_NAME]
        samplings = {
            "anywhere": sample_pairs(city, pairs, seed, required_m=required, open_space=False),
            "open space": sample_pairs(city, pairs, seed + 1, required_m=required, open_space=True),
        }
        _warm(cities, samplings["open space"], uav)
        for sampling, chosen in samplings.items():
            outcomes += plan_variants(cities, chosen, dataset=dataset, sampling=sampling, uav=uav)
            log(f"ablation {dataset} {sampling}: {len(chosen)} pairs x {len(VARIANTS)} variants")
    return AblationResults(summarise(outcomes, required), pairs, list(datasets), required)
