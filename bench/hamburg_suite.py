"""Hamburg maps: build time, and astar_apf against astar_smooth, astar and apf on seeded pairs.

Each footprint set's OpenStreetMap buildings are projected to metres and rasterised on a 1 m
grid. Pairs are
drawn from the free cells of the largest connected part of the free space (at the UAV's
required clearance), so that every pair is joined by some path; two samplings are reported:
anywhere in that free space, and in the open (clearance >= the 6 m danger distance: depots and
drop points in streets and yards). For each pair the four planners run one after the other
(warm), and each path that reaches the goal is measured exactly (length, minimum clearance),
with its length-weighted mean clearance and share of length inside the danger distance (the
planner's metrics), its minimum clearance checked independently with shapely, and, for
``astar_apf`` and ``astar_smooth``, compared with the shortest path that keeps the same
minimum clearance (the "gap"), found by :mod:`bench.visibility`. The headline ratios are
against ``astar_smooth``: plain A* with the same clearance-keeping shortcuts, the baseline a
user would pick instead.
"""

from __future__ import annotations

import importlib.util
import math
import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path

import numpy as np
import shapely
from scipy import ndimage

from bench.datasets import HAMBURG_DATASETS, Footprints, load_footprints
from bench.timing import fraction, median, median_ratio, percentile, timed
from bench.visibility import (
    ellipse_polygon,
    extremitypathfinder_length,
    inflated_obstacles,
    shortest_path,
)
from planner import Algorithm, PlanningError, PlanningMap, UAVConfig, build_map, plan, warm_up

__all__ = [
    "ALGORITHMS",
    "AlgorithmRow",
    "BottleneckRow",
    "BuildRow",
    "GAP_ALGORITHMS",
    "CrossCheckRow",
    "HamburgResults",
    "PairOutcome",
    "RatioRow",
    "bottlenecks",
    "measure_gaps",
    "plan_pairs",
    "ratios",
    "run",
    "run_dataset",
    "sample_pairs",
    "summarise",
]

ALGORITHMS = (Algorithm.ASTAR, Algorithm.APF, Algorithm.ASTAR_SMOOTH, Algorithm.ASTAR_APF)
BASELINE = Algorithm.ASTAR_SMOOTH.value
# the gap is the costly measure (a visibility graph per path): only where a target needs it
GAP_ALGORITHMS = (Algorithm.ASTAR_APF.value, Algorithm.ASTAR_SMOOTH.value)
OPEN_SPACE_M = 6.0  # the paper's danger distance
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


@dataclass(frozen=True, eq=False)
class PairOutcome:
    """One planner on one pair: its status and exact figures, and the reference length."""

    sampling: str
    pair: int
    algorithm: str
    start: Point
    goal: Point
    status: str
    length_m: float = math.nan
    min_clearance_m: float = math.nan
    planning_ms: float = math.nan
    call_ms: float = math.nan
    mean_clearance_m: float = math.nan
    danger_share: float = math.nan
    shapely_clearance_m: float = math.nan
    expanded_nodes: int = 0
    endpoint_clearance_m: float = math.nan
    shortest_m: float = math.nan
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)

    @property
    def reached(self) -> bool:
        """Whether the planner reached the goal."""
        return self.status == "reached"

    @property
    def gap(self) -> float:
        """Length over the shortest length at the same clearance, less one (NaN if none)."""
        if not (math.isfinite(self.shortest_m) and self.shortest_m > 0):
            return math.nan
        return self.length_m / self.shortest_m - 1.0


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


@dataclass(frozen=True)
class CrossCheckRow:
    """Our visibility-graph length against extremitypathfinder's, on the same obstacles."""

    paths: int
    max_abs_difference_m: float
    ours_median_ms: float
    extremitypathfinder_median_ms: float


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


def _largest_region(city: PlanningMap, required_m: float, connectivity: int) -> int:
    structure = ndimage.generate_binary_structure(2, 1 if connectivity == 4 else 2)
    labels, _ = ndimage.label(city.free_mask(required_m), structure=structure)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    return int(sizes.max())


