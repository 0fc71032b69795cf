"""Hamburg maps: build time, and astar_apf against astar_smooth, astar and apf on seeded pairs.

Each footprint set's OpenStreetMap buildings are projected to metres and rasterised on a 1 m
grid. Two samplings of seeded pairs (:mod:`bench.scenarios.hamburg_pairs`) are reported: anywhere
in the largest free region, and in the open (clearance >= the 6 m danger distance: depots and drop
points in streets and yards). For each pair the four planners run one after the other (warm),
each path that reaches the goal is measured exactly, and for ``astar_apf`` and
``astar_smooth`` compared with the shortest path that keeps the same minimum clearance (the
"gap", :mod:`bench.suites.hamburg_gaps`). The figures and the headline ratios against
``astar_smooth``, the baseline a user would pick instead, are :mod:`bench.suites.hamburg_summary`'s.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from bench.common.datasets import HAMBURG_DATASETS, Footprints, load_footprints
from bench.common.timing import median, timed
from bench.scenarios.hamburg_pairs import (
    BASELINE,
    PairOutcome,
    largest_region,
    plan_pairs,
    sample_pairs,
)
from bench.suites.hamburg_gaps import CrossCheckRow, cross_check, measure_gaps
from bench.suites.hamburg_summary import (
    AlgorithmRow,
    BottleneckRow,
    RatioRow,
    bottlenecks,
    ratios,
    summarise,
)
from planner import Algorithm, PlannerConfig, PlanningMap, UAVConfig, build_map, warm_up

__all__ = ["BuildRow", "DatasetRun", "HamburgResults", "run", "run_dataset"]

Point = tuple[float, float]
Log = Callable[[str], None]


@dataclass(frozen=True)
class BuildRow:
    """Map build time (rasterise and fields), median of a few builds."""

    obstacles: int
    cells: tuple[int, int]
    builds: int
    median_ms: float
    min_ms: float
    max_ms: float


@dataclass(frozen=True)
class HamburgResults:
    """Everything the Hamburg suite measured."""

    dataset: str
    required_clearance_m: float
    build: BuildRow
    rows: list[AlgorithmRow]
    ratio_rows: list[RatioRow]
    bottleneck_rows: list[BottleneckRow]
    crosscheck: CrossCheckRow | None
    pairs_per_sampling: int
    gap_pairs: int
    median_straight_m: dict[str, float]
    region_cells: tuple[int, int]


def _build(footprints: Footprints, builds: int) -> tuple[PlanningMap, BuildRow]:
    times, city = [], None
    for _ in range(builds):
        city, ms = timed(build_map, footprints.obstacles, bounds=footprints.bounds, resolution=1.0)
        times.append(ms)
    assert city is not None
    row = BuildRow(
        len(footprints.obstacles), city.grid.shape, builds, median(times), min(times), max(times)
    )
    return city, row


@dataclass(frozen=True)
class DatasetRun:
    """How the suite runs on one footprint set.

    The gap is measured on the first ``gap_pairs`` pairs of each sampling (all when None);
    the cross-check takes the ``crosscheck_paths`` shortest astar_apf paths (its solver's time
    grows fast with the obstacles in a path's ellipse). ``config`` (else the defaults) is every
    planner's tuning; ``quick`` plans 4 pairs per sampling and checks at most 1 path.
    """

    dataset: str = "hamburg_1km2"
    pairs: int = 100
    builds: int = 5
    crosscheck_paths: int = 10
    gap_pairs: int | None = None
    gap_workers: int = 2
    seed: int = 7
    config: PlannerConfig | None = None
    quick: bool = False

    def sized(self) -> DatasetRun:
        """The run cut down to a smoke run's size when ``quick``, else itself."""
        if not self.quick:
            return self
        return replace(self, pairs=4, builds=2, crosscheck_paths=min(self.crosscheck_paths, 1))


def run(
    root: Path,
    *,
    quick: bool = False,
    pairs: int = 50,
    datasets: Sequence[str] = tuple(HAMBURG_DATASETS),
    log: Log = lambda message: None,
) -> list[HamburgResults]:
    """The suite on every footprint set; ``quick``: 4 pairs per sampling, 1 km2 and Stellingen.

    The cross-check with extremitypathfinder runs on the first map only.
    """
    if quick:
        datasets = [d for d in datasets if d in ("hamburg_1km2", "hamburg_stellingen")]
    return [
        run_dataset(
            root,
            DatasetRun(
                dataset=name, quick=quick, pairs=pairs, crosscheck_paths=10 if index == 0 else 0
            ),
            log=log,
        )
        for index, name in enumerate(datasets)
    ]


def _length(outcome: PairOutcome) -> float:
    return outcome.length_m


def run_dataset(
    root: Path, options: DatasetRun = DatasetRun(), *, log: Log = lambda message: None
) -> HamburgResults:
    """The suite on one map, as ``options`` say."""
    options = options.sized()
    dataset, pairs, config = options.dataset, options.pairs, options.config
    uav = UAVConfig()
    required = uav.required_clearance_m
    footprints = load_footprints(root, dataset)
    city, build = _build(footprints, options.builds)
    log(f"hamburg {dataset} build: median {build.median_ms:.0f} ms over {options.builds} builds")
    warm_up()
    samplings = {
        "anywhere": sample_pairs(city, pairs, options.seed, required_m=required, open_space=False),
        "open space": sample_pairs(
            city, pairs, options.seed + 1, required_m=required, open_space=True
        ),
    }
    warm = samplings["open space"][:1]
    plan_pairs(city, warm, "warm-up", uav=uav, config=config)  # derived fields cached
    outcomes: list[PairOutcome] = []
    for name, chosen in samplings.items():
        outcomes += plan_pairs(city, chosen, name, uav=uav, config=config)
        log(f"hamburg {dataset} {name}: {len(chosen)} pairs planned")
    outcomes = measure_gaps(
        footprints, outcomes, pairs=options.gap_pairs, workers=options.gap_workers, profile=True
    )
    log(f"hamburg {dataset}: gaps measured")
    reached = [o for o in outcomes if o.reached and o.algorithm == Algorithm.ASTAR_APF.value]
    can_check = importlib.util.find_spec("extremitypathfinder") is not None
    check = (
        cross_check(footprints, sorted(reached, key=_length)[: options.crosscheck_paths])
        if options.crosscheck_paths and can_check
        else None
    )
    straight = {
        name: median([math.dist(a, b) for a, b in chosen]) for name, chosen in samplings.items()
    }
    gap_pairs = options.gap_pairs
    return HamburgResults(
        dataset=dataset,
        required_clearance_m=required,
        build=build,
        rows=summarise(outcomes, required),
        ratio_rows=ratios(outcomes, Algorithm.ASTAR_APF.value)
        + ratios(outcomes, Algorithm.ASTAR_APF.value, Algorithm.ASTAR.value)
        + ratios(outcomes, BASELINE, Algorithm.ASTAR.value)
        + ratios(outcomes, Algorithm.APF.value),
        bottleneck_rows=bottlenecks(city, outcomes, required),
        crosscheck=check,
        pairs_per_sampling=pairs,
        gap_pairs=pairs if gap_pairs is None else min(pairs, gap_pairs),
        median_straight_m=straight,
        region_cells=(largest_region(city, required, 4), largest_region(city, required, 8)),
    )