def sample_pairs(
    city: PlanningMap, count: int, seed: int, *, required_m: float, open_space: bool
) -> list[tuple[Point, Point]]:
    """Seeded start-goal pairs at cell centres of the largest connected free region.

    Connectivity is 4-neighbour: A* never cuts a corner, so two cells that touch only at a
    corner are not joined by a step; 4-connected regions are exactly those A* can cross.
    ``open_space`` keeps only cells whose clearance is at least the 6 m danger distance.
    """
    free = city.free_mask(required_m)
    labels, _ = ndimage.label(free)  # the default structure is 4-connectivity
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    pool = labels == int(sizes.argmax())
    if open_space:
        pool &= city.clearance_m >= OPEN_SPACE_M
    cells = np.argwhere(pool)
    rng = np.random.default_rng(seed)
    pairs = []
    for _ in range(count):
        picked = rng.choice(len(cells), size=2, replace=False)
        start, goal = city.grid.centers_of(cells[picked])
        pairs.append(((float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))))
    return pairs


def plan_pairs(
    city: PlanningMap,
    pairs: Sequence[tuple[Point, Point]],
    sampling: str,
    *,
    uav: UAVConfig | None = None,
    algorithms: Sequence[Algorithm] = ALGORITHMS,
) -> list[PairOutcome]:
    """Run every planner on every pair, interleaved pair by pair so that load hits them alike."""
    outcomes = []
    for index, (start, goal) in enumerate(pairs):
        endpoints = float(city.world.distances(np.array([start, goal])).min())
        for algorithm in algorithms:
            try:
                result, call_ms = timed(plan, city, start, goal, algorithm=algorithm, uav=uav)
            except PlanningError as error:
                outcomes.append(
                    PairOutcome(sampling, index, algorithm.value, start, goal, error.code)
                )
                continue
            metrics = result.metrics
            outcomes.append(
                PairOutcome(
                    sampling,
                    index,
                    algorithm.value,
                    start,
                    goal,
                    result.status.value,
                    length_m=metrics.length_m,
                    min_clearance_m=metrics.min_clearance_m,
                    planning_ms=metrics.planning_ms,
                    call_ms=call_ms,
                    mean_clearance_m=metrics.mean_clearance_m,
                    danger_share=metrics.danger_share,
                    shapely_clearance_m=city.world.polyline_clearance(result.waypoints),
                    expanded_nodes=metrics.expanded_nodes,
                    endpoint_clearance_m=endpoints,
                    waypoints=result.waypoints,
                )
            )
    return outcomes


class _Footprints:
    """The building polygons with a spatial index, to inflate only those near a path."""

    def __init__(self, footprints: Footprints) -> None:
        self.geometries = np.array([o.geometry for o in footprints.obstacles], dtype=object)
        self.tree = shapely.STRtree(self.geometries)
        self.bounds = footprints.bounds

    def inflated_near(
        self, outcome: PairOutcome, tolerance_m: float, quad_segs: int
    ) -> shapely.Geometry:
        """The footprints that can matter to a path no longer than ``outcome``'s, inflated."""
        window = ellipse_polygon(outcome.start, outcome.goal, outcome.length_m)
        reach = shapely.buffer(window, outcome.min_clearance_m + 1.0)
        near = self.geometries[self.tree.query(reach)]
        return inflated_obstacles(
            near, outcome.min_clearance_m, bounds=self.bounds, tolerance_m=tolerance_m,
            quad_segs=quad_segs,
        )  # fmt: skip


def _shortest_lengths(
    footprints: Footprints, outcomes: Sequence[PairOutcome], tolerance_m: float
) -> list[float]:
    """The shortest length at each outcome's own minimum clearance (one process's share)."""
    index = _Footprints(footprints)
    lengths = []
    for outcome in outcomes:
        obstacles = index.inflated_near(outcome, tolerance_m, quad_segs=16)
        found = shortest_path(
            obstacles, outcome.start, outcome.goal, upper_bound_m=outcome.length_m
        )
        lengths.append(found.length_m)
    return lengths


def measure_gaps(
    footprints: Footprints,
    outcomes: Sequence[PairOutcome],
    *,
    tolerance_m: float = 0.02,
    algorithms: Sequence[str] = GAP_ALGORITHMS,
    pairs: int | None = None,
    workers: int = 1,
) -> list[PairOutcome]:
    """Fill ``shortest_m`` (the shortest length at its clearance) for reached ``algorithms``.

    Only the first ``pairs`` pairs of each sampling are measured when it is given; ``workers``
    processes share the work (the references are independent, and no timing is taken here).
    """
    wanted = [
        i
        for i, o in enumerate(outcomes)
        if o.reached and o.min_clearance_m > 0 and o.algorithm in algorithms
        and (pairs is None or o.pair < pairs)
    ]  # fmt: skip
    chosen = [outcomes[i] for i in wanted]
    if workers > 1 and len(chosen) > 1:
        shares = [chosen[k::workers] for k in range(workers)]
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(workers, mp_context=context) as pool:
            done = list(
                pool.map(partial(_shortest_lengths, footprints, tolerance_m=tolerance_m), shares)
            )
        lengths = [0.0] * len(chosen)
        for k, share in enumerate(done):
            lengths[k::workers] = share
    else:
        lengths = _shortest_lengths(footprints, chosen, tolerance_m)
    measured = list(outcomes)
    for i, length in zip(wanted, lengths, strict=True):
        measured[i] = replace(outcomes[i], shortest_m=length)
    return measured


def cross_check(
    footprints: Footprints, outcomes: Sequence[PairOutcome], *, tolerance_m: float = 0.1
) -> CrossCheckRow:
    """Solve the gap's shortest paths with both solvers on the same (coarser) obstacles."""
    index = _Footprints(footprints)
    differences, ours_ms, theirs_ms = [], [], []
    for outcome in outcomes:
        obstacles = index.inflated_near(outcome, tolerance_m, quad_segs=8)
        ours, ms = timed(
            shortest_path, obstacles, outcome.start, outcome.goal, upper_bound_m=outcome.length_m
        )
        ours_ms.append(ms)
        theirs, ms = timed(
            extremitypathfinder_length, obstacles, outcome.start, outcome.goal,
            upper_bound_m=outcome.length_m,
        )  # fmt: skip
        theirs_ms.append(ms)
        differences.append(abs(ours.length_m - theirs))
    return CrossCheckRow(
        len(outcomes), max(differences, default=math.nan), median(ours_ms), median(theirs_ms)
    )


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
            )
        )
    return rows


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


def run(
    root: Path,
    *,
    quick: bool = False,
    pairs: int = 50,
    gap_pairs: int | None = 12,
    datasets: Sequence[str] = tuple(HAMBURG_DATASETS),
    log: Log = lambda message: None,
) -> list[HamburgResults]:
    """The suite on every footprint set; ``quick``: 4 pairs per sampling, 1 km2 and Stellingen.

    The cross-check with extremitypathfinder runs on the first map only.
    """
    if quick:
        datasets = [d for d in datasets if d in ("hamburg_1km2", "hamburg_stellingen")]
    return [
        run_dataset(root, dataset=name, quick=quick, pairs=pairs, gap_pairs=gap_pairs, log=log,
                    crosscheck_paths=10 if index == 0 else 0)
        for index, name in enumerate(datasets)
    ]  # fmt: skip


def run_dataset(
    root: Path,
    *,
    quick: bool = False,
    seed: int = 7,
    pairs: int = 100,
    builds: int = 5,
    crosscheck_paths: int = 10,
    dataset: str = "hamburg_1km2",
    gap_pairs: int | None = 12,
    gap_workers: int = 2,
    log: Log = lambda message: None,
) -> HamburgResults:
    """The suite on one map; ``quick`` plans 4 pairs per sampling and checks at most 1 path."""
    if quick:
        pairs, builds, crosscheck_paths = 4, 2, min(crosscheck_paths, 1)
    uav = UAVConfig()
    required = uav.required_clearance_m
    footprints = load_footprints(root, dataset)
    city, build = _build(footprints, builds)
    log(f"hamburg {dataset} build: median {build.median_ms:.0f} ms over {builds} builds")
    warm_up()
    samplings = {
        "anywhere": sample_pairs(city, pairs, seed, required_m=required, open_space=False),
        "open space": sample_pairs(city, pairs, seed + 1, required_m=required, open_space=True),
    }
    plan_pairs(city, samplings["open space"][:1], "warm-up", uav=uav)  # derived fields cached
    outcomes: list[PairOutcome] = []
    for name, chosen in samplings.items():
        outcomes += plan_pairs(city, chosen, name, uav=uav)
        log(f"hamburg {dataset} {name}: {len(chosen)} pairs planned")
    outcomes = measure_gaps(footprints, outcomes, pairs=gap_pairs, workers=gap_workers)
    log(f"hamburg {dataset}: gaps measured")
    reached = [o for o in outcomes if o.reached and o.algorithm == Algorithm.ASTAR_APF.value]
    can_check = importlib.util.find_spec("extremitypathfinder") is not None
    check = (
        cross_check(footprints, reached[:crosscheck_paths])
        if crosscheck_paths and can_check
        else None
    )
    straight = {
        name: median([math.dist(a, b) for a, b in chosen]) for name, chosen in samplings.items()
    }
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
        region_cells=(_largest_region(city, required, 4), _largest_region(city, required, 8)),
    )
